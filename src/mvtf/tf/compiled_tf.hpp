// The one evaluation path of every TF kind: a TransferFunction compiled into lookup
// tables over quantized attributes. The classifier runs it over whole volumes in blocks
// (quantize each input once per block, then table lookups); the renderer calls sample()
// with the trilinearly interpolated values of one ray sample. Both give the same answer
// for the same values.
//
//   values of input k  --quantize (bin_of: range, bins)-->  bin b_k
//   1D:        LUT[b_0]
//   2D:        map[b_x + B b_y]
//   combined:  entry mask[b_p + B b_q] -> for each entry j: α2D_j[..] · LUT_j[b_r]
//   HDTF:      AND_i IDmap_i[b_i + B b_i+1] -> first set bit -> group
//   binary:    AND_k mask_k[b_k]
//   projected: (u, v) = P(values) -> bins over the projected ranges -> 2D map
//
// A CompiledTF is immutable and cheap to copy (shared tables); evaluate it from any
// number of threads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mvtf/tf/transfer_function.hpp"

namespace mvtf {

// One value a compiled TF reads per voxel: an attribute at a quantization (or the raw
// value, for the inputs of a projection). The same attribute may appear twice with
// different quantizations (e.g. binary masks of different bin counts).
struct TfInput {
  std::string attribute;
  Range range;
  int bins = kDefaultBins;
  bool quantized = true;
};

struct TfSample {
  Label group = 0;
  Rgba rgba;
};

class CompiledTF {
 public:
  // Largest block evaluate() processes at once (longer calls are split).
  static constexpr std::size_t kBlock = 1024;

  CompiledTF();  // a TF that classifies nothing and reads nothing

  const std::vector<TfInput>& inputs() const;
  // The groups voxels can be classified into (ids ascending).
  const std::vector<TfGroup>& groups() const;
  const std::string& kind() const;
  // For each input, the index of its attribute in `mv`; ArgumentError when one is missing.
  std::vector<std::size_t> input_indices(const MultiVolume& mv) const;

  // Whether labels and visibility depend on input k (false for an attribute that only
  // HDTF pairs covering every bin alike read); evaluate() without RGBA skips the others.
  bool label_input(std::size_t k) const;

  // values[k]: the value of input k (attribute value units).
  TfSample sample(const float* values) const;

  // HDTF and visibility kinds: the ID map of adjacent pair `pair` (bins² entries, index
  // bx + bins*by, bit g = the g-th group covers the bin pair), for editors that show it.
  // Empty for other kinds or an out-of-range pair.
  std::vector<std::uint64_t> id_map(std::size_t pair) const;

  // values[k][i]: value i of input k, i < n. Each output may be null (not wanted):
  // labels[i] the group (0 = none), rgba[i] the colour and opacity, visible[i] = 1 where
  // the opacity is positive (§4.2.1's condition TF(v).a > 0), else 0.
  void evaluate(const float* const* values, std::size_t n, Label* labels, Rgba8* rgba,
                std::uint8_t* visible) const {
    evaluate(values, nullptr, n, labels, rgba, visible);
  }
  // The same, for callers that have quantized some inputs already (histograms share the
  // bins of their axes): where bins[k] is not null, bins[k][i] must be the bin of
  // values[k][i] under inputs()[k], and is used instead of quantizing again.
  void evaluate(const float* const* values, const std::uint16_t* const* bins, std::size_t n, Label* labels,
                Rgba8* rgba, std::uint8_t* visible) const;

 private:
  struct Impl;
  friend CompiledTF compile_tf(const TransferFunction&, const MultiVolume*);
  std::shared_ptr<const Impl> impl_;
};

// Validates and compiles `tf`. With `mv`, attributes are checked against it and axes
// without a range take the attribute's value range; without it every range must be given
// (ArgumentError otherwise). A constant attribute (min == max) is quantized over
// [min, min + 1].
CompiledTF compile_tf(const TransferFunction& tf, const MultiVolume* mv);
inline CompiledTF compile_tf(const TransferFunction& tf) { return compile_tf(tf, nullptr); }
inline CompiledTF compile_tf(const TransferFunction& tf, const MultiVolume& mv) { return compile_tf(tf, &mv); }

// A locked axis passes its whole range: in a pair map (bins² values, index bx + bins * by)
// the coverage and opacity of the other axis become the max over the locked one (its
// projection), repeated along the locked axis; both locked: 1 everywhere. What the
// classifier reads of an HDTF pair with locked axes.
void lock_axes(std::vector<float>& pair_map, int bins, bool x_locked, bool y_locked);

// Bins of n values, exactly as bin_of (core/quantize.hpp) computes them, written so the
// compiler vectorises the loop.
void quantize_values(const float* values, std::size_t n, Range r, int bins, std::uint16_t* out);

}  // namespace mvtf
