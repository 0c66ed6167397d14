#include "mvtf/learn/gmm.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <cstdlib>
#include <numbers>
#include <random>

#include "../python_reference.hpp"
#include "mvtf/core/error.hpp"

namespace mvtf {
namespace {

struct TrueComponent {
  double mx, my, sx, sy, rho;
  int n;
};

// Correlated 2D normal samples from our own Box–Muller over mt19937_64, so the fixture is
// identical on every platform.
std::vector<double> sample_mixture(const std::vector<TrueComponent>& comps, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto uniform = [&] { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  std::vector<double> pts;
  for (const auto& c : comps)
    for (int i = 0; i < c.n; ++i) {
      const double r = std::sqrt(-2 * std::log(uniform())), t = 2 * std::numbers::pi * uniform();
      const double z1 = r * std::cos(t), z2 = r * std::sin(t);
      pts.push_back(c.mx + c.sx * z1);
      pts.push_back(c.my + c.sy * (c.rho * z1 + std::sqrt(1 - c.rho * c.rho) * z2));
    }
  return pts;
}

const std::vector<TrueComponent> kTruth = {
    {0.0, 0.0, 1.0, 0.5, 0.3, 5000}, {6.0, 1.0, 0.7, 1.2, -0.4, 4000}, {2.0, 7.0, 1.5, 0.8, 0.0, 6000}};

// The fitted component nearest to each true mean.
std::vector<int> match(const GaussianMixture& g) {
  std::vector<int> m;
  for (const auto& t : kTruth) {
    int best = 0;
    double bd = 1e300;
    for (std::size_t j = 0; j < g.components.size(); ++j) {
      const double d = std::hypot(g.components[j].mean(0) - t.mx, g.components[j].mean(1) - t.my);
      if (d < bd) bd = d, best = static_cast<int>(j);
    }
    m.push_back(best);
  }
  return m;
}

TEST(Gmm, ThreeGaussians_MeansWithinFiveHundredthsSigma) {
  const auto pts = sample_mixture(kTruth, 7);
  const PointsView view{pts.data(), pts.size() / 2, 2};
  const GaussianMixture g = fit_gmm(view, {}, GmmOptions{});
  ASSERT_EQ(g.components.size(), 3u);
  EXPECT_TRUE(g.converged);
  const auto m = match(g);
  EXPECT_NE(m[0], m[1]);
  EXPECT_NE(m[1], m[2]);
  EXPECT_NE(m[0], m[2]);
  for (std::size_t t = 0; t < kTruth.size(); ++t) {
    const auto& c = g.components[static_cast<std::size_t>(m[t])];
    EXPECT_LT(std::abs(c.mean(0) - kTruth[t].mx), 0.05 * kTruth[t].sx) << t;
    EXPECT_LT(std::abs(c.mean(1) - kTruth[t].my), 0.05 * kTruth[t].sy) << t;
    EXPECT_NEAR(c.weight, kTruth[t].n / 15000.0, 0.01) << t;
    EXPECT_NEAR(std::sqrt(c.covariance(0, 0)), kTruth[t].sx, 0.05 * kTruth[t].sx) << t;
    EXPECT_NEAR(c.covariance(0, 1) / std::sqrt(c.covariance(0, 0) * c.covariance(1, 1)), kTruth[t].rho, 0.05) << t;
  }
}

// predict is the component of the largest responsibility: each true mean goes to the
// component fitted there (an argmin would send each to the farthest), and a point between
// two components goes to the one it is closer to in Mahalanobis terms.
TEST(Gmm, Predict_TheComponentOfTheLargestResponsibility) {
  const auto pts = sample_mixture(kTruth, 7);
  const GaussianMixture g = fit_gmm(PointsView{pts.data(), pts.size() / 2, 2}, {}, GmmOptions{});
  const auto m = match(g);
  for (std::size_t t = 0; t < kTruth.size(); ++t) {
    const double x[] = {kTruth[t].mx, kTruth[t].my};
    EXPECT_EQ(g.predict(x), m[t]) << t;
  }
  // Two unit Gaussians of equal weight at 0 and 10: 4 belongs to the first, 6 to the second.
  GaussianMixture two;
  for (double mu : {0.0, 10.0})
    two.components.push_back({0.5, Eigen::VectorXd::Constant(1, mu), Eigen::MatrixXd::Identity(1, 1)});
  const double four = 4, six = 6;
  EXPECT_EQ(two.predict(&four), 0);
  EXPECT_EQ(two.predict(&six), 1);
}

// A cluster of identical points has a zero scatter: reg_covar keeps its covariance positive
// definite, so the fit succeeds with reg_covar on the diagonal (scikit-learn's rule).
TEST(Gmm, IdenticalPoints_RegularisedCovariance) {
  std::vector<double> pts;
  for (int i = 0; i < 50; ++i) pts.insert(pts.end(), {1.0, 2.0});
  for (int i = 0; i < 50; ++i) pts.insert(pts.end(), {5.0 + 0.01 * i, -1.0 + 0.02 * (i % 7)});
  GmmOptions o;
  o.k = 2;
  const GaussianMixture g = fit_gmm(PointsView{pts.data(), pts.size() / 2, 2}, {}, o);
  ASSERT_EQ(g.components.size(), 2u);
  const double at[] = {1.0, 2.0};
  const auto& c = g.components[static_cast<std::size_t>(g.predict(at))];
  EXPECT_NEAR(c.mean(0), 1.0, 1e-9);
  EXPECT_NEAR(c.covariance(0, 0), o.reg_covar, 1e-12);
  EXPECT_NEAR(c.covariance(1, 1), o.reg_covar, 1e-12);
  EXPECT_TRUE(std::isfinite(g.log_likelihood));
}

bool sklearn_available() {
  static const bool ok = std::system("/usr/bin/python3 -c 'import sklearn.mixture' >/dev/null 2>&1") == 0;
  return ok;
}

TEST(Gmm, SameInitialisation_MatchesScikitLearnLogLikelihood) {
  if (!pyref::scipy_available() || !sklearn_available()) GTEST_SKIP() << "no python3 with scikit-learn";
  const auto pts = sample_mixture(kTruth, 11);
  const PointsView view{pts.data(), pts.size() / 2, 2};
  const KMeansResult km = kmeans(view, {}, KMeansOptions{});
  const GaussianMixture init = gmm_from_labels(view, {}, km.labels, 3);
  GmmOptions opt;
  opt.tolerance = 1e-3;
  const GaussianMixture g = fit_gmm(view, {}, init, opt);

  nlohmann::json in;
  in["x"] = pts;
  for (const auto& c : init.components) {
    in["weights"].push_back(c.weight);
    in["means"].push_back({c.mean(0), c.mean(1)});
    in["covs"].push_back({{c.covariance(0, 0), c.covariance(0, 1)}, {c.covariance(1, 0), c.covariance(1, 1)}});
  }
  const auto out = pyref::run_python(in, R"(
from sklearn.mixture import GaussianMixture
X = np.array(data['x']).reshape(-1, 2)
prec = np.array([np.linalg.inv(c) for c in data['covs']])
gm = GaussianMixture(3, covariance_type='full', tol=1e-3, reg_covar=1e-6, max_iter=100,
                     weights_init=data['weights'], means_init=data['means'], precisions_init=prec)
gm.fit(X)
print(json.dumps({'score': gm.score(X), 'n_iter': int(gm.n_iter_), 'means': gm.means_.tolist()}))
)");
  ASSERT_TRUE(out.is_object());
  EXPECT_NEAR(g.mean_log_likelihood, out["score"].get<double>(), 1e-3);
  EXPECT_EQ(g.iterations, out["n_iter"].get<int>());
  for (std::size_t j = 0; j < 3; ++j)
    for (int d = 0; d < 2; ++d) EXPECT_NEAR(g.components[j].mean(d), out["means"][j][d].get<double>(), 1e-6);
}

TEST(Gmm, IntegerWeights_EqualReplicatedPoints) {
  // Weighted points (histogram bins) and the same points repeated give one fit.
  const std::vector<double> pts = {0, 0, 1, 0, 0, 1, 5, 5, 6, 5, 5, 6, 6, 6, 10, 0, 11, 1, 10, 1};
  const std::vector<double> w = {3, 1, 2, 1, 4, 2, 1, 2, 5, 1};
  std::vector<double> rep;
  for (std::size_t i = 0; i < w.size(); ++i)
    for (int r = 0; r < static_cast<int>(w[i]); ++r) rep.insert(rep.end(), {pts[2 * i], pts[2 * i + 1]});
  const PointsView pv{pts.data(), w.size(), 2}, rv{rep.data(), rep.size() / 2, 2};
  std::vector<std::int32_t> lab = {0, 0, 0, 1, 1, 1, 1, 2, 2, 2}, rlab;
  for (std::size_t i = 0; i < w.size(); ++i) rlab.insert(rlab.end(), static_cast<std::size_t>(w[i]), lab[i]);
  GmmOptions opt;
  opt.tolerance = 0;
  opt.max_iterations = 25;
  const auto a = fit_gmm(pv, w, gmm_from_labels(pv, w, lab, 3), opt);
  const auto b = fit_gmm(rv, {}, gmm_from_labels(rv, {}, rlab, 3), opt);
  EXPECT_NEAR(a.log_likelihood, b.log_likelihood, 1e-9);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_NEAR(a.components[j].weight, b.components[j].weight, 1e-12);
    EXPECT_NEAR((a.components[j].mean - b.components[j].mean).norm(), 0, 1e-9);
    EXPECT_NEAR((a.components[j].covariance - b.components[j].covariance).norm(), 0, 1e-9);
  }
}

TEST(Gmm, FromLabels_IsClusterMeanAndScatter) {
  const std::vector<double> pts = {0, 0, 2, 0, 0, 2, 2, 2, 10, 10, 12, 10};
  const PointsView v{pts.data(), 6, 2};
  const std::vector<std::int32_t> lab = {0, 0, 0, 0, 1, 1};
  const auto g = gmm_from_labels(v, {}, lab, 2, 0.0);
  EXPECT_NEAR(g.components[0].weight, 4.0 / 6, 1e-12);
  EXPECT_NEAR(g.components[0].mean(0), 1, 1e-12);
  EXPECT_NEAR(g.components[0].mean(1), 1, 1e-12);
  EXPECT_NEAR(g.components[0].covariance(0, 0), 1, 1e-12);
  EXPECT_NEAR(g.components[0].covariance(0, 1), 0, 1e-12);
  EXPECT_NEAR(g.components[1].mean(0), 11, 1e-12);
  EXPECT_NEAR(g.components[1].covariance(0, 0), 1, 1e-12);
  EXPECT_NEAR(g.components[1].covariance(1, 1), 0, 1e-12);
}

TEST(Gmm, LogDensity_SingleGaussianClosedForm) {
  GaussianMixture g;
  GaussianComponent c;
  c.weight = 1;
  c.mean = Eigen::Vector2d(1, 2);
  c.covariance = (Eigen::Matrix2d() << 4, 1, 1, 2).finished();
  g.components.push_back(c);
  const double x[2] = {2, 1};
  const Eigen::Vector2d d(1, -1);
  const double expect = -std::log(2 * std::numbers::pi) - 0.5 * std::log(c.covariance.determinant()) -
                        0.5 * d.dot(c.covariance.inverse() * d);
  EXPECT_NEAR(g.log_density(x), expect, 1e-12);
  EXPECT_EQ(g.predict(x), 0);
}

TEST(Gmm, ThreeDimensionalPoints_RecoversSeparatedMeans) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n01;
  std::vector<double> pts;
  const double centres[2][3] = {{0, 0, 0}, {5, -5, 5}};
  for (int c = 0; c < 2; ++c)
    for (int i = 0; i < 2000; ++i)
      for (int d = 0; d < 3; ++d) pts.push_back(centres[c][d] + n01(rng));
  GmmOptions opt;
  opt.k = 2;
  const auto g = fit_gmm(PointsView{pts.data(), 4000, 3}, {}, opt);
  ASSERT_EQ(g.dim(), 3u);
  const int a = g.components[0].mean(0) < 2.5 ? 0 : 1;
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(g.components[static_cast<std::size_t>(a)].mean(d), centres[0][d], 0.1);
    EXPECT_NEAR(g.components[static_cast<std::size_t>(1 - a)].mean(d), centres[1][d], 0.1);
  }
}

TEST(Gmm, BadInput_Throws) {
  const std::vector<double> pts = {0, 0, 1, 1};
  const PointsView v{pts.data(), 2, 2};
  GmmOptions opt;
  EXPECT_THROW(fit_gmm(v, {}, opt), ArgumentError);  // 2 points, k = 3
  const std::vector<double> w = {1};
  opt.k = 1;
  EXPECT_THROW(fit_gmm(v, w, opt), ArgumentError);  // weight count
  const std::vector<double> neg = {1, -1};
  EXPECT_THROW(fit_gmm(v, neg, opt), ArgumentError);
  const std::vector<double> nan = {0, std::nan("")};
  EXPECT_THROW(fit_gmm(PointsView{nan.data(), 1, 2}, {}, opt), ArgumentError);
}

TEST(KMeans, SeparatedClusters_CentroidsAreClusterMeans) {
  const std::vector<double> pts = {0, 0, 1, 0, 0, 1, 20, 20, 21, 20, 50, 0, 51, 0, 52, 0};
  // Initial centres off the clusters' means, one per cluster.
  const auto r = kmeans(PointsView{pts.data(), 8, 2}, {}, {0, 0, 21, 20, 50, 0});
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.labels[0], r.labels[1]);
  EXPECT_EQ(r.labels[0], r.labels[2]);
  EXPECT_EQ(r.labels[3], r.labels[4]);
  EXPECT_EQ(r.labels[5], r.labels[7]);
  EXPECT_NE(r.labels[0], r.labels[3]);
  EXPECT_NE(r.labels[3], r.labels[5]);
  const auto c = [&](int i, int d) { return r.centers[static_cast<std::size_t>(r.labels[static_cast<std::size_t>(i)]) * 2 + static_cast<std::size_t>(d)]; };
  EXPECT_DOUBLE_EQ(c(0, 0), 1.0 / 3);
  EXPECT_DOUBLE_EQ(c(3, 0), 20.5);
  EXPECT_DOUBLE_EQ(c(5, 0), 51);
  EXPECT_DOUBLE_EQ(r.inertia, (1.0 / 9 + 1.0 / 9) + (4.0 / 9 + 1.0 / 9) + (1.0 / 9 + 4.0 / 9) + 0.5 + 2);
}

TEST(KMeans, RandomInit_SameSeedSamePointsNeverZeroWeight) {
  const std::vector<double> pts = {0, 1, 2, 3, 4, 5};
  const std::vector<double> w = {0, 1, 0, 1, 1, 0};
  const auto a = kmeans_random_init(PointsView{pts.data(), 6, 1}, w, 3, 42);
  const auto b = kmeans_random_init(PointsView{pts.data(), 6, 1}, w, 3, 42);
  EXPECT_EQ(a, b);
  std::vector<double> sorted = a;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, (std::vector<double>{1, 3, 4}));
  EXPECT_THROW(kmeans_random_init(PointsView{pts.data(), 6, 1}, w, 4, 42), ArgumentError);
}

}  // namespace
}  // namespace mvtf
