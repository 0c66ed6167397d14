#include "mvtf/learn/fastmap.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mvtf/core/error.hpp"
#include "mvtf/tf/projection.hpp"

namespace mvtf {
namespace {

TEST(FastMap, CollinearPoints_DistancesPreservedExactly) {
  // 4-D points on the line p0 + t d: FastMap's first coordinate is t |d| up to a shift,
  // so every pairwise distance is reproduced, and the residual space is empty.
  const double p0[4] = {0.2, 0.1, 0.5, 0.3}, d[4] = {0.3, -0.2, 0.1, 0.25};
  const std::vector<double> t = {0.0, 0.37, 1.0, -0.5, 2.25, 0.9, -1.3};
  std::vector<double> pts;
  for (double ti : t)
    for (int k = 0; k < 4; ++k) pts.push_back(p0[k] + ti * d[k]);
  const std::vector<Range> unit(4, Range{0, 1});  // no rescaling: distances in value units
  const auto r = fastmap(PointsView{pts.data(), t.size(), 4}, unit);
  const double len = std::sqrt(0.09 + 0.04 + 0.01 + 0.0625);
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_NEAR(r.coordinates[i * 2 + 1], 0.0, 1e-12) << i;
    for (std::size_t j = 0; j < t.size(); ++j)
      EXPECT_NEAR(std::abs(r.coordinates[i * 2] - r.coordinates[j * 2]), std::abs(t[i] - t[j]) * len, 1e-12);
  }
  // The pivots are the two ends of the segment.
  const auto& piv = r.projection->pivots()[0];
  const double span = std::sqrt((piv[0][0] - piv[1][0]) * (piv[0][0] - piv[1][0]) +
                                (piv[0][1] - piv[1][1]) * (piv[0][1] - piv[1][1]) +
                                (piv[0][2] - piv[1][2]) * (piv[0][2] - piv[1][2]) +
                                (piv[0][3] - piv[1][3]) * (piv[0][3] - piv[1][3]));
  EXPECT_NEAR(span, (2.25 + 1.3) * len, 1e-12);
}

TEST(FastMap, PlanarPoints_TwoLevelsPreserveDistances) {
  // Points in a 2-D plane embedded in 3-D: two levels reproduce all distances.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> pts;
  for (int i = 0; i < 50; ++i) {
    const double a = u(rng), b = u(rng);
    pts.insert(pts.end(), {a + b, a - b, 2 * a});
  }
  const std::vector<Range> unit(3, Range{0, 1});
  const auto r = fastmap(PointsView{pts.data(), 50, 3}, unit);
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 50; ++j) {
      double d2 = 0;
      for (int k = 0; k < 3; ++k) d2 += (pts[i * 3 + k] - pts[j * 3 + k]) * (pts[i * 3 + k] - pts[j * 3 + k]);
      const double e = std::hypot(r.coordinates[i * 2] - r.coordinates[j * 2],
                                  r.coordinates[i * 2 + 1] - r.coordinates[j * 2 + 1]);
      EXPECT_NEAR(e, std::sqrt(d2), 1e-9);
    }
}

TEST(FastMap, NewPoint_ProjectedLikeTheSamples) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n01;
  std::vector<double> pts;
  for (int i = 0; i < 200 * 5; ++i) pts.push_back(n01(rng) * (1 + i % 5));
  const auto r = fastmap(PointsView{pts.data(), 200, 5});
  for (std::size_t i = 0; i < 200; i += 17) {
    double out[2];
    r.projection->project_all(&pts[i * 5], out);
    EXPECT_NEAR(out[0], r.coordinates[i * 2], 1e-9);
    EXPECT_NEAR(out[1], r.coordinates[i * 2 + 1], 1e-9);
    float f[5];
    for (int k = 0; k < 5; ++k) f[k] = static_cast<float>(pts[i * 5 + static_cast<std::size_t>(k)]);
    const auto uv = r.projection->project(f);
    EXPECT_NEAR(uv[0], r.coordinates[i * 2], 1e-5);
    EXPECT_NEAR(uv[1], r.coordinates[i * 2 + 1], 1e-5);
  }
}

TEST(FastMap, Json_RoundTripsThroughProjectionRegistry) {
  const std::vector<double> pts = {0, 0, 1, 3, 1, 0, 0, 1, 2, 2, 0.5, 1, 3, 0, 1};
  const auto r = fastmap(PointsView{pts.data(), 5, 3});
  const nlohmann::json j = projection_to_json(*r.projection);
  EXPECT_EQ(j["type"], "fastmap");
  const auto back = projection_from_json(nlohmann::json::parse(j.dump()));
  ASSERT_EQ(back->type(), "fastmap");
  EXPECT_EQ(back->parameters(), r.projection->parameters());
  const float x[3] = {0.3f, 2.0f, 0.7f};
  EXPECT_EQ(back->project(x), r.projection->project(x));
}

TEST(FastMap, BadParameters_Throw) {
  nlohmann::json j = {{"type", "fastmap"}, {"parameters", {{"offset", {0, 0}}, {"scale", {1}}, {"pivots", {{{0, 0}, {1, 1}}}}}}};
  EXPECT_THROW(projection_from_json(j), ArgumentError);
  j["parameters"]["scale"] = {1, 1};
  EXPECT_NO_THROW(projection_from_json(j));
  j["parameters"]["pivots"] = {{{0, 0}, {1}}};
  EXPECT_THROW(projection_from_json(j), ArgumentError);
  const std::vector<double> pts = {0, 1};
  FastMapOptions o;
  o.dimensions = 0;
  EXPECT_THROW(fastmap(PointsView{pts.data(), 2, 1}, {}, o), ArgumentError);
}

}  // namespace
}  // namespace mvtf
