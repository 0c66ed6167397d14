// Binned 2D kernel density estimation (§4.3.2; Wand 1994 for linear binning) and the
// exact direct summation it approximates. See kde.hpp for the estimator and eq. 4.5.
//
// Binned convolution, separable after a shear (x fastest; kde.hpp):
//
//   counts(U, y)  <- linear binning of (x_i + c y_i, y_i)
//   T(U, Y)       =  Σ_dy counts(U, Y - dy) g_y(dy)                     (dense rows)
//   f(bx, Y)      =  Σ_k T(bx + n_Y + k, Y) g_U(k - f_Y),  c Y = n_Y + f_Y (row-specific taps)
//
// Both passes are long contiguous multiply-adds that vectorise; the cost is about
// B (1 + |c|) B (2·4σ_y + 1) + B² (2·4σ_U + 3), independent of the sample count, instead of
// (non-zero bins) × (taps of the full 2D kernel) for a direct scatter.
#include "mvtf/learn/kde.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "mvtf/core/error.hpp"

namespace mvtf {

namespace {

double weight_of(std::span<const double> w, std::size_t i) { return w.empty() ? 1.0 : w[i]; }

constexpr double kBinningVariance = 1.0 / 6;

void check_samples(std::span<const double> x, std::span<const double> y, std::span<const double> w, int bins) {
  if (bins < 1) throw ArgumentError("must be at least 1", "kde", "bins");
  if (x.size() != y.size())
    throw ArgumentError(std::to_string(x.size()) + " x for " + std::to_string(y.size()) + " y", "kde", "samples");
  if (x.empty()) throw ArgumentError("no samples", "kde", "samples");
  if (!w.empty() && w.size() != x.size()) throw ArgumentError("one weight per sample expected", "kde", "weights");
  // One branch-free pass (the NaN-safe comparisons fail for non-finite values); the
  // offending sample is looked for only when there is one.
  const double hi = bins - 0.5;
  auto off_grid = [&](std::size_t i) { return !(x[i] >= -0.5 && x[i] <= hi && y[i] >= -0.5 && y[i] <= hi); };
  bool bad = false;
  for (std::size_t i = 0; i < x.size(); ++i) bad |= off_grid(i);
  if (bad)
    for (std::size_t i = 0; i < x.size(); ++i)
      if (off_grid(i)) throw ArgumentError("sample " + std::to_string(i) + " is not on the grid", "kde", "samples");
  double total = 0;
  if (w.empty()) {
    total = static_cast<double>(x.size());
  } else {
    for (double wi : w) {
      if (!(wi >= 0) || !std::isfinite(wi)) throw ArgumentError("weights must be non-negative", "kde", "weights");
      total += wi;
    }
  }
  if (!(total > 0)) throw ArgumentError("every weight is 0", "kde", "weights");
}

struct Kernel {
  double ixx, ixy, iyy;  // H⁻¹
  double norm;           // 1 / (2π √det H)
};

Kernel kernel_of(const Bandwidth2D& h) {
  const double det = h[0] * h[2] - h[1] * h[1];
  if (!(h[0] > 0) || !(h[2] > 0) || !(det > 0) || !std::isfinite(det))
    throw ArgumentError("bandwidth is not positive definite", "kde", "bandwidth");
  return {h[2] / det, -h[1] / det, h[0] / det, 1.0 / (2 * std::numbers::pi * std::sqrt(det))};
}

Bandwidth2D bandwidth_for(std::span<const double> x, std::span<const double> y, std::span<const double> w,
                          const KdeOptions& o) {
  if (o.bandwidth[0] != 0 || o.bandwidth[1] != 0 || o.bandwidth[2] != 0) return o.bandwidth;
  return silverman_bandwidth(x, y, w, o.factor);
}

double total_of(std::span<const double> w, std::size_t n) {
  if (w.empty()) return static_cast<double>(n);
  double t = 0;
  for (double v : w) t += v;
  return t;
}

}  // namespace

Bandwidth2D silverman_bandwidth(std::span<const double> x, std::span<const double> y,
                                std::span<const double> weights, double factor) {
  if (x.size() != y.size() || x.empty()) throw ArgumentError("need equally many x and y samples", "kde", "samples");
  double v1 = 0, v2 = 0, mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double w = weight_of(weights, i);
    v1 += w;
    v2 += w * w;
    mx += w * x[i];
    my += w * y[i];
  }
  if (!(v1 > 0)) throw ArgumentError("every weight is 0", "kde", "weights");
  mx /= v1;
  my /= v1;
  double sxx = 0, sxy = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double w = weight_of(weights, i), dx = x[i] - mx, dy = y[i] - my;
    sxx += w * dx * dx;
    sxy += w * dx * dy;
    syy += w * dy * dy;
  }
  // numpy.cov's unbiased normalisation with aweights: v1 - v2 / v1 (n - 1 without weights).
  const double norm = v1 - v2 / v1;
  if (norm > 0) {
    sxx /= norm;
    sxy /= norm;
    syy /= norm;
  } else {
    sxx = sxy = syy = 0;  // a single sample: the kernel floor below decides its width
  }
  // Effective sample count as SciPy's gaussian_kde: (Σw)² / Σw² (n without weights).
  const double n = v1 * v1 / v2;
  const double h = factor > 0 ? factor : 1.06 * std::pow(n, -0.2);
  Bandwidth2D H{h * h * sxx, h * h * sxy, h * h * syy};
  constexpr double kFloor = 0.25;  // (half a bin)²
  const double tr = H[0] + H[2], det = H[0] * H[2] - H[1] * H[1];
  const double lmin = 0.5 * tr - std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
  if (!(lmin >= kFloor)) {
    const double add = kFloor - (std::isfinite(lmin) ? lmin : 0.0);
    H[0] += add;
    H[2] += add;
  }
  return H;
}

Kde2D kde_2d_binned(std::span<const double> x, std::span<const double> y, std::span<const double> weights, int bins,
                    const KdeOptions& options) {
  check_samples(x, y, weights, bins);
  if (!(options.truncation > 0)) throw ArgumentError("must be positive", "kde", "truncation");
  Kde2D r;
  r.bins = bins;
  r.bandwidth = bandwidth_for(x, y, weights, options);
  r.total_weight = total_of(weights, x.size());
  (void)kernel_of(r.bandwidth);  // positive definite, or ArgumentError
  const std::size_t B = static_cast<std::size_t>(bins);
  r.density.assign(B * B, 0.0f);

  // Shear along the axis whose coefficient is at most 1 in magnitude (|c_x c_y| = ρ² < 1,
  // so one is): the U span, B (1 + |c|), stays below 2B. Along y: the same with x and y
  // swapped, and the result transposed.
  const double hxx = r.bandwidth[0], hxy = r.bandwidth[1], hyy = r.bandwidth[2];
  const bool along_x = std::abs(hxy) <= hyy;
  const std::span<const double> sx = along_x ? x : y, sy = along_x ? y : x;
  const double ha = along_x ? hxx : hyy, hb = along_x ? hyy : hxx;
  const double c = -hxy / hb;
  // The kernel in (U, Y): diag(σ_U², σ_Y²), less the variance linear binning adds along
  // each (1/6 bin² on average); the half-bin floor of silverman_bandwidth keeps both
  // positive (σ_U² = det H / h_yy >= λ_min >= 1/4).
  const double vu = ha - hxy * hxy / hb - kBinningVariance, vy = hb - kBinningVariance;
  if (!(vu > 0) || !(vy > 0))
    throw ArgumentError("bandwidth is narrower than the binning (half a bin)", "kde", "bandwidth");
  const double t = options.truncation;
  const int ku = static_cast<int>(std::ceil(t * std::sqrt(vu))), ky = static_cast<int>(std::ceil(t * std::sqrt(vy)));

  // U nodes j = lo .. lo + L - 1, with ku + 1 nodes of margin on each side for the U pass.
  const double umin = std::min(0.0, c * (bins - 1)), umax = bins - 1 + std::max(0.0, c * (bins - 1));
  const long lo = static_cast<long>(std::floor(umin)) - ku - 1;
  const std::size_t L = static_cast<std::size_t>(static_cast<long>(std::ceil(umax)) + ku + 2 - lo + 1);

  // Linear binning onto the (U, Y) nodes; the outer half bins go to the edge centres.
  std::vector<float> counts(L * B, 0.0f);
  long j0 = static_cast<long>(L), j1 = -1;
  int y0 = bins, y1 = -1;
  for (std::size_t i = 0; i < sx.size(); ++i) {
    const double w = weight_of(weights, i);
    if (w == 0) continue;
    const double cx = std::clamp(sx[i], 0.0, bins - 1.0), cy = std::clamp(sy[i], 0.0, bins - 1.0);
    const int iy = std::min(static_cast<int>(cy), bins - 1), jy = std::min(iy + 1, bins - 1);
    const double fy = cy - iy;
    const double u = cx + c * cy - static_cast<double>(lo);
    const long iu = static_cast<long>(std::floor(u));
    const double fu = u - static_cast<double>(iu);
    float* row_i = counts.data() + L * static_cast<std::size_t>(iy) + iu;
    float* row_j = counts.data() + L * static_cast<std::size_t>(jy) + iu;
    row_i[0] += static_cast<float>(w * (1 - fu) * (1 - fy));
    row_i[1] += static_cast<float>(w * fu * (1 - fy));
    row_j[0] += static_cast<float>(w * (1 - fu) * fy);
    row_j[1] += static_cast<float>(w * fu * fy);
    j0 = std::min(j0, iu);
    j1 = std::max(j1, iu + 1);
    y0 = std::min(y0, iy);
    y1 = std::max(y1, jy);
  }

  // Y pass: T(j, Y) = Σ_dy counts(j, Y - dy) g_Y(dy) for the output rows Y it reaches,
  // with the kernel's normalisation folded into g_Y.
  const double norm = 1.0 / (2 * std::numbers::pi * std::sqrt(vu * vy) * r.total_weight);
  std::vector<float> gy(static_cast<std::size_t>(2 * ky + 1));
  for (int d = -ky; d <= ky; ++d)
    gy[static_cast<std::size_t>(d + ky)] = d * d <= t * t * vy ? static_cast<float>(norm * std::exp(-0.5 * d * d / vy)) : 0.0f;
  const std::size_t span = static_cast<std::size_t>(j1 - j0 + 1);
  std::vector<float> T(L, 0.0f), wu(static_cast<std::size_t>(2 * ku + 3)), out_row(B);
  for (int Y = std::max(0, y0 - ky); Y <= std::min(bins - 1, y1 + ky); ++Y) {
    std::fill(T.begin(), T.end(), 0.0f);
    float* __restrict tr = T.data() + j0;
    for (int yy = std::max(y0, Y - ky); yy <= std::min(y1, Y + ky); ++yy) {
      const float g = gy[static_cast<std::size_t>(Y - yy + ky)];
      const float* __restrict cr = counts.data() + L * static_cast<std::size_t>(yy) + j0;
      for (std::size_t j = 0; j < span; ++j) tr[j] += g * cr[j];
    }
    // U pass of row Y, evaluated at the output centres U = bx + c Y exactly: with
    // s = c Y - lo = n + f, out(bx) = Σ_k T(bx + n + k) g_U(k - f), |k - f| <= t σ_U.
    const double s = c * Y - static_cast<double>(lo);
    const long n = static_cast<long>(std::floor(s));
    const double f = s - static_cast<double>(n);
    const double tu2 = t * t * vu;
    for (int k = -ku - 1; k <= ku + 1; ++k) {
      const double d = k - f;
      wu[static_cast<std::size_t>(k + ku + 1)] = d * d <= tu2 ? static_cast<float>(std::exp(-0.5 * d * d / vu)) : 0.0f;
    }
    // Only the bx whose taps reach T's non-zero span [j0, j1].
    const long bx0 = std::max(0L, j0 - n - ku - 1), bx1 = std::min<long>(bins - 1, j1 - n + ku + 1);
    if (bx0 > bx1) continue;
    const std::size_t m = static_cast<std::size_t>(bx1 - bx0 + 1);
    float* __restrict o = out_row.data();
    std::fill(o, o + m, 0.0f);
    for (int k = -ku - 1; k <= ku + 1; ++k) {
      const float w = wu[static_cast<std::size_t>(k + ku + 1)];
      if (w == 0) continue;
      const float* __restrict src = T.data() + (bx0 + n + k);
      for (std::size_t b = 0; b < m; ++b) o[b] += w * src[b];
    }
    for (std::size_t b = 0; b < m; ++b) {
      const std::size_t bx = static_cast<std::size_t>(bx0) + b;
      if (along_x)
        r.density[bx + B * static_cast<std::size_t>(Y)] = o[b];
      else
        r.density[static_cast<std::size_t>(Y) + B * bx] = o[b];
    }
  }
  return r;
}

Kde2D kde_2d_exact(std::span<const double> x, std::span<const double> y, std::span<const double> weights, int bins,
                   const KdeOptions& options) {
  check_samples(x, y, weights, bins);
  Kde2D r;
  r.bins = bins;
  r.bandwidth = bandwidth_for(x, y, weights, options);
  r.total_weight = total_of(weights, x.size());
  const Kernel k = kernel_of(r.bandwidth);
  const std::size_t B = static_cast<std::size_t>(bins);
  r.density.assign(B * B, 0.0f);
  for (int by = 0; by < bins; ++by)
    for (int bx = 0; bx < bins; ++bx) {
      double s = 0;
      for (std::size_t i = 0; i < x.size(); ++i) {
        const double dx = bx - x[i], dy = by - y[i];
        s += weight_of(weights, i) * std::exp(-0.5 * (k.ixx * dx * dx + 2 * k.ixy * dx * dy + k.iyy * dy * dy));
      }
      r.density[static_cast<std::size_t>(bx) + B * static_cast<std::size_t>(by)] =
          static_cast<float>(s * k.norm / r.total_weight);
    }
  return r;
}

}  // namespace mvtf
