// Gaussian mixture models fitted by expectation maximisation (Dempster, Laird & Rubin
// 1977; §4.3.3, eqs. 4.7–4.9), initialised from k-means as §4.3.3 does: means = k-means
// centres, covariances = the clusters' scatter, priors = the clusters' shares.
//
// Points are D-dimensional with optional non-negative weights, so the bins of a (joint)
// histogram can be fitted as weighted points (bin centre, count) instead of expanding
// every voxel: a point of weight w counts as w coincident points.
//
//   E step:  r_ij = α_j N(x_i | μ_j, Σ_j) / Σ_l α_l N(x_i | μ_l, Σ_l)
//   M step:  n_j = Σ_i w_i r_ij,  α_j = n_j / Σ_i w_i,  μ_j = Σ_i w_i r_ij x_i / n_j,
//            Σ_j = Σ_i w_i r_ij (x_i - μ_j)(x_i - μ_j)ᵀ / n_j + reg_covar · I
//   stop:    |L_t - L_(t-1)| < tolerance,  L = Σ_i w_i ln p(x_i | θ) / Σ_i w_i
//
// The iteration (E step, then M step, convergence tested on the E step's log-likelihood)
// and reg_covar follow scikit-learn's GaussianMixture, so both reach the same fit from
// the same initial θ (tests/unit/learn/gmm_test.cpp compares them).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "mvtf/learn/kmeans.hpp"

namespace mvtf {

struct GaussianComponent {
  double weight = 0;           // α_j, the prior
  Eigen::VectorXd mean;        // μ_j
  Eigen::MatrixXd covariance;  // Σ_j, symmetric positive definite
};

struct GaussianMixture {
  std::vector<GaussianComponent> components;
  // Of the final parameters over the fitted points: Σ_i w_i ln p(x_i | θ), and that over
  // Σ_i w_i (the per-sample value scikit-learn's score() returns).
  double log_likelihood = 0;
  double mean_log_likelihood = 0;
  int iterations = 0;      // EM iterations run
  bool converged = false;  // the tolerance was reached within max_iterations

  std::size_t dim() const { return components.empty() ? 0 : static_cast<std::size_t>(components[0].mean.size()); }
  // ln p(x | θ) (eq. 4.8) at x[0 .. dim()).
  double log_density(const double* x) const;
  // ln α_j N(x | μ_j, Σ_j) for each component into out[0 .. k).
  void log_component_densities(const double* x, double* out) const;
  // The index of the component with the largest responsibility for x.
  int predict(const double* x) const;
};

struct GmmOptions {
  int k = 3;                  // §4.3.3: 3 components by default
  int max_iterations = 100;   // EM iterations
  double tolerance = 1e-3;    // on the change of the mean log-likelihood per sample
  double reg_covar = 1e-6;    // added to the covariance diagonals (keeps them invertible)
  std::uint64_t seed = 1;     // of k-means' random initial means
  int kmeans_iterations = 100;
};

// θ from a hard assignment (labels[i] in [0, k)): the initialisation §4.3.3 derives from
// k-means. A component without points keeps a zero prior, and reg_covar · I as covariance.
GaussianMixture gmm_from_labels(PointsView points, std::span<const double> weights,
                                std::span<const std::int32_t> labels, int k, double reg_covar = 1e-6);

// EM from `initial` until the log-likelihood converges (options.k, seed and
// kmeans_iterations are not used).
GaussianMixture fit_gmm(PointsView points, std::span<const double> weights, const GaussianMixture& initial,
                        const GmmOptions& options = {});

// k-means (seeded random init) then EM: what §4.3.3 runs on the projected samples.
// Throws ArgumentError for bad points/weights, k < 1 or fewer than k weighted points.
GaussianMixture fit_gmm(PointsView points, std::span<const double> weights, const GmmOptions& options = {});

}  // namespace mvtf
