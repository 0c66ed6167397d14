// Evidence tuning (evidence.hpp). Per attribute, the inside and band histograms over the
// pixels the other attributes' intervals pass; prefix sums make every interval's TP and FP
// two subtractions, so the search over all [lo, hi] whose ends hold inside pixels costs
// O(bins^2) additions per attribute and round, independent of the lasso's size.
#include "mvtf/guideme/evidence.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "mvtf/core/error.hpp"
#include "mvtf/imgproc/morphology.hpp"

namespace mvtf::guideme {

namespace {

std::int64_t count_set(const Image<std::uint8_t>& m) {
  return std::count_if(m.pixels.begin(), m.pixels.end(), [](std::uint8_t v) { return v != 0; });
}

struct Interval {
  int lo = 0, hi = 0;
  double score = 0;
};

// D of [lo, hi] from prefix sums (P[b] = sum of bins below b).
double dice_of(const std::vector<double>& in, const std::vector<double>& out, int lo, int hi, double n_in) {
  const double tp = in[static_cast<std::size_t>(hi) + 1] - in[static_cast<std::size_t>(lo)];
  const double fp = out[static_cast<std::size_t>(hi) + 1] - out[static_cast<std::size_t>(lo)];
  const double den = n_in + tp + fp;
  return den > 0 ? 2 * tp / den : 0;
}

// The interval maximizing D, its ends on bins holding inside pixels; ties: the wider.
Interval best_interval(const std::vector<double>& in, const std::vector<double>& out, double n_in) {
  std::vector<int> ends;
  for (std::size_t b = 0; b + 1 < in.size(); ++b)
    if (in[b + 1] > in[b]) ends.push_back(static_cast<int>(b));
  Interval best{0, static_cast<int>(in.size()) - 2, -1};
  for (std::size_t i = 0; i < ends.size(); ++i)
    for (std::size_t k = i; k < ends.size(); ++k) {
      const double d = dice_of(in, out, ends[i], ends[k], n_in);
      if (d > best.score || (d == best.score && ends[k] - ends[i] > best.hi - best.lo)) best = {ends[i], ends[k], d};
    }
  return best;
}

// Moves each end of the interval halfway into the run of bins beyond it that neither the
// inside nor the band occupies (to the grid's end where the band has nothing beyond it):
// the evidence leaves out the partial-volume rim, so values between the two tissues are
// seen only in 3D, and the middle of the gap puts the feature's surface where its voxels
// are half feature, as a truth drawn on the tissue's edge has it.
void widen_into_gaps(Interval& iv, const std::vector<double>& in, const std::vector<double>& out) {
  const int last = static_cast<int>(in.size()) - 2;
  const auto empty = [&](int b) {
    return in[static_cast<std::size_t>(b) + 1] == in[static_cast<std::size_t>(b)] &&
           out[static_cast<std::size_t>(b) + 1] == out[static_cast<std::size_t>(b)];
  };
  int below = iv.lo;
  while (below > 0 && empty(below - 1)) --below;
  iv.lo = below == 0 ? 0 : (below + iv.lo) / 2;
  int above = iv.hi;
  while (above < last && empty(above + 1)) ++above;
  iv.hi = above == last ? last : (above + iv.hi + 1) / 2;
}

}  // namespace

SliceEvidence slice_evidence(const Image<std::uint8_t>& I_s, const EvidenceParams& params) {
  if (params.rim < 0) throw ArgumentError("the evidence rim must be >= 0", {}, "rim");
  if (!(params.band_ratio > 0)) throw ArgumentError("the band ratio must be > 0", {}, "band_ratio");
  const std::int64_t lasso = count_set(I_s);
  if (lasso == 0) throw ArgumentError("the lasso image is empty", {}, "lasso");
  SliceEvidence e;
  e.inside = I_s;
  for (auto& v : e.inside.pixels) v = v != 0;
  Grid g;
  g.dims = {I_s.width, I_s.height, 1};
  imgproc::erode_cube(VolumeView<std::uint8_t>(e.inside.pixels.data(), g), params.rim);
  const std::int64_t inside = count_set(e.inside);
  if (4 * inside < lasso) {
    e.inside = I_s;
    for (auto& v : e.inside.pixels) v = v != 0;
  }
  const double want = params.band_ratio * static_cast<double>(count_set(e.inside));
  const Image<std::int32_t> d = imgproc::distance_to(I_s);
  std::vector<std::int64_t> at(1, 0);  // pixels at each distance
  for (const std::int32_t v : d.pixels)
    if (v > params.rim) {
      if (static_cast<std::size_t>(v) >= at.size()) at.resize(static_cast<std::size_t>(v) + 1, 0);
      ++at[static_cast<std::size_t>(v)];
    }
  double have = 0;
  e.band_width = params.rim;
  while (have < want && static_cast<std::size_t>(e.band_width + 1) < at.size()) have += static_cast<double>(at[static_cast<std::size_t>(++e.band_width)]);
  e.band = Image<std::uint8_t>(I_s.width, I_s.height, 0);
  e.band.spacing_x = I_s.spacing_x;
  e.band.spacing_y = I_s.spacing_y;
  for (std::size_t p = 0; p < d.pixels.size(); ++p) e.band.pixels[p] = d.pixels[p] > params.rim && d.pixels[p] <= e.band_width;
  return e;
}

TuningResult tune_from_evidence(const std::vector<SliceAttribute>& attributes, const Image<std::uint8_t>& I_s,
                                const TuningParams& tuning, const EvidenceParams& params) {
  if (tuning.bins > EvidenceParams::kMaxBins)
    throw ArgumentError("the evidence tuning takes at most " + std::to_string(EvidenceParams::kMaxBins) +
                            " bins, got " + std::to_string(tuning.bins) + " (the reference's tuning takes more)",
                        {}, "bins");
  if (params.rounds < 1) throw ArgumentError("the evidence tuning needs at least one round", {}, "rounds");
  std::vector<StackAttribute> stacks;
  for (const auto& a : attributes) stacks.push_back({a.name, a.range, {a.slice}});
  TuningResult out;
  const auto bin_of_pixel = lasso_f0(stacks, 0, I_s, tuning, out);
  const SliceEvidence ev = slice_evidence(I_s, params);
  const std::size_t m = attributes.size(), bins = static_cast<std::size_t>(tuning.bins);

  // The evidence pixels, less those where an attribute has no value.
  std::vector<std::size_t> inside, band;
  for (std::size_t p = 0; p < I_s.pixels.size(); ++p) {
    if (!ev.inside.pixels[p] && !ev.band.pixels[p]) continue;
    bool finite = true;
    for (const auto& a : attributes) finite = finite && std::isfinite(a.slice.pixels[p]);
    if (finite) (ev.inside.pixels[p] ? inside : band).push_back(p);
  }
  if (inside.empty()) throw ArgumentError("no pixel inside the lasso has a value of every attribute", {}, "lasso");
  const double n_in = static_cast<double>(inside.size());
  const double band_weight = band.empty() ? 0 : params.band_ratio * n_in / static_cast<double>(band.size());

  std::vector<int> lo(m, 0), hi(m, static_cast<int>(bins) - 1);
  const auto passes = [&](std::size_t p, std::size_t skip) {
    for (std::size_t i = 0; i < m; ++i) {
      if (i == skip) continue;
      const int b = bin_of_pixel[i][p];
      if (b < lo[i] || b > hi[i]) return false;
    }
    return true;
  };
  std::vector<double> pin(bins + 1), pout(bins + 1);
  // Prefix sums of attribute j's histograms over the pixels the other intervals pass.
  const auto histograms = [&](std::size_t j) {
    std::fill(pin.begin(), pin.end(), 0.0);
    std::fill(pout.begin(), pout.end(), 0.0);
    for (const std::size_t p : inside)
      if (passes(p, j)) pin[bin_of_pixel[j][p] + 1u] += 1;
    for (const std::size_t p : band)
      if (passes(p, j)) pout[bin_of_pixel[j][p] + 1u] += band_weight;
    std::partial_sum(pin.begin(), pin.end(), pin.begin());
    std::partial_sum(pout.begin(), pout.end(), pout.begin());
  };

  // R (eq. 5.4) on the slice of a TF, so every step and the result compare with the reference.
  ResponseEvaluator evaluator(I_s, tuning.response, tuning.connectivity);
  std::vector<std::uint8_t> I_f(I_s.pixels.size());
  const auto R_of = [&](auto&& selects) {
    for (std::size_t p = 0; p < I_f.size(); ++p) {
      std::uint8_t keep = 1;
      for (std::size_t i = 0; i < m && keep; ++i) keep = selects(i, bin_of_pixel[i][p]);
      I_f[p] = keep;
    }
    return evaluator.evaluate(I_f.data());
  };
  const auto in_intervals = [&](std::size_t i, int b) -> std::uint8_t { return b >= lo[i] && b <= hi[i]; };

  // Alg. 5.1's order, by the D each attribute reaches alone.
  std::vector<double> alone(m);
  for (std::size_t j = 0; j < m; ++j) {
    histograms(j);  // the others are all full now
    alone[j] = best_interval(pin, pout, n_in).score;
  }
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return alone[a] > alone[b]; });
  for (const std::size_t j : order) out.order.push_back(attributes[j].name);

  for (int round = 0; round < params.rounds; ++round) {
    bool changed = false;
    for (const std::size_t j : order) {
      histograms(j);
      Interval best = best_interval(pin, pout, n_in);
      const double whole = dice_of(pin, pout, 0, static_cast<int>(bins) - 1, n_in);
      if (best.score < whole + params.min_gain) {
        best = {0, static_cast<int>(bins) - 1, whole};
      } else {
        widen_into_gaps(best, pin, pout);
      }
      const bool moved = best.lo != lo[j] || best.hi != hi[j];
      changed = changed || moved;
      lo[j] = best.lo;
      hi[j] = best.hi;
      TuningStep step{"interval", attributes[j].name, "", -1, R_of(in_intervals), moved};
      step.lo = best.lo;
      step.hi = best.hi;
      step.score = best.score;
      out.steps.push_back(std::move(step));
    }
    if (!changed) break;
  }

  out.tf = out.f0;
  for (std::size_t j = 0; j < m; ++j) {
    auto& mask = out.tf.masks[j].bins;
    for (std::size_t b = 0; b < bins; ++b) mask[b] = static_cast<int>(b) >= lo[j] && static_cast<int>(b) <= hi[j];
  }
  out.initial = R_of([&](std::size_t i, int b) { return out.f0.masks[i].bins[static_cast<std::size_t>(b)]; });
  out.final = R_of(in_intervals);
  return out;
}

TuningResult tune_from_evidence(const MultiVolume& mv, const std::vector<std::string>& attributes, Axis axis,
                                std::int64_t index, const Image<std::uint8_t>& I_s, const TuningParams& tuning,
                                const EvidenceParams& params) {
  int lasso_slice = 0;
  auto stacks = slice_stacks(mv, attributes, axis, index, 0, lasso_slice);
  std::vector<SliceAttribute> slices;
  for (auto& s : stacks) slices.push_back({s.name, s.range, std::move(s.slices[0])});
  return tune_from_evidence(slices, I_s, tuning, params);
}

}  // namespace mvtf::guideme
