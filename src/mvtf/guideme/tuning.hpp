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
  // Beyond the reference (tuning.cpp says why): scan each direction of Alg. 5.2 to its best
  // point instead of stopping at the first drop that does not raise R,
  bool full_scan = false;
  // and judge each TF by its 3D component on `depth` slices either side of the lasso's
  // (0: on the lasso's slice alone, §5.3.1). The MultiVolume overload reads it.
  int depth = 0;
};

// One attribute on the lasso's slice.
struct SliceAttribute {
  std::string name;
  Range range;  // the attribute's value range: the mask's bins cover it
  Image<float> slice;
};

// One attribute on a stack of slices of the lasso's size, in order along the axis, the
// lasso's slice among them (TuningParams::depth).
struct StackAttribute {
  std::string name;
  Range range;
  std::vector<Image<float>> slices;
};

// One evaluation of R during Alg. 5.1 (phase "order": f0 of that attribute alone) or
// Alg. 5.2 (phase "drop": the TF with `bin` of `attribute` dropped from its `end`), or one
// interval the evidence tuning chose (phase "interval", evidence.hpp).
struct TuningStep {
  std::string phase;  // "order" or "drop"
  std::string attribute;
  std::string end;  // "low" or "high" (drop steps)
  int bin = -1;     // the bin tried (drop steps)
  Response response;
  bool accepted = false;  // drop steps: R rose (and N_c >= N_min), the bin stays dropped
  // "interval" steps of the evidence tuning (evidence.hpp): the interval chosen and its D.
  int lo = -1, hi = -1;
  double score = 0;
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

// The same on stacks of slices, the lasso on slice `lasso_slice` of each: f0 and H_i come
// from the lasso's slice, I_c from the dominant 3D component of the stack. Also throws when
// the stacks differ in length or lasso_slice is not in them.
TuningResult tune_binary_tf(const std::vector<StackAttribute>& attributes, int lasso_slice,
                            const Image<std::uint8_t>& I_s, const TuningParams& params = {});

// On slice `index` along `axis` of `mv`, with params.depth slices either side (clamped to
// the volume); `attributes` empty means all of them. Throws also for a negative depth.
TuningResult tune_binary_tf(const MultiVolume& mv, const std::vector<std::string>& attributes, Axis axis,
                            std::int64_t index, const Image<std::uint8_t>& I_s, const TuningParams& params = {});

// Shared by both tunings. The stacks of `attributes` (empty: all) around slice `index`:
// `depth` slices either side, clamped to the volume; `lasso_slice` is set to the lasso
// slice's place in them. Throws ArgumentError for an unknown attribute, an index out of
// range or a negative depth.
std::vector<StackAttribute> slice_stacks(const MultiVolume& mv, const std::vector<std::string>& attributes, Axis axis,
                                         std::int64_t index, int depth, int& lasso_slice);

// Checks the input as tune_binary_tf documents, fills out.f0 and out.histograms (H_i), and
// returns every voxel's bin per attribute (stack order, x fastest).
std::vector<std::vector<std::uint16_t>> lasso_f0(const std::vector<StackAttribute>& attributes, int lasso_slice,
                                                 const Image<std::uint8_t>& I_s, const TuningParams& params,
                                                 TuningResult& out);

}  // namespace mvtf::guideme
