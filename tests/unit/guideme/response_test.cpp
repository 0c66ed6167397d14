#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mvtf/core/error.hpp"
#include "mvtf/guideme/response.hpp"
#include "mvtf/imgproc/connected_components.hpp"

using namespace mvtf;
using namespace mvtf::guideme;

namespace {
Image<std::uint8_t> block(int w, int h, int x0, int y0, int x1, int y1) {
  Image<std::uint8_t> m(w, h, 0);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) m(x, y) = 1;
  return m;
}
}  // namespace

TEST(Response, Correlation_HandComputed) {
  // N = 16, |I_s| = 4 (2x2 block), |I_c| = 4 with 3 inside: r = (3*16 - 16) / (4*12) = 2/3.
  const auto s = block(4, 4, 0, 0, 1, 1);
  auto c = block(4, 4, 0, 0, 1, 1);
  c(1, 1) = 0;
  c(3, 3) = 1;
  EXPECT_NEAR(correlation(s, c), 2.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(correlation(s, s), 1.0);
  EXPECT_DOUBLE_EQ(correlation(s, Image<std::uint8_t>(4, 4, 0)), 0.0);  // constant: no deviation
  Image<std::uint8_t> inverse(4, 4);
  for (std::size_t i = 0; i < 16; ++i) inverse.pixels[i] = 1 - s.pixels[i];
  EXPECT_DOUBLE_EQ(correlation(s, inverse), -1.0);
}

TEST(Response, Smoothness_HandComputed) {
  // I_s: 5x5 block in 7x7, P_s its inner 3x3. I_c: the block without its centre: each of
  // the 8 classified P_s pixels has one unclassified neighbour, s = -8 / (2 * 9).
  const auto s = block(7, 7, 1, 1, 5, 5);
  auto c = s;
  c(3, 3) = 0;
  EXPECT_NEAR(smoothness(s, c), -8.0 / 18.0, 1e-12);
  EXPECT_DOUBLE_EQ(smoothness(s, s), 0.0);
  // Only the centre classified: 8 unclassified neighbours, s = -8 / 18 as well.
  Image<std::uint8_t> centre(7, 7, 0);
  centre(3, 3) = 1;
  EXPECT_NEAR(smoothness(s, centre), -8.0 / 18.0, 1e-12);
  // A lasso without interior pixels has s = 0.
  EXPECT_DOUBLE_EQ(smoothness(block(7, 7, 1, 1, 2, 5), centre), 0.0);
}

TEST(Response, R_WeightsTermsAndChecksNmin) {
  const auto s = block(7, 7, 1, 1, 5, 5);  // 25 pixels, N_min = 22.5
  auto c = s;
  c(3, 3) = 0;  // 24 pixels
  const Response r = response(s, c);
  const double expected_r = (24.0 * 49 - 25.0 * 24) / std::sqrt((25.0 * 49 - 625) * (24.0 * 49 - 576));
  EXPECT_NEAR(r.r, expected_r, 1e-12);
  EXPECT_NEAR(r.s, -8.0 / 18.0, 1e-12);
  EXPECT_NEAR(r.R, 0.7 * expected_r + 0.3 * (-8.0 / 18.0), 1e-12);
  EXPECT_EQ(r.N_c, 24);
  EXPECT_DOUBLE_EQ(r.N_min, 22.5);
  EXPECT_TRUE(r.feasible());
  const Response small = response(s, block(7, 7, 1, 1, 5, 4));  // 20 < 22.5
  EXPECT_FALSE(small.feasible());
  ResponseParams p;
  p.w_r = 1.0;
  EXPECT_NEAR(response(s, c, p).R, expected_r, 1e-12);
}

TEST(Response, DominantComponent_MostLassoPixelsWins) {
  // Two components of I_f: A covers 3 lasso pixels, B (larger overall) covers 2.
  Image<std::uint8_t> f(10, 3, 0), s(10, 3, 0);
  for (int x = 0; x < 3; ++x) f(x, 0) = 1;   // A
  for (int x = 5; x < 10; ++x) f(x, 2) = 1;  // B
  for (int x = 0; x < 7; ++x) s(x, 0) = 1;  // A: 3 votes (x = 0..2)
  for (int x = 1; x < 7; ++x) s(x, 2) = 1;  // B: 2 votes (x = 5, 6)
  const auto c = dominant_component(f, s);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 10; ++x) EXPECT_EQ(c(x, y), y == 0 && x < 3 ? 1 : 0) << x << "," << y;
  EXPECT_EQ(dominant_component(Image<std::uint8_t>(10, 3, 0), s).pixels, Image<std::uint8_t>(10, 3, 0).pixels);
}

TEST(ResponseEvaluator, EqualsStandaloneTermsOnRandomImages) {
  std::mt19937 rng(11);
  std::bernoulli_distribution on(0.6);
  const auto s = block(48, 40, 8, 6, 37, 30);
  ResponseEvaluator ev(s, {});
  for (int trial = 0; trial < 20; ++trial) {
    Image<std::uint8_t> f(48, 40);
    for (auto& v : f.pixels) v = on(rng);
    const Response fast = ev.evaluate(f);
    const Response slow = response(s, dominant_component(f, s));
    EXPECT_NEAR(fast.r, slow.r, 1e-12);
    EXPECT_NEAR(fast.s, slow.s, 1e-12);
    EXPECT_NEAR(fast.R, slow.R, 1e-12);
    EXPECT_EQ(fast.N_c, slow.N_c);
    EXPECT_DOUBLE_EQ(fast.N_min, slow.N_min);
  }
}

TEST(ResponseEvaluator, OnAStack_IsTheLassoSliceOfTheDominant3DComponent) {
  // Random stacks of 5 slices, the lasso on slice 3: the evaluator's R equals response() of
  // the lasso slice's cross-section of the 26-connected component (scipy's numbering,
  // imgproc::label_components) with the most lasso votes.
  std::mt19937 rng(12);
  std::bernoulli_distribution on(0.35);
  const auto s = block(30, 20, 5, 4, 22, 15);
  ResponseEvaluator ev(s, {}, imgproc::Connectivity::c8, 5, 3);
  Grid g;
  g.dims = {30, 20, 5};
  for (int trial = 0; trial < 20; ++trial) {
    Volume<std::uint8_t> f(g);
    for (auto& v : f.values()) v = on(rng);
    const Response fast = ev.evaluate(f.values().data());
    std::int32_t count = 0;
    const Volume<std::int32_t> labels = imgproc::label_components(f.view(), imgproc::Connectivity::c26, &count);
    std::vector<std::int64_t> votes(static_cast<std::size_t>(count) + 1, 0);
    for (int y = 0; y < 20; ++y)
      for (int x = 0; x < 30; ++x)
        if (s(x, y)) ++votes[static_cast<std::size_t>(labels(x, y, 3))];
    std::int32_t best = 0;  // ties: the lower label
    std::int64_t best_votes = 0;
    for (std::int32_t l = 1; l <= count; ++l)
      if (votes[static_cast<std::size_t>(l)] > best_votes) {
        best = l;
        best_votes = votes[static_cast<std::size_t>(l)];
      }
    Image<std::uint8_t> I_c(30, 20, 0);
    for (int y = 0; y < 20; ++y)
      for (int x = 0; x < 30; ++x) I_c(x, y) = best > 0 && labels(x, y, 3) == best;
    const Response slow = response(s, I_c);
    EXPECT_NEAR(fast.r, slow.r, 1e-12);
    EXPECT_NEAR(fast.s, slow.s, 1e-12);
    EXPECT_NEAR(fast.R, slow.R, 1e-12);
    EXPECT_EQ(fast.N_c, slow.N_c);
  }
  EXPECT_THROW(ResponseEvaluator(s, {}, imgproc::Connectivity::c8, 5, 5), ArgumentError);
  EXPECT_THROW(ResponseEvaluator(s, {}, imgproc::Connectivity::c8, 0, 0), ArgumentError);
}

TEST(Response, SizeMismatchAndBadWeights_Throw) {
  EXPECT_THROW(correlation(block(4, 4, 0, 0, 1, 1), block(5, 4, 0, 0, 1, 1)), ArgumentError);
  ResponseParams p;
  p.w_r = 1.5;
  EXPECT_THROW(ResponseEvaluator(block(4, 4, 0, 0, 1, 1), p), ArgumentError);
}
