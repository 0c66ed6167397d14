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
//
// Speed: sample() runs once per ray sample, so every per-level constant (dims, clamps,
// brick grid, chunk shifts) is computed once at construction; with power-of-two chunks
// (the default 64³) the brick of a voxel is a shift, not a division.
#pragma once

#include <algorithm>
#include <memory>
#include <vector>

#include "mvtf/render/sample_source.hpp"
#include "mvtf/store/cache.hpp"

namespace mvtf::store {

class CachedStoreSource final : public render::SampleSource {
 public:
  explicit CachedStoreSource(std::shared_ptr<BrickCache> cache);

  BrickCache& cache() const { return *cache_; }
  // The finest level samples use (and request): a floor under the level the ray caster
  // asks for from each ray's screen footprint, chosen by the application (default 0; e.g.
  // level_fitting_cache()). Not concurrent with sample().
  void set_finest_level(int level) { finest_ = std::clamp(level, 0, level_count() - 1); }
  int finest_level() const override { return finest_; }
  // The finest level whose bricks all fit in the cache's unpinned slots: a footprint
  // level at which a view of the whole volume can become fully resident.
  int level_fitting_cache() const;

  const Grid& grid() const override { return grid_; }
  int level_count() const override { return cache_->store().levels(); }
  std::size_t attribute_count() const override { return cache_->store().attribute_count(); }
  std::string attribute_name(std::size_t a) const override { return cache_->store().info().attributes.at(a); }
  Range attribute_range(std::size_t a) const override { return cache_->store().info().ranges.at(a); }
  int sample(const render::Point3f& p, int level, const std::size_t* attrs, std::size_t n, float* out) const override;
  // Keeps the previous point's brick: one page-table lookup per brick a run enters.
  int sample_run(const render::Point3f* p, std::size_t count, int level, std::size_t attr, float* out,
                 std::uint64_t& coarser) const override;
  int resident_level(const render::Point3f& p, int level) const override;
  // Union of the level-0 range blocks (8³) the box touches: a superset, as allowed.
  Range bounds(std::size_t attribute, const Index3& lo, const Index3& hi) const override;
  // The range table itself when its blocks are `cell`³ (they are the ray caster's macro
  // cells for chunks divisible by 8): what bounds() gives per cell, without a call each.
  std::vector<Range> cell_bounds(std::size_t attribute, int cell) const override;

 private:
  // Samples at exactly `level` if its bricks are resident (requesting them if `request`);
  // false otherwise. With out == nullptr only residency is checked.
  bool sample_level(const render::Point3f& p, int level, const std::size_t* attrs, std::size_t n, float* out,
                    bool request) const;

  // Per level: q = (p - shift) · inv (inv = 2^-l, exact), clamped like TrilinearGrid.
  struct Level {
    float inv = 1, shift = 0;
    float hi[3] = {0, 0, 0}, base[3] = {0, 0, 0};  // clamp q to [0, hi], base voxel <= base
    std::int64_t step[3] = {0, 0, 0};                // +1 neighbour: 1, or 0 on a 1-voxel axis
    Index3 bricks{1, 1, 1};
  };
  // A sample's trilinear cell at one level: base voxel i, its +1 neighbour i1 (= i on a
  // 1-voxel axis), fractions f, and the bricks b, b1 holding i and i1.
  struct Cell {
    std::int64_t i[3], i1[3];
    Index3 b, b1;  // the bricks of corner 000 and of corner 111
    float f[3];
    bool one_brick() const { return b == b1; }
  };
  void locate(const render::Point3f& p, const Level& lv, Cell& cell) const;
  void in_brick(const Cell& cell, std::int64_t& base, std::int64_t& dx, std::int64_t& dy, std::int64_t& dz) const;

  std::shared_ptr<BrickCache> cache_;
  Grid grid_;
  int finest_ = 0;
  std::vector<Level> levels_;
  Index3 chunk_{1, 1, 1};
  int chunk_shift_[3] = {-1, -1, -1};  // log2 of the chunk edge when a power of two, else -1
  bool shifts_ = false;                // every chunk edge is a power of two
};

}  // namespace mvtf::store
