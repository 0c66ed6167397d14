#include "mvtf/sampling/lock.hpp"

#include <gtest/gtest.h>

#include "mvtf/core/error.hpp"

namespace mvtf {
namespace {

// Samples over attributes a, b, c with range [0, 1]; columns[k] holds attribute k's values.
SampleSet samples(const std::vector<std::vector<float>>& columns) {
  SampleSet s;
  s.attributes = {"a", "b", "c"};
  s.ranges = {{0, 1}, {0, 1}, {0, 1}};
  for (std::size_t i = 0; i < columns[0].size(); ++i) {
    for (const auto& c : columns) s.values.push_back(c[i]);
    s.voxels.push_back({static_cast<std::int64_t>(i), 0, 0});
  }
  return s;
}

AxisLockParams four_bins() {
  AxisLockParams p;
  p.bins = 4;  // [0, .25), [.25, .5), [.5, .75), [.75, 1]
  return p;
}

TEST(SuggestLockedAxes, Overlaps_AreTheHistogramOverlapCoefficients) {
  // a: all selected in bin 0, the rest in bin 3 -> 0. b: selected half in bin 0, half in
  // bin 1, the rest all in bin 1 -> 0.5 (not above 0.5: kept). c: one sample per bin in
  // both -> 1 (locked).
  const SampleSet sel = samples({{0.1f, 0.1f, 0.1f, 0.1f}, {0.1f, 0.1f, 0.3f, 0.3f}, {0.1f, 0.3f, 0.6f, 0.8f}});
  const SampleSet rest = samples({{0.9f, 0.9f, 0.9f, 0.9f}, {0.3f, 0.3f, 0.3f, 0.3f}, {0.15f, 0.35f, 0.65f, 0.85f}});
  const auto s = suggest_locked_axes(sel, rest, four_bins());
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].attribute, "a");
  EXPECT_DOUBLE_EQ(s[0].overlap, 0.0);
  EXPECT_FALSE(s[0].locked);
  EXPECT_EQ(s[1].attribute, "b");
  EXPECT_DOUBLE_EQ(s[1].overlap, 0.5);
  EXPECT_FALSE(s[1].locked);
  EXPECT_EQ(s[2].attribute, "c");
  EXPECT_DOUBLE_EQ(s[2].overlap, 1.0);
  EXPECT_TRUE(s[2].locked);
  // A stricter threshold locks b too.
  AxisLockParams p = four_bins();
  p.max_overlap = 0.4;
  const auto t = suggest_locked_axes(sel, rest, p);
  EXPECT_FALSE(t[0].locked);
  EXPECT_TRUE(t[1].locked);
  EXPECT_TRUE(t[2].locked);
}

TEST(SuggestLockedAxes, NothingDistinctive_KeepsTheLeastOverlappingAxis) {
  // Overlaps a 0.75, b 1, c 0.75: every one above 0.5; a (the first of the least) stays.
  const SampleSet sel = samples({{0.1f, 0.1f, 0.1f, 0.6f}, {0.3f, 0.3f, 0.3f, 0.3f}, {0.1f, 0.1f, 0.1f, 0.6f}});
  const SampleSet rest = samples({{0.1f, 0.1f, 0.1f, 0.9f}, {0.3f, 0.3f, 0.3f, 0.3f}, {0.1f, 0.1f, 0.1f, 0.9f}});
  const auto s = suggest_locked_axes(sel, rest, four_bins());
  EXPECT_DOUBLE_EQ(s[0].overlap, 0.75);
  EXPECT_DOUBLE_EQ(s[1].overlap, 1.0);
  EXPECT_DOUBLE_EQ(s[2].overlap, 0.75);
  EXPECT_FALSE(s[0].locked);
  EXPECT_TRUE(s[1].locked);
  EXPECT_TRUE(s[2].locked);
}

TEST(SuggestLockedAxes, RangeEndsAndConstantAttributes_FallInTheEdgeBins) {
  // The range maximum falls in the last bin (with 0.8), a value below the minimum in the
  // first; a constant attribute (range width 0) puts everything in bin 0: overlap 1.
  SampleSet sel = samples({{1.0f, -0.2f}, {0.5f, 0.5f}, {0.1f, 0.1f}});
  SampleSet rest = samples({{0.8f, 0.1f}, {0.5f, 0.5f}, {0.9f, 0.9f}});
  sel.ranges[1] = rest.ranges[1] = {0.5f, 0.5f};
  const auto s = suggest_locked_axes(sel, rest, four_bins());
  EXPECT_DOUBLE_EQ(s[0].overlap, 1.0);
  EXPECT_DOUBLE_EQ(s[1].overlap, 1.0);
  EXPECT_DOUBLE_EQ(s[2].overlap, 0.0);
  EXPECT_TRUE(s[0].locked);
  EXPECT_TRUE(s[1].locked);
  EXPECT_FALSE(s[2].locked);
}

TEST(SuggestLockedAxes, OnASlice_ComparesTheSelectionWithTheRestOfTheSlice) {
  // 4 × 2 × 1: p = 0 left (x < 2), 1 right; q = x mod 2 on both sides. Selecting the left
  // half: p tells it apart (overlap 0), q does not (1).
  Grid g;
  g.dims = {4, 2, 1};
  MultiVolume mv(g);
  Volume<float> p(g), q(g);
  for (std::int64_t y = 0; y < 2; ++y)
    for (std::int64_t x = 0; x < 4; ++x) {
      p(x, y, 0) = x < 2 ? 0.0f : 1.0f;
      q(x, y, 0) = static_cast<float>(x % 2);
    }
  mv.add("p", std::move(p));
  mv.add("q", std::move(q));
  Image<std::uint8_t> left(4, 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) left(x, y) = 1;
  const auto s = suggest_locked_axes(mv, Axis::Z, 0, left);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].attribute, "p");
  EXPECT_DOUBLE_EQ(s[0].overlap, 0.0);
  EXPECT_FALSE(s[0].locked);
  EXPECT_EQ(s[1].attribute, "q");
  EXPECT_DOUBLE_EQ(s[1].overlap, 1.0);
  EXPECT_TRUE(s[1].locked);

  Image<std::uint8_t> all(4, 2);
  for (auto& v : all.pixels) v = 1;
  EXPECT_THROW(suggest_locked_axes(mv, Axis::Z, 0, all), ArgumentError);
}

TEST(SuggestLockedAxes, ApplyAxisLocks_SetsTheNamedAxes) {
  std::vector<HdAxis> axes = {{AttributeAxis{"a", {}}, true}, {AttributeAxis{"b", {}}, false},
                              {AttributeAxis{"x", {}}, true}};
  apply_axis_locks(axes, {{"a", 0.1, false}, {"b", 0.9, true}});
  EXPECT_FALSE(axes[0].locked);
  EXPECT_TRUE(axes[1].locked);
  EXPECT_TRUE(axes[2].locked);  // not named: unchanged
}

TEST(LockNamedAxes, LocksExactlyTheNamedAxes) {
  std::vector<HdAxis> axes = {{AttributeAxis{"a", {}}, true}, {AttributeAxis{"b", {}}, false},
                              {AttributeAxis{"x", {}}, true}};
  lock_named_axes(axes, {"b", "nope"});
  EXPECT_FALSE(axes[0].locked);  // not named: unlocked
  EXPECT_TRUE(axes[1].locked);
  EXPECT_FALSE(axes[2].locked);
}

TEST(SuggestLockedAxes, BadInput_Throws) {
  const SampleSet s = samples({{0.1f}, {0.2f}, {0.3f}});
  AxisLockParams p;
  p.bins = 0;
  EXPECT_THROW(suggest_locked_axes(s, s, p), ArgumentError);
  p = {};
  p.max_overlap = 1.5;
  EXPECT_THROW(suggest_locked_axes(s, s, p), ArgumentError);
  SampleSet other = s;
  other.attributes[2] = "z";
  EXPECT_THROW(suggest_locked_axes(s, other, {}), ArgumentError);
  EXPECT_THROW(suggest_locked_axes(s, samples({{}, {}, {}}), {}), ArgumentError);
}

}  // namespace
}  // namespace mvtf
