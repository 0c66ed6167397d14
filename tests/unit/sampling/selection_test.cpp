#include "mvtf/sampling/selection.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "mvtf/core/error.hpp"

namespace mvtf {
namespace {

// A disc of constant value 200 (radius 30 around (64, 64)) on a background of 50 with
// Gaussian noise (σ = 8), values on the 8-bit scale.
Image<float> noisy_disc(Image<std::uint8_t>* inside = nullptr) {
  Image<float> im(128, 128);
  if (inside) *inside = Image<std::uint8_t>(128, 128);
  std::mt19937_64 rng(4);
  std::normal_distribution<float> noise(0, 8);
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x) {
      const bool in = (x - 64) * (x - 64) + (y - 64) * (y - 64) <= 30 * 30;
      im(x, y) = in ? 200.0f : 50.0f + noise(rng);
      if (inside) (*inside)(x, y) = in;
    }
  return im;
}

std::int64_t count(const Image<std::uint8_t>& m) {
  std::int64_t n = 0;
  for (auto v : m.pixels) n += v != 0;
  return n;
}

TEST(MagicWand, NoisyDisc_StaysInsideAndFillsItGivenTime) {
  Image<std::uint8_t> inside;
  const Image<float> im = noisy_disc(&inside);
  const std::vector<imgproc::Pixel> stroke = {{58, 64}, {70, 64}};
  MagicWandParams p;
  p.iterations = 3000;
  const auto sel = magic_wand(im, Range{0, 255}, stroke, p);
  std::int64_t outside = 0, covered = 0;
  for (std::size_t i = 0; i < sel.pixels.size(); ++i) {
    outside += sel.pixels[i] && !inside.pixels[i];
    covered += sel.pixels[i] && inside.pixels[i];
  }
  EXPECT_EQ(outside, 0);
  EXPECT_EQ(covered, count(inside));  // the whole disc, nothing else
}

TEST(MagicWand, DefaultIterations_GrowBeyondTheBrushButNotTheDisc) {
  Image<std::uint8_t> inside;
  const Image<float> im = noisy_disc(&inside);
  const std::vector<imgproc::Pixel> stroke = {{58, 64}, {70, 64}};
  const MagicWandParams p;  // T = 100
  const auto sel = magic_wand(im, Range{0, 255}, stroke, p);
  const auto brush = brush_selection(stroke, p.brush_radius, 128, 128);
  EXPECT_GT(count(sel), 5 * count(brush));
  for (std::size_t i = 0; i < sel.pixels.size(); ++i) EXPECT_FALSE(sel.pixels[i] && !inside.pixels[i]);
  // Seeds are sources: the density is 1 on the brush and falls with distance.
  const auto d = magic_wand_density(im, Range{0, 255}, stroke, p);
  EXPECT_FLOAT_EQ(d(64, 64), 1.0f);
  EXPECT_GT(d(64, 72), d(64, 80));
  EXPECT_GT(d(64, 80), 0.0f);
}

TEST(MagicWand, StrongEdge_IsNotCrossed) {
  // A constant field split by a one-pixel wall of high values at x = 40.
  Image<float> im(80, 40, 100.0f);
  for (int y = 0; y < 40; ++y) im(40, y) = 250.0f;
  MagicWandParams p;
  p.iterations = 2000;
  const auto sel = magic_wand(im, Range{0, 255}, {{20, 20}}, p);
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 40; ++x) EXPECT_TRUE(sel(x, y)) << x << "," << y;
    for (int x = 40; x < 80; ++x) EXPECT_FALSE(sel(x, y)) << x << "," << y;
  }
}

TEST(MagicWand, WeakEdge_IsCrossedWhenKIsLarge) {
  Image<float> im(60, 20, 100.0f);
  for (int y = 0; y < 20; ++y)
    for (int x = 30; x < 60; ++x) im(x, y) = 110.0f;  // a step of 10 on the 8-bit scale
  MagicWandParams p;
  p.iterations = 1500;
  p.K = 100;
  EXPECT_TRUE(magic_wand(im, Range{0, 255}, {{10, 10}}, p)(50, 10));
  p.K = 1;  // a step of 10 stops it
  EXPECT_FALSE(magic_wand(im, Range{0, 255}, {{10, 10}}, p)(50, 10));
}

// Eq. 4.3 stepped one step at a time over the whole slice in double precision, straight
// from the definition: S(p) += h Σ_q g(|V(q) - V(p)| / |q - p|) (S(q) - S(p)), seeds held
// at 1, no flux across the border.
std::vector<double> reference_wand(const Image<float>& im, const Image<std::uint8_t>& seeds, double K, int T) {
  const int w = im.width, h = im.height;
  std::vector<double> S(static_cast<std::size_t>(w) * h, 0.0);
  for (std::size_t i = 0; i < S.size(); ++i) S[i] = seeds.pixels[i] ? 1.0 : 0.0;
  for (int t = 0; t < T; ++t) {
    std::vector<double> next = S;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t p = static_cast<std::size_t>(y) * w + x;
        if (seeds.pixels[p]) continue;
        double flux = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int qx = x + dx, qy = y + dy;
            if ((dx == 0 && dy == 0) || qx < 0 || qy < 0 || qx >= w || qy >= h) continue;
            const double s = (static_cast<double>(im(qx, qy)) - im(x, y)) / std::sqrt(double(dx * dx + dy * dy));
            flux += std::exp(-s * s / (K * K)) * (S[static_cast<std::size_t>(qy) * w + qx] - S[p]);
          }
        next[p] = S[p] + flux / 9;
      }
    S.swap(next);
  }
  return S;
}

// The time-blocked, banded steps give eq. 4.3's density: a stroke across the whole slice
// (every band in play from the first step; enough work for the bands to run in
// parallel), a T that is no multiple of the block length, a slice taller than several
// bands; and a short stroke (serial, the box growing).
TEST(MagicWand, BlockedSteps_EqualEquation43SteppedOneByOne) {
  Image<float> im(180, 200);
  std::mt19937_64 rng(11);
  std::normal_distribution<float> noise(0, 20);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) im(x, y) = ((x / 15 + y / 25) % 2 ? 180.0f : 60.0f) + noise(rng);
  const std::vector<imgproc::Pixel> stroke = {{3, 2}, {175, 195}, {45, 100}};
  MagicWandParams p;
  p.iterations = 37;
  const Image<float> d = magic_wand_density(im, Range{0, 255}, stroke, p);
  const std::vector<double> ref = reference_wand(im, brush_selection(stroke, p.brush_radius, 180, 200), p.K, 37);
  double worst = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) worst = std::max(worst, std::abs(d.pixels[i] - ref[i]));
  EXPECT_LT(worst, 1e-5);
  // A short stroke: the diffusion reaches only part of the slice, the rest stays 0.
  const Image<float> d2 = magic_wand_density(im, Range{0, 255}, {{45, 20}}, p);
  const std::vector<double> ref2 = reference_wand(im, brush_selection({{45, 20}}, 2, 180, 200), p.K, 37);
  worst = 0;
  for (std::size_t i = 0; i < ref2.size(); ++i) worst = std::max(worst, std::abs(d2.pixels[i] - ref2[i]));
  EXPECT_LT(worst, 1e-5);
  EXPECT_EQ(d2(45, 20 + 2 + 37 + 1), 0.0f);  // beyond T steps of the brush
}

TEST(MagicWand, BadParameters_Throw) {
  const Image<float> im(8, 8, 1.0f);
  EXPECT_THROW(magic_wand(im, Range{0, 1}, {}, {}), ArgumentError);
  EXPECT_THROW(magic_wand(im, Range{0, 1}, {{20, 20}}, {}), ArgumentError);
  MagicWandParams p;
  p.K = 0;
  EXPECT_THROW(magic_wand(im, Range{0, 1}, {{2, 2}}, p), ArgumentError);
  p = {};
  p.v = 2;
  EXPECT_THROW(magic_wand(im, Range{0, 1}, {{2, 2}}, p), ArgumentError);
}

TEST(Selection, Modes_NewAddRemove) {
  Image<std::uint8_t> a(4, 1), b(4, 1);
  a.pixels = {1, 1, 0, 0};
  b.pixels = {0, 1, 1, 0};
  Image<std::uint8_t> t = a;
  combine_selection(t, b, SelectionMode::add);
  EXPECT_EQ(t.pixels, (std::vector<std::uint8_t>{1, 1, 1, 0}));
  t = a;
  combine_selection(t, b, SelectionMode::remove);
  EXPECT_EQ(t.pixels, (std::vector<std::uint8_t>{1, 0, 0, 0}));
  t = a;
  combine_selection(t, b, SelectionMode::replace);
  EXPECT_EQ(t.pixels, b.pixels);
  Image<std::uint8_t> empty;
  combine_selection(empty, b, SelectionMode::add);
  EXPECT_EQ(empty.pixels, b.pixels);
  Image<std::uint8_t> other(3, 1);
  EXPECT_THROW(combine_selection(other, b, SelectionMode::add), ArgumentError);
  EXPECT_EQ(parse_selection_mode("NEW"), SelectionMode::replace);
  EXPECT_EQ(parse_selection_mode("remove"), SelectionMode::remove);
  EXPECT_THROW(parse_selection_mode("xor"), ArgumentError);
}

TEST(Selection, Lasso_SquareSelectsItsPixels) {
  const auto m = lasso_selection({{2, 2}, {5, 2}, {5, 4}, {2, 4}}, 8, 8);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) EXPECT_EQ(m(x, y) != 0, x >= 2 && x <= 5 && y >= 2 && y <= 4) << x << "," << y;
  EXPECT_THROW(lasso_selection({{1, 1}, {2, 2}}, 8, 8), ArgumentError);
}

TEST(Selection, Brush_DiscAroundSegment) {
  const auto m = brush_selection({{2, 5}, {8, 5}}, 1, 12, 10);
  EXPECT_EQ(count(m), 7 + 2 * 7 + 2);  // the segment's 7 pixels, the rows above and below, the two ends
  EXPECT_TRUE(m(1, 5));
  EXPECT_TRUE(m(9, 5));
  EXPECT_FALSE(m(1, 4));
}

}  // namespace
}  // namespace mvtf
