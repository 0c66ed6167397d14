// k-means by Lloyd's iterations (assignment to the nearest centre, then centroids), the
// initialisation of the GMM in §4.3.3 (MacQueen, "Some methods for classification and
// analysis of multivariate observations", 1967). Initial centres are k distinct random
// points as the reference prescribes (not k-means++), drawn with a fixed-seed
// std::mt19937_64 through our own inverse-CDF draw so results do not depend on the
// standard library's distribution implementations.
#include "mvtf/learn/kmeans.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "mvtf/core/error.hpp"

namespace mvtf {

void check_points(PointsView points, std::span<const double> weights, const char* what) {
  if (points.dim == 0) throw ArgumentError("points have no dimensions", what, "dim");
  if (points.count == 0) throw ArgumentError("no points", what, "count");
  if (!points.data) throw ArgumentError("no point data", what, "data");
  for (std::size_t i = 0; i < points.count * points.dim; ++i)
    if (!std::isfinite(points.data[i]))
      throw ArgumentError("point " + std::to_string(i / points.dim) + " is not finite", what, "points");
  if (weights.empty()) return;
  if (weights.size() != points.count)
    throw ArgumentError(std::to_string(weights.size()) + " weights for " + std::to_string(points.count) + " points",
                        what, "weights");
  double total = 0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (!(weights[i] >= 0) || !std::isfinite(weights[i]))
      throw ArgumentError("weight " + std::to_string(i) + " is negative or not finite", what, "weights");
    total += weights[i];
  }
  if (!(total > 0)) throw ArgumentError("every weight is 0", what, "weights");
}

namespace {

double weight_of(std::span<const double> weights, std::size_t i) { return weights.empty() ? 1.0 : weights[i]; }

double squared_distance(const double* a, const double* b, std::size_t dim) {
  double s = 0;
  for (std::size_t d = 0; d < dim; ++d) {
    const double t = a[d] - b[d];
    s += t * t;
  }
  return s;
}

// Blocks of points processed per task; fixed so partial sums are added in one order
// whatever the thread count (the result does not depend on it).
constexpr std::size_t kBlock = 4096;

}  // namespace

std::vector<double> kmeans_random_init(PointsView points, std::span<const double> weights, int k,
                                       std::uint64_t seed) {
  check_points(points, weights, "kmeans");
  if (k < 1) throw ArgumentError("k must be at least 1", "kmeans", "k");
  std::vector<double> cumulative(points.count);
  double total = 0;
  std::size_t positive = 0;
  for (std::size_t i = 0; i < points.count; ++i) {
    const double w = weight_of(weights, i);
    positive += w > 0;
    total += w;
    cumulative[i] = total;
  }
  if (positive < static_cast<std::size_t>(k))
    throw ArgumentError(std::to_string(positive) + " points with positive weight for k = " + std::to_string(k),
                        "kmeans", "k");
  std::mt19937_64 rng(seed);
  std::vector<std::size_t> chosen;
  std::vector<double> centers;
  centers.reserve(static_cast<std::size_t>(k) * points.dim);
  while (chosen.size() < static_cast<std::size_t>(k)) {
    // 53 random bits -> u in [0, 1).
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53 * total;
    std::size_t i = static_cast<std::size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), u) -
                                             cumulative.begin());
    i = std::min(i, points.count - 1);
    if (weight_of(weights, i) <= 0 || std::find(chosen.begin(), chosen.end(), i) != chosen.end()) continue;
    chosen.push_back(i);
    centers.insert(centers.end(), points.row(i), points.row(i) + points.dim);
  }
  return centers;
}

KMeansResult kmeans(PointsView points, std::span<const double> weights, std::vector<double> initial_centers,
                    const KMeansOptions& options) {
  check_points(points, weights, "kmeans");
  const std::size_t dim = points.dim;
  if (initial_centers.empty() || initial_centers.size() % dim != 0)
    throw ArgumentError("initial centres are not k x dim values", "kmeans", "initial_centers");
  if (options.max_iterations < 0) throw ArgumentError("must not be negative", "kmeans", "max_iterations");
  const std::size_t k = initial_centers.size() / dim;
  KMeansResult r;
  r.centers = std::move(initial_centers);
  r.labels.assign(points.count, -1);
  const std::size_t blocks = (points.count + kBlock - 1) / kBlock;
  // Per block: Σ w x per cluster (k × dim), Σ w per cluster, and whether a label changed.
  std::vector<double> block_sums(blocks * k * dim), block_weights(blocks * k);
  std::vector<std::uint8_t> block_changed(blocks);
  std::vector<double> distance(points.count);

  auto assign = [&](bool accumulate) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1), [&](const tbb::blocked_range<std::size_t>& br) {
      for (std::size_t b = br.begin(); b != br.end(); ++b) {
        double* sums = block_sums.data() + b * k * dim;
        double* ws = block_weights.data() + b * k;
        std::fill(sums, sums + k * dim, 0.0);
        std::fill(ws, ws + k, 0.0);
        bool changed = false;
        const std::size_t end = std::min(points.count, (b + 1) * kBlock);
        for (std::size_t i = b * kBlock; i < end; ++i) {
          const double* x = points.row(i);
          std::int32_t best = 0;
          double best_d = std::numeric_limits<double>::infinity();
          for (std::size_t j = 0; j < k; ++j) {
            const double d = squared_distance(x, r.centers.data() + j * dim, dim);
            if (d < best_d) {
              best_d = d;
              best = static_cast<std::int32_t>(j);
            }
          }
          changed |= r.labels[i] != best;
          r.labels[i] = best;
          distance[i] = best_d;
          if (accumulate) {
            const double w = weight_of(weights, i);
            ws[best] += w;
            for (std::size_t d = 0; d < dim; ++d) sums[best * dim + d] += w * x[d];
          }
        }
        block_changed[b] = changed;
      }
    });
    return std::any_of(block_changed.begin(), block_changed.end(), [](std::uint8_t c) { return c != 0; });
  };

  for (int it = 0; it < options.max_iterations; ++it) {
    const bool changed = assign(true);
    if (!changed) {
      r.converged = true;
      break;
    }
    ++r.iterations;
    std::vector<double> sums(k * dim, 0.0), ws(k, 0.0);
    for (std::size_t b = 0; b < blocks; ++b) {
      for (std::size_t j = 0; j < k; ++j) ws[j] += block_weights[b * k + j];
      for (std::size_t t = 0; t < k * dim; ++t) sums[t] += block_sums[b * k * dim + t];
    }
    std::vector<std::uint8_t> taken(points.count, 0);
    for (std::size_t j = 0; j < k; ++j) {
      if (ws[j] > 0) {
        for (std::size_t d = 0; d < dim; ++d) r.centers[j * dim + d] = sums[j * dim + d] / ws[j];
        continue;
      }
      // Empty cluster: restart it at the weighted point farthest from its centre.
      std::size_t far = 0;
      double far_d = -1;
      for (std::size_t i = 0; i < points.count; ++i)
        if (!taken[i] && weight_of(weights, i) > 0 && distance[i] > far_d) {
          far_d = distance[i];
          far = i;
        }
      taken[far] = 1;
      distance[far] = 0;
      std::copy(points.row(far), points.row(far) + dim, r.centers.begin() + static_cast<std::ptrdiff_t>(j * dim));
    }
  }
  if (!r.converged) assign(false);  // labels and distances of the final centres
  r.inertia = 0;
  for (std::size_t i = 0; i < points.count; ++i) r.inertia += weight_of(weights, i) * distance[i];
  return r;
}

KMeansResult kmeans(PointsView points, std::span<const double> weights, const KMeansOptions& options) {
  return kmeans(points, weights, kmeans_random_init(points, weights, options.k, options.seed), options);
}

}  // namespace mvtf
