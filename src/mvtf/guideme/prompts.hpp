// Corrective prompts: after GuideME's first lasso, more prompts refine the same feature, as
// interactive segmentation tools have them (nnInteractive, 3D Slicer): include or exclude,
// each a lasso or a stroke, on any slice of any axis. The default method only (the
// reference has no evidence to add to).
//
// A lasso outlines tissue, so it adds evidence for the TF and space; a stroke is a brush
// that edits the feature in space only:
//   include lasso  its inside (less the rim) is the feature, the band just outside it is not
//                  (as the first lasso's, evidence.hpp), and its inside joins the feature
//                  with the components it touches (connected to the first lasso's or not);
//   exclude lasso  the pixels it encloses are not the feature: outside samples, 1 each (a
//                  statement, where the band is a guess), and removed before labelling;
//   include stroke the brushed pixels join the feature with the components they touch;
//   exclude stroke the brushed pixels are removed before labelling.
// The TF is tuned anew over all the evidence (tune_intervals) and the feature extracted anew
// with the first lasso's vote, the spatial prompts and the extraction's controls. A new TF is
// kept only when its feature refines the last one (keeps 90 % of it after an include, is no
// larger after an exclude), fails no more sanity checks (extraction_warnings) and agrees
// with the prompts' evidence in space at least as well as the last TF's (D over every
// prompt's pixels, as the tuning weighs them): the values of an
// excluded false positive can be the feature's too, and then its exclusion in space is
// the correction, not a narrower TF. The first
// prompt is an include lasso whose points are the anchors the live-wire joins; later lassos
// are taken as drawn (free-hand, their points a polygon).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mvtf/guideme/guideme.hpp"

namespace mvtf::guideme {

enum class PromptKind { include, exclude };
enum class PromptShape { lasso, stroke };

struct Prompt {
  PromptKind kind = PromptKind::include;
  PromptShape shape = PromptShape::lasso;
  Axis axis = Axis::Z;
  std::int64_t index = 0;
  std::vector<Pixel> points;
  int radius = 2;  // strokes: the brush's radius in pixels, [0, 64]
};

// "include" / "exclude", "lasso" / "stroke"; ArgumentError naming `field` otherwise.
PromptKind parse_prompt_kind(const std::string& s, const std::string& field);
PromptShape parse_prompt_shape(const std::string& s, const std::string& field);

// One clear ArgumentError (field `field`) for a prompt that cannot be used on this grid: an
// index off the axis, a point off the slice, a lasso of fewer than 3 points, a later lasso
// crossing itself or enclosing no pixel, a stroke without points or a radius outside
// [0, 64]; and, for the first prompt (`first`), anything but an include lasso.
void check_prompt(const Grid& grid, const Prompt& prompt, bool first, const std::string& field);

// A prompt from its JSON object {"kind": "include"|"exclude" (default include), "shape":
// "lasso"|"stroke" (default lasso), "axis" (default z), "index", "points": [[x, y], ...],
// "radius" (default 2)}, checked as above. ArgumentError naming `field`.key otherwise.
Prompt prompt_from_json(const nlohmann::json& j, const Grid& grid, bool first, const std::string& field);

class PromptSession {
 public:
  // Runs GuideME on `first` (checked as above; the boundary and attributes as GuideMeInput's).
  // Throws ArgumentError for params.reference.
  PromptSession(const MultiVolume& mv, std::vector<std::string> boundary, std::vector<std::string> attributes,
                const Prompt& first, const GuideMeParams& params = {}, const Progress& progress = {});

  // Refines the feature with one more prompt (checked as above); result() is the new one.
  void add(const Prompt& prompt);

  const GuideMeResult& result() const { return result_; }
  const std::vector<Prompt>& prompts() const { return prompts_; }
  double last_update_ms() const { return last_ms_; }

 private:
  void extract();
  // D of a feature over the evidence pixels below.
  double agreement(const Volume<std::uint8_t>& feature) const;
  // Records the voxels of `in` and `out` (on slice `index` along `axis`), out's sharing `out_total`.
  void record(Axis axis, std::int64_t index, const Image<std::uint8_t>* in, const Image<std::uint8_t>* out,
              double out_total);

  const MultiVolume& mv_;
  std::vector<std::string> attributes_;  // of the TF, resolved (all when none were given)
  GuideMeParams params_;
  std::vector<Prompt> prompts_;
  GuideMeResult result_;
  EvidenceSamples samples_;
  SpatialPrompts spatial_;
  std::vector<std::int64_t> in_voxels_, out_voxels_;  // the evidence pixels as voxels
  std::vector<double> out_weights_;
  imgproc::ComponentRuns runs_;
  double last_ms_ = 0;
};

}  // namespace mvtf::guideme
