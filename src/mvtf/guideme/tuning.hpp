// Automated transfer-function tuning (§5.3.1, Algorithms 5.1 and 5.2): a binary AND TF
// starts as f0, the bins of every attribute's values inside the lasso, and is tuned on the
// lasso's slice by dropping bins from the ends of each attribute's mask while the response
// R(I_s, I_c) grows.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mvtf/core/multivolume.hpp"
#include "mvtf/core/slice.hpp"
#include "mvtf/guideme/response.hpp"
#include "mvtf/tf/binary_tf.hpp"

namespace mvtf::guideme {

struct TuningParams {
  ResponseParams response;  // w_r = 0.7, N_min = 0.9 |I_s|
  int bins = kDefaultBins;  // bins per attribute mask (256)
  // Connectivity of the components of I_f on the slice (8 matches the 26 used in 3D).
  imgproc::Connectivity connectivity = imgproc::Connectivity::c8;
  // f0 per attribute: the whole span from the lowest to the highest bin the lasso's values
  // fall in (true), or only the bins they fall in (false, §5.3.1 read literally). A lasso
  // of a few hundred pixels leaves many of 256 bins empty by chance inside the feature's
  // value range; voxels of the feature on other slices fall into those gaps, and the 3D
  // component breaks up. The reference queried large lassos on finely sampled data, where
  // the nonzero bins form (nearly) one span, and its Alg. 5.2 only ever moves the span's
  // two ends, so the span is the model it tunes.
  bool f0_fill_gaps = true;
};

// One attribute on the lasso's slice.
struct SliceAttribute {
  std::string name;
  Range range;  // the attribute's value range: the mask's bins cover it
  Image<float> slice;
};

// One evaluation of R during Alg. 5.1 (phase "order": f0 of that attribute alone) or
// Alg. 5.2 (phase "drop": the TF with `bin` of `attribute` dropped from its `end`).
struct TuningStep {
  std::string phase;  // "order" or "drop"
  std::string attribute;
  std::string end;  // "low" or "high" (drop steps)
  int bin = -1;     // the bin tried (drop steps)
  Response response;
  bool accepted = false;  // drop steps: R rose (and N_c >= N_min), the bin stays dropped
};

struct TuningResult {
  BinaryTF f0;  // the lasso's bins, before tuning
  BinaryTF tf;  // tuned
  std::vector<std::string> order;  // attributes in the order Alg. 5.1 tuned them
  std::vector<std::vector<std::int64_t>> histograms;  // H_i over the lasso, per attribute of f0
  std::vector<TuningStep> steps;  // every evaluation of R, in order
  Response initial;  // R of f0
  Response final;    // R of tf
  int iterations() const { return static_cast<int>(steps.size()); }
};

// Tunes a TF over `attributes` (all of one slice size, that of I_s). f0 and H_i count the
// lasso's finite values only: NaN marks missing data, which the TF model puts in bin 0.
// Throws ArgumentError when the list is empty, a slice differs in size, the lasso is
// empty, an attribute has no finite value inside it, or bins is not in [1, 65536].
TuningResult tune_binary_tf(const std::vector<SliceAttribute>& attributes, const Image<std::uint8_t>& I_s,
                            const TuningParams& params = {});

// The same on slice `index` along `axis` of `mv`; `attributes` empty means all of them.
TuningResult tune_binary_tf(const MultiVolume& mv, const std::vector<std::string>& attributes, Axis axis,
                            std::int64_t index, const Image<std::uint8_t>& I_s, const TuningParams& params = {});

}  // namespace mvtf::guideme
