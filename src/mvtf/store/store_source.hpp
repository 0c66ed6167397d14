// A store as a render::SampleSource (§6.1.1): the ray caster samples the brick cache.
// A sample asked for at level l is read from level l when the bricks under its trilinear
// cell are resident (and requests them otherwise, at level l only: the level the ray's
// footprint calls for), else from the finest coarser level whose bricks are resident.
// The coarsest level is pinned in the cache, so a sample always has data, never garbage.
//
// Level mapping: level-0 continuous index p is, at level l, q = (p - (2^l - 1)/2) / 2^l
// (the voxel centres of the 2x2x2 mean pyramid, store.hpp). Trilinear interpolation uses
// the same cell location and operation order as render::TrilinearCell, so a level-0
// sample equals the in-core MultiVolumeSource's bit for bit.
#pragma once

#include <algorithm>
#include <memory>

#include "mvtf/render/sample_source.hpp"
#include "mvtf/store/cache.hpp"

namespace mvtf::store {

class CachedStoreSource final : public render::SampleSource {
 public:
  explicit CachedStoreSource(std::shared_ptr<BrickCache> cache);

  BrickCache& cache() const { return *cache_; }
  // The finest level samples use (and request): what the screen footprint of the voxels
  // calls for, chosen by the application (default 0). Not concurrent with sample().
  void set_finest_level(int level) { finest_ = std::clamp(level, 0, level_count() - 1); }
  int finest_level() const { return finest_; }
  // The finest level whose bricks all fit in the cache's unpinned slots: a footprint
  // level at which a view of the whole volume can become fully resident.
  int level_fitting_cache() const;

  const Grid& grid() const override { return grid_; }
  int level_count() const override { return cache_->store().levels(); }
  std::size_t attribute_count() const override { return cache_->store().attribute_count(); }
  std::string attribute_name(std::size_t a) const override { return cache_->store().info().attributes.at(a); }
  Range attribute_range(std::size_t a) const override { return cache_->store().info().ranges.at(a); }
  int sample(const render::Point3f& p, int level, const std::size_t* attrs, std::size_t n, float* out) const override;
  int resident_level(const render::Point3f& p, int level) const override;
  // Union of the level-0 range blocks (8³) the box touches: a superset, as allowed.
  Range bounds(std::size_t attribute, const Index3& lo, const Index3& hi) const override;

 private:
  // Samples at exactly `level` if its bricks are resident (requesting them if `request`);
  // false otherwise. With out == nullptr only residency is checked.
  bool sample_level(const render::Point3f& p, int level, const std::size_t* attrs, std::size_t n, float* out,
                    bool request) const;

  std::shared_ptr<BrickCache> cache_;
  Grid grid_;
  int finest_ = 0;
};

}  // namespace mvtf::store
