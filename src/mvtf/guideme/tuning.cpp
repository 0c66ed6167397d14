// GuideME automated TF tuning (§5.3.1). Alg. 5.1 (TF-Opt) ranks the attributes by the R
// their own f0 mask reaches alone and tunes them in that order, highest first; Alg. 5.2
// (ModifyTF) drops bins from one end of an attribute's mask — first the end farther from
// the mean of the lasso's histogram H_i, as it more likely holds false positives — while R
// rises, then tries the other end once, and stops when neither end improves R. A
// candidate violating N_c >= N_min counts as no improvement. A drop moves the end to the
// next bin holding lasso pixels: bins without any would leave R unchanged and stop the
// search on a plateau that only finite sampling made.
//
// With TuningParams::full_scan, ModifyTF reads as §5.3.1's prose has it: "finds the
// optimal point that maximizes R by dropping bins ... in the direction d, and then performs
// the same operations on the other direction until converges" — each direction is scanned
// to its end (or to the first candidate violating N_min) and its best point kept, the
// directions alternating until neither improves R. The greedy rule stops at the first drop
// that does not raise R, so a few lasso pixels of another tissue at one end of H_i (the
// ventricle or cortex a lasso's edge grazes) hold the whole end in place.
//
// With TuningParams::depth > 0, I_f is classified on a stack of slices around the lasso's
// slice and I_c is the lasso slice's cross-section of the dominant 3D component in it
// (ResponseEvaluator), so a TF whose component leaves the slice and spreads back onto it
// elsewhere — what the extraction of §5.3.2 will keep — scores as it will look.
//
// While attribute j is tuned the other masks are fixed, so their AND over the stack is
// computed once per attribute and each candidate costs one pass over it:
//
//   I_f(p) = others_j(p) AND f^j(bin_j(p))
#include "mvtf/guideme/tuning.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <string>

#include "mvtf/core/error.hpp"
#include "mvtf/guideme/confidence.hpp"

namespace mvtf::guideme {

namespace {

enum class End { low, high };

const char* end_name(End e) { return e == End::low ? "low" : "high"; }

}  // namespace

TuningResult tune_binary_tf(const std::vector<SliceAttribute>& attributes, const Image<std::uint8_t>& I_s,
                            const TuningParams& params) {
  std::vector<StackAttribute> stacks;
  for (const auto& a : attributes) stacks.push_back({a.name, a.range, {a.slice}});
  return tune_binary_tf(stacks, 0, I_s, params);
}

std::vector<std::vector<std::uint16_t>> lasso_f0(const std::vector<StackAttribute>& attributes, int lasso_slice,
                                                 const Image<std::uint8_t>& I_s, const TuningParams& params,
                                                 TuningResult& out) {
  if (attributes.empty()) throw ArgumentError("no attribute to tune", {}, "attributes");
  if (params.bins < 1 || params.bins > 65536) throw ArgumentError("bins must be in [1, 65536]", {}, "bins");
  const int w = I_s.width, h = I_s.height;
  const std::size_t n = I_s.pixels.size();
  const std::size_t slices = attributes[0].slices.size();
  for (std::size_t i = 0; i < attributes.size(); ++i) {
    const auto& a = attributes[i];
    if (a.slices.size() != slices || slices == 0)
      throw ArgumentError("attribute '" + a.name + "' has " + std::to_string(a.slices.size()) + " slices, expected " +
                              std::to_string(slices) + " (and at least one)",
                          {}, "attributes");
    for (const auto& sl : a.slices)
      if (sl.width != w || sl.height != h)
        throw ArgumentError("slice of '" + a.name + "' is not the lasso's size", {}, "attributes");
    for (std::size_t k = 0; k < i; ++k)
      if (attributes[k].name == a.name) throw ArgumentError("attribute '" + a.name + "' is listed twice", {}, "attributes");
  }
  if (lasso_slice < 0 || static_cast<std::size_t>(lasso_slice) >= slices)
    throw ArgumentError("the lasso's slice " + std::to_string(lasso_slice) + " is not in the stack of " +
                            std::to_string(slices),
                        {}, "lasso_slice");
  if (std::none_of(I_s.pixels.begin(), I_s.pixels.end(), [](std::uint8_t v) { return v != 0; }))
    throw ArgumentError("the lasso image is empty", {}, "lasso");

  const std::size_t m = attributes.size();
  const std::size_t voxels = n * slices, lasso_offset = n * static_cast<std::size_t>(lasso_slice);
  const auto bins = static_cast<std::size_t>(params.bins);
  std::vector<std::vector<std::uint16_t>> bin_of_voxel(m, std::vector<std::uint16_t>(voxels));
  out.histograms.assign(m, std::vector<std::int64_t>(bins, 0));
  for (std::size_t i = 0; i < m; ++i) {
    const auto& a = attributes[i];
    for (std::size_t z = 0; z < slices; ++z)
      for (std::size_t p = 0; p < n; ++p)
        bin_of_voxel[i][z * n + p] = static_cast<std::uint16_t>(bin_of(a.slices[z].pixels[p], a.range, params.bins));
    const auto& lasso_values = a.slices[static_cast<std::size_t>(lasso_slice)].pixels;
    for (std::size_t p = 0; p < n; ++p)
      // NaN (no data: land in an ocean grid, outside a scan's field of view) is not a value
      // of the feature; counted, it would join bin 0 to f0 and stretch the span down to it.
      if (I_s.pixels[p] && std::isfinite(lasso_values[p]))
        ++out.histograms[i][bin_of_voxel[i][lasso_offset + p]];
    if (std::all_of(out.histograms[i].begin(), out.histograms[i].end(), [](std::int64_t c) { return c == 0; }))
      throw ArgumentError("'" + a.name + "' has no finite value inside the lasso", {}, "attributes");
    BinMask mask{a.name, a.range, std::vector<std::uint8_t>(bins, 0)};
    for (std::size_t b = 0; b < bins; ++b) mask.bins[b] = out.histograms[i][b] > 0;
    if (params.f0_fill_gaps) {
      const auto [lo, hi] = mask.selected_span();
      for (int b = lo; b <= hi; ++b) mask.bins[static_cast<std::size_t>(b)] = 1;
    }
    out.f0.masks.push_back(std::move(mask));
  }
  return bin_of_voxel;
}

std::vector<StackAttribute> slice_stacks(const MultiVolume& mv, const std::vector<std::string>& attributes, Axis axis,
                                         std::int64_t index, int depth, int& lasso_slice) {
  const std::vector<std::string> names = attributes.empty() ? mv.names() : attributes;
  std::vector<const Attribute*> attrs;
  for (const auto& name : names) attrs.push_back(&mv[name]);
  check_slice_index(mv.grid(), axis, index);
  if (depth < 0) throw ArgumentError("the tuning depth must be >= 0, got " + std::to_string(depth), {}, "depth");
  // The stack: `depth` slices on either side of the lasso's, as far as the volume goes.
  const std::int64_t first = std::max<std::int64_t>(0, index - depth),
                     last = std::min(slice_count(mv.grid(), axis) - 1, index + depth);
  std::vector<StackAttribute> stacks;
  for (const Attribute* a : attrs) {
    StackAttribute s{a->name, a->range, {}};
    for (std::int64_t k = first; k <= last; ++k) s.slices.push_back(extract_slice<float>(a->volume->view(), axis, k));
    stacks.push_back(std::move(s));
  }
  lasso_slice = static_cast<int>(index - first);
  return stacks;
}

TuningResult tune_binary_tf(const std::vector<StackAttribute>& attributes, int lasso_slice,
                            const Image<std::uint8_t>& I_s, const TuningParams& params) {
  TuningResult out;
  const auto bin_of_voxel = lasso_f0(attributes, lasso_slice, I_s, params, out);
  const std::size_t m = attributes.size(), slices = attributes[0].slices.size();
  const std::size_t voxels = I_s.pixels.size() * slices;
  const auto bins = static_cast<std::size_t>(params.bins);

  ResponseEvaluator evaluator(I_s, params.response, params.connectivity, static_cast<int>(slices), lasso_slice);
  std::vector<std::uint8_t> I_f(voxels);

  // Alg. 5.1: R of each attribute's f0 alone.
  std::vector<double> r_alone(m);
  for (std::size_t i = 0; i < m; ++i) {
    const auto& mask = out.f0.masks[i].bins;
    for (std::size_t p = 0; p < voxels; ++p) I_f[p] = mask[bin_of_voxel[i][p]];
    TuningStep step{"order", attributes[i].name, "", -1, evaluator.evaluate(I_f.data()), false};
    r_alone[i] = step.response.R;
    out.steps.push_back(std::move(step));
  }
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return r_alone[a] > r_alone[b]; });

  out.tf = out.f0;
  std::vector<std::uint8_t> others(voxels);
  for (std::size_t p = 0; p < voxels; ++p) {
    std::uint8_t keep = 1;
    for (std::size_t i = 0; i < m && keep; ++i) keep = out.tf.masks[i].bins[bin_of_voxel[i][p]];
    I_f[p] = keep;
  }
  out.initial = evaluator.evaluate(I_f.data());
  Response current = out.initial;

  for (std::size_t j : order) {
    out.order.push_back(attributes[j].name);
    for (std::size_t p = 0; p < voxels; ++p) {
      std::uint8_t keep = 1;
      for (std::size_t i = 0; i < m && keep; ++i)
        if (i != j) keep = out.tf.masks[i].bins[bin_of_voxel[i][p]];
      others[p] = keep;
    }
    auto& mask = out.tf.masks[j].bins;
    const auto& hist = out.histograms[j];
    const std::uint16_t* bj = bin_of_voxel[j].data();
    double total = 0, moment = 0;
    for (std::size_t b = 0; b < bins; ++b) {
      total += static_cast<double>(hist[b]);
      moment += static_cast<double>(b) * static_cast<double>(hist[b]);
    }
    const double mu = moment / total;
    // lo and hi are the mask's ends; both hold lasso pixels. A drop moves one end to the
    // next bin that holds lasso pixels, clearing the bins in between; `drop` does it to the
    // mask and records the candidate's R.
    auto [lo, hi] = out.tf.masks[j].selected_span();
    const auto drop = [&](End end, int& l, int& r) {
      const int step_dir = end == End::low ? 1 : -1;
      int next = (end == End::low ? l : r) + step_dir;
      while (next > l && next < r && hist[static_cast<std::size_t>(next)] == 0) next += step_dir;
      const int bin = end == End::low ? l : r;
      const int first = end == End::low ? l : next + 1, last = end == End::low ? next - 1 : r;
      std::fill(mask.begin() + first, mask.begin() + last + 1, std::uint8_t{0});
      (end == End::low ? l : r) = next;
      for (std::size_t p = 0; p < voxels; ++p) I_f[p] = others[p] & mask[bj[p]];
      out.steps.push_back({"drop", attributes[j].name, end_name(end), bin, evaluator.evaluate(I_f.data()), false});
      return &out.steps.back();
    };
    const auto better = [&](const Response& r) { return r.feasible() && r.R > current.R; };
    End end = mu - lo > hi - mu ? End::low : End::high;  // a tie starts at the high end
    std::vector<std::uint8_t> saved;
    if (params.full_scan) {
      for (int idle = 0; idle < 2; end = end == End::low ? End::high : End::low) {
        saved = mask;
        int l = lo, r = hi, best_lo = lo, best_hi = hi;
        std::optional<std::size_t> best;  // index into out.steps (which the scan keeps growing)
        double best_R = current.R;
        while (l < r) {
          const TuningStep* step = drop(end, l, r);
          if (!step->response.feasible()) break;  // dropping more only shrinks I_c
          if (step->response.R > best_R) {
            best = out.steps.size() - 1;
            best_R = step->response.R;
            best_lo = l;
            best_hi = r;
          }
        }
        mask = saved;
        if (!best) {
          ++idle;
          continue;
        }
        idle = 0;
        std::fill(mask.begin() + lo, mask.begin() + best_lo, std::uint8_t{0});
        std::fill(mask.begin() + best_hi + 1, mask.begin() + hi + 1, std::uint8_t{0});
        lo = best_lo;
        hi = best_hi;
        out.steps[*best].accepted = true;
        current = out.steps[*best].response;
      }
    } else {
      bool switched = false;
      for (;;) {
        bool improved = false;
        if (lo < hi) {
          saved = mask;
          int l = lo, r = hi;
          TuningStep* step = drop(end, l, r);
          improved = step->accepted = better(step->response);
          if (improved) {
            current = step->response;
            lo = l;
            hi = r;
          } else {
            mask = saved;
          }
        }
        if (improved) continue;
        if (switched) break;
        end = end == End::low ? End::high : End::low;
        switched = true;
      }
    }
  }
  out.final = current;
  return out;
}

TuningResult tune_binary_tf(const MultiVolume& mv, const std::vector<std::string>& attributes, Axis axis,
                            std::int64_t index, const Image<std::uint8_t>& I_s, const TuningParams& params) {
  int lasso_slice = 0;
  const auto stacks = slice_stacks(mv, attributes, axis, index, params.depth, lasso_slice);
  return tune_binary_tf(stacks, lasso_slice, I_s, params);
}

}  // namespace mvtf::guideme
