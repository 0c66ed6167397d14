// Binned 2D kernel density estimation (§4.3.2; Wand 1994 for linear binning) and the
// exact direct summation it approximates. See kde.hpp for the estimator and eq. 4.5.
//
// Binned convolution, scattered from the non-zero counts (x fastest):
//
//   out(x + dx, y + dy) += C(x, y) · K(dx, dy)
//               for each kernel row dy, only the dx span inside the truncation ellipse,
//               one contiguous run (a vectorised multiply-add)
//
// so the cost is (non-zero bins) × (kernel taps), independent of the number of samples
// and of the grid cells the samples leave empty. The kernel is the full 2 × 2 bandwidth
// (not separable once the attributes correlate), hence no separable passes.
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
  double total = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]) || x[i] < -0.5 || y[i] < -0.5 || x[i] > bins - 0.5 ||
        y[i] > bins - 0.5)
      throw ArgumentError("sample " + std::to_string(i) + " is not on the grid", "kde", "samples");
    const double wi = weight_of(w, i);
    if (!(wi >= 0) || !std::isfinite(wi)) throw ArgumentError("weights must be non-negative", "kde", "weights");
    total += wi;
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
  const std::size_t B = static_cast<std::size_t>(bins);

  // Linear binning onto the centres; the outer half bins go to the edge centres.
  std::vector<float> counts(B * B, 0.0f);
  int x0 = bins, x1 = -1, y0 = bins, y1 = -1;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double w = weight_of(weights, i);
    if (w == 0) continue;
    const double cx = std::clamp(x[i], 0.0, bins - 1.0), cy = std::clamp(y[i], 0.0, bins - 1.0);
    const int ix = std::min(static_cast<int>(cx), bins - 1), iy = std::min(static_cast<int>(cy), bins - 1);
    const double fx = cx - ix, fy = cy - iy;
    const int jx = std::min(ix + 1, bins - 1), jy = std::min(iy + 1, bins - 1);
    counts[ix + B * iy] += static_cast<float>(w * (1 - fx) * (1 - fy));
    counts[jx + B * iy] += static_cast<float>(w * fx * (1 - fy));
    counts[ix + B * jy] += static_cast<float>(w * (1 - fx) * fy);
    counts[jx + B * jy] += static_cast<float>(w * fx * fy);
    x0 = std::min(x0, ix);
    x1 = std::max(x1, jx);
    y0 = std::min(y0, iy);
    y1 = std::max(y1, jy);
  }

  // The sampled kernel, narrowed by the mean variance linear binning adds (a sample at
  // fraction f between two centres is spread with variance f(1-f), 1/6 on average per
  // axis); silverman_bandwidth's half-bin floor keeps it positive definite.
  const Bandwidth2D hk{r.bandwidth[0] - kBinningVariance, r.bandwidth[1], r.bandwidth[2] - kBinningVariance};
  const Kernel k = kernel_of(hk);
  const double t2 = options.truncation * options.truncation;
  const int rx = static_cast<int>(std::ceil(options.truncation * std::sqrt(hk[0])));
  const int ry = static_cast<int>(std::ceil(options.truncation * std::sqrt(hk[2])));
  // Kernel rows dy = -ry..ry: the dx span inside the ellipse q(dx, dy) <= t², i.e.
  // ixx dx² + 2 ixy dy dx + iyy dy² - t² <= 0, and its weights.
  struct Row {
    int dy, lo, hi;
    std::vector<float> w;
  };
  std::vector<Row> rows;
  const float scale = static_cast<float>(k.norm / r.total_weight);
  for (int dy = -ry; dy <= ry; ++dy) {
    const double a = k.ixx, b = 2 * k.ixy * dy, c = k.iyy * dy * dy - t2;
    const double disc = b * b - 4 * a * c;
    if (disc < 0) continue;
    const int lo = std::max(-rx, static_cast<int>(std::ceil((-b - std::sqrt(disc)) / (2 * a))));
    const int hi = std::min(rx, static_cast<int>(std::floor((-b + std::sqrt(disc)) / (2 * a))));
    if (lo > hi) continue;
    Row row{dy, lo, hi, {}};
    for (int dx = lo; dx <= hi; ++dx)
      row.w.push_back(scale * static_cast<float>(std::exp(-0.5 * (k.ixx * dx * dx + 2 * k.ixy * dx * dy +
                                                                   k.iyy * dy * dy))));
    rows.push_back(std::move(row));
  }
  // Scatter every non-zero count through the kernel, one contiguous run per kernel row.
  r.density.assign(B * B, 0.0f);
  for (int by = y0; by <= y1; ++by) {
    const float* crow = counts.data() + B * static_cast<std::size_t>(by);
    for (int bx = x0; bx <= x1; ++bx) {
      const float cnt = crow[bx];
      if (cnt == 0) continue;
      for (const Row& row : rows) {
        const int oy = by + row.dy;
        if (oy < 0 || oy >= bins) continue;
        const int xa = std::max(0, bx + row.lo), xb = std::min(bins - 1, bx + row.hi);
        float* out = r.density.data() + B * static_cast<std::size_t>(oy) + bx;
        const float* w = row.w.data() - row.lo;
        for (int dx = xa - bx; dx <= xb - bx; ++dx) out[dx] += cnt * w[dx];
      }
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
