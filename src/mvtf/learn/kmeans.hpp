// k-means (Lloyd's algorithm; MacQueen 1967, the K-means of §4.3.3 [40]) on D-dimensional
// points with optional per-point weights, seeded with k distinct random points as §4.3.3
// prescribes ("the initial means are k random samples").
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace mvtf {

// Non-owning row-major count × dim matrix of points: point i is data[i*dim .. i*dim+dim).
struct PointsView {
  const double* data = nullptr;
  std::size_t count = 0;
  std::size_t dim = 0;
  const double* row(std::size_t i) const { return data + i * dim; }
};

struct KMeansOptions {
  int k = 3;                  // §4.3.3: 3 classes by default
  int max_iterations = 100;   // Lloyd iterations; stops earlier when no assignment changes
  std::uint64_t seed = 1;     // of the random initial means
};

struct KMeansResult {
  std::vector<double> centers;       // k × dim, row-major
  std::vector<std::int32_t> labels;  // per point, the index of its nearest centre
  double inertia = 0;                // Σ w_i |x_i - c(x_i)|²
  int iterations = 0;
  bool converged = false;            // assignments stopped changing before max_iterations
};

// The k initial centres: k distinct points drawn at random (with probability proportional
// to their weight, so a histogram's bins are drawn as often as the samples they count).
// Points of weight 0 are never drawn. Throws ArgumentError when fewer than k points have a
// positive weight.
std::vector<double> kmeans_random_init(PointsView points, std::span<const double> weights, int k,
                                       std::uint64_t seed);

// Lloyd iterations from `initial_centers` (k × dim). A cluster that empties is re-seeded
// with the point farthest from its centre, so k clusters always remain. weights: empty
// (every point 1) or one non-negative finite weight per point.
KMeansResult kmeans(PointsView points, std::span<const double> weights, std::vector<double> initial_centers,
                    const KMeansOptions& options = {});
// kmeans_random_init + kmeans.
KMeansResult kmeans(PointsView points, std::span<const double> weights, const KMeansOptions& options = {});

// Checks a point set and its weights (finite values, weights empty or one per point,
// non-negative and not all 0); throws ArgumentError naming `what`.
void check_points(PointsView points, std::span<const double> weights, const char* what);

}  // namespace mvtf
