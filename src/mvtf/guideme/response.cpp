// GuideME's response function (§5.3.1, eqs. 5.4–5.6). With binary images, the Pearson
// correlation of eq. 5.5 reduces to counts: N pixels, a = |I_s|, b = |I_c|,
// c = |I_s AND I_c|,
//
//   r = (c N - a b) / sqrt((a N - a^2) (b N - b^2)).
//
// The smoothness stencil of eq. 5.6, at a classified interior lasso pixel p:
//
//   n n n
//   n p n    sum over the 8 n of (p_c - p_cn) = the number of n outside I_c
//   n n n
#include "mvtf/guideme/response.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "mvtf/core/error.hpp"

namespace mvtf::guideme {

namespace {

constexpr int kDx[8] = {-1, 0, 1, -1, 1, -1, 0, 1};
constexpr int kDy[8] = {-1, -1, -1, 0, 0, 1, 1, 1};

void check_same_size(const Image<std::uint8_t>& a, const Image<std::uint8_t>& b) {
  if (a.width != b.width || a.height != b.height)
    throw ArgumentError("images differ in size: " + std::to_string(a.width) + "x" + std::to_string(a.height) +
                            " and " + std::to_string(b.width) + "x" + std::to_string(b.height),
                        {}, "image");
}

double correlation_from_counts(double n, double a, double b, double c) {
  const double var = (a * n - a * a) * (b * n - b * b);
  if (!(var > 0)) return 0.0;
  return (c * n - a * b) / std::sqrt(var);
}

// Lasso pixels whose eight neighbours are all lasso pixels (P_s of eq. 5.6).
std::vector<std::int32_t> interior_pixels(const Image<std::uint8_t>& I_s) {
  std::vector<std::int32_t> out;
  const int w = I_s.width, h = I_s.height;
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      if (!I_s(x, y)) continue;
      bool all = true;
      for (int k = 0; k < 8 && all; ++k) all = I_s(x + kDx[k], y + kDy[k]) != 0;
      if (all) out.push_back(y * w + x);
    }
  return out;
}

double smoothness_from(const std::vector<std::int32_t>& interior, int w, auto&& classified) {
  if (interior.empty()) return 0.0;
  std::int64_t diff = 0;
  for (std::int32_t p : interior) {
    if (!classified(p)) continue;
    const int x = p % w, y = p / w;
    for (int k = 0; k < 8; ++k) diff += classified((y + kDy[k]) * w + x + kDx[k]) ? 0 : 1;
  }
  return -static_cast<double>(diff) / (2.0 * static_cast<double>(interior.size()));
}

}  // namespace

double correlation(const Image<std::uint8_t>& I_s, const Image<std::uint8_t>& I_c) {
  check_same_size(I_s, I_c);
  double a = 0, b = 0, c = 0;
  for (std::size_t i = 0; i < I_s.pixels.size(); ++i) {
    const bool s = I_s.pixels[i] != 0, k = I_c.pixels[i] != 0;
    a += s;
    b += k;
    c += s && k;
  }
  return correlation_from_counts(static_cast<double>(I_s.pixels.size()), a, b, c);
}

double smoothness(const Image<std::uint8_t>& I_s, const Image<std::uint8_t>& I_c) {
  check_same_size(I_s, I_c);
  return smoothness_from(interior_pixels(I_s), I_s.width,
                         [&](std::int32_t p) { return I_c.pixels[static_cast<std::size_t>(p)] != 0; });
}

Response response(const Image<std::uint8_t>& I_s, const Image<std::uint8_t>& I_c, const ResponseParams& params) {
  Response out;
  out.r = correlation(I_s, I_c);
  out.s = smoothness(I_s, I_c);
  out.R = params.w_r * out.r + (1 - params.w_r) * out.s;
  out.N_c = std::count_if(I_c.pixels.begin(), I_c.pixels.end(), [](std::uint8_t v) { return v != 0; });
  const auto lasso = std::count_if(I_s.pixels.begin(), I_s.pixels.end(), [](std::uint8_t v) { return v != 0; });
  out.N_min = params.N_min_fraction * static_cast<double>(lasso);
  return out;
}

Image<std::uint8_t> dominant_component(const Image<std::uint8_t>& I_f, const Image<std::uint8_t>& I_s,
                                       imgproc::Connectivity connectivity) {
  check_same_size(I_f, I_s);
  std::int32_t count = 0;
  const Image<std::int32_t> labels = imgproc::label_components(I_f, connectivity, &count);
  std::vector<std::int64_t> votes(static_cast<std::size_t>(count) + 1, 0);
  for (std::size_t i = 0; i < labels.pixels.size(); ++i)
    if (I_s.pixels[i]) ++votes[static_cast<std::size_t>(labels.pixels[i])];
  std::int32_t best = 0;
  std::int64_t best_votes = 0;
  for (std::int32_t l = 1; l <= count; ++l)
    if (votes[static_cast<std::size_t>(l)] > best_votes) {
      best = l;
      best_votes = votes[static_cast<std::size_t>(l)];
    }
  Image<std::uint8_t> out(I_f.width, I_f.height, 0);
  out.spacing_x = I_f.spacing_x;
  out.spacing_y = I_f.spacing_y;
  if (best == 0) return out;
  for (std::size_t i = 0; i < labels.pixels.size(); ++i) out.pixels[i] = labels.pixels[i] == best;
  return out;
}

ResponseEvaluator::ResponseEvaluator(const Image<std::uint8_t>& I_s, const ResponseParams& params,
                                     imgproc::Connectivity connectivity, int slices, int lasso_slice)
    : w_(I_s.width), h_(I_s.height), slices_(slices), lasso_slice_(lasso_slice), params_(params) {
  if (connectivity != imgproc::Connectivity::c4 && connectivity != imgproc::Connectivity::c8)
    throw ArgumentError("slice components take connectivity 4 or 8", {}, "connectivity");
  if (slices < 1 || lasso_slice < 0 || lasso_slice >= slices)
    throw ArgumentError("the lasso's slice must lie in the stack of slices", {}, "slices");
  if (!(params.w_r >= 0 && params.w_r <= 1)) throw ArgumentError("w_r must be in [0, 1]", {}, "w_r");
  if (!(params.N_min_fraction >= 0 && params.N_min_fraction <= 1))
    throw ArgumentError("N_min fraction must be in [0, 1]", {}, "N_min");
  connectivity_ = slices == 1                                 ? connectivity
                  : connectivity == imgproc::Connectivity::c8 ? imgproc::Connectivity::c26
                                                              : imgproc::Connectivity::c6;
  labels_.resize(static_cast<std::size_t>(w_) * h_);
  for (std::size_t i = 0; i < I_s.pixels.size(); ++i)
    if (I_s.pixels[i]) lasso_.push_back(static_cast<std::int32_t>(i));
  interior_ = interior_pixels(I_s);
}

Response ResponseEvaluator::evaluate(const Image<std::uint8_t>& I_f) {
  if (I_f.width != w_ || I_f.height != h_ || slices_ != 1)
    throw ArgumentError("classified image differs from the lasso in size");
  return evaluate(I_f.pixels.data());
}

Response ResponseEvaluator::evaluate(const std::uint8_t* I_f) {
  Grid g;
  g.dims = {w_, h_, slices_};
  runs_.build(VolumeView<const std::uint8_t>(I_f, g), connectivity_);
  runs_.paint_slice_labels(lasso_slice_, labels_.data());
  const std::int32_t count = runs_.count();
  votes_.assign(static_cast<std::size_t>(count) + 1, 0);
  const std::int32_t* lab = labels_.data();
  for (std::int32_t p : lasso_) ++votes_[static_cast<std::size_t>(lab[p])];
  std::int32_t best = 0;
  std::int64_t best_votes = 0;
  for (std::int32_t l = 1; l <= count; ++l)
    if (votes_[static_cast<std::size_t>(l)] > best_votes) {
      best = l;
      best_votes = votes_[static_cast<std::size_t>(l)];
    }
  Response out;
  const double a = static_cast<double>(lasso_.size());
  out.N_min = params_.N_min_fraction * a;
  if (best == 0) {
    out.R = params_.w_r * out.r + (1 - params_.w_r) * out.s;
    return out;
  }
  out.N_c = std::count(lab, lab + static_cast<std::ptrdiff_t>(w_) * h_, best);  // its pixels on the lasso's slice
  out.r = correlation_from_counts(static_cast<double>(w_) * h_, a, static_cast<double>(out.N_c),
                                  static_cast<double>(best_votes));
  out.s = smoothness_from(interior_, w_, [&](std::int32_t p) { return lab[p] == best; });
  out.R = params_.w_r * out.r + (1 - params_.w_r) * out.s;
  return out;
}

}  // namespace mvtf::guideme
