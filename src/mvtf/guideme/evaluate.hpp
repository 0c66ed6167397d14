// Evaluation harness for GuideME against ground truth (§5.6): a seeded stand-in for the
// user's clicks, the pipeline, and the Dice score of the extracted feature.
//
// Anchor placement (place_truth_anchors), the documented procedure:
//   1. the truth region on the slice is the largest 8-connected component of the voxels
//      whose label is one of `ids` (e.g. enhancing rim + necrosis = the tumour core);
//   2. its outer boundary is traced (Moore-neighbour tracing, clockwise on screen, from
//      its top-left pixel) into a closed list of L pixels;
//   3. anchor i (0..k-1) is contour pixel floor(o + i L / k), with the offset o drawn
//      uniformly from [0, L / k) by std::mt19937_64(seed) — evenly spaced clicks around the
//      feature, starting anywhere;
//   4. each anchor moves to the pixel of highest boundary confidence within a Chebyshev
//      radius r (default 2; ties: the nearer, then the first in raster order), as a user
//      "placing anchor points on the feature's boundary with relatively high boundary
//      confidence" (§5.6.1) would; r = 0 keeps the contour pixels;
//   5. consecutive duplicates are merged.
//
// Spatial fine tuning (§5.4) has a stand-in too (place_truth_screen_lasso): a keep-mode
// lasso on the rendered image around the feature as the user sees it in 3D, with k clicks
// placed by steps 1–3 on the truth's silhouette in that view (the screen pixels whose
// centre the screen rectangle of a truth voxel's 8 corners covers), without snapping.
// The reference fine-tuned its MRI features this way (§5.6.2); it removes what the TF
// reached beyond the feature's outline in that view — the layers a salt dome's
// component spreads into, seen from above — and cannot add what the TF missed.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mvtf/analysis/metrics.hpp"
#include "mvtf/core/labels.hpp"
#include "mvtf/guideme/guideme.hpp"
#include "mvtf/guideme/prompts.hpp"

namespace mvtf::guideme {

struct AnchorPlacement {
  int count = 12;  // k
  std::uint64_t seed = 1;
  int snap_radius = 2;  // r
};

// The outer boundary of a binary region (its nonzero pixels, assumed 8-connected), in
// order; a single pixel gives itself. Empty for an empty image.
std::vector<Pixel> trace_outer_contour(const Image<std::uint8_t>& region);

// Steps 1–5 above. Throws ArgumentError when the labels are absent from the slice,
// count < 3, or the contour has fewer than `count` pixels.
std::vector<Pixel> place_truth_anchors(const Image<Label>& truth_slice, const std::vector<Label>& ids,
                                       const Image<float>& confidence, const AnchorPlacement& placement);

// The slice along `axis` holding the most voxels labelled one of `ids` (ties: the lowest
// index). Throws ArgumentError when they occur nowhere.
std::int64_t largest_label_slice(const LabelVolume& truth, const std::vector<Label>& ids, Axis axis);

// The truth's silhouette in the camera's view: a ceil(width) x ceil(height) image of the
// viewport, 1 where a voxel labelled one of `ids` projects (see above).
Image<std::uint8_t> truth_silhouette(const LabelVolume& truth, const std::vector<Label>& ids,
                                     const ScreenProjection& camera);

// The sides of a 3D view the stand-in rasterises the silhouette at: [1, 8192] pixels each
// (at most 64 Mpixel). Throws ArgumentError naming `field` otherwise.
void check_viewport(double width, double height, const std::string& field);

// The §5.4 stand-in's polygon (screen coordinates, closed): placement.count clicks on the
// outer contour of the silhouette's largest component (placement.seed, no snapping).
// Throws ArgumentError for fewer than 3 clicks, a truth out of view, or a contour shorter
// than the clicks.
std::vector<imgproc::Point2> place_truth_screen_lasso(const LabelVolume& truth, const std::vector<Label>& ids,
                                                      const ScreenProjection& camera,
                                                      const AnchorPlacement& placement);

struct ScreenRefinement {
  std::vector<imgproc::Point2> polygon;
  std::int64_t removed = 0;  // feature voxels outside the polygon
  Confusion confusion;       // the refined feature against the truth
  double dice() const { return confusion.dice(); }
};

// Keeps the voxels of `feature` (nonzero) whose projection falls inside the stand-in's
// polygon, through refine_with_screen_lasso, and scores the result.
ScreenRefinement refine_against_truth(Volume<std::uint8_t>& feature, const LabelVolume& truth,
                                      const std::vector<Label>& ids, const ScreenProjection& camera,
                                      const AnchorPlacement& placement);

// Slice `index` along `axis` of the feature (nonzero) against the truth voxels labelled
// one of `ids`: 1 both, 2 the feature only, 3 the truth only, 0 neither (eval-guideme --png).
Image<std::uint8_t> agreement_slice(const Volume<std::uint8_t>& feature, const LabelVolume& truth,
                                    const std::vector<Label>& ids, Axis axis, std::int64_t index);

// The feature (nonzero) against the truth voxels labelled one of `ids`, whole volume.
Confusion score_feature(const Volume<std::uint8_t>& feature, const LabelVolume& truth, const std::vector<Label>& ids);

struct EvalResult {
  std::vector<Pixel> anchors;
  GuideMeResult run;
  Confusion confusion;  // feature against the truth voxels labelled one of ids, whole volume
  double dice() const { return confusion.dice(); }
  int clicks() const { return static_cast<int>(anchors.size()); }
};

// Places the anchors on the truth of `ids` on the input's slice (input.anchors is
// ignored), runs GuideME and scores the feature. The truth must have the volume's grid.
EvalResult evaluate_guideme(const MultiVolume& mv, const LabelVolume& truth, const std::vector<Label>& ids,
                            GuideMeInput input,
                            const AnchorPlacement& placement = {}, const GuideMeParams& params = {});

// The corrective prompts' stand-in (eval-guideme --corrections): the largest error region of
// the feature against the truth — the larger of the 26-connected components of its false
// positives and of its misses — on the slice along `axis` where it has the most voxels;
// there `placement.count` clicks on the outline of its largest 8-connected part (steps 2–3
// above, no snapping) make an exclude lasso around a false positive or an include lasso
// around a miss, when at least 90 % of what that lasso encloses is the part; a part too thin
// for a lasso, or one that wraps around other pixels (a ring), is brushed along its outline
// instead (a stroke through the contour's pixels, radius 0). nullopt when the feature equals
// the truth.
std::optional<Prompt> correction_prompt(const Volume<std::uint8_t>& feature, const LabelVolume& truth,
                                        const std::vector<Label>& ids, Axis axis, const AnchorPlacement& placement);

}  // namespace mvtf::guideme
