// The GuideME pipeline (§5.1–5.3): the stages in the order of Figure 5.1, each timed, with
// every input checked before the first stage so a bad request fails fast with one message.
#include "mvtf/guideme/guideme.hpp"

#include <algorithm>
#include <chrono>
#include <string>

#include "mvtf/core/error.hpp"

namespace mvtf::guideme {

namespace {
constexpr double kRetryFarRatio = 1.0;
using Clock = std::chrono::steady_clock;
double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}
}  // namespace

void check_guideme_input(const MultiVolume& mv, const GuideMeInput& input, const GuideMeParams& params) {
  if (input.boundary.empty()) throw ArgumentError("no boundary attribute selected", {}, "boundary");
  for (const auto& name : input.boundary) (void)mv[name];
  for (const auto& name : input.attributes) (void)mv[name];
  check_slice_index(mv.grid(), input.axis, input.index);
  const auto [w, h] = slice_shape(mv.grid(), input.axis);
  if (input.anchors.size() < 3)
    throw ArgumentError("a lasso needs at least 3 anchors, got " + std::to_string(input.anchors.size()), {},
                        "anchors");
  check_anchors(input.anchors, w, h);
  if (const auto& parent = params.parent) {
    if (parent->grid().dims != mv.grid().dims)
      throw ArgumentError("the parent feature is " + std::to_string(parent->grid().dims[0]) + "x" +
                              std::to_string(parent->grid().dims[1]) + "x" + std::to_string(parent->grid().dims[2]) +
                              ", the volume " + std::to_string(mv.grid().dims[0]) + "x" +
                              std::to_string(mv.grid().dims[1]) + "x" + std::to_string(mv.grid().dims[2]),
                          {}, "parent");
    const Image<std::uint8_t> s = extract_slice<std::uint8_t>(parent->view(), input.axis, input.index);
    if (std::none_of(s.pixels.begin(), s.pixels.end(), [](std::uint8_t v) { return v != 0; }))
      throw ArgumentError("the parent feature has no voxel on " + std::string(axis_name(input.axis)) + " = " +
                              std::to_string(input.index) + ", the lasso's slice",
                          {}, "parent");
  }
}

std::shared_ptr<const Volume<std::uint8_t>> parent_from_labels(const Volume<Label>& labels,
                                                                const std::vector<Label>& ids,
                                                                const std::string& field) {
  auto parent = std::make_shared<Volume<std::uint8_t>>(labels.grid());
  std::vector<std::int64_t> count(ids.size(), 0);
  std::int64_t total = 0;
  for (std::int64_t i = 0; i < labels.size(); ++i) {
    const Label v = labels[i];
    if (v == 0) continue;
    bool in = ids.empty();
    for (std::size_t k = 0; k < ids.size(); ++k)
      if (ids[k] == v) in = true, ++count[k];
    (*parent)[i] = in;
    total += in;
  }
  for (std::size_t k = 0; k < ids.size(); ++k)
    if (count[k] == 0)
      throw ArgumentError("the parent's label map has no voxel of label " + std::to_string(ids[k]), {}, field);
  if (total == 0) throw ArgumentError("the parent's label map has no labelled voxel", {}, field);
  return parent;
}

GuideMeResult run_guideme(const MultiVolume& mv, const GuideMeInput& input, const GuideMeParams& params,
                          const Progress& progress) {
  check_guideme_input(mv, input, params);
  const auto [w, h] = slice_shape(mv.grid(), input.axis);

  GuideMeResult r;
  const auto t0 = Clock::now();
  progress.step("confidence", 0);
  r.confidence = boundary_confidence(mv, input.axis, input.index, input.boundary, params.boundary);
  const auto t1 = Clock::now();
  progress.step("live-wire", 0);
  r.lasso_path = closed_live_wire(r.confidence, input.anchors);
  const auto t2 = Clock::now();
  r.lasso = lasso_image(r.lasso_path, w, h);
  if (!params.reference) {
    // A live-wire segment that runs the long way round the outline (cheaper along a strong
    // edge than across a weak spot) cancels the winding of the part it doubles, and the
    // lasso encloses a sliver of what the anchors outline; one that follows an edge away
    // (along a vessel to the next structure) encloses that too. When the lasso and the
    // anchors' polygon differ in area by more than a factor of 2, the polygon is the better
    // lasso: the user placed the anchors on the outline.
    std::vector<imgproc::Point2> polygon;
    for (const Pixel& a : input.anchors) polygon.push_back({double(a.x), double(a.y)});
    const Image<std::uint8_t> outlined = imgproc::fill_polygon(polygon, w, h);
    std::int64_t lasso_area = 0, outlined_area = 0;
    for (std::size_t p = 0; p < outlined.pixels.size(); ++p) {
      lasso_area += r.lasso.pixels[p] != 0;
      outlined_area += outlined.pixels[p] != 0;
    }
    if (2 * lasso_area < outlined_area || lasso_area > 2 * outlined_area) {
      r.lasso = outlined;
      r.lasso_from_anchors = true;
    }
  }
  const auto t3 = Clock::now();
  progress.step("tuning", 0);
  r.tuning = params.reference
                 ? tune_binary_tf(mv, input.attributes, input.axis, input.index, r.lasso, params.tuning)
                 : tune_from_evidence(mv, input.attributes, input.axis, input.index, r.lasso, params.tuning,
                                      params.evidence);
  const auto t4 = Clock::now();
  progress.step("extraction", 0);
  r.feature = Volume<std::uint8_t>(mv.grid());
  imgproc::ComponentRuns runs;
  r.extraction = extract_feature(mv, r.tuning.tf, input.axis, input.index, r.lasso, params.connectivity,
                                 r.feature.view(), runs,
                                 params.reference ? ExtractionControls::reference() : params.extraction);
  std::int64_t area = 0;
  for (const auto v : r.lasso.pixels) area += v != 0;
  r.warnings = extraction_warnings(mv.grid(), input.axis, r.extraction, area);
  r.evidence = params.evidence;
  if (!params.reference && !r.warnings.empty() && params.evidence.far_ratio < kRetryFarRatio) {
    // The TF tells the lasso from the tissue just around it but not from the rest of the
    // slice (a core inside edema: "not as bright as edema" is the whole brain), and the
    // feature runs into it. Tuned again with the rest of the slice as evidence; kept when
    // it fails fewer checks. Measured on `synth brats`: the core from 0.001 to 0.71-0.98.
    EvidenceParams strict = params.evidence;
    strict.far_ratio = kRetryFarRatio;
    TuningResult t = tune_from_evidence(mv, input.attributes, input.axis, input.index, r.lasso, params.tuning, strict);
    Volume<std::uint8_t> f(mv.grid());
    const Extraction e = extract_feature(mv, t.tf, input.axis, input.index, r.lasso, params.connectivity, f.view(),
                                         runs, params.extraction);
    auto w = extraction_warnings(mv.grid(), input.axis, e, area);
    if (w.size() < r.warnings.size()) {
      r.tuning = std::move(t);
      r.feature = std::move(f);
      r.extraction = e;
      r.warnings = std::move(w);
      r.evidence = strict;
      r.retuned = true;
    }
  }
  if (params.parent) {
    // The TF is chosen as without a parent (the retry's evidence is the whole slice, and a
    // parent that stops every leak would hide the sanity checks that ask for it); the
    // feature is then extracted inside the parent. Measured on `synth brats`: choosing the
    // TF with the parent in place took a core from 0.979 to 0.79-0.86.
    SpatialPrompts spatial;
    spatial.parent = params.parent.get();
    r.extraction = extract_feature(mv, r.tuning.tf, input.axis, input.index, r.lasso, params.connectivity,
                                   r.feature.view(), runs,
                                   params.reference ? ExtractionControls::reference() : params.extraction, spatial);
    r.warnings = extraction_warnings(mv.grid(), input.axis, r.extraction, area);
  }
  const auto t5 = Clock::now();
  progress.step("extraction", 1);
  r.times.confidence = ms_between(t0, t1);
  r.times.livewire = ms_between(t1, t2);
  r.times.lasso = ms_between(t2, t3);
  r.times.tuning = ms_between(t3, t4);
  r.times.classify = r.extraction.classify_ms;
  r.times.components = r.extraction.label_ms;
  r.times.total = ms_between(t0, t5);
  return r;
}

}  // namespace mvtf::guideme
