#include "mvtf/core/multivolume.hpp"

#include <cmath>
#include <limits>

namespace mvtf {

Range value_range(VolumeView<const float> v, std::int64_t* nonfinite) {
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  std::int64_t skipped = 0;
  for (float x : v.span()) {
    if (!std::isfinite(x)) {
      ++skipped;
      continue;
    }
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  if (nonfinite) *nonfinite = skipped;
  if (lo > hi) return {0, 0};
  return {lo, hi};
}

Attribute& MultiVolume::add(std::string name, Volume<float> volume) {
  return add(std::move(name), std::make_shared<Volume<float>>(std::move(volume)));
}

Attribute& MultiVolume::add(std::string name, std::shared_ptr<Volume<float>> volume) {
  if (!volume) throw ArgumentError("attribute '" + name + "' has no volume");
  if (find(name)) throw ArgumentError("attribute '" + name + "' already exists");
  if (!grid_set_ && attributes_.empty()) {
    if (grid_.voxel_count() == 0) grid_ = volume->grid();
    grid_set_ = true;
  }
  if (!volume->grid().same_as(grid_))
    throw ArgumentError("attribute '" + name + "' grid " + volume->grid().describe() +
                        " differs from the dataset grid " + grid_.describe());
  std::int64_t nonfinite = 0;
  const Range r = value_range(volume->view(), &nonfinite);
  attributes_.push_back({std::move(name), std::move(volume), r, nonfinite});
  return attributes_.back();
}

const Attribute& MultiVolume::at(std::size_t i) const {
  if (i >= attributes_.size())
    throw ArgumentError("attribute index " + std::to_string(i) + " out of range (" +
                        std::to_string(attributes_.size()) + " attributes)");
  return attributes_[i];
}

std::optional<std::size_t> MultiVolume::find(const std::string& name) const {
  for (std::size_t i = 0; i < attributes_.size(); ++i)
    if (attributes_[i].name == name) return i;
  return std::nullopt;
}

std::vector<std::string> MultiVolume::names() const {
  std::vector<std::string> n;
  for (const auto& a : attributes_) n.push_back(a.name);
  return n;
}

const Attribute& MultiVolume::operator[](const std::string& name) const {
  if (auto i = find(name)) return attributes_[*i];
  std::string have;
  for (const auto& a : attributes_) have += (have.empty() ? "" : ", ") + a.name;
  throw ArgumentError("no attribute '" + name + "' (have: " + have + ")", {}, "attribute");
}

void MultiVolume::set_context(const std::string& name) {
  (void)(*this)[name];
  context_ = *find(name);
}

}  // namespace mvtf
