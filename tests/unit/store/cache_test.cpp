// The brick cache and the store's sample source: once resident, samples equal the in-core
// source bit for bit; before, every sample is the exact trilinear value of the coarser
// level it reports (never garbage); the budget bounds the residents and LRU evicts
// what the last frame did not use.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "mvtf/render/sample_source.hpp"
#include "mvtf/store/build.hpp"
#include "mvtf/store/cache.hpp"
#include "mvtf/store/store_source.hpp"

using namespace mvtf;
using namespace mvtf::store;
namespace fs = std::filesystem;

namespace {

std::shared_ptr<MultiVolume> volume(Index3 dims, int attributes) {
  Grid g;
  g.dims = dims;
  auto mv = std::make_shared<MultiVolume>(g);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1);
  for (int a = 0; a < attributes; ++a) {
    Volume<float> v(g);
    for (std::int64_t z = 0; z < dims[2]; ++z)
      for (std::int64_t y = 0; y < dims[1]; ++y)
        for (std::int64_t x = 0; x < dims[0]; ++x)
          v(x, y, z) = std::sin(0.2f * x + a) + std::cos(0.15f * y * (a + 1)) + 0.05f * z + 0.1f * u(rng);
    mv->add("a" + std::to_string(a), std::move(v));
  }
  return mv;
}

struct Fixture {
  std::shared_ptr<MultiVolume> mv;
  fs::path dir;
  std::shared_ptr<Store> store;
  Fixture(Index3 dims, Index3 chunk, const std::string& name) {
    mv = volume(dims, 3);
    dir = fs::temp_directory_path() / ("mvtf_cache_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    BuildOptions o;
    o.chunk = chunk;
    o.gmm_components = 0;
    auto src = memory_source(*mv);
    build_store(*src, dir.string(), o);
    store = std::make_shared<Store>(dir.string());
  }
  ~Fixture() { fs::remove_all(dir); }
};

std::uint64_t slot_bytes(const Store& s) {
  return static_cast<std::uint64_t>(s.info().brick_voxels()) * s.attribute_count() * 4;
}

std::vector<render::Point3f> random_points(const Index3& dims, int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<render::Point3f> pts;
  for (int i = 0; i < n; ++i) {
    render::Point3f p;
    for (int d = 0; d < 3; ++d)
      p[d] = std::uniform_real_distribution<float>(-1.5f, static_cast<float>(dims[d]) + 0.5f)(rng);
    pts.push_back(p);
  }
  // Cell corners on brick boundaries (the straddling path) and exact voxel centres.
  pts.push_back({7.5f, 7.5f, 7.5f});
  pts.push_back({8.f, 15.99f, 0.f});
  pts.push_back({static_cast<float>(dims[0] - 1), static_cast<float>(dims[1] - 1), static_cast<float>(dims[2] - 1)});
  return pts;
}

}  // namespace

TEST(StoreSource, AllResident_SamplesEqualInCoreBitForBit) {
  Fixture f({45, 37, 29}, {8, 8, 8}, "equal");
  auto cache = std::make_shared<BrickCache>(f.store, CacheOptions{std::uint64_t{64} << 20, 2, 0.125});
  CachedStoreSource src(cache);
  const render::MultiVolumeSource incore(f.mv);
  const auto pts = random_points(f.mv->grid().dims, 3000, 1);
  const std::size_t attrs[3] = {0, 1, 2};
  float got[3], want[3];
  for (const auto& p : pts) src.sample(p, 0, attrs, 3, got);  // requests every brick it touches
  ASSERT_TRUE(cache->wait_idle());
  for (const auto& p : pts) {
    ASSERT_EQ(src.sample(p, 0, attrs, 3, got), 0);
    incore.sample(p, 0, attrs, 3, want);
    for (int k = 0; k < 3; ++k) ASSERT_EQ(got[k], want[k]) << p[0] << "," << p[1] << "," << p[2];
  }
  EXPECT_EQ(src.resident_level({10, 10, 10}, 0), 0);
  EXPECT_EQ(src.attribute_name(2), "a2");
  EXPECT_EQ(src.level_count(), f.store->levels());
  // Bounds: a superset of the exact box range, from the brick ranges.
  for (std::size_t a = 0; a < 3; ++a) {
    const Range exact = incore.bounds(a, {3, 9, 17}, {20, 12, 18});
    const Range b = src.bounds(a, {3, 9, 17}, {20, 12, 18});
    EXPECT_LE(b.min, exact.min);
    EXPECT_GE(b.max, exact.max);
    EXPECT_EQ(src.bounds(a, {0, 0, 0}, {44, 36, 28}).max, f.mv->at(a).range.max);
  }
}

TEST(StoreSource, NotYetResident_SamplesAreExactCoarserLevelValues) {
  Fixture f({45, 37, 29}, {8, 8, 8}, "coarse");
  std::vector<std::shared_ptr<const MultiVolume>> levels;
  for (int l = 0; l < f.store->levels(); ++l) levels.push_back(std::make_shared<MultiVolume>(f.store->read_level(l)));
  const auto pts = random_points(f.mv->grid().dims, 2000, 2);
  const std::size_t attrs[2] = {2, 0};
  int coarser = 0;
  for (int round = 0; round < 3; ++round) {
    // 200 slots: the pinned share (25) holds levels 1 and up, not level 0's 120 bricks.
    auto cache = std::make_shared<BrickCache>(f.store, CacheOptions{200 * slot_bytes(*f.store), 1, 0.125});
    ASSERT_EQ(cache->stats().pinned_finest_level, 1);
    CachedStoreSource src(cache);
    for (const auto& p : pts) {
      float got[2], want[2];
      const int l = src.sample(p, 0, attrs, 2, got);
      ASSERT_GE(l, 0);
      ASSERT_LT(l, f.store->levels());
      coarser += l > 0;
      const float s = std::ldexp(1.f, l);
      const render::Point3f q = {l ? (p[0] - (s - 1) / 2) / s : p[0], l ? (p[1] - (s - 1) / 2) / s : p[1],
                                 l ? (p[2] - (s - 1) / 2) / s : p[2]};
      render::MultiVolumeSource(levels[static_cast<std::size_t>(l)]).sample(q, 0, attrs, 2, want);
      ASSERT_EQ(got[0], want[0]);
      ASSERT_EQ(got[1], want[1]);
    }
  }
  EXPECT_GT(coarser, 0);  // a fresh cache starts from the pinned coarse levels
}

TEST(BrickCache, SmallBudget_LruEvictsBricksTheLastFrameDidNotUse) {
  Fixture f({64, 64, 64}, {16, 16, 16}, "lru");
  // 12 slots: the 8 bricks of level 1 and the 1 of level 2 are pinned (pinned share 0.75).
  const std::uint64_t budget = 12 * slot_bytes(*f.store);
  BrickCache cache(f.store, CacheOptions{budget, 2, 0.75});
  CacheStats s = cache.stats();
  EXPECT_EQ(s.slots, 12u);
  EXPECT_EQ(s.pinned, 9u);
  EXPECT_EQ(s.pinned_finest_level, 1);
  EXPECT_TRUE(cache.resident(1, 5));
  // Frame 1 wants bricks 0, 1, 2 of level 0: they fit the 3 free slots.
  for (std::int64_t b : {0, 1, 2}) EXPECT_EQ(cache.lookup(0, b), nullptr);
  ASSERT_TRUE(cache.wait_idle());
  for (std::int64_t b : {0, 1, 2}) EXPECT_NE(cache.lookup(0, b), nullptr);
  cache.begin_frame();
  // Frame 2 uses brick 1 and wants 10 and 11: the pool is full.
  EXPECT_NE(cache.lookup(0, 1), nullptr);
  EXPECT_EQ(cache.lookup(0, 10), nullptr);
  EXPECT_EQ(cache.lookup(0, 11), nullptr);
  EXPECT_FALSE(cache.wait_idle());  // no free slot until the next begin_frame
  cache.begin_frame();  // evicts 0 and 2 (not used by frame 2), keeps 1
  ASSERT_TRUE(cache.wait_idle());
  EXPECT_TRUE(cache.resident(0, 1));
  EXPECT_TRUE(cache.resident(0, 10));
  EXPECT_TRUE(cache.resident(0, 11));
  EXPECT_FALSE(cache.resident(0, 0));
  EXPECT_FALSE(cache.resident(0, 2));
  s = cache.stats();
  EXPECT_EQ(s.evictions, 2u);
  EXPECT_EQ(s.loads, 5u);
  EXPECT_EQ(s.resident, 12u);
  // The slot holds every attribute of the brick, each equal to the store's.
  const float* slot = cache.lookup(0, 10);
  ASSERT_NE(slot, nullptr);
  std::vector<float> want(static_cast<std::size_t>(f.store->info().brick_voxels()));
  for (std::size_t a = 0; a < 3; ++a) {
    f.store->read_brick(0, a, {2, 2, 0}, want.data());
    EXPECT_TRUE(std::equal(want.begin(), want.end(), slot + a * want.size())) << a;
  }
}

TEST(BrickCache, BudgetBelowOneBrick_ArgumentError) {
  Fixture f({32, 32, 32}, {16, 16, 16}, "tiny");
  EXPECT_THROW(BrickCache(f.store, CacheOptions{slot_bytes(*f.store) - 1, 1, 0.1}), ArgumentError);
}

TEST(StoreRanges, RangeOver_IsExactForMacroCellsAndASupersetElsewhere) {
  Fixture f({45, 37, 29}, {16, 8, 8}, "ranges");
  EXPECT_EQ(f.store->info().range_block, (Index3{8, 8, 8}));
  const render::MultiVolumeSource incore(f.mv);
  for (std::size_t a = 0; a < 3; ++a) {
    // The ray caster's macro cell c reads voxels 8c-1 .. 8c+8: one table entry, exact.
    for (const auto& [lo, hi] : std::vector<std::pair<Index3, Index3>>{
             {{7, 15, 23}, {16, 24, 28}}, {{0, 0, 0}, {8, 8, 8}}, {{39, 31, 23}, {44, 36, 28}}}) {
      const Range got = f.store->range_over(a, lo, hi), want = incore.bounds(a, lo, hi);
      EXPECT_EQ(got.min, want.min);
      EXPECT_EQ(got.max, want.max);
    }
    const Range any = f.store->range_over(a, {3, 5, 2}, {30, 19, 27}), exact = incore.bounds(a, {3, 5, 2}, {30, 19, 27});
    EXPECT_LE(any.min, exact.min);
    EXPECT_GE(any.max, exact.max);
    // Past the grid (edge bricks): clamped, not an endless cover.
    EXPECT_GE(f.store->range_over(a, {32, 32, 16}, {47, 39, 31}).max, incore.bounds(a, {32, 32, 16}, {44, 36, 28}).max);
  }
}

TEST(StoreRanges, CellBounds_AreTheInCoreBoundsOfEveryMacroCellFootprint) {
  Fixture f({45, 37, 29}, {16, 8, 8}, "cells");
  auto cache = std::make_shared<BrickCache>(f.store, CacheOptions{std::uint64_t{8} << 20, 0});
  const CachedStoreSource source(cache);
  const render::MultiVolumeSource incore(f.mv);
  const Index3 cells{6, 5, 4}, dims{45, 37, 29};
  for (std::size_t a = 0; a < 3; ++a) {
    const std::vector<Range> got = source.cell_bounds(a, 8);
    ASSERT_EQ(got.size(), 120u);
    // Cell c covers voxels 8c-1 .. 8c+8 per axis, clipped: what the ray caster asks bounds() for.
    for (std::int64_t cz = 0; cz < cells[2]; ++cz)
      for (std::int64_t cy = 0; cy < cells[1]; ++cy)
        for (std::int64_t cx = 0; cx < cells[0]; ++cx) {
          const std::int64_t c[3] = {cx, cy, cz};
          Index3 lo, hi;
          for (int d = 0; d < 3; ++d) {
            lo[d] = std::max<std::int64_t>(8 * c[d] - 1, 0);
            hi[d] = std::min<std::int64_t>(8 * c[d] + 8, dims[d] - 1);
          }
          const Range want = incore.bounds(a, lo, hi), cell = got[static_cast<std::size_t>(cx + 6 * (cy + 5 * cz))];
          EXPECT_EQ(cell.min, want.min);
          EXPECT_EQ(cell.max, want.max);
        }
    // Other cell sizes are not in the table.
    EXPECT_TRUE(source.cell_bounds(a, 16).empty());
  }
}
