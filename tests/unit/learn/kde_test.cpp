#include "mvtf/learn/kde.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "../python_reference.hpp"
#include "mvtf/core/error.hpp"

namespace mvtf {
namespace {

// Two correlated blobs plus a few outliers, in bin coordinates of a `bins` grid.
void fixture(int n, int bins, std::uint64_t seed, std::vector<double>& x, std::vector<double>& y) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01;
  std::uniform_real_distribution<double> u(0, bins - 1);
  x.clear();
  y.clear();
  for (int i = 0; i < n; ++i) {
    const double a = n01(rng), b = n01(rng);
    double px, py;
    if (i % 20 == 19) {
      px = u(rng), py = u(rng);  // outlier
    } else if (i % 3 == 0) {
      px = 0.6 * bins + 0.05 * bins * a, py = 0.3 * bins + 0.04 * bins * (0.6 * a + 0.8 * b);
    } else {
      px = 0.35 * bins + 0.07 * bins * a, py = 0.55 * bins + 0.06 * bins * (-0.5 * a + 0.866 * b);
    }
    x.push_back(std::clamp(px, -0.5, bins - 0.5));
    y.push_back(std::clamp(py, -0.5, bins - 0.5));
  }
}

// Relative L∞ error max |a - b| / max b over the cells where b is above 1% of its
// maximum (the cells a 0.15 density threshold can reach), and the largest per-cell ratio
// |a - b| / b there.
double relative_linf(const std::vector<float>& a, const std::vector<float>& b, double* per_cell = nullptr) {
  const double mb = *std::max_element(b.begin(), b.end());
  double e = 0, pc = 0;
  for (std::size_t i = 0; i < b.size(); ++i)
    if (b[i] > 0.01 * mb) {
      const double d = std::abs(static_cast<double>(a[i]) - b[i]);
      e = std::max(e, d / mb);
      pc = std::max(pc, d / b[i]);
    }
  if (per_cell) *per_cell = pc;
  return e;
}

TEST(Kde, Binned_WithinOnePercentOfExactSummation) {
  std::vector<double> x, y;
  fixture(3000, 128, 1, x, y);
  const Kde2D binned = kde_2d_binned(x, y, {}, 128);
  const Kde2D exact = kde_2d_exact(x, y, {}, 128);
  EXPECT_EQ(binned.bandwidth, exact.bandwidth);
  double per_cell = 0;
  const double e = relative_linf(binned.density, exact.density, &per_cell);
  EXPECT_LT(e, 0.01);
  EXPECT_GT(e, 0.0);  // it is an approximation
  EXPECT_LT(per_cell, 0.02);
  std::printf("binned vs exact: relative Linf %.2e, largest per-cell ratio %.2e\n", e, per_cell);
  double sum = 0;
  for (float v : binned.density) sum += v;
  EXPECT_NEAR(sum, 1.0, 0.01);  // a density over bin units
}

// A blob elongated along x and strongly correlated (|h_xy| > h_yy): the grid is sheared
// along y (kde.hpp), still within 1 % of exact summation (the kernel's conditional σ
// across the shear is 1.4 bins; the error grows as it narrows towards a bin).
TEST(Kde, BinnedShearedAlongY_WithinOnePercentOfExactSummation) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n01;
  std::vector<double> x, y;
  for (int i = 0; i < 2000; ++i) {
    const double a = n01(rng), b = n01(rng);
    x.push_back(std::clamp(64 + 16 * a, -0.5, 127.5));
    y.push_back(std::clamp(64 + 10 * (0.8 * a + 0.6 * b), -0.5, 127.5));
  }
  const Kde2D binned = kde_2d_binned(x, y, {}, 128);
  ASSERT_GT(std::abs(binned.bandwidth[1]), binned.bandwidth[2]);
  double per_cell = 0;
  const double e = relative_linf(binned.density, kde_2d_exact(x, y, {}, 128).density, &per_cell);
  std::printf("sheared along y: relative Linf %.2e, largest per-cell ratio %.2e\n", e, per_cell);
  EXPECT_LT(e, 0.01);
}

TEST(Kde, Exact_EqualsScipyGaussianKdeWithSameBandwidth) {
  if (!pyref::scipy_available()) GTEST_SKIP() << "no python3 with SciPy";
  std::vector<double> x, y;
  fixture(400, 48, 2, x, y);
  const Kde2D exact = kde_2d_exact(x, y, {}, 48);
  const Kde2D binned = kde_2d_binned(x, y, {}, 48);
  const double factor = 1.06 * std::pow(400.0, -0.2);
  const auto out = pyref::run_python({{"x", x}, {"y", y}, {"bins", 48}, {"factor", factor}}, R"(
k = stats.gaussian_kde(np.vstack([data['x'], data['y']]), bw_method=data['factor'])
b = data['bins']
gx, gy = np.meshgrid(np.arange(b), np.arange(b))  # gy rows: index bx + b*by
pdf = k(np.vstack([gx.ravel(), gy.ravel()]))
print(json.dumps({'pdf': pdf.tolist(), 'cov': k.covariance.ravel().tolist()}))
)");
  ASSERT_TRUE(out.is_object());
  const auto cov = out["cov"].get<std::vector<double>>();
  EXPECT_NEAR(exact.bandwidth[0], cov[0], 1e-9 * cov[0]);
  EXPECT_NEAR(exact.bandwidth[1], cov[1], 1e-9 * std::abs(cov[0]));
  EXPECT_NEAR(exact.bandwidth[2], cov[3], 1e-9 * cov[3]);
  const auto pdf = out["pdf"].get<std::vector<double>>();
  ASSERT_EQ(pdf.size(), exact.density.size());
  const double peak = *std::max_element(pdf.begin(), pdf.end());
  std::vector<float> ref(pdf.begin(), pdf.end());
  for (std::size_t i = 0; i < pdf.size(); ++i) EXPECT_NEAR(exact.density[i], pdf[i], 1e-6 * peak) << i;
  double per_cell = 0;
  const double e = relative_linf(binned.density, ref, &per_cell);
  std::printf("binned vs SciPy: relative Linf %.2e, largest per-cell ratio %.2e\n", e, per_cell);
  EXPECT_LT(e, 0.01);
}

// A sample on a node of the sheared grid (U = x + c y integer, y integer) is binned onto
// that node alone, so the binned KDE is the kernel sampled at the bin centres: in (U, Y)
// the axis-aligned Gaussian diag(vu, vy) = H's sheared form less the binning variance
// (1/6 per axis), cut at 4 σ along each sheared axis (a parallelogram in x, y).
void expect_sampled_kernel(const Bandwidth2D& h, double sx, double sy, bool along_x, double c, double vu, double vy) {
  KdeOptions o;
  o.bandwidth = h;
  const Kde2D k = kde_2d_binned(std::vector<double>{sx}, std::vector<double>{sy}, {}, 32, o);
  for (int by = 0; by < 32; ++by)
    for (int bx = 0; bx < 32; ++bx) {
      const double dx = bx - sx, dy = by - sy;
      const double du = along_x ? dx + c * dy : dy + c * dx, dv = along_x ? dy : dx;
      if (std::abs(du * du - 16 * vu) < 1e-9 || std::abs(dv * dv - 16 * vy) < 1e-9) continue;  // on the cut
      const bool inside = du * du <= 16 * vu && dv * dv <= 16 * vy;
      const double expect =
          inside ? std::exp(-0.5 * (du * du / vu + dv * dv / vy)) / (2 * std::numbers::pi * std::sqrt(vu * vy)) : 0.0;
      EXPECT_NEAR(k.density[static_cast<std::size_t>(bx + 32 * by)], expect, 1e-7) << bx << "," << by;
    }
}

TEST(Kde, SampleOnShearedNode_BinnedIsTheSampledKernelLessBinningVariance) {
  // Sheared along x (|h_xy| <= h_yy): c = -h_xy / h_yy = 0.5, σ_U² = h_xx - h_xy² / h_yy
  // = 13/6, so (vu, vy) = (2, 3); the sample (10, 12) is on the node U = 16.
  expect_sampled_kernel({71.0 / 24, -19.0 / 12, 19.0 / 6}, 10, 12, true, 0.5, 2, 3);
  // Sheared along y (|h_xy| > h_yy): c = -h_xy / h_xx = 0.5, (vu, vy) = (0.5, 3); the
  // sample (12, 10) is on the node U = y + c x = 16.
  expect_sampled_kernel({19.0 / 6, -19.0 / 12, 35.0 / 24}, 12, 10, false, 0.5, 0.5, 3);
  // Uncorrelated: no shear, an axis-aligned box cut.
  expect_sampled_kernel({4 + 1.0 / 6, 0, 2 + 1.0 / 6}, 10, 12, true, 0, 4, 2);
}

TEST(Kde, Weights_EqualRepeatedSamples) {
  const std::vector<double> x = {3.2, 7.7, 5.1}, y = {4.4, 2.5, 6.0}, w = {2, 1, 3};
  const std::vector<double> rx = {3.2, 3.2, 7.7, 5.1, 5.1, 5.1}, ry = {4.4, 4.4, 2.5, 6.0, 6.0, 6.0};
  KdeOptions o;
  o.bandwidth = {3, 0.5, 2};
  const Kde2D a = kde_2d_binned(x, y, w, 16, o), b = kde_2d_binned(rx, ry, {}, 16, o);
  for (std::size_t i = 0; i < a.density.size(); ++i) EXPECT_NEAR(a.density[i], b.density[i], 1e-7);
}

TEST(Kde, SilvermanBandwidth_Eq45FactorAndHalfBinFloor) {
  // Σ of (0,0), (2,0), (0,2), (2,2): unbiased variances 4/3, covariance 0.
  const std::vector<double> x = {0, 2, 0, 2}, y = {0, 0, 2, 2};
  const double h = 1.06 * std::pow(4.0, -0.2);
  const auto H = silverman_bandwidth(x, y, {});
  EXPECT_NEAR(H[0], h * h * 4.0 / 3, 1e-12);
  EXPECT_NEAR(H[1], 0, 1e-12);
  // A constant y: its variance is raised to a quarter bin².
  const std::vector<double> c = {5, 5, 5, 5};
  const auto F = silverman_bandwidth(x, c, {});
  EXPECT_NEAR(F[2], 0.25, 1e-12);
  EXPECT_NEAR(F[0], h * h * 4.0 / 3 + 0.25, 1e-12);
}

TEST(Kde, BadInput_Throws) {
  const std::vector<double> x = {1, 2}, y = {1};
  EXPECT_THROW(kde_2d_binned(x, y, {}, 8), ArgumentError);
  const std::vector<double> off = {1, 9}, y2 = {1, 2};
  EXPECT_THROW(kde_2d_binned(off, y2, {}, 8), ArgumentError);  // 9 > bins - 0.5
  KdeOptions o;
  o.bandwidth = {1, 2, 1};  // not positive definite
  EXPECT_THROW(kde_2d_binned(x, std::vector<double>{1, 2}, {}, 8, o), ArgumentError);
}

}  // namespace
}  // namespace mvtf
