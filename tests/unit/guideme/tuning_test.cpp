#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "mvtf/core/error.hpp"
#include "mvtf/guideme/tuning.hpp"

using namespace mvtf;
using namespace mvtf::guideme;

namespace {

// The constructed case. A 64x64 slice of attribute "a" over [0, 8) with 8 bins (bin b holds
// values [b, b+1)):
//   feature  [11,50]^2, vertical stripes of bin 3 (odd x) and bin 4 (even x)
//   lasso    [10,51]^2: the feature plus a one-pixel ring; the ring is bin 1 except its
//            right side (x = 51), bin 5
//   band     x = 52..54, y = 10..51, bin 5 (a false positive touching the ring)
//   elsewhere bin 1
// The optimum is bins {3, 4}: it selects exactly the feature, which keeps 1600 of the
// 1764 lasso pixels (>= N_min = 1587.6); dropping bin 3 or 4 as well breaks the feature
// into stripes far below N_min.
struct Case {
  SliceAttribute a;
  Image<std::uint8_t> lasso;
};

Case constructed_case() {
  Case c;
  c.a.name = "a";
  c.a.range = {0, 8};
  c.a.slice = Image<float>(64, 64, 1.5f);
  c.lasso = Image<std::uint8_t>(64, 64, 0);
  for (int y = 10; y <= 51; ++y)
    for (int x = 10; x <= 51; ++x) {
      c.lasso(x, y) = 1;
      const bool ring = x == 10 || x == 51 || y == 10 || y == 51;
      if (!ring) c.a.slice(x, y) = x % 2 ? 3.5f : 4.5f;
      else if (x == 51) c.a.slice(x, y) = 5.5f;
    }
  for (int y = 10; y <= 51; ++y)
    for (int x = 52; x <= 54; ++x) c.a.slice(x, y) = 5.5f;
  return c;
}

}  // namespace

TEST(TuneBinaryTF, ConstructedCase_DropsBothEndsToKnownOptimum) {
  const Case c = constructed_case();
  TuningParams p;
  p.bins = 8;
  const TuningResult t = tune_binary_tf({c.a}, c.lasso, p);
  // H over the lasso: bin 1: 122 ring pixels, bins 3 and 4: 800 each, bin 5: 42.
  EXPECT_EQ(t.histograms[0], (std::vector<std::int64_t>{0, 122, 0, 800, 800, 42, 0, 0}));
  EXPECT_EQ(t.f0.masks[0].bins, (std::vector<std::uint8_t>{0, 1, 1, 1, 1, 1, 0, 0}));  // gap at 2 filled
  EXPECT_EQ(t.tf.masks[0].bins, (std::vector<std::uint8_t>{0, 0, 0, 1, 1, 0, 0, 0}));
  // mu = 5932 / 1764 = 3.36, farther from bin 1 than from bin 5: the low end goes first.
  ASSERT_EQ(t.steps.size(), 5u);
  EXPECT_EQ(t.steps[0].phase, "order");
  const std::vector<std::tuple<std::string, int, bool>> drops{
      {"low", 1, true}, {"low", 3, false}, {"high", 5, true}, {"high", 4, false}};
  for (std::size_t i = 0; i < drops.size(); ++i) {
    const auto& s = t.steps[i + 1];
    EXPECT_EQ(s.phase, "drop");
    EXPECT_EQ(s.end, std::get<0>(drops[i])) << i;
    EXPECT_EQ(s.bin, std::get<1>(drops[i])) << i;
    EXPECT_EQ(s.accepted, std::get<2>(drops[i])) << i;
  }
  EXPECT_FALSE(t.steps[2].response.feasible());
  EXPECT_FALSE(t.steps[4].response.feasible());
  // f0 selects the whole slice: I_c is constant, r = 0, s = 0.
  EXPECT_DOUBLE_EQ(t.initial.R, 0.0);
  EXPECT_GT(t.steps[3].response.R, t.steps[1].response.R);
  // The final R is that of the feature square against the lasso, by hand:
  // r = (1600*4096 - 1764*1600) / sqrt(1764*2332 * 1600*2496); s = -476 / 3200
  // (the feature's 152 edge pixels have 3 unclassified neighbours, its 4 corners 5).
  const double r = (1600.0 * 4096 - 1764.0 * 1600) / std::sqrt(1764.0 * 2332 * 1600.0 * 2496);
  EXPECT_NEAR(t.final.r, r, 1e-12);
  EXPECT_NEAR(t.final.s, -476.0 / 3200.0, 1e-12);
  EXPECT_NEAR(t.final.R, 0.7 * r + 0.3 * (-476.0 / 3200.0), 1e-12);
  EXPECT_EQ(t.final.N_c, 1600);
  EXPECT_EQ(t.iterations(), 5);
  // Read literally (f0 = the nonzero bins only), the same steps reach the same optimum.
  p.f0_fill_gaps = false;
  const TuningResult literal = tune_binary_tf({c.a}, c.lasso, p);
  EXPECT_EQ(literal.f0.masks[0].bins, (std::vector<std::uint8_t>{0, 1, 0, 1, 1, 1, 0, 0}));
  EXPECT_EQ(literal.tf.masks[0].bins, t.tf.masks[0].bins);
  EXPECT_EQ(literal.steps.size(), t.steps.size());
}

TEST(TuneBinaryTF, Alg51_TunesTheHigherResponseAttributeFirst) {
  const Case c = constructed_case();
  // "b" is bin 1 inside the lasso and bin 6 outside: its f0 alone gives I_c = I_s, R = 0.7.
  // "flat" is one bin everywhere, and "a" alone selects the whole slice too: both R = 0.
  SliceAttribute flat{"flat", {0, 1}, Image<float>(64, 64, 0.5f)};
  SliceAttribute b{"b", {0, 8}, Image<float>(64, 64, 6.5f)};
  for (std::size_t i = 0; i < b.slice.pixels.size(); ++i)
    if (c.lasso.pixels[i]) b.slice.pixels[i] = 1.5f;
  TuningParams p;
  p.bins = 8;
  const TuningResult t = tune_binary_tf({flat, c.a, b}, c.lasso, p);
  EXPECT_EQ(t.order, (std::vector<std::string>{"b", "flat", "a"}));  // ties keep the input order
  ASSERT_EQ(t.steps.size(), 5u);
  EXPECT_DOUBLE_EQ(t.steps[0].response.R, 0.0);
  EXPECT_DOUBLE_EQ(t.steps[1].response.R, 0.0);
  EXPECT_NEAR(t.steps[2].response.R, 0.7, 1e-12);
  // With b fixed to the lasso, no bin of "a" improves on R = 0.7: dropping bin 1 (low end
  // first) or bin 5 only removes lasso pixels; b and flat have one bin, never dropped.
  EXPECT_EQ(t.steps[3].attribute, "a");
  EXPECT_EQ(t.steps[3].bin, 1);
  EXPECT_FALSE(t.steps[3].accepted);
  EXPECT_EQ(t.steps[4].bin, 5);
  EXPECT_FALSE(t.steps[4].accepted);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(t.tf.masks[i].bins, t.f0.masks[i].bins);
  EXPECT_NEAR(t.final.R, 0.7, 1e-12);
}

// A slice over [0, 8) with 8 bins, background bin 6: the lasso [10,51]^2 of bin 4 holds
// two patches of 20 pixels, bin 1 (x 12..15, y 12..16) and bin 2 (x 12..15, y 40..44);
// outside, a band of bin 2 (x 52..62, y 10..51) touches the lasso's right edge. f0 is
// bins 1..4 and selects the band with the feature.
TEST(TuneBinaryTF, FullScan_CrossesTheDropThatLowersR) {
  SliceAttribute a{"a", {0, 8}, Image<float>(64, 64, 6.5f)};
  Image<std::uint8_t> lasso(64, 64, 0);
  for (int y = 10; y <= 51; ++y)
    for (int x = 10; x <= 51; ++x) {
      lasso(x, y) = 1;
      const bool patch_column = x >= 12 && x <= 15;
      a.slice(x, y) = patch_column && y >= 12 && y <= 16 ? 1.5f : patch_column && y >= 40 && y <= 44 ? 2.5f : 4.5f;
    }
  for (int y = 10; y <= 51; ++y)
    for (int x = 52; x <= 62; ++x) a.slice(x, y) = 2.5f;
  TuningParams p;
  p.bins = 8;
  // mu = (20 + 40 + 1724 * 4) / 1764 = 3.94: the low end goes first. Dropping bin 1 only
  // punches a hole into the lasso, so R falls and the greedy rule stops there (the high end,
  // bin 4, takes the feature with it); the band stays.
  const TuningResult greedy = tune_binary_tf({a}, lasso, p);
  EXPECT_EQ(greedy.f0.masks[0].bins, (std::vector<std::uint8_t>{0, 1, 1, 1, 1, 0, 0, 0}));
  EXPECT_EQ(greedy.tf.masks[0].bins, greedy.f0.masks[0].bins);
  ASSERT_EQ(greedy.steps.size(), 3u);
  EXPECT_EQ(greedy.steps[1].bin, 1);
  EXPECT_LT(greedy.steps[1].response.R, greedy.initial.R);
  EXPECT_FALSE(greedy.steps[2].response.feasible());
  // The full scan goes on to drop bin 2 as well, which removes the band: the best point of
  // the low direction. Nothing is left to drop at the other end.
  p.full_scan = true;
  const TuningResult full = tune_binary_tf({a}, lasso, p);
  EXPECT_EQ(full.tf.masks[0].bins, (std::vector<std::uint8_t>{0, 0, 0, 0, 1, 0, 0, 0}));
  ASSERT_EQ(full.steps.size(), 3u);
  EXPECT_EQ(full.steps[1].bin, 1);
  EXPECT_FALSE(full.steps[1].accepted);
  EXPECT_EQ(full.steps[2].bin, 2);
  EXPECT_TRUE(full.steps[2].accepted);
  EXPECT_EQ(full.final.N_c, 1764 - 40);
  const double r = (1724.0 * 4096 - 1764.0 * 1724) / std::sqrt(1764.0 * 2332 * 1724.0 * 2372);
  EXPECT_NEAR(full.final.r, r, 1e-12);
  EXPECT_GT(full.final.R, greedy.final.R);
}

// Three 64x64 slices, the lasso [10,51]^2 on the middle one: value 4.5 with a 20-pixel
// patch of 2.5 (x 12..15, y 12..16). Beside it on the same slice, not touching it, a band
// of 2.5 (x 54..62, y 10..51); on the slice before, a bridge of 2.5 (x 50..55, y 10..51)
// joins the two in 3D. Background 6.5. Over the values' range [2.5, 6.5] with 8 bins, 2.5
// is bin 0, 4.5 bin 4, 6.5 bin 7.
TEST(TuneBinaryTF, Depth_SeesTheComponentComeBackOntoTheSlice) {
  Grid g;
  g.dims = {64, 64, 3};
  Volume<float> v(g, 6.5f);
  Image<std::uint8_t> lasso(64, 64, 0);
  for (int y = 10; y <= 51; ++y) {
    for (int x = 10; x <= 51; ++x) {
      lasso(x, y) = 1;
      v(x, y, 1) = x >= 12 && x <= 15 && y >= 12 && y <= 16 ? 2.5f : 4.5f;
    }
    for (int x = 54; x <= 62; ++x) v(x, y, 1) = 2.5f;
    for (int x = 50; x <= 55; ++x) v(x, y, 0) = 2.5f;
  }
  MultiVolume mv;
  mv.add("a", std::move(v));
  const Range range = mv["a"].range;
  ASSERT_EQ(range.min, 2.5f);
  ASSERT_EQ(range.max, 6.5f);
  std::vector<Image<float>> slices;
  for (int z = 0; z < 3; ++z) slices.push_back(extract_slice<float>(mv["a"].volume->view(), Axis::Z, z));
  TuningParams p;
  p.bins = 8;
  // On the slice alone the band is another component: dropping bin 0 only removes the
  // patch, R falls, bin 0 stays.
  const TuningResult flat = tune_binary_tf({SliceAttribute{"a", range, slices[1]}}, lasso, p);
  EXPECT_EQ(flat.tf.masks[0].bins, (std::vector<std::uint8_t>{1, 1, 1, 1, 1, 0, 0, 0}));
  // On the stack the band is part of I_c through the bridge: dropping bin 0 removes it.
  const TuningResult deep = tune_binary_tf({StackAttribute{"a", range, slices}}, 1, lasso, p);
  EXPECT_EQ(deep.tf.masks[0].bins, (std::vector<std::uint8_t>{0, 0, 0, 0, 1, 0, 0, 0}));
  EXPECT_EQ(deep.initial.N_c, 1764 + 9 * 42);  // the band's cross-section counts in I_c
  EXPECT_EQ(deep.final.N_c, 1764 - 20);
  // Through the volume overload: depth 0 as the slice, depth 1 and 5 (clamped to the
  // volume's 3 slices) as the stack.
  for (int depth : {0, 1, 5}) {
    p.depth = depth;
    const TuningResult t = tune_binary_tf(mv, {}, Axis::Z, 1, lasso, p);
    EXPECT_EQ(t.tf.masks[0].bins, (depth == 0 ? flat : deep).tf.masks[0].bins) << depth;
  }
}

TEST(TuneBinaryTF, BadInput_Throws) {
  const Case c = constructed_case();
  EXPECT_THROW(tune_binary_tf({}, c.lasso), ArgumentError);
  EXPECT_THROW(tune_binary_tf({c.a}, Image<std::uint8_t>(64, 64, 0)), ArgumentError);
  EXPECT_THROW(tune_binary_tf({c.a}, Image<std::uint8_t>(32, 64, 1)), ArgumentError);
  EXPECT_THROW(tune_binary_tf({c.a, c.a}, c.lasso), ArgumentError);
  TuningParams p;
  p.bins = 0;
  EXPECT_THROW(tune_binary_tf({c.a}, c.lasso, p), ArgumentError);
  Grid g;
  g.dims = {64, 64, 3};
  MultiVolume mv;
  mv.add("a", Volume<float>(g, 1.0f));
  EXPECT_THROW(tune_binary_tf(mv, {"nope"}, Axis::Z, 1, c.lasso), ArgumentError);
  EXPECT_THROW(tune_binary_tf(mv, {"a"}, Axis::Z, 3, c.lasso), ArgumentError);
  p.bins = 8;
  p.depth = -1;
  EXPECT_THROW(tune_binary_tf(mv, {"a"}, Axis::Z, 1, c.lasso, p), ArgumentError);
  const StackAttribute two{"a", {0, 8}, {c.a.slice, c.a.slice}}, one{"b", {0, 8}, {c.a.slice}};
  EXPECT_THROW(tune_binary_tf({two, one}, 0, c.lasso), ArgumentError);  // stacks differ in length
  EXPECT_THROW(tune_binary_tf({two}, 2, c.lasso), ArgumentError);       // lasso slice not in the stack
}

TEST(TuneBinaryTF, NaNInsideTheLasso_IsMissingDataNotBinZero) {
  // The constructed case with the lasso's top row made NaN: H and f0 lose those pixels
  // instead of gaining bin 0, and the tuning still reaches the optimum.
  Case c = constructed_case();
  for (int x = 10; x <= 51; ++x) c.a.slice(x, 10) = std::nanf("");
  TuningParams p;
  p.bins = 8;
  const TuningResult t = tune_binary_tf({c.a}, c.lasso, p);
  EXPECT_EQ(t.histograms[0], (std::vector<std::int64_t>{0, 122 - 41, 0, 800, 800, 42 - 1, 0, 0}));
  EXPECT_EQ(t.f0.masks[0].bins, (std::vector<std::uint8_t>{0, 1, 1, 1, 1, 1, 0, 0}));
  EXPECT_EQ(t.tf.masks[0].bins, (std::vector<std::uint8_t>{0, 0, 0, 1, 1, 0, 0, 0}));
  for (auto& v : c.a.slice.pixels) v = std::nanf("");
  try {
    tune_binary_tf({c.a}, c.lasso, p);
    FAIL() << "expected an ArgumentError";
  } catch (const ArgumentError& e) {
    EXPECT_NE(std::string(e.what()).find("'a' has no finite value inside the lasso"), std::string::npos) << e.what();
  }
}
