// GuideME (§5, Figure 5.1): from a few anchor clicks on one slice to the 3D feature.
//
//   boundary attributes --(diffusion, Canny, eq. 5.1)--> I_b --(live-wire, eq. 5.2)--> lasso
//   lasso --(fill)--> I_s --(Alg. 5.1/5.2 on the slice)--> tuned binary TF
//   tuned TF --(classify volume, 3D components, lasso vote)--> feature
//
// This header is the module's public entry point; the stages have their own headers.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mvtf/core/labels.hpp"
#include "mvtf/core/multivolume.hpp"
#include "mvtf/core/progress.hpp"
#include "mvtf/guideme/confidence.hpp"
#include "mvtf/guideme/evidence.hpp"
#include "mvtf/guideme/extract.hpp"
#include "mvtf/guideme/lasso.hpp"
#include "mvtf/guideme/livewire.hpp"
#include "mvtf/guideme/refine.hpp"
#include "mvtf/guideme/response.hpp"
#include "mvtf/guideme/tuning.hpp"

namespace mvtf::guideme {

// Two methods share the stages. The default tunes the TF from the lasso's evidence inside
// and just outside it (evidence.hpp) and extracts with leak control and hole filling
// (ExtractionControls); `reference` runs the dissertation's Alg. 5.1 / 5.2 and §5.3.2
// exactly, as `tuning` configures them. docs/guideme.md compares them on real volumes.
struct GuideMeParams {
  BoundaryParams boundary;
  bool reference = false;
  TuningParams tuning;      // bins, connectivity and R for both; the rest for the reference
  EvidenceParams evidence;  // the default's tuning
  ExtractionControls extraction;  // the default's extraction (the reference takes none)
  imgproc::Connectivity connectivity = imgproc::Connectivity::c26;  // of the 3D components
  // A parent feature (nonzero voxels; both methods): the feature lies inside it (a core in
  // its tumour, a geobody in its layer). The TF is tuned as without it.
  std::shared_ptr<const Volume<std::uint8_t>> parent;
};

struct GuideMeInput {
  Axis axis = Axis::Z;
  std::int64_t index = 0;
  std::vector<std::string> boundary;    // attributes whose edges guide the lasso (Ā_s)
  std::vector<std::string> attributes;  // attributes of the TF; empty: all
  std::vector<Pixel> anchors;           // ordered clicks on the slice (>= 3)
};

struct StageTimes {  // milliseconds
  double confidence = 0, livewire = 0, lasso = 0, tuning = 0, classify = 0, components = 0, total = 0;
};

struct GuideMeResult {
  Image<float> confidence;        // I_b
  std::vector<Pixel> lasso_path;  // closed live-wire path
  Image<std::uint8_t> lasso;      // I_s
  // The default method's check: the live-wire lasso enclosed less than half or more than
  // twice the anchors' polygon, so I_s is that polygon instead.
  bool lasso_from_anchors = false;
  TuningResult tuning;
  Extraction extraction;
  Volume<std::uint8_t> feature;  // 1 on the extracted component
  std::vector<std::string> warnings;  // extraction_warnings: what the user must be told
  // The default method's evidence parameters that made the TF: params.evidence, or its
  // retry with the rest of the slice as evidence (far_ratio 1) when the first feature failed
  // its sanity checks and the retry fails fewer.
  EvidenceParams evidence;
  bool retuned = false;
  StageTimes times;
};

// ArgumentError for an unknown attribute, an empty boundary list, an index out of range,
// fewer than three anchors or an anchor outside the slice; and for a parent of another
// size than the volume or without a voxel on the lasso's slice.
void check_guideme_input(const MultiVolume& mv, const GuideMeInput& input, const GuideMeParams& params = {});

// A parent feature (GuideMeParams::parent) from a label map: its voxels of `ids` (every
// nonzero voxel when `ids` is empty). ArgumentError naming `field` for an id the map does
// not hold, or a map without a nonzero voxel.
std::shared_ptr<const Volume<std::uint8_t>> parent_from_labels(const Volume<Label>& labels,
                                                                const std::vector<Label>& ids,
                                                                const std::string& field);

// Runs every stage. Throws ArgumentError, before any work, as check_guideme_input; and for
// a lasso enclosing no area.
GuideMeResult run_guideme(const MultiVolume& mv, const GuideMeInput& input, const GuideMeParams& params = {},
                          const Progress& progress = {});

}  // namespace mvtf::guideme
