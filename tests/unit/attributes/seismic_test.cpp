#include "mvtf/attributes/seismic.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace mvtf::attributes {
namespace {

Grid grid_of(std::int64_t nx, std::int64_t ny, std::int64_t nz) {
  Grid g;
  g.dims = {nx, ny, nz};
  return g;
}

double wrap(double a) { return a - 2 * std::numbers::pi * std::floor((a + std::numbers::pi) / (2 * std::numbers::pi)); }

// A Gaussian-windowed cosine, negligible at both ends: its analytic signal is the window
// times exp(i(wt + phi)) (the negative-frequency leakage is ~exp(-(sigma w)^2 / 4), here
// below 1e-20), so the envelope is the window and the phase is linear.
void expect_burst(std::int64_t n, double period, double sigma, double phi) {
  Volume<float> u(grid_of(1, 1, n)), env(u.grid()), ph(u.grid());
  const double w = 2 * std::numbers::pi / period, c = 0.5 * static_cast<double>(n - 1);
  auto window = [&](double t) { return std::exp(-((t - c) / sigma) * ((t - c) / sigma)); };
  for (std::int64_t t = 0; t < n; ++t) u(0, 0, t) = static_cast<float>(window(t) * std::cos(w * t + phi));
  hilbert_envelope_phase(u.view(), env.view(), ph.view());
  for (std::int64_t t = 0; t < n; ++t) {
    EXPECT_NEAR(env(0, 0, t), window(t), 1e-5) << "n " << n << " t " << t;
    if (window(t) > 0.1) {
      EXPECT_NEAR(wrap(ph(0, 0, t) - (w * t + phi)), 0.0, 1e-4) << "n " << n << " t " << t;
    }
  }
}

TEST(HilbertEnvelopePhase, CosineBurst_EnvelopeIsTheWindow_PhaseLinear) {
  expect_burst(128, 8, 20, 0.3);
  expect_burst(101, 7, 16, -1.0);  // odd length
}

// The ends of a trace are not neighbours: an event at the top leaves the bottom quiet.
// Without the padding (periodic trace) the last sample's envelope would be 0.211.
TEST(HilbertEnvelopePhase, EventAtTheTop_DoesNotWrapToTheBottom) {
  const std::int64_t n = 64;
  Volume<float> u(grid_of(1, 1, n)), env(u.grid()), ph(u.grid());
  u(0, 0, 2) = 1;
  hilbert_envelope_phase(u.view(), env.view(), ph.view());
  EXPECT_NEAR(env(0, 0, 2), 1.0, 1e-6);
  for (std::int64_t t = 40; t < n; ++t) EXPECT_LT(env(0, 0, t), 0.012) << t;
  EXPECT_NEAR(env(0, 0, n - 1), 0.0011526, 1e-6);  // scipy.signal.hilbert(u, 128)[63]
}

TEST(HilbertEnvelopePhase, ZeroTrace_ZeroEnvelope) {
  Volume<float> u(grid_of(2, 1, 8)), env(u.grid()), ph(u.grid());
  hilbert_envelope_phase(u.view(), env.view(), ph.view());
  for (std::int64_t i = 0; i < env.size(); ++i) EXPECT_EQ(env[i], 0.0f);
}

TEST(HilbertEnvelopePhase, RandomTraces_EnvelopeAtLeastAbs_RealPartIsTheTrace) {
  Volume<float> u(grid_of(3, 4, 50)), env(u.grid()), ph(u.grid());
  std::mt19937 rng(3);
  std::normal_distribution<float> g;
  for (auto& v : u.values()) v = g(rng);
  hilbert_envelope_phase(u.view(), env.view(), ph.view());
  for (std::int64_t i = 0; i < u.size(); ++i) {
    ASSERT_GE(env[i], std::abs(u[i]));
    EXPECT_NEAR(env[i] * std::cos(ph[i]), u[i], 1e-5);  // Re a = u
  }
}

TEST(HilbertEnvelopePhase, ShortTraces_MatchScipySignalHilbert) {
  // Reference: numpy.abs / numpy.angle of scipy.signal.hilbert(u, N)[:n] (scipy 1.10), N = 16
  // for n = 8 and n = 7 (the smallest 5-smooth multiple of 4 >= 2n).
  const std::vector<std::vector<double>> trace = {{1, 2, 0, -1, 3, 0.5, -2, 1}, {1, 2, 0, -1, 3, 0.5, -2}};
  const std::vector<std::vector<double>> envelope = {
      {1.51372700, 2.01366979, 1.70819212, 1.65922952, 3.09368008, 3.26413185, 2.02773673, 1.20411672},
      {1.49515130, 2.01366979, 1.79171445, 1.65922952, 3.05338558, 3.26413185, 2.02151935}};
  const std::vector<std::vector<double>> phase = {
      {-0.84915052, 0.11658635, 1.57079633, -2.21766341, -0.24671922, 1.41701079, -2.97600303, -0.59081983},
      {-0.83816431, 0.11658635, 1.57079633, -2.21766341, -0.18727119, 1.41701079, 2.99555103}};
  for (std::size_t c = 0; c < trace.size(); ++c) {
    const auto n = static_cast<std::int64_t>(trace[c].size());
    Volume<float> u(grid_of(1, 1, n)), env(u.grid()), ph(u.grid());
    for (std::int64_t t = 0; t < n; ++t) u[t] = static_cast<float>(trace[c][t]);
    hilbert_envelope_phase(u.view(), env.view(), ph.view());
    for (std::int64_t t = 0; t < n; ++t) {
      EXPECT_NEAR(env[t], envelope[c][t], 1e-6) << "trace " << c << " t " << t;
      EXPECT_NEAR(ph[t], phase[c][t], 1e-6) << "trace " << c << " t " << t;
    }
  }
}

TEST(HilbertEnvelopePhase, GridMismatch_ThrowsArgumentError) {
  Volume<float> u(grid_of(2, 2, 8)), env(grid_of(2, 2, 7)), ph(u.grid());
  EXPECT_THROW(hilbert_envelope_phase(u.view(), env.view(), ph.view()), ArgumentError);
}

TEST(Semblance, IdenticalTraces_One) {
  Volume<float> u(grid_of(5, 4, 30)), s(u.grid());
  std::mt19937 rng(1);
  std::normal_distribution<float> g;
  std::vector<float> trace(30);
  for (auto& v : trace) v = g(rng);
  for (std::int64_t y = 0; y < 4; ++y)
    for (std::int64_t x = 0; x < 5; ++x)
      for (std::int64_t t = 0; t < 30; ++t) u(x, y, t) = trace[t];
  semblance(u.view(), s.view(), 1, 3);
  for (float v : s.values()) EXPECT_NEAR(v, 1.0, 1e-6);
}

TEST(Semblance, HandComputedTwoTraces) {
  Volume<float> u(grid_of(2, 1, 2)), s(u.grid());
  u(0, 0, 0) = 1;
  u(1, 0, 0) = 3;
  u(0, 0, 1) = 2;
  u(1, 0, 1) = -2;
  semblance(u.view(), s.view(), 1, 0);
  EXPECT_NEAR(s(0, 0, 0), 16.0 / 20.0, 1e-6);  // (1+3)^2 / (2 (1+9))
  EXPECT_NEAR(s(1, 0, 1), 0.0, 1e-6);          // opposite polarity
  semblance(u.view(), s.view(), 1, 1);
  EXPECT_NEAR(s(0, 0, 0), (16.0 + 0.0) / (2 * (10.0 + 8.0)), 1e-6);
  semblance(u.view(), s.view(), 0, 0);  // one trace: always coherent
  for (float v : s.values()) EXPECT_NEAR(v, 1.0, 1e-6);
}

TEST(Semblance, RandomTraces_NearOneOverJ) {
  Volume<float> u(grid_of(24, 24, 64)), s(u.grid());
  std::mt19937 rng(2);
  std::normal_distribution<float> g;
  for (auto& v : u.values()) v = g(rng);
  semblance(u.view(), s.view(), 1, 4);
  double mean = 0;
  for (float v : s.values()) mean += v / static_cast<double>(s.size());
  EXPECT_GT(mean, 0.08);  // ~1/9 for 9 independent traces
  EXPECT_LT(mean, 0.16);
}

TEST(Semblance, NoEnergy_One_NegativeWindow_Throws) {
  Volume<float> u(grid_of(3, 3, 4)), s(u.grid());
  semblance(u.view(), s.view());
  for (float v : s.values()) EXPECT_EQ(v, 1.0f);
  try {
    semblance(u.view(), s.view(), -1, 2);
    FAIL() << "no error";
  } catch (const ArgumentError& e) {
    EXPECT_EQ(e.field(), "half_traces");
  }
}

TEST(PhaseEntropy, ConstantPhase_Zero) {
  Volume<float> p(grid_of(6, 5, 7), 0.7f), e(p.grid());
  phase_entropy(p.view(), e.view(), 16, 2, 1);
  for (float v : e.values()) EXPECT_NEAR(v, 0.0, 1e-9);
}

TEST(PhaseEntropy, HandComputedHistograms) {
  // Bins of width pi over [-pi, pi): -3, -1 in bin 0; 1, 3 in bin 1.
  Volume<float> p(grid_of(4, 1, 1)), e(p.grid());
  p(0, 0, 0) = -3;
  p(1, 0, 0) = -1;
  p(2, 0, 0) = 1;
  p(3, 0, 0) = 3;
  phase_entropy(p.view(), e.view(), 2, 2, 0);
  const double h21 = -(2.0 / 3 * std::log(2.0 / 3) + 1.0 / 3 * std::log(1.0 / 3)) / std::log(2.0);
  EXPECT_NEAR(e(0, 0, 0), h21, 1e-6);  // window x 0..2: {2, 1}
  EXPECT_NEAR(e(1, 0, 0), 1.0, 1e-6);  // window x 0..3: {2, 2}
  EXPECT_NEAR(e(2, 0, 0), 1.0, 1e-6);
  EXPECT_NEAR(e(3, 0, 0), h21, 1e-6);  // window x 1..3: {1, 2}
}

TEST(PhaseEntropy, SlidingWindowMatchesDirectCount) {
  Volume<float> p(grid_of(7, 6, 40)), e(p.grid());
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> g(-4, 4);  // beyond +-pi: wrapped
  for (auto& v : p.values()) v = g(rng);
  const int bins = 8, h = 1, hs = 3;
  phase_entropy(p.view(), e.view(), bins, h, hs);
  for (std::int64_t t = 0; t < 40; t += 7)
    for (std::int64_t y = 0; y < 6; ++y)
      for (std::int64_t x = 0; x < 7; ++x) {
        std::vector<double> c(bins, 0);
        double w = 0;
        for (std::int64_t tt = std::max<std::int64_t>(0, t - hs); tt <= std::min<std::int64_t>(39, t + hs); ++tt)
          for (std::int64_t yy = std::max<std::int64_t>(0, y - h); yy <= std::min<std::int64_t>(5, y + h); ++yy)
            for (std::int64_t xx = std::max<std::int64_t>(0, x - h); xx <= std::min<std::int64_t>(6, x + h); ++xx) {
              const double f = (wrap(p(xx, yy, tt)) + std::numbers::pi) / (2 * std::numbers::pi);
              c[std::min(bins - 1, static_cast<int>(f * bins))] += 1;
              w += 1;
            }
        double ent = 0;
        for (double k : c)
          if (k > 0) ent -= k / w * std::log(k / w);
        EXPECT_NEAR(e(x, y, t), ent / std::log(double(bins)), 1e-5) << x << "," << y << "," << t;
      }
}

TEST(PhaseEntropy, NonFinite_NotCounted_BadBins_Throws) {
  Volume<float> p(grid_of(3, 1, 1)), e(p.grid());
  p(0, 0, 0) = 0.5f;
  p(1, 0, 0) = std::numeric_limits<float>::quiet_NaN();
  p(2, 0, 0) = 0.5f;
  phase_entropy(p.view(), e.view(), 4, 1, 0);
  for (float v : e.values()) EXPECT_EQ(v, 0.0f);
  try {
    phase_entropy(p.view(), e.view(), 1);
    FAIL() << "no error";
  } catch (const ArgumentError& e) {
    EXPECT_EQ(e.field(), "bins");
  }
}

}  // namespace
}  // namespace mvtf::attributes
