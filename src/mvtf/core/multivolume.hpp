// A multivariate dataset: named float32 attributes sampled on one grid, each with its
// value range, and one of them marked as the context (background) attribute.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mvtf/core/volume.hpp"

namespace mvtf {

struct Range {
  float min = 0, max = 0;
  float width() const { return max - min; }
};

// Finite min/max of a volume (NaN and inf are skipped); {0,0} when nothing is finite.
// `nonfinite`, when given, receives the count of the skipped voxels.
Range value_range(VolumeView<const float> v, std::int64_t* nonfinite = nullptr);

struct Attribute {
  std::string name;
  std::shared_ptr<Volume<float>> volume;  // shared: attributes are large and copied rarely
  Range range;
  // NaN and ±Inf voxels (a failed fit, a division by zero in a derived map): left out of
  // the range, shown by no TF; counted so that `info` and the studio can say so.
  std::int64_t nonfinite = 0;
};

class MultiVolume {
 public:
  MultiVolume() = default;
  explicit MultiVolume(const Grid& grid) : grid_(grid) {}

  const Grid& grid() const { return grid_; }
  std::size_t size() const { return attributes_.size(); }
  bool empty() const { return attributes_.empty(); }

  // Adds an attribute; the first one sets the grid if none was given. Throws ArgumentError
  // on a duplicate name or a grid that differs from the dataset's.
  Attribute& add(std::string name, Volume<float> volume);
  Attribute& add(std::string name, std::shared_ptr<Volume<float>> volume);

  const std::vector<Attribute>& attributes() const { return attributes_; }
  const Attribute& at(std::size_t i) const;
  // By name; throws ArgumentError listing the names there are.
  const Attribute& operator[](const std::string& name) const;
  std::optional<std::size_t> find(const std::string& name) const;
  std::vector<std::string> names() const;

  // The context (background) attribute, the first one unless set.
  std::size_t context_index() const { return context_; }
  void set_context(const std::string& name);

 private:
  Grid grid_;
  bool grid_set_ = false;
  std::vector<Attribute> attributes_;
  std::size_t context_ = 0;
};

}  // namespace mvtf
