// Where the ray caster reads attribute values: a small abstract interface, so the same
// renderer draws an in-core MultiVolume (MultiVolumeSource, the fast default) and a
// bricked multiresolution store (§6.1.1's virtual memory: the store implements
// SampleSource over its brick cache).
//
// Coordinates. Every point is in level-0 *continuous index* coordinates of grid():
// voxel (i, j, k)'s centre is the point (i, j, k), and world = grid().world(p). The ray
// caster transforms each ray into index space once, so sources never see a world point;
// a store maps p to level l as p / 2^l (voxel centres of level l at 2^l · (i, j, k) +
// (2^l - 1) / 2 for the usual 2x2x2 averaging pyramid; the store states its own rule).
//
// Levels. Level 0 is full resolution, level l is 2^l times coarser along each axis. The
// renderer asks for the level each ray's screen footprint calls for (never finer than
// finest_level()); a source answers from that level or, when those bricks are not
// resident, from the finest coarser level it has, and returns the level it used, so
// the caller can tell that the frame needs refining once the bricks arrive.
//
// Threads. sample() and bounds() are called concurrently from the render threads; a
// source must allow that (a brick cache locks or uses lock-free page tables).
//
// Speed. The ray caster devirtualises the in-core case: when the source is a
// MultiVolumeSource it reads the volumes directly in its inlined hot loop and calls
// none of these virtuals; any other source pays one virtual call per sample.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mvtf/core/multivolume.hpp"

namespace mvtf::render {

using Point3f = std::array<float, 3>;

class SampleSource {
 public:
  virtual ~SampleSource() = default;

  // Level-0 grid (dims, spacing, origin, direction): what world coordinates refer to.
  virtual const Grid& grid() const = 0;
  // Number of resolution levels (>= 1).
  virtual int level_count() const { return 1; }
  // The finest level sample() serves (it answers a finer request from this one): the
  // renderer samples no finer than this, with the step of this level.
  virtual int finest_level() const { return 0; }

  virtual std::size_t attribute_count() const = 0;
  virtual std::string attribute_name(std::size_t attribute) const = 0;
  // Value range of the attribute (what TFs without a range are quantized over).
  virtual Range attribute_range(std::size_t attribute) const = 0;
  std::optional<std::size_t> find(const std::string& name) const;

  // Trilinear values of attributes attrs[0 .. n) at p (level-0 continuous index
  // coordinates, clamped to the grid), read from `level` or the finest coarser level
  // that is resident; writes out[0 .. n) and returns the level used.
  virtual int sample(const Point3f& p, int level, const std::size_t* attrs, std::size_t n, float* out) const = 0;
  // sample() of one attribute at `count` points (a stretch of a ray): out[0 .. count),
  // the coarsest level used returned, and the points answered from a level coarser than
  // asked for added to `coarser`. The default calls sample() per point; a source can do
  // better for points that lie close together (a store looks up each brick once).
  virtual int sample_run(const Point3f* p, std::size_t count, int level, std::size_t attr, float* out,
                         std::uint64_t& coarser) const;
  // The finest level sample() would use at p when asked for `level` (no data read).
  virtual int resident_level(const Point3f& p, int level) const = 0;

  // Min and max of the attribute over the voxels lo .. hi (inclusive level-0 indices,
  // within the grid). A conservative superset (e.g. from per-brick metadata) is allowed;
  // the empty-space skipping grid is built from it.
  virtual Range bounds(std::size_t attribute, const Index3& lo, const Index3& hi) const = 0;
  // bounds() of every cell of the grid of `cell`³-voxel cells (x fastest), each over voxels
  // cell·c - 1 .. cell·c + cell per axis (clipped to the grid), when the source has them at
  // hand (a store's range table); empty otherwise, and the caller asks bounds() per cell.
  virtual std::vector<Range> cell_bounds(std::size_t /*attribute*/, int /*cell*/) const { return {}; }
};

// The in-core source over a MultiVolume (shared, not copied). One level.
class MultiVolumeSource final : public SampleSource {
 public:
  explicit MultiVolumeSource(std::shared_ptr<const MultiVolume> mv);
  // The same voxels placed on another geometry of the same dims (e.g. seismic with a
  // vertical exaggeration, or index space: spacing 1, no rotation, for mixed units such
  // as metres × milliseconds). ArgumentError when the dims differ.
  MultiVolumeSource(std::shared_ptr<const MultiVolume> mv, const Grid& display);
  const MultiVolume& volumes() const { return *mv_; }

  const Grid& grid() const override { return grid_; }
  std::size_t attribute_count() const override { return mv_->size(); }
  std::string attribute_name(std::size_t attribute) const override { return mv_->at(attribute).name; }
  Range attribute_range(std::size_t attribute) const override { return mv_->at(attribute).range; }
  int sample(const Point3f& p, int level, const std::size_t* attrs, std::size_t n, float* out) const override;
  int resident_level(const Point3f&, int) const override { return 0; }
  Range bounds(std::size_t attribute, const Index3& lo, const Index3& hi) const override;

 private:
  std::shared_ptr<const MultiVolume> mv_;
  Grid grid_;
};

}  // namespace mvtf::render
