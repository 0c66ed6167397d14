// The in-core sample source: trilinear interpolation of MultiVolume attributes at level-0
// continuous index coordinates (voxel centres at integers, clamped to the grid), and
// exact min/max scans over index boxes for the empty-space skipping grid.
#include "mvtf/render/sample_source.hpp"

#include <algorithm>
#include <cmath>

#include "mvtf/core/error.hpp"
#include "mvtf/render/trilinear.hpp"

namespace mvtf::render {

std::optional<std::size_t> SampleSource::find(const std::string& name) const {
  for (std::size_t i = 0; i < attribute_count(); ++i)
    if (attribute_name(i) == name) return i;
  return std::nullopt;
}

int SampleSource::sample_run(const Point3f* p, std::size_t count, int level, std::size_t attr, float* out,
                             std::uint64_t& coarser) const {
  int used = level;
  for (std::size_t k = 0; k < count; ++k) {
    const int got = sample(p[k], level, &attr, 1, out + k);
    used = std::max(used, got);
    coarser += got > level ? 1 : 0;
  }
  return used;
}

MultiVolumeSource::MultiVolumeSource(std::shared_ptr<const MultiVolume> mv) : mv_(std::move(mv)) {
  if (!mv_ || mv_->empty()) throw ArgumentError("a render source needs at least one attribute", {}, "volumes");
  grid_ = mv_->grid();
}

MultiVolumeSource::MultiVolumeSource(std::shared_ptr<const MultiVolume> mv, const Grid& display)
    : MultiVolumeSource(std::move(mv)) {
  if (display.dims != grid_.dims)
    throw ArgumentError("display grid " + display.describe() + " does not have the dims of " + grid_.describe(), {},
                        "grid");
  grid_ = display;
}

int MultiVolumeSource::sample(const Point3f& p, int, const std::size_t* attrs, std::size_t n, float* out) const {
  const TrilinearCell c(p, mv_->grid().dims);
  for (std::size_t k = 0; k < n; ++k) out[k] = c.interpolate(mv_->at(attrs[k]).volume->data());
  return 0;
}

Range MultiVolumeSource::bounds(std::size_t attribute, const Index3& lo, const Index3& hi) const {
  const Volume<float>& v = *mv_->at(attribute).volume;
  float mn = std::numeric_limits<float>::infinity(), mx = -mn;
  for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
    for (std::int64_t y = lo[1]; y <= hi[1]; ++y) {
      const float* row = &v(0, y, z);
      for (std::int64_t x = lo[0]; x <= hi[0]; ++x) {
        // NaN fails both comparisons and so never widens the range.
        mn = std::min(mn, row[x]);
        mx = std::max(mx, row[x]);
      }
    }
  return {mn, mx};
}

}  // namespace mvtf::render
