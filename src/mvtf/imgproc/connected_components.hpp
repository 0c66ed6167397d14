// Connected-component labelling of binary images and volumes (run-based union–find).
// Labels are 1..n in the order of each component's first pixel in memory order (x
// fastest, then y, then z) — the numbering scipy.ndimage.label gives a C-ordered (z, y, x)
// array — and 0 is background.
#pragma once

#include <cstdint>
#include <vector>

#include "mvtf/core/slice.hpp"
#include "mvtf/core/volume.hpp"

namespace mvtf::imgproc {

// 4 and 8 for images; 6 (faces), 18 (faces + edges) and 26 (faces + edges + corners) for
// volumes. On a volume one voxel thick, 6 equals 4, and 18 and 26 equal 8.
enum class Connectivity : int { c4 = 4, c8 = 8, c6 = 6, c18 = 18, c26 = 26 };

// Parses "4", "8", "6", "18", "26"; throws ArgumentError otherwise.
Connectivity parse_connectivity(int value);

// The components of a mask as runs of consecutive foreground voxels along x, each run
// tagged with its component. Extraction needs only this (which component covers a voxel,
// how large it is, painting one of them), so it never writes a label per voxel; the
// object keeps its buffers between build() calls.
class ComponentRuns {
 public:
  struct Run {
    std::int32_t begin, end;  // [begin, end) along x
  };

  // Labels the nonzero voxels of `mask`. Throws ArgumentError for 4/8-connectivity on a
  // volume thicker than one slice, or when the mask has more than 2^31 - 1 runs.
  void build(VolumeView<const std::uint8_t> mask, Connectivity connectivity);

  const Index3& dims() const { return dims_; }
  std::int32_t count() const { return count_; }
  // The label of voxel (x, y, z), 0 for background.
  std::int32_t label_at(std::int64_t x, std::int64_t y, std::int64_t z) const;
  // Voxels in component `label` (1..count).
  std::int64_t size_of(std::int32_t label) const { return sizes_[static_cast<std::size_t>(label)]; }

  // Writes every voxel's label (same dims as the mask).
  void paint_labels(VolumeView<std::int32_t> out) const;
  // Writes the labels of slice z (nx * ny values, x fastest); throws ArgumentError when z
  // is outside the volume.
  void paint_slice_labels(std::int64_t z, std::int32_t* out) const;
  // Writes `value` on the voxels of component `label` and 0 elsewhere.
  template <class T>
  void paint_component(std::int32_t label, VolumeView<T> out, T value) const;

 private:
  Index3 dims_{0, 0, 0};
  std::vector<std::int64_t> row_begin_;  // runs of row (y + ny*z) are [row_begin_[r], row_begin_[r+1])
  std::vector<Run> runs_;
  std::vector<std::vector<Run>> slab_runs_;  // per slab, while building
  std::vector<std::int32_t> parent_;  // union-find forest over runs, then the run's label
  std::vector<std::int64_t> sizes_;   // per label, index 0 unused
  std::int32_t count_ = 0;
};

// Labels into `out` (same dims); returns the number of components.
std::int32_t label_components(VolumeView<const std::uint8_t> mask, Connectivity connectivity,
                              VolumeView<std::int32_t> out);
Volume<std::int32_t> label_components(VolumeView<const std::uint8_t> mask, Connectivity connectivity,
                                      std::int32_t* count = nullptr);
// Images: 4- or 8-connectivity.
Image<std::int32_t> label_components(const Image<std::uint8_t>& mask, Connectivity connectivity,
                                     std::int32_t* count = nullptr);

}  // namespace mvtf::imgproc
