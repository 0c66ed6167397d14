#include "mvtf/attributes/local_statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "mvtf/attributes/statistical_tests.hpp"

using namespace mvtf;
using namespace mvtf::attributes;

namespace {

struct Expected {
  double mean, stddev;
  int radius;
};

// The procedure of §3.2.3 written out with explicit sample lists.
Expected brute_force(const Volume<float>& v, std::int64_t x, std::int64_t y, std::int64_t z,
                     const LocalStatisticsParams& p) {
  const auto shells = sphere_shells(p.r_max);
  auto gather = [&](int r) {
    std::vector<double> s;
    for (const auto& [dz, dy, dx] : shells[static_cast<std::size_t>(r)]) {
      const std::int64_t i = x + dx, j = y + dy, k = z + dz;
      if (v.grid().contains(i, j, k)) s.push_back(v(i, j, k));
    }
    return s;
  };
  std::vector<double> region = gather(0), first = gather(1);
  region.insert(region.end(), first.begin(), first.end());
  int radius = 1;
  for (int r = 2; r <= p.r_max; ++r) {
    const std::vector<double> shell = gather(r);
    if (shell.size() >= 2) {
      if (shell.size() >= 8 && dagostino_k2(shell).k2 >= k2_critical_value(p.normality_level)) break;
      if (region.size() >= 2 && welch_t_test(region, shell).p < p.confidence) break;
    }
    region.insert(region.end(), shell.begin(), shell.end());
    radius = r;
  }
  const Moments m = moments_of(region);
  return {m.mean, std::sqrt(m.m2), radius};
}

// Two materials split by a plane, each Gaussian noise, plus a bright inclusion: the
// neighbourhoods of voxels near the plane stop early, those in the middle of a half grow.
Volume<float> two_materials(Index3 dims, unsigned seed) {
  Grid g;
  g.dims = dims;
  Volume<float> v(g);
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, 0.05f);
  for (std::int64_t z = 0; z < dims[2]; ++z)
    for (std::int64_t y = 0; y < dims[1]; ++y)
      for (std::int64_t x = 0; x < dims[0]; ++x)
        v(x, y, z) =
            (x < dims[0] / 2 ? 0.2f : 0.8f) + ((x - 3) * (x - 3) + (y - 3) * (y - 3) < 3 ? 0.4f : 0.0f) + noise(rng);
  return v;
}

}  // namespace

TEST(SphereShells, Sizes_AreLatticePointCountsOfTheShells) {
  const auto s = sphere_shells(3);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[0].size(), 1u);   // the centre
  EXPECT_EQ(s[1].size(), 6u);   // d^2 = 1
  EXPECT_EQ(s[2].size(), 26u);  // d^2 = 2, 3, 4: 12 + 8 + 6
  EXPECT_EQ(s[3].size(), 90u);  // d^2 = 5, 6, 8, 9: 24 + 24 + 12 + 30
}

TEST(LocalStatistics, RandomTwoMaterialVolume_EqualsBruteForceProcedure) {
  const Volume<float> v = two_materials({14, 11, 9}, 7);
  for (const LocalStatisticsParams p : {LocalStatisticsParams{4, 0.1, 0.999}, LocalStatisticsParams{3, 0.001, 0.999},
                                        LocalStatisticsParams{5, 0.5, 0.99}}) {
    const LocalStatistics s = local_statistics(v.view(), p);
    std::set<int> radii;
    for (std::int64_t z = 0; z < 9; ++z)
      for (std::int64_t y = 0; y < 11; ++y)
        for (std::int64_t x = 0; x < 14; ++x) {
          const Expected e = brute_force(v, x, y, z, p);
          ASSERT_EQ(s.radius(x, y, z), e.radius) << x << "," << y << "," << z << " r_max " << p.r_max;
          ASSERT_NEAR(s.mean(x, y, z), e.mean, 1e-5);
          ASSERT_NEAR(s.stddev(x, y, z), e.stddev, 1e-5);
          radii.insert(e.radius);
        }
    // The fixture exercises both stopping early and growing to r_max.
    EXPECT_GE(radii.size(), 3u) << "r_max " << p.r_max;
    EXPECT_TRUE(radii.count(p.r_max)) << "r_max " << p.r_max;
    EXPECT_TRUE(radii.count(1)) << "r_max " << p.r_max;
  }
}

TEST(LocalStatistics, ConstantVolume_GrowsToRmaxWithZeroDeviation) {
  Grid g;
  g.dims = {9, 9, 9};
  Volume<float> v(g, -1024.0f);
  const LocalStatistics s = local_statistics(v.view(), {4, 0.1, 0.999});
  for (std::int64_t i = 0; i < v.size(); ++i) {
    ASSERT_EQ(s.mean[i], -1024.0f);
    ASSERT_EQ(s.stddev[i], 0.0f);
    ASSERT_EQ(s.radius[i], 4.0f);
  }
}

TEST(LocalStatistics, OnlyRequestedOutputs_AreWritten) {
  const Volume<float> v = two_materials({8, 8, 8}, 3);
  Volume<float> mean(v.grid());
  local_statistics(v.view(), {}, mean.view(), {}, {});
  const LocalStatistics all = local_statistics(v.view());
  for (std::int64_t i = 0; i < v.size(); ++i) ASSERT_EQ(mean[i], all.mean[i]);
}

TEST(LocalStatistics, BadInput_Throws) {
  Volume<float> v = two_materials({6, 6, 6}, 1);
  EXPECT_THROW(local_statistics(v.view(), {0, 0.1, 0.999}), ArgumentError);
  EXPECT_THROW(local_statistics(v.view(), {3, 1.0, 0.999}), ArgumentError);
  EXPECT_THROW(local_statistics(v.view(), {3, 0.1, 1.0}), ArgumentError);
  EXPECT_THROW(local_statistics(v.view(), {kMaxStatsRadius + 1, 0.1, 0.999}), ArgumentError);
  EXPECT_THROW(sphere_shells(2000), ArgumentError);  // 3e10 offsets: refused, not built
  v(2, 2, 2) = NAN;
  EXPECT_THROW(local_statistics(v.view()), ArgumentError);
}

TEST(LocalStatistics, ProgressReportsAndCancelStops) {
  const Volume<float> v = two_materials({8, 8, 8}, 3);
  double last = -1;
  const LocalStatistics s = local_statistics(v.view(), {}, Progress([&](const std::string&, double f) { last = f; }));
  EXPECT_EQ(last, 1.0);
  CancelToken cancel{true};
  EXPECT_THROW(local_statistics(v.view(), {}, Progress({}, &cancel)), Cancelled);
}

// A cancel set while the first block of slices runs stops it row by row: no voxel is
// written after it (a slice at rmax 32 takes seconds, and SIGTERM waits for the job).
TEST(LocalStatistics, CancelDuringABlock_WritesNoFurtherRow) {
  const Volume<float> v = two_materials({16, 16, 16}, 3);
  Volume<float> mean(v.grid());
  for (std::int64_t i = 0; i < mean.size(); ++i) mean[i] = -1.0f;
  CancelToken cancel{false};
  // The first step (fraction 0) passes the check, then sets the token: every row sees it.
  const Progress progress([&](const std::string&, double) { cancel = true; }, &cancel);
  EXPECT_THROW(local_statistics(v.view(), {kMaxStatsRadius, 0.1, 0.999}, mean.view(), {}, {}, progress), Cancelled);
  for (std::int64_t i = 0; i < mean.size(); ++i) ASSERT_EQ(mean[i], -1.0f) << "voxel " << i << " was computed";
}
