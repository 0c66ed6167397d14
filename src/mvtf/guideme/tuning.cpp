// GuideME automated TF tuning (§5.3.1). Alg. 5.1 (TF-Opt) ranks the attributes by the R
// their own f0 mask reaches alone and tunes them in that order, highest first; Alg. 5.2
// (ModifyTF) drops bins from one end of an attribute's mask — first the end farther from
// the mean of the lasso's histogram H_i, as it more likely holds false positives — while R
// rises, then tries the other end once, and stops when neither end improves R. A
// candidate violating N_c >= N_min counts as no improvement. A drop moves the end to the
// next bin holding lasso pixels: bins without any would leave R unchanged and stop the
// search on a plateau that only finite sampling made.
//
// While attribute j is tuned the other masks are fixed, so their AND over the slice is
// computed once per attribute and each candidate costs one pass over the slice:
//
//   I_f(p) = others_j(p) AND f^j(bin_j(p))
#include "mvtf/guideme/tuning.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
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
  if (attributes.empty()) throw ArgumentError("no attribute to tune", {}, "attributes");
  if (params.bins < 1 || params.bins > 65536) throw ArgumentError("bins must be in [1, 65536]", {}, "bins");
  const int w = I_s.width, h = I_s.height;
  const std::size_t n = I_s.pixels.size();
  for (std::size_t i = 0; i < attributes.size(); ++i) {
    const auto& a = attributes[i];
    if (a.slice.width != w || a.slice.height != h)
      throw ArgumentError("slice of '" + a.name + "' is not the lasso's size", {}, "attributes");
    for (std::size_t k = 0; k < i; ++k)
      if (attributes[k].name == a.name) throw ArgumentError("attribute '" + a.name + "' is listed twice", {}, "attributes");
  }
  if (std::none_of(I_s.pixels.begin(), I_s.pixels.end(), [](std::uint8_t v) { return v != 0; }))
    throw ArgumentError("the lasso image is empty", {}, "lasso");

  const std::size_t m = attributes.size();
  const auto bins = static_cast<std::size_t>(params.bins);
  std::vector<std::vector<std::uint16_t>> bin_of_pixel(m, std::vector<std::uint16_t>(n));
  TuningResult out;
  out.histograms.assign(m, std::vector<std::int64_t>(bins, 0));
  for (std::size_t i = 0; i < m; ++i) {
    const auto& a = attributes[i];
    for (std::size_t p = 0; p < n; ++p) {
      const int b = bin_of(a.slice.pixels[p], a.range, params.bins);
      bin_of_pixel[i][p] = static_cast<std::uint16_t>(b);
      // NaN (no data: land in an ocean grid, outside a scan's field of view) is not a value
      // of the feature; counted, it would join bin 0 to f0 and stretch the span down to it.
      if (I_s.pixels[p] && std::isfinite(a.slice.pixels[p])) ++out.histograms[i][static_cast<std::size_t>(b)];
    }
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

  ResponseEvaluator evaluator(I_s, params.response, params.connectivity);
  Image<std::uint8_t> I_f(w, h);

  // Alg. 5.1: R of each attribute's f0 alone.
  std::vector<double> r_alone(m);
  for (std::size_t i = 0; i < m; ++i) {
    const auto& mask = out.f0.masks[i].bins;
    for (std::size_t p = 0; p < n; ++p) I_f.pixels[p] = mask[bin_of_pixel[i][p]];
    TuningStep step{"order", attributes[i].name, "", -1, evaluator.evaluate(I_f), false};
    r_alone[i] = step.response.R;
    out.steps.push_back(std::move(step));
  }
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return r_alone[a] > r_alone[b]; });

  out.tf = out.f0;
  std::vector<std::uint8_t> others(n);
  for (std::size_t p = 0; p < n; ++p) {
    std::uint8_t keep = 1;
    for (std::size_t i = 0; i < m && keep; ++i) keep = out.tf.masks[i].bins[bin_of_pixel[i][p]];
    I_f.pixels[p] = keep;
  }
  out.initial = evaluator.evaluate(I_f);
  Response current = out.initial;

  for (std::size_t j : order) {
    out.order.push_back(attributes[j].name);
    for (std::size_t p = 0; p < n; ++p) {
      std::uint8_t keep = 1;
      for (std::size_t i = 0; i < m && keep; ++i)
        if (i != j) keep = out.tf.masks[i].bins[bin_of_pixel[i][p]];
      others[p] = keep;
    }
    auto& mask = out.tf.masks[j].bins;
    const auto& hist = out.histograms[j];
    double total = 0, moment = 0;
    for (std::size_t b = 0; b < bins; ++b) {
      total += static_cast<double>(hist[b]);
      moment += static_cast<double>(b) * static_cast<double>(hist[b]);
    }
    const double mu = moment / total;
    // lo and hi are the mask's ends; both hold lasso pixels. A drop moves one end to the
    // next bin that holds lasso pixels, clearing the bins in between.
    auto [lo, hi] = out.tf.masks[j].selected_span();
    End end = mu - lo > hi - mu ? End::low : End::high;  // a tie starts at the high end
    bool switched = false;
    std::vector<std::uint8_t> saved;
    for (;;) {
      bool improved = false;
      if (lo < hi) {
        const int step_dir = end == End::low ? 1 : -1;
        int next = (end == End::low ? lo : hi) + step_dir;
        while (next > lo && next < hi && hist[static_cast<std::size_t>(next)] == 0) next += step_dir;
        const int bin = end == End::low ? lo : hi;
        const int first = end == End::low ? lo : next + 1, last = end == End::low ? next - 1 : hi;
        saved.assign(mask.begin() + first, mask.begin() + last + 1);
        std::fill(mask.begin() + first, mask.begin() + last + 1, std::uint8_t{0});
        const std::uint16_t* bj = bin_of_pixel[j].data();
        for (std::size_t p = 0; p < n; ++p) I_f.pixels[p] = others[p] & mask[bj[p]];
        TuningStep step{"drop", attributes[j].name, end_name(end), bin, evaluator.evaluate(I_f), false};
        improved = step.response.feasible() && step.response.R > current.R;
        step.accepted = improved;
        if (improved) {
          current = step.response;
          (end == End::low ? lo : hi) = next;
        } else {
          std::copy(saved.begin(), saved.end(), mask.begin() + first);
        }
        out.steps.push_back(std::move(step));
      }
      if (improved) continue;
      if (switched) break;
      end = end == End::low ? End::high : End::low;
      switched = true;
    }
  }
  out.final = current;
  return out;
}

TuningResult tune_binary_tf(const MultiVolume& mv, const std::vector<std::string>& attributes, Axis axis,
                            std::int64_t index, const Image<std::uint8_t>& I_s, const TuningParams& params) {
  const std::vector<std::string> names = attributes.empty() ? mv.names() : attributes;
  std::vector<const Attribute*> attrs;
  for (const auto& name : names) attrs.push_back(&mv[name]);
  check_slice_index(mv.grid(), axis, index);
  std::vector<SliceAttribute> slices;
  for (const Attribute* a : attrs) slices.push_back({a->name, a->range, extract_slice<float>(a->volume->view(), axis, index)});
  return tune_binary_tf(slices, I_s, params);
}

}  // namespace mvtf::guideme
