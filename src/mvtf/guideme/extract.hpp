// 3D feature extraction (§5.3.2): classify the whole volume with the tuned binary TF,
// label its 3D connected components, and keep the one whose label is most frequent inside
// the lasso on the lasso's slice.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mvtf/core/multivolume.hpp"
#include "mvtf/core/slice.hpp"
#include "mvtf/imgproc/connected_components.hpp"
#include "mvtf/tf/binary_tf.hpp"

namespace mvtf::guideme {

// Beyond the reference, what the default extraction adds after the dominant component
// (the reference's §5.3.2 is `reference()`: none of it). Both steps are taken only when the
// lasso's slice supports them, so a feature that the lasso outlines well stays as it is:
//
//   leak control: the classified volume opened (eroded by the 3 x 3 x 3 cube `opening`
//     times), its dominant component dilated back as often and kept within the classified
//     voxels, which cuts the feature off where it runs on through necks thinner than the
//     cube — to cortex or vessels of the same values. Taken when it removes at least
//     `min_cut` of the component and its cross-section on the lasso's slice loses at most
//     `max_slice_loss` of Dice against the lasso (a thin feature, which the opening erases,
//     keeps its component).
//   holes: the feature's enclosed holes on every slice along the lasso's axis filled (a
//     tumour core's necrosis inside its enhancing rim), when that raises the lasso slice's
//     Dice against the lasso by `min_fill_gain`: the lasso says the holes are inside.
struct ExtractionControls {
  int opening = 1;
  double min_cut = 0.2;
  double max_slice_loss = 0.02;
  bool fill_holes = true;
  double min_fill_gain = 0.01;
  static ExtractionControls reference() { return {0, 0, 0, false, 0}; }
};

// What is said about the feature in space. Corrective prompts (prompts.hpp): voxels (offsets
// in the grid) that are the feature, whose components join it, and voxels that are not,
// removed before labelling. A parent feature (a core inside its tumour, a geobody inside its
// layer; may be null): the feature lies inside its nonzero voxels, before labelling and after
// hole filling.
struct SpatialPrompts {
  std::vector<std::int64_t> include, exclude;
  const Volume<std::uint8_t>* parent = nullptr;
};

struct Extraction {
  std::int32_t component = 0;        // label of the kept component (0: the TF missed the lasso)
  std::int32_t component_count = 0;  // components of the classified volume
  std::int64_t voxels = 0;           // voxels of the feature (the kept component, then the controls)
  std::int64_t lasso_votes = 0;      // lasso pixels it covers on the slice
  std::int64_t classified_voxels = 0;
  std::int64_t cut_voxels = 0;       // leak control: removed from the component
  std::int64_t filled_voxels = 0;    // holes filled
  std::int64_t slice_voxels = 0;     // the feature's pixels on the lasso's slice
  double slice_dice = 0;             // ... against the lasso
  std::int64_t parent_voxels = 0;    // of the parent feature (SpatialPrompts), 0 without one
  double classify_ms = 0, label_ms = 0;  // stage timings (label_ms includes the controls)
};

// Slice pixel (x, y) of slice `index` along `axis` as a voxel (core/slice.hpp's layout).
Index3 slice_to_voxel(Axis axis, std::int64_t index, int x, int y);

// Writes 1 on the kept component's voxels and 0 elsewhere into `out` (the volume's dims;
// also used as the classification buffer, so no other volume-sized memory is touched).
// `runs` keeps the labelling's buffers between calls. Throws ArgumentError when `out` or
// I_s does not match the volume and slice, or the index is out of range.
Extraction extract_feature(const MultiVolume& mv, const BinaryTF& tf, Axis axis, std::int64_t index,
                           const Image<std::uint8_t>& I_s, imgproc::Connectivity connectivity,
                           VolumeView<std::uint8_t> out, imgproc::ComponentRuns& runs,
                           const ExtractionControls& controls = ExtractionControls::reference(),
                           const SpatialPrompts& spatial = {});

// Convenience: allocates the output.
Volume<std::uint8_t> extract_feature(const MultiVolume& mv, const BinaryTF& tf, Axis axis, std::int64_t index,
                                     const Image<std::uint8_t>& I_s,
                                     imgproc::Connectivity connectivity = imgproc::Connectivity::c26,
                                     Extraction* info = nullptr,
                                     const ExtractionControls& controls = ExtractionControls::reference(),
                                     const SpatialPrompts& spatial = {});

// What a person should be told about a feature before trusting it: one sentence each when
// it takes more than half of the volume, is over 8 times the volume of a ball whose
// cross-section is the lasso (what the slice suggests), spreads on the lasso's own slice
// over 1.5 times the lasso's area, fills over 90 % of its parent, or is empty. `lasso_area`
// in pixels of the slice.
std::vector<std::string> extraction_warnings(const Grid& grid, Axis axis, const Extraction& e,
                                             std::int64_t lasso_area);

}  // namespace mvtf::guideme
