// §6.2: circle–triangle and ellipse–polygon tests against brute-force sampling on random
// cases; triangulation covers the polygon's area; per-brick GMMs find a brick's
// clusters; the store query's counts, histograms and missed-voxel fraction equal a
// brute-force scan.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <nlohmann/json.hpp>
#include <random>

#include "mvtf/store/build.hpp"
#include "mvtf/store/query.hpp"

using namespace mvtf;
using namespace mvtf::store;
namespace fs = std::filesystem;

namespace {

double min_distance_sampled(const Vec2& c, const Triangle2& t, int n) {
  double best = INFINITY;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const double a = static_cast<double>(i) / n, b = static_cast<double>(j) / n, g = 1 - a - b;
      const double x = a * t[0][0] + b * t[1][0] + g * t[2][0], y = a * t[0][1] + b * t[1][1] + g * t[2][1];
      best = std::min(best, std::hypot(x - c[0], y - c[1]));
    }
  return best;
}

std::vector<Vec2> random_polygon(std::mt19937& rng, bool simple) {
  std::uniform_real_distribution<double> u(0, 1);
  const int n = 3 + static_cast<int>(u(rng) * 9);
  const Vec2 centre = {u(rng) * 10 - 5, u(rng) * 10 - 5};
  std::vector<Vec2> p;
  std::vector<double> angles;
  // Simple: angles in order about the centre with gaps below π (a star-shaped polygon);
  // otherwise in random order (self-intersecting, mostly).
  for (int i = 0; i < n; ++i)
    angles.push_back(simple ? 2 * std::numbers::pi * (i + 0.4 * u(rng)) / n : u(rng) * 2 * std::numbers::pi);
  for (double a : angles) {
    const double r = 0.5 + u(rng) * 3;
    p.push_back({centre[0] + r * std::cos(a), centre[1] + r * std::sin(a)});
  }
  return p;
}

}  // namespace

TEST(CircleTriangle, RandomCases_AgreeWithBruteForceSampling) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-5, 5);
  int hits = 0, misses = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Triangle2 t = {Vec2{u(rng), u(rng)}, Vec2{u(rng), u(rng)}, Vec2{u(rng), u(rng)}};
    const Vec2 c = {u(rng), u(rng)};
    const double r = std::abs(u(rng)) * 0.6;
    const bool test = circle_intersects_triangle(c, r, t);
    const double d = min_distance_sampled(c, t, 120);
    const double h = 12.0 / 120;  // sampling step bound (triangle sides < 15)
    if (d <= r) {
      EXPECT_TRUE(test) << trial;
    }
    if (d > r + h) {
      EXPECT_FALSE(test) << trial;
    }
    (test ? hits : misses)++;
  }
  EXPECT_GT(hits, 300);
  EXPECT_GT(misses, 300);
}

TEST(Triangulate, RandomSimplePolygons_TrianglesCoverTheAreaAndAgreeOnInside) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-9, 9);
  for (int trial = 0; trial < 300; ++trial) {
    const auto poly = random_polygon(rng, true);
    const auto tris = triangulate(poly);
    ASSERT_TRUE(tris.has_value()) << trial << " " << nlohmann::json(poly).dump();
    EXPECT_EQ(tris->size(), poly.size() - 2);
    double area = 0, tri_area = 0;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const auto& a = poly[i];
      const auto& b = poly[(i + 1) % poly.size()];
      area += a[0] * b[1] - a[1] * b[0];
    }
    for (const auto& t : *tris)
      tri_area += std::abs((t[1][0] - t[0][0]) * (t[2][1] - t[0][1]) - (t[1][1] - t[0][1]) * (t[2][0] - t[0][0]));
    EXPECT_NEAR(std::abs(area), tri_area, 1e-9 * (1 + tri_area));
    for (int s = 0; s < 50; ++s) {
      const Vec2 p = {u(rng), u(rng)};
      bool in_tri = false;
      for (const auto& t : *tris) in_tri = in_tri || circle_intersects_triangle(p, 0, t);
      EXPECT_EQ(in_tri, point_in_polygon(p, poly));
    }
  }
  // A bow-tie is not simple.
  EXPECT_FALSE(triangulate({{0, 0}, {1, 1}, {1, 0}, {0, 1}}).has_value());
}

TEST(EllipsePolygon, RandomCases_AgreeWithBruteForceSampling) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  int hits = 0, misses = 0, non_simple = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const bool simple = trial % 4 != 0;
    const QueryPolygon poly(random_polygon(rng, simple));
    non_simple += !poly.simple();
    // A random SPD Σ from its axes.
    const double a = 0.1 + u(rng) * 1.5, b = 0.05 + u(rng) * 1.0, th = u(rng) * std::numbers::pi;
    const double c = std::cos(th), s = std::sin(th);
    const double sxx = a * a * c * c + b * b * s * s, syy = a * a * s * s + b * b * c * c, sxy = (a * a - b * b) * c * s;
    const Vec2 mean = {u(rng) * 14 - 7, u(rng) * 14 - 7};
    const double k = 1 + u(rng) * 2;
    const bool test = poly.intersects_ellipse(mean, sxx, sxy, syy, k);
    // Brute force: points μ + Σ^½ (ρ cos φ, ρ sin φ) of the disc, ρ <= k', in the polygon?
    auto sampled = [&](double kk) {
      for (int i = 0; i <= 160; ++i)
        for (int j = 0; j < 160; ++j) {
          const double rho = kk * std::sqrt(i / 160.0), phi = 2 * std::numbers::pi * j / 160;
          const double x = rho * std::cos(phi), y = rho * std::sin(phi);
          // Σ^½ (x, y): rotate the axes-scaled point.
          const double px = mean[0] + c * a * x - s * b * y, py = mean[1] + s * a * x + c * b * y;
          if (point_in_polygon({px, py}, poly.vertices())) return true;
        }
      return false;
    };
    if (sampled(k * 0.97)) {
      EXPECT_TRUE(test) << trial;
    }
    if (!sampled(k * 1.03)) {
      EXPECT_FALSE(test) << trial;
    }
    (test ? hits : misses)++;
  }
  EXPECT_GT(hits, 60);
  EXPECT_GT(misses, 60);
  EXPECT_GT(non_simple, 20);  // the direct rule for self-intersecting lassos was exercised
}

TEST(EllipsePolygon, InverseSqrt_MapsSigmaToIdentity) {
  const auto m = inverse_sqrt(4.0, 1.5, 2.0);
  ASSERT_TRUE(m.has_value());
  const auto& s = *m;
  // S Σ S = I
  const double sig[4] = {4.0, 1.5, 1.5, 2.0};
  double t[4], r[4];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) t[2 * i + j] = s[2 * i] * sig[j] + s[2 * i + 1] * sig[2 + j];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) r[2 * i + j] = t[2 * i] * s[j] + t[2 * i + 1] * s[2 + j];
  EXPECT_NEAR(r[0], 1, 1e-12);
  EXPECT_NEAR(r[1], 0, 1e-12);
  EXPECT_NEAR(r[3], 1, 1e-12);
  EXPECT_FALSE(inverse_sqrt(1, 2, 1).has_value());
}

namespace {

// Three attributes on a 48 x 32 x 32 grid in two regions: x < 24 clusters near
// (1, 1, 1), x >= 24 near (4, 6, 2); noise correlated along x.
std::shared_ptr<MultiVolume> two_region_volume() {
  Grid g;
  g.dims = {48, 32, 32};
  auto mv = std::make_shared<MultiVolume>(g);
  std::mt19937 rng(9);
  std::normal_distribution<float> nd(0, 0.3f);
  const float centre[2][3] = {{1, 1, 1}, {4, 6, 2}};
  for (int a = 0; a < 3; ++a) {
    Volume<float> v(g);
    for (std::int64_t z = 0; z < 32; ++z)
      for (std::int64_t y = 0; y < 32; ++y)
        for (std::int64_t x = 0; x < 48; ++x) v(x, y, z) = centre[x >= 24][a] + nd(rng);
    mv->add("q" + std::to_string(a), std::move(v));
  }
  return mv;
}

}  // namespace

TEST(StoreQuery, TwoRegions_GmmsFindClustersAndQueryEqualsBruteForce) {
  const auto mv = two_region_volume();
  const fs::path dir = fs::temp_directory_path() / ("mvtf_query_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  BuildOptions o;
  o.chunk = {16, 16, 16};
  auto src = memory_source(*mv);
  build_store(*src, dir.string(), o);
  const Store s(dir.string());
  ASSERT_TRUE(s.has_gmm());
  ASSERT_EQ(s.info().brick_count(0), 3 * 2 * 2);
  // Brick 0 (x 0..15) holds region 0 only: the mixture of pair (q0, q1) has its mean at
  // (1, 1) (within the quantization to 32 bins) and weights summing to 1.
  const BrickGaussian* g = s.gaussians(0, 0);
  double wsum = 0, mx = 0, my = 0;
  for (int j = 0; j < 3; ++j) {
    wsum += g[j].weight;
    mx += g[j].weight * g[j].mean[0];
    my += g[j].weight * g[j].mean[1];
  }
  EXPECT_NEAR(wsum, 1.0, 1e-5);
  EXPECT_NEAR(mx, 1.0, 0.05);
  EXPECT_NEAR(my, 1.0, 0.05);

  // Select region 1 in pair 0 (around (4, 6)) and q2 < 2.5 in pair 1.
  std::vector<PairQuery> q(2);
  q[0].pair = 0;
  q[0].polygons.emplace_back(std::vector<Vec2>{{3, 5}, {5, 5}, {5.2, 7}, {3.8, 7.4}, {2.9, 6.5}});
  q[1].pair = 1;
  q[1].polygons.emplace_back(std::vector<Vec2>{{-10, -10}, {20, -10}, {20, 2.5}, {-10, 2.5}});
  QueryOptions qo;
  qo.bins = 64;
  qo.measure_missed = true;
  const QueryResult r = query_store(s, q, qo);
  // Bricks with x index 1 (x 16..31) straddle both regions; x index 2 holds region 1 only.
  std::vector<std::int64_t> expect;
  for (std::int64_t b = 0; b < 12; ++b)
    if (b % 3 != 0) expect.push_back(b);
  EXPECT_EQ(r.bricks, expect);
  std::uint64_t brute = 0, in_selected = 0;
  std::vector<std::uint64_t> h0(64, 0);
  const Grid& gr = mv->grid();
  for (std::int64_t z = 0; z < 32; ++z)
    for (std::int64_t y = 0; y < 32; ++y)
      for (std::int64_t x = 0; x < 48; ++x) {
        const std::int64_t i = gr.offset(x, y, z);
        const float v[3] = {(*mv->at(0).volume)[i], (*mv->at(1).volume)[i], (*mv->at(2).volume)[i]};
        if (!voxel_matches(q, v)) continue;
        ++brute;
        const std::int64_t b = x / 16 + 3 * (y / 16 + 2 * (z / 16));
        if (std::find(r.bricks.begin(), r.bricks.end(), b) == r.bricks.end()) continue;
        ++in_selected;
        ++h0[static_cast<std::size_t>(bin_of(v[0], s.info().ranges[0], 64))];
      }
  EXPECT_GT(brute, 10000u);
  EXPECT_EQ(r.matched, in_selected);
  EXPECT_EQ(r.matched + r.matched_elsewhere, brute);
  EXPECT_EQ(r.histograms[0].counts, h0);
  EXPECT_EQ(r.histograms[2].total(), r.matched);
  EXPECT_EQ(r.joints[1].total(), r.matched);
  EXPECT_DOUBLE_EQ(r.missed_fraction, static_cast<double>(brute - in_selected) / static_cast<double>(brute));
  EXPECT_EQ(r.voxels_scanned, 8u * 16 * 16 * 16);
  ASSERT_EQ(r.pcp.layers.size(), 1u);
  EXPECT_FALSE(r.pcp.layers[0].quads.empty());
  fs::remove_all(dir);
}
