// FastMap (Faloutsos & Lin, SIGMOD 1995; Alg. 4.1 of §4.3.3) with the Euclidean distance
// of normalised attribute values. Pivots are chosen by Faloutsos & Lin's heuristic (start
// at a random object, take the object farthest from it as O_a, the object farthest from
// O_a as O_b, repeat from O_b a few times) on each level's residual distance D'.
//
// A new point is projected by the same recursion as the samples, which needs only the
// pivots: on level c,
//
//   D_c(p, q)² = |p - q|² - Σ_{c' < c} (p_c' - q_c')²
//   x_c        = (D_c(a, x)² + D_c(a, b)² - D_c(b, x)²) / (2 D_c(a, b))
//
// with the pivots' own earlier coordinates computed once. When D_c(a, b)² is at round-off
// level (below 1e-12 of the first level's, i.e. the residual space collapsed, as for
// collinear points on level 1) the level's coordinate is 0.
#include "mvtf/learn/fastmap.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "mvtf/core/error.hpp"
#include "mvtf/tf/tf_basics.hpp"

namespace mvtf {

namespace {

// Relative size of D_c(a, b)² against D_0(a, b)² below which level c is collapsed.
constexpr double kCollapsed = 1e-12;

double squared_distance(const double* a, const double* b, std::size_t n) {
  double s = 0;
  for (std::size_t d = 0; d < n; ++d) {
    const double t = a[d] - b[d];
    s += t * t;
  }
  return s;
}

// D_c² from the full squared distance and both points' first c coordinates; clamped at
// 0 against round-off.
double residual(double full2, const double* pc, const double* qc, std::size_t c) {
  for (std::size_t l = 0; l < c; ++l) full2 -= (pc[l] - qc[l]) * (pc[l] - qc[l]);
  return std::max(0.0, full2);
}

std::shared_ptr<const Projection> read_fastmap(const nlohmann::json& p) {
  if (!p.is_object()) throw ArgumentError("must be an object", {}, "parameters");
  auto numbers = [](const nlohmann::json& a, const std::string& field) {
    if (!a.is_array() || a.empty()) throw ArgumentError("must be a non-empty array of numbers", {}, field);
    std::vector<double> v;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (!a[i].is_number() || !std::isfinite(a[i].get<double>()))
        throw ArgumentError("must be a finite number", {}, field + "[" + std::to_string(i) + "]");
      v.push_back(a[i].get<double>());
    }
    return v;
  };
  if (!p.contains("offset")) throw ArgumentError("missing", {}, "parameters.offset");
  if (!p.contains("scale")) throw ArgumentError("missing", {}, "parameters.scale");
  if (!p.contains("pivots") || !p["pivots"].is_array() || p["pivots"].empty())
    throw ArgumentError("must be a non-empty array of pivot pairs", {}, "parameters.pivots");
  std::vector<FastMapProjection::PivotPair> pivots;
  for (std::size_t c = 0; c < p["pivots"].size(); ++c) {
    const auto& pair = p["pivots"][c];
    const std::string field = "parameters.pivots[" + std::to_string(c) + "]";
    if (!pair.is_array() || pair.size() != 2) throw ArgumentError("must be a pair [a, b]", {}, field);
    pivots.push_back({numbers(pair[0], field + "[0]"), numbers(pair[1], field + "[1]")});
  }
  return std::make_shared<FastMapProjection>(numbers(p["offset"], "parameters.offset"),
                                             numbers(p["scale"], "parameters.scale"), std::move(pivots));
}

const bool registered_at_startup = (register_fastmap_projection(), true);

}  // namespace

void register_fastmap_projection() { register_projection_type("fastmap", read_fastmap); }

FastMapProjection::FastMapProjection(std::vector<double> offset, std::vector<double> scale,
                                     std::vector<PivotPair> pivots)
    : offset_(std::move(offset)), scale_(std::move(scale)), pivots_(std::move(pivots)) {
  const std::size_t n = offset_.size();
  if (n == 0) throw ArgumentError("a FastMap needs at least one input", {}, "offset");
  if (scale_.size() != n)
    throw ArgumentError(std::to_string(scale_.size()) + " scales for " + std::to_string(n) + " inputs", {}, "scale");
  for (std::size_t k = 0; k < n; ++k)
    if (!std::isfinite(scale_[k]) || scale_[k] == 0 || !std::isfinite(offset_[k]))
      throw ArgumentError("must be finite and non-zero", {}, "scale[" + std::to_string(k) + "]");
  if (pivots_.empty()) throw ArgumentError("a FastMap needs at least one pivot pair", {}, "pivots");
  for (std::size_t c = 0; c < pivots_.size(); ++c)
    for (int s = 0; s < 2; ++s)
      if (pivots_[c][static_cast<std::size_t>(s)].size() != n)
        throw ArgumentError("pivot has " + std::to_string(pivots_[c][static_cast<std::size_t>(s)].size()) +
                                " values for " + std::to_string(n) + " inputs",
                            {}, "pivots[" + std::to_string(c) + "][" + std::to_string(s) + "]");
  const std::size_t levels = pivots_.size();
  pivot_a_coords_.assign(levels, std::vector<double>(levels, 0.0));
  pivot_b_coords_.assign(levels, std::vector<double>(levels, 0.0));
  pivot_distance_.assign(levels, 0.0);
  // Level by level: the pivots of level c are projected onto levels 0..c-1 (already
  // complete), which fixes D_c(a, b).
  auto coordinate = [&](const std::vector<double>& z, const std::vector<double>& zc, std::size_t c) {
    const double dab = pivot_distance_[c];
    if (dab == 0) return 0.0;
    const auto& a = pivots_[c][0];
    const auto& b = pivots_[c][1];
    const double da = residual(squared_distance(z.data(), a.data(), n), zc.data(), pivot_a_coords_[c].data(), c);
    const double db = residual(squared_distance(z.data(), b.data(), n), zc.data(), pivot_b_coords_[c].data(), c);
    return (da + dab * dab - db) / (2 * dab);
  };
  for (std::size_t c = 0; c < levels; ++c) {
    for (std::size_t l = 0; l < c; ++l) {
      pivot_a_coords_[c][l] = coordinate(pivots_[c][0], pivot_a_coords_[c], l);
      pivot_b_coords_[c][l] = coordinate(pivots_[c][1], pivot_b_coords_[c], l);
    }
    const double d2 = residual(squared_distance(pivots_[c][0].data(), pivots_[c][1].data(), n),
                               pivot_a_coords_[c].data(), pivot_b_coords_[c].data(), c);
    const double first2 = c == 0 ? d2 : pivot_distance_[0] * pivot_distance_[0];
    pivot_distance_[c] = d2 > kCollapsed * first2 ? std::sqrt(d2) : 0.0;
  }
}

void FastMapProjection::project_all(const double* values, double* out) const {
  const std::size_t n = offset_.size();
  double z[kMaxTfInputs];
  std::vector<double> heap;
  double* zp = z;
  if (n > static_cast<std::size_t>(kMaxTfInputs)) {
    heap.resize(n);
    zp = heap.data();
  }
  for (std::size_t k = 0; k < n; ++k) zp[k] = (values[k] - offset_[k]) * scale_[k];
  for (std::size_t c = 0; c < pivots_.size(); ++c) {
    const double dab = pivot_distance_[c];
    if (dab == 0) {
      out[c] = 0;
      continue;
    }
    const double da = residual(squared_distance(zp, pivots_[c][0].data(), n), out, pivot_a_coords_[c].data(), c);
    const double db = residual(squared_distance(zp, pivots_[c][1].data(), n), out, pivot_b_coords_[c].data(), c);
    out[c] = (da + dab * dab - db) / (2 * dab);
  }
}

std::array<float, 2> FastMapProjection::project(const float* values) const {
  const std::size_t n = offset_.size();
  std::vector<double> v(values, values + n), out(pivots_.size());
  project_all(v.data(), out.data());
  return {static_cast<float>(out[0]), pivots_.size() > 1 ? static_cast<float>(out[1]) : 0.0f};
}

void FastMapProjection::project_block(const float* const* values, std::size_t count, float* u, float* v) const {
  const std::size_t n = offset_.size();
  std::vector<double> x(n), out(pivots_.size());
  for (std::size_t i = 0; i < count; ++i) {
    for (std::size_t k = 0; k < n; ++k) x[k] = values[k][i];
    project_all(x.data(), out.data());
    u[i] = static_cast<float>(out[0]);
    v[i] = pivots_.size() > 1 ? static_cast<float>(out[1]) : 0.0f;
  }
}

nlohmann::json FastMapProjection::parameters() const {
  nlohmann::json piv = nlohmann::json::array();
  for (const auto& p : pivots_) piv.push_back({p[0], p[1]});
  return {{"offset", offset_}, {"scale", scale_}, {"pivots", piv}};
}

FastMapResult fastmap(PointsView samples, const std::vector<Range>& normalisation, const FastMapOptions& options) {
  check_points(samples, {}, "fastmap");
  if (options.dimensions < 1) throw ArgumentError("must be at least 1", "fastmap", "dimensions");
  if (options.pivot_iterations < 1) throw ArgumentError("must be at least 1", "fastmap", "pivot_iterations");
  const std::size_t n = samples.dim, count = samples.count, levels = static_cast<std::size_t>(options.dimensions);
  if (!normalisation.empty() && normalisation.size() != n)
    throw ArgumentError(std::to_string(normalisation.size()) + " ranges for " + std::to_string(n) + " attributes",
                        "fastmap", "normalisation");
  std::vector<double> offset(n), scale(n);
  for (std::size_t k = 0; k < n; ++k) {
    double lo, hi;
    if (!normalisation.empty()) {
      lo = normalisation[k].min;
      hi = normalisation[k].max;
    } else {
      lo = hi = samples.row(0)[k];
      for (std::size_t i = 1; i < count; ++i) {
        lo = std::min(lo, samples.row(i)[k]);
        hi = std::max(hi, samples.row(i)[k]);
      }
    }
    offset[k] = lo;
    scale[k] = hi > lo ? 1.0 / (hi - lo) : 1.0;
  }
  std::vector<double> z(count * n);
  for (std::size_t i = 0; i < count; ++i)
    for (std::size_t k = 0; k < n; ++k) z[i * n + k] = (samples.row(i)[k] - offset[k]) * scale[k];

  FastMapResult result;
  result.coordinates.assign(count * levels, 0.0);
  double* X = result.coordinates.data();
  std::vector<FastMapProjection::PivotPair> pivots;
  std::vector<double> dist2(count);
  std::mt19937_64 rng(options.seed);
  double first2 = 0;
  // D_c(i, p)² for every sample i against sample p, in parallel.
  auto distances_to = [&](std::size_t p, std::size_t c) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i)
        dist2[i] = residual(squared_distance(&z[i * n], &z[p * n], n), X + i * levels, X + p * levels, c);
    });
  };
  auto farthest = [&] {
    return static_cast<std::size_t>(std::max_element(dist2.begin(), dist2.end()) - dist2.begin());
  };
  for (std::size_t c = 0; c < levels; ++c) {
    // Faloutsos & Lin: from a random object walk to the farthest object until two objects
    // are each other's farthest (or the rounds run out); they are O_a, O_b.
    std::size_t a = static_cast<std::size_t>(rng() % count), b = a;
    for (int it = 0; it < options.pivot_iterations; ++it) {
      distances_to(b, c);
      const std::size_t far = farthest();
      if (it > 0 && far == a) break;
      a = b;
      b = far;
    }
    distances_to(a, c);
    const double dab2 = dist2[b];
    if (c == 0) first2 = dab2;
    pivots.push_back({std::vector<double>(&z[a * n], &z[a * n] + n), std::vector<double>(&z[b * n], &z[b * n] + n)});
    if (!(dab2 > kCollapsed * first2)) continue;  // residual space collapsed: coordinate 0
    const double dab = std::sqrt(dab2);
    std::vector<double> da2 = dist2;
    distances_to(b, c);
    for (std::size_t i = 0; i < count; ++i) X[i * levels + c] = (da2[i] + dab2 - dist2[i]) / (2 * dab);
  }
  result.projection = std::make_shared<FastMapProjection>(offset, scale, std::move(pivots));
  return result;
}

}  // namespace mvtf
