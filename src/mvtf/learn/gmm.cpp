// Gaussian mixture by expectation maximisation (Dempster, Laird & Rubin, "Maximum
// likelihood from incomplete data via the EM algorithm", JRSS B 1977), initialised from
// k-means (§4.3.3). The iteration mirrors scikit-learn's GaussianMixture (full
// covariances): precision Cholesky factors for the densities, reg_covar on the diagonals,
// 10·eps added to the component masses, convergence on the E step's mean log-likelihood.
//
// One pass over the points per iteration does the E step and gathers the M step's
// sufficient statistics (Σ w r, Σ w r x, Σ w r x xᵀ) per block of points; coordinates are
// shifted by the weighted data mean first so the second moments lose no precision. The
// blocks are fixed and summed in order, so the fit does not depend on the thread count.
#include "mvtf/learn/gmm.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "mvtf/core/error.hpp"

namespace mvtf {

namespace {

constexpr std::size_t kBlock = 2048;
constexpr double kMassEpsilon = 10 * std::numeric_limits<double>::epsilon();

double weight_of(std::span<const double> weights, std::size_t i) { return weights.empty() ? 1.0 : weights[i]; }

// Per component, what the densities need: ln α + ln det U - D/2 ln 2π, μ, and the upper
// triangular U with Σ⁻¹ = U Uᵀ (row-major), so that ln α N(x) = c - ½ |(x - μ)ᵀ U|².
struct Evaluator {
  std::size_t k = 0, dim = 0;
  std::vector<double> constant, mean, precision_chol;

  Evaluator(const GaussianMixture& g, const double* shift) : k(g.components.size()), dim(g.dim()) {
    constant.resize(k);
    mean.resize(k * dim);
    precision_chol.assign(k * dim * dim, 0.0);
    for (std::size_t j = 0; j < k; ++j) {
      const GaussianComponent& c = g.components[j];
      Eigen::LLT<Eigen::MatrixXd> llt(c.covariance);
      if (llt.info() != Eigen::Success)
        throw ArgumentError("covariance of component " + std::to_string(j) + " is not positive definite", "gmm",
                            "covariance");
      const Eigen::MatrixXd L = llt.matrixL();
      const Eigen::MatrixXd Linv =
          L.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(static_cast<Eigen::Index>(dim),
                                                                           static_cast<Eigen::Index>(dim)));
      double log_det_u = 0;
      for (std::size_t d = 0; d < dim; ++d) log_det_u -= std::log(L(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(d)));
      for (std::size_t r = 0; r < dim; ++r)
        for (std::size_t col = r; col < dim; ++col)
          precision_chol[(j * dim + r) * dim + col] = Linv(static_cast<Eigen::Index>(col), static_cast<Eigen::Index>(r));
      for (std::size_t d = 0; d < dim; ++d)
        mean[j * dim + d] = c.mean(static_cast<Eigen::Index>(d)) - (shift ? shift[d] : 0.0);
      constant[j] = (c.weight > 0 ? std::log(c.weight) : -std::numeric_limits<double>::infinity()) + log_det_u -
                    0.5 * static_cast<double>(dim) * std::log(2 * std::numbers::pi);
    }
  }

  // ln α_j N(x | μ_j, Σ_j) into out; x in the shifted coordinates; diff is dim scratch.
  void log_densities(const double* x, double* out, double* diff) const {
    for (std::size_t j = 0; j < k; ++j) {
      const double* m = mean.data() + j * dim;
      const double* u = precision_chol.data() + j * dim * dim;
      for (std::size_t d = 0; d < dim; ++d) diff[d] = x[d] - m[d];
      double q = 0;
      for (std::size_t col = 0; col < dim; ++col) {
        double y = 0;
        for (std::size_t r = 0; r <= col; ++r) y += diff[r] * u[r * dim + col];
        q += y * y;
      }
      out[j] = constant[j] - 0.5 * q;
    }
  }
};

double log_sum_exp(const double* v, std::size_t n) {
  double m = -std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < n; ++j) m = std::max(m, v[j]);
  if (!std::isfinite(m)) return m;
  double s = 0;
  for (std::size_t j = 0; j < n; ++j) s += std::exp(v[j] - m);
  return m + std::log(s);
}

// Weighted data mean, the origin of the shifted coordinates.
std::vector<double> weighted_mean(PointsView points, std::span<const double> weights) {
  std::vector<double> m(points.dim, 0.0);
  double total = 0;
  for (std::size_t i = 0; i < points.count; ++i) {
    const double w = weight_of(weights, i);
    total += w;
    for (std::size_t d = 0; d < points.dim; ++d) m[d] += w * points.row(i)[d];
  }
  for (double& v : m) v /= total;
  return m;
}

// One pass: Σ w ln p (returned) and, with `stats`, per component [Σ w r, Σ w r x (dim),
// Σ w r x xᵀ (dim², upper triangle filled)] in shifted coordinates.
double expectation(PointsView points, std::span<const double> weights, const std::vector<double>& shift,
                   const Evaluator& ev, std::vector<double>* stats) {
  const std::size_t k = ev.k, dim = ev.dim;
  const std::size_t stride = 1 + dim + dim * dim;
  const std::size_t blocks = (points.count + kBlock - 1) / kBlock;
  std::vector<double> block_ll(blocks, 0.0);
  std::vector<double> block_stats(stats ? blocks * k * stride : 0, 0.0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1), [&](const tbb::blocked_range<std::size_t>& br) {
    std::vector<double> x(dim), diff(dim), lp(k);
    for (std::size_t b = br.begin(); b != br.end(); ++b) {
      double ll = 0;
      double* s = stats ? block_stats.data() + b * k * stride : nullptr;
      const std::size_t end = std::min(points.count, (b + 1) * kBlock);
      for (std::size_t i = b * kBlock; i < end; ++i) {
        const double w = weight_of(weights, i);
        if (w == 0) continue;
        const double* p = points.row(i);
        for (std::size_t d = 0; d < dim; ++d) x[d] = p[d] - shift[d];
        ev.log_densities(x.data(), lp.data(), diff.data());
        const double l = log_sum_exp(lp.data(), k);
        ll += w * l;
        if (!s) continue;
        for (std::size_t j = 0; j < k; ++j) {
          const double wr = w * std::exp(lp[j] - l);
          if (wr == 0) continue;
          double* sj = s + j * stride;
          sj[0] += wr;
          for (std::size_t d = 0; d < dim; ++d) {
            const double wx = wr * x[d];
            sj[1 + d] += wx;
            double* row = sj + 1 + dim + d * dim;
            for (std::size_t e = d; e < dim; ++e) row[e] += wx * x[e];
          }
        }
      }
      block_ll[b] = ll;
    }
  });
  double ll = 0;
  for (double v : block_ll) ll += v;
  if (stats) {
    stats->assign(k * stride, 0.0);
    for (std::size_t b = 0; b < blocks; ++b)
      for (std::size_t t = 0; t < k * stride; ++t) (*stats)[t] += block_stats[b * k * stride + t];
  }
  return ll;
}

void maximisation(const std::vector<double>& stats, const std::vector<double>& shift, double total_weight,
                  double reg_covar, GaussianMixture& g) {
  const std::size_t k = g.components.size(), dim = shift.size();
  const std::size_t stride = 1 + dim + dim * dim;
  const auto D = static_cast<Eigen::Index>(dim);
  for (std::size_t j = 0; j < k; ++j) {
    const double* sj = stats.data() + j * stride;
    const double nk = sj[0] + kMassEpsilon;
    GaussianComponent& c = g.components[j];
    c.weight = nk / total_weight;
    Eigen::VectorXd m(D);
    for (std::size_t d = 0; d < dim; ++d) m(static_cast<Eigen::Index>(d)) = sj[1 + d] / nk;
    Eigen::MatrixXd cov(D, D);
    for (std::size_t d = 0; d < dim; ++d)
      for (std::size_t e = d; e < dim; ++e) {
        const auto di = static_cast<Eigen::Index>(d), ei = static_cast<Eigen::Index>(e);
        // Σ w r (x-μ)(x-μ)ᵀ / n = Σ w r x xᵀ / n - μ μᵀ (n·μ = Σ w r x, up to the 10 eps).
        const double v = sj[1 + dim + d * dim + e] / nk - m(di) * m(ei);
        cov(di, ei) = v;
        cov(ei, di) = v;
      }
    cov.diagonal().array() += reg_covar;
    for (std::size_t d = 0; d < dim; ++d) m(static_cast<Eigen::Index>(d)) += shift[d];
    c.mean = std::move(m);
    c.covariance = std::move(cov);
  }
}

void check_mixture(const GaussianMixture& g, std::size_t dim) {
  if (g.components.empty()) throw ArgumentError("mixture has no components", "gmm", "components");
  for (std::size_t j = 0; j < g.components.size(); ++j) {
    const auto& c = g.components[j];
    const std::string field = "components[" + std::to_string(j) + "]";
    if (static_cast<std::size_t>(c.mean.size()) != dim)
      throw ArgumentError("mean has " + std::to_string(c.mean.size()) + " values, points have " +
                              std::to_string(dim),
                          "gmm", field + ".mean");
    if (static_cast<std::size_t>(c.covariance.rows()) != dim || static_cast<std::size_t>(c.covariance.cols()) != dim)
      throw ArgumentError("covariance is not dim x dim", "gmm", field + ".covariance");
    if (!(c.weight >= 0) || !std::isfinite(c.weight)) throw ArgumentError("negative prior", "gmm", field + ".weight");
  }
}

double total_weight(PointsView points, std::span<const double> weights) {
  if (weights.empty()) return static_cast<double>(points.count);
  double t = 0;
  for (double w : weights) t += w;
  return t;
}

}  // namespace

void GaussianMixture::log_component_densities(const double* x, double* out) const {
  const Evaluator ev(*this, nullptr);
  std::vector<double> diff(ev.dim);
  ev.log_densities(x, out, diff.data());
}

double GaussianMixture::log_density(const double* x) const {
  std::vector<double> lp(components.size());
  log_component_densities(x, lp.data());
  return log_sum_exp(lp.data(), lp.size());
}

int GaussianMixture::predict(const double* x) const {
  std::vector<double> lp(components.size());
  log_component_densities(x, lp.data());
  return static_cast<int>(std::max_element(lp.begin(), lp.end()) - lp.begin());
}

GaussianMixture gmm_from_labels(PointsView points, std::span<const double> weights,
                                std::span<const std::int32_t> labels, int k, double reg_covar) {
  check_points(points, weights, "gmm");
  if (k < 1) throw ArgumentError("k must be at least 1", "gmm", "k");
  if (labels.size() != points.count) throw ArgumentError("one label per point expected", "gmm", "labels");
  const std::size_t dim = points.dim, kk = static_cast<std::size_t>(k);
  const std::size_t stride = 1 + dim + dim * dim;
  const std::vector<double> shift = weighted_mean(points, weights);
  std::vector<double> stats(kk * stride, 0.0);
  for (std::size_t i = 0; i < points.count; ++i) {
    const std::int32_t j = labels[i];
    if (j < 0 || j >= k) throw ArgumentError("label " + std::to_string(j) + " not in [0, k)", "gmm", "labels");
    const double w = weight_of(weights, i);
    double* sj = stats.data() + static_cast<std::size_t>(j) * stride;
    sj[0] += w;
    for (std::size_t d = 0; d < dim; ++d) {
      const double xd = points.row(i)[d] - shift[d];
      sj[1 + d] += w * xd;
      for (std::size_t e = d; e < dim; ++e) sj[1 + dim + d * dim + e] += w * xd * (points.row(i)[e] - shift[e]);
    }
  }
  GaussianMixture g;
  g.components.resize(kk);
  maximisation(stats, shift, total_weight(points, weights), reg_covar, g);
  return g;
}

GaussianMixture fit_gmm(PointsView points, std::span<const double> weights, const GaussianMixture& initial,
                        const GmmOptions& options) {
  check_points(points, weights, "gmm");
  check_mixture(initial, points.dim);
  if (options.max_iterations < 0) throw ArgumentError("must not be negative", "gmm", "max_iterations");
  if (!(options.tolerance >= 0)) throw ArgumentError("must not be negative", "gmm", "tolerance");
  if (!(options.reg_covar >= 0)) throw ArgumentError("must not be negative", "gmm", "reg_covar");
  const std::vector<double> shift = weighted_mean(points, weights);
  const double total = total_weight(points, weights);
  GaussianMixture g = initial;
  g.converged = false;
  g.iterations = 0;
  std::vector<double> stats;
  double previous = -std::numeric_limits<double>::infinity();
  for (int it = 1; it <= options.max_iterations; ++it) {
    const double mean_ll = expectation(points, weights, shift, Evaluator(g, shift.data()), &stats) / total;
    maximisation(stats, shift, total, options.reg_covar, g);
    g.iterations = it;
    if (std::abs(mean_ll - previous) < options.tolerance) {
      g.converged = true;
      break;
    }
    previous = mean_ll;
  }
  g.log_likelihood = expectation(points, weights, shift, Evaluator(g, shift.data()), nullptr);
  g.mean_log_likelihood = g.log_likelihood / total;
  return g;
}

GaussianMixture fit_gmm(PointsView points, std::span<const double> weights, const GmmOptions& options) {
  KMeansOptions ko;
  ko.k = options.k;
  ko.seed = options.seed;
  ko.max_iterations = options.kmeans_iterations;
  const KMeansResult km = kmeans(points, weights, ko);
  const GaussianMixture init = gmm_from_labels(points, weights, km.labels, options.k, options.reg_covar);
  return fit_gmm(points, weights, init, options);
}

}  // namespace mvtf
