// GuideME's default TF tuning: the bins of each attribute that the lasso's evidence supports,
// where the reference (Alg. 5.1 / 5.2, tuning.hpp) lets R decide. On real volumes a lasso
// drawn on a feature's boundary takes in partial-volume rims and a share of the tissue
// around it, and f0 then spans nearly every bin; Alg. 5.2 stops at the first drop that does
// not raise R, so the TF stays broad and its component is the whole organ (docs/guideme.md
// has the numbers). Here the lasso is evidence of two kinds:
//
//   inside: the lasso less a rim of `rim` pixels along its path (the partial-volume width),
//   band:   the pixels outside it, beyond a gap of `rim` pixels, in a ring just wide enough
//           to hold band_ratio times as many pixels as the inside (what the user did not
//           select, next to what they did),
//   far:    the rest of the slice beyond the band, weighing far_ratio times the inside in
//           all: the band alone is local, and a TF that tells the feature from the tissue
//           around it can still select most of the slice (a core's band is all edema, and
//           "not as bright as edema" is the whole brain and the zero background),
//
// and each attribute keeps the interval of bins [lo, hi] that best tells the two apart on
// the slice: the one maximizing the Dice of the inside against what the interval selects
// of inside and band,
//
//   D = 2 TP / (|inside| + TP + FP),   FP weighted so band and far count as above,
//
// so bins more frequent in the band than inside go first, and a few pixels of another
// tissue cannot pin an end. Attributes are tuned in the order of the D each reaches alone
// (as Alg. 5.1 orders by R), each with the others' intervals fixed, for `rounds` rounds; an
// attribute narrows from its whole range only when that raises D by min_gain, so attributes
// that do not tell the feature apart leave it alone. Ties go to the wider interval, and
// each end of the chosen one then moves halfway into the empty bins beyond it: the
// evidence leaves the partial-volume rim out, so the gap between the two tissues' values is
// where the feature's surface voxels fall, and its middle is where they are half feature.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mvtf/core/multivolume.hpp"
#include "mvtf/core/slice.hpp"
#include "mvtf/guideme/tuning.hpp"

namespace mvtf::guideme {

struct EvidenceParams {
  int rim = 1;              // pixels: the lasso's inner rim left out, and the gap before the band
  double band_ratio = 1.0;  // band pixels per inside pixel
  double far_ratio = 0;     // the far pixels' total weight per inside pixel (run_guideme's retry: 1)
  double min_gain = 0.005;  // D an attribute must gain to narrow from its whole range
  int rounds = 2;
  // The interval search is quadratic in the bins.
  static constexpr int kMaxBins = 4096;
};

struct SliceEvidence {
  Image<std::uint8_t> inside, band, far;
  int band_width = 0;  // outermost distance (Chebyshev pixels) from the lasso in the band
};

// The inside, the band and the far pixels of a lasso image. The inside keeps the whole lasso when eroding
// the rim would leave less than a quarter of it (a lasso a few pixels wide). Throws
// ArgumentError for an empty lasso or negative parameters.
SliceEvidence slice_evidence(const Image<std::uint8_t>& I_s, const EvidenceParams& params = {});

// Evidence as samples of every attribute's bin: inside (the feature, 1 each) and outside
// (not the feature, each with its weight). Corrective prompts add to it from any slice.
struct EvidenceSamples {
  std::vector<std::vector<std::uint16_t>> inside, outside;  // [attribute][sample]
  std::vector<double> outside_weight;                       // per outside sample
  // The pixels set in `in` (inside) and in `out` (outside) of `slices` (one per attribute,
  // in one order for every call) where every attribute is finite; the new outside samples
  // share the weight `out_total` (< 0: 1 each). Either image may be null.
  void add(const std::vector<const Image<float>*>& slices, const std::vector<Range>& ranges, int bins,
           const Image<std::uint8_t>* in, const Image<std::uint8_t>* out, double out_total);
};

// Adds a lasso's evidence (on the slice of `slices`) to `samples`: the inside 1 each, the
// band sharing band_ratio and the far pixels far_ratio times the inside's count. Returns
// those two totals.
std::array<double, 2> add_lasso_evidence(EvidenceSamples& samples, const std::vector<const Image<float>*>& slices,
                                         const std::vector<Range>& ranges, int bins, const SliceEvidence& evidence,
                                         const EvidenceParams& params);

struct IntervalTuning {
  std::vector<int> lo, hi;                                // per attribute, in the samples' order
  std::vector<std::size_t> order;                         // attributes as Alg. 5.1 orders them
  std::vector<std::pair<std::size_t, TuningStep>> steps;  // (attribute, step) in order
};

// The intervals of the header's rule over the samples; `respond` (may be empty) gives each
// step's R. Throws ArgumentError for no inside sample, bins outside [1, kMaxBins] or no round.
IntervalTuning tune_intervals(const EvidenceSamples& samples, int bins, const EvidenceParams& params,
                              const std::function<Response(const std::vector<int>&, const std::vector<int>&)>& respond = {});

// `like` (masks of the same attributes and bins) with each mask set on its interval only.
BinaryTF interval_tf(const BinaryTF& like, const IntervalTuning& t);

// The tuned TF over `attributes` (one slice each, the lasso's size). Pixels where an
// attribute is not finite are no evidence. TuningResult.f0 is the lasso's span (as the
// reference's), .steps holds one "interval" step per attribute and round (accepted: the
// interval changed; score: its D), .initial and .final the slice's R (eq. 5.4) of f0 and
// of the tuned TF, for comparison with the reference. Throws ArgumentError as
// tune_binary_tf does, and for more than kMaxBins bins.
TuningResult tune_from_evidence(const std::vector<SliceAttribute>& attributes, const Image<std::uint8_t>& I_s,
                                const TuningParams& tuning = {}, const EvidenceParams& params = {});

// On slice `index` along `axis` of `mv`; `attributes` empty means all of them.
TuningResult tune_from_evidence(const MultiVolume& mv, const std::vector<std::string>& attributes, Axis axis,
                                std::int64_t index, const Image<std::uint8_t>& I_s, const TuningParams& tuning = {},
                                const EvidenceParams& params = {});

}  // namespace mvtf::guideme
