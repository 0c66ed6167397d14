// Evidence tuning (evidence.hpp). Per attribute, the inside and band histograms over the
// pixels the other attributes' intervals pass; prefix sums make every interval's TP and FP
// two subtractions, so the search over all [lo, hi] whose ends hold inside pixels costs
// O(bins^2) additions per attribute and round, independent of the lasso's size.
#include "mvtf/guideme/evidence.hpp"

#include <algorithm>
#include <functional>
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

// One message for both entry points.
void check_evidence_bins(int bins) {
  if (bins < 1 || bins > EvidenceParams::kMaxBins)
    throw ArgumentError("the evidence tuning takes 1 to " + std::to_string(EvidenceParams::kMaxBins) + " bins, got " +
                            std::to_string(bins) + " (the reference's tuning takes more)",
                        {}, "bins");
}

}  // namespace

SliceEvidence slice_evidence(const Image<std::uint8_t>& I_s, const EvidenceParams& params) {
  if (params.rim < 0) throw ArgumentError("the evidence rim must be >= 0", {}, "rim");
  if (!(params.band_ratio > 0)) throw ArgumentError("the band ratio must be > 0", {}, "band_ratio");
  if (!(params.far_ratio >= 0)) throw ArgumentError("the far ratio must be >= 0", {}, "far_ratio");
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
  e.far = e.band;
  for (std::size_t p = 0; p < d.pixels.size(); ++p) {
    e.band.pixels[p] = d.pixels[p] > params.rim && d.pixels[p] <= e.band_width;
    e.far.pixels[p] = d.pixels[p] > e.band_width;
  }
  return e;
}

std::array<double, 2> add_lasso_evidence(EvidenceSamples& samples, const std::vector<const Image<float>*>& slices,
                                         const std::vector<Range>& ranges, int bins, const SliceEvidence& evidence,
                                         const EvidenceParams& params) {
  const std::size_t before = samples.inside.empty() ? 0 : samples.inside[0].size();
  samples.add(slices, ranges, bins, &evidence.inside, nullptr, -1);
  const double n = static_cast<double>(samples.inside[0].size() - before);
  const std::array<double, 2> totals{params.band_ratio * n, params.far_ratio * n};
  samples.add(slices, ranges, bins, nullptr, &evidence.band, totals[0]);
  if (totals[1] > 0) samples.add(slices, ranges, bins, nullptr, &evidence.far, totals[1]);
  return totals;
}

void EvidenceSamples::add(const std::vector<const Image<float>*>& slices, const std::vector<Range>& ranges, int bins,
                          const Image<std::uint8_t>* in, const Image<std::uint8_t>* out, double out_total) {
  if (inside.empty()) {
    inside.resize(slices.size());
    outside.resize(slices.size());
  }
  if (slices.size() != inside.size() || ranges.size() != slices.size())
    throw ArgumentError("evidence samples need every attribute once", {}, "attributes");
  const std::size_t n = slices[0]->pixels.size();
  const auto finite = [&](std::size_t p) {
    for (const auto* s : slices)
      if (!std::isfinite(s->pixels[p])) return false;
    return true;
  };
  const auto take = [&](std::size_t p, std::vector<std::vector<std::uint16_t>>& to) {
    for (std::size_t i = 0; i < slices.size(); ++i)
      to[i].push_back(static_cast<std::uint16_t>(bin_of(slices[i]->pixels[p], ranges[i], bins)));
  };
  for (std::size_t p = 0; in && p < n; ++p)
    if (in->pixels[p] && finite(p)) take(p, inside);
  const std::size_t first = outside[0].size();
  for (std::size_t p = 0; out && p < n; ++p)
    if (out->pixels[p] && finite(p)) take(p, outside);
  const std::size_t added = outside[0].size() - first;
  const double w = out_total < 0 || added == 0 ? 1.0 : out_total / static_cast<double>(added);
  outside_weight.resize(outside[0].size(), w);
}

IntervalTuning tune_intervals(const EvidenceSamples& ev, int bin_count, const EvidenceParams& params,
                              const std::function<Response(const std::vector<int>&, const std::vector<int>&)>& respond) {
  check_evidence_bins(bin_count);
  if (params.rounds < 1) throw ArgumentError("the evidence tuning needs at least one round", {}, "rounds");
  if (ev.inside.empty() || ev.inside[0].empty())
    throw ArgumentError("no pixel inside the lasso has a value of every attribute", {}, "lasso");
  const std::size_t m = ev.inside.size(), bins = static_cast<std::size_t>(bin_count);
  const double n_in = static_cast<double>(ev.inside[0].size());
  IntervalTuning t;
  t.lo.assign(m, 0);
  t.hi.assign(m, bin_count - 1);
  auto& lo = t.lo;
  auto& hi = t.hi;
  const auto passes = [&](const std::vector<std::vector<std::uint16_t>>& s, std::size_t p, std::size_t skip) {
    for (std::size_t i = 0; i < m; ++i) {
      if (i == skip) continue;
      const int b = s[i][p];
      if (b < lo[i] || b > hi[i]) return false;
    }
    return true;
  };
  std::vector<double> pin(bins + 1), pout(bins + 1);
  // Prefix sums of attribute j's histograms over the samples the other intervals pass.
  const auto histograms = [&](std::size_t j) {
    std::fill(pin.begin(), pin.end(), 0.0);
    std::fill(pout.begin(), pout.end(), 0.0);
    for (std::size_t p = 0; p < ev.inside[j].size(); ++p)
      if (passes(ev.inside, p, j)) pin[ev.inside[j][p] + 1u] += 1;
    for (std::size_t p = 0; p < ev.outside[j].size(); ++p)
      if (passes(ev.outside, p, j)) pout[ev.outside[j][p] + 1u] += ev.outside_weight[p];
    std::partial_sum(pin.begin(), pin.end(), pin.begin());
    std::partial_sum(pout.begin(), pout.end(), pout.begin());
  };

  // Alg. 5.1's order, by the D each attribute reaches alone.
  std::vector<double> alone(m);
  for (std::size_t j = 0; j < m; ++j) {
    histograms(j);  // the others are all full now
    alone[j] = best_interval(pin, pout, n_in).score;
  }
  t.order.resize(m);
  std::iota(t.order.begin(), t.order.end(), 0);
  std::stable_sort(t.order.begin(), t.order.end(), [&](std::size_t a, std::size_t b) { return alone[a] > alone[b]; });

  for (int round = 0; round < params.rounds; ++round) {
    bool changed = false;
    for (const std::size_t j : t.order) {
      histograms(j);
      Interval best = best_interval(pin, pout, n_in);
      const double whole = dice_of(pin, pout, 0, bin_count - 1, n_in);
      if (best.score < whole + params.min_gain) {
        best = {0, bin_count - 1, whole};
      } else {
        widen_into_gaps(best, pin, pout);
      }
      const bool moved = best.lo != lo[j] || best.hi != hi[j];
      changed = changed || moved;
      lo[j] = best.lo;
      hi[j] = best.hi;
      TuningStep step{"interval", "", "", -1, respond ? respond(lo, hi) : Response{}, moved};
      step.lo = best.lo;
      step.hi = best.hi;
      step.score = best.score;
      t.steps.emplace_back(j, std::move(step));
    }
    if (!changed) break;
  }
  return t;
}

BinaryTF interval_tf(const BinaryTF& like, const IntervalTuning& t) {
  BinaryTF tf = like;
  for (std::size_t j = 0; j < tf.masks.size(); ++j) {
    auto& mask = tf.masks[j].bins;
    for (std::size_t b = 0; b < mask.size(); ++b) mask[b] = static_cast<int>(b) >= t.lo[j] && static_cast<int>(b) <= t.hi[j];
  }
  return tf;
}

TuningResult tune_from_evidence(const std::vector<SliceAttribute>& attributes, const Image<std::uint8_t>& I_s,
                                const TuningParams& tuning, const EvidenceParams& params) {
  check_evidence_bins(tuning.bins);  // before lasso_f0, which takes up to 65536
  std::vector<StackAttribute> stacks;
  for (const auto& a : attributes) stacks.push_back({a.name, a.range, {a.slice}});
  TuningResult out;
  const auto bin_of_pixel = lasso_f0(stacks, 0, I_s, tuning, out);
  const SliceEvidence ev = slice_evidence(I_s, params);
  const std::size_t m = attributes.size();
  std::vector<const Image<float>*> slices;
  std::vector<Range> ranges;
  for (const auto& a : attributes) {
    slices.push_back(&a.slice);
    ranges.push_back(a.range);
  }
  EvidenceSamples samples;
  add_lasso_evidence(samples, slices, ranges, tuning.bins, ev, params);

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
  const IntervalTuning t = tune_intervals(samples, tuning.bins, params, [&](const std::vector<int>& lo, const std::vector<int>& hi) {
    return R_of([&](std::size_t i, int b) -> std::uint8_t { return b >= lo[i] && b <= hi[i]; });
  });
  for (const std::size_t j : t.order) out.order.push_back(attributes[j].name);
  for (const auto& [j, step] : t.steps) {
    out.steps.push_back(step);
    out.steps.back().attribute = attributes[j].name;
  }
  out.tf = interval_tf(out.f0, t);
  out.initial = R_of([&](std::size_t i, int b) { return out.f0.masks[i].bins[static_cast<std::size_t>(b)]; });
  out.final = R_of([&](std::size_t i, int b) { return out.tf.masks[i].bins[static_cast<std::size_t>(b)]; });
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
