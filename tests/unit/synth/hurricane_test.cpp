#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "mvtf/imgproc/connected_components.hpp"
#include "mvtf/synth/synth.hpp"

namespace mvtf::synth {
namespace {

enum : Label { kEye = 1, kEyewall = 2, kBands = 3 };

Dataset make(bool noise, std::uint64_t seed = 1) {
  SynthOptions o;
  o.size = {96, 96, 24};
  o.noise = noise;
  o.seed = seed;
  return make_hurricane(o);
}

// Generated once and shared by the tests that only read them.
const Dataset& noisy() {
  static const Dataset d = make(true);
  return d;
}
const Dataset& clean() {
  static const Dataset d = make(false);
  return d;
}

// Azimuthal means of `v` at level k in rings of 1/per_spacing grid spacings around the
// storm centre of that level; ring b covers radii [b, b+1) * dr (NaN where empty). The
// centre is the centroid of the pressure deficit over the voxels within 10 hPa of the
// minimum (the pressure field is axially symmetric, so this is sub-voxel accurate).
std::vector<double> radial_profile(const Dataset& d, const std::string& name, std::int64_t k, int per_spacing,
                                   double& dr) {
  const auto& p = *d.attributes["pressure"].volume;
  const auto& v = *d.attributes[name].volume;
  const Grid& g = d.attributes.grid();
  float p_min = p(0, 0, k);
  for (std::int64_t y = 0; y < g.dims[1]; ++y)
    for (std::int64_t x = 0; x < g.dims[0]; ++x) p_min = std::min(p_min, p(x, y, k));
  double cx = 0, cy = 0, w = 0;
  for (std::int64_t y = 0; y < g.dims[1]; ++y)
    for (std::int64_t x = 0; x < g.dims[0]; ++x)
      if (const double deficit = p_min + 10.0 - p(x, y, k); deficit > 0) {
        cx += deficit * static_cast<double>(x);
        cy += deficit * static_cast<double>(y);
        w += deficit;
      }
  cx /= w;
  cy /= w;
  dr = g.spacing[0] / per_spacing;
  std::vector<double> sum(static_cast<std::size_t>(40 * per_spacing), 0), n(sum.size(), 0);
  for (std::int64_t y = 0; y < g.dims[1]; ++y)
    for (std::int64_t x = 0; x < g.dims[0]; ++x) {
      const auto b = static_cast<std::size_t>(per_spacing * std::hypot(double(x) - cx, double(y) - cy));
      if (b >= sum.size()) continue;
      sum[b] += v(x, y, k);
      n[b] += 1;
    }
  for (std::size_t b = 0; b < sum.size(); ++b) sum[b] = n[b] > 0 ? sum[b] / n[b] : std::nan("");
  return sum;
}

TEST(Hurricane, Attributes_NamesUnitsAndPressureContext) {
  const Dataset& d = noisy();
  EXPECT_EQ(d.attributes.names(),
            (std::vector<std::string>{"pressure", "temperature", "QVAPOR", "QCLOUD", "wind_speed"}));
  EXPECT_EQ(d.attributes.context_index(), 0u);
  EXPECT_EQ(d.attributes.grid().spacing, (Vec3{6.25, 6.25, 0.75}));
  EXPECT_EQ(d.labels->present_ids(), (std::vector<Label>{kEye, kEyewall, kBands}));
  const Range p = d.attributes["pressure"].range;
  EXPECT_GT(p.min, 50.0f);  // hPa: ~100 at 18 km, ~945 in the eye at the surface
  EXPECT_LT(p.max, 1015.0f);
}

TEST(Hurricane, Wind_MaximumAtTheEyewallRadius_CalmEye) {
  const Dataset& d = clean();
  for (std::int64_t k : {1, 4, 8}) {  // z = 1.1, 3.4, 6.4 km
    double dr = 0;
    const auto w = radial_profile(d, "wind_speed", k, 2, dr);
    const double z = (static_cast<double>(k) + 0.5) * 0.75;
    const double rmw = kHurricaneRmwSurface * (1 + 0.35 * z / 16);
    std::size_t peak = 0;
    for (std::size_t b = 0; b < w.size(); ++b)
      if (w[b] > w[peak] || std::isnan(w[peak])) peak = b;
    EXPECT_NEAR((static_cast<double>(peak) + 0.5) * dr, rmw, 1.5 * dr) << "level " << k;
    for (std::size_t b = 0; (b + 1) * dr < 0.25 * rmw; ++b)  // calm eye
      if (!std::isnan(w[b])) {
        EXPECT_LT(w[b], 0.4 * w[peak]) << "level " << k << " ring " << b;
      }
  }
}

TEST(Hurricane, Pressure_LowestInTheEye_RisingOutward) {
  const Dataset& d = clean();
  double dr = 0;
  const auto p = radial_profile(d, "pressure", 0, 1, dr);
  for (std::size_t b = 1; b < p.size(); ++b) EXPECT_GT(p[b], p[b - 1]) << "ring " << b;
  // Level 0 is at 375 m (environment 966 hPa); the deficit there is ~65 hPa at the centre.
  EXPECT_LT(p[0], 910.0);
  EXPECT_GT(p.back() - p[0], 50.0);
}

TEST(Hurricane, Temperature_WarmCoreAloft) {
  const Dataset& d = clean();
  double dr = 0;
  const auto hi = radial_profile(d, "temperature", 12, 1, dr);  // z = 9.4 km
  const auto lo = radial_profile(d, "temperature", 0, 1, dr);
  EXPECT_GT(hi[0] - hi[35], 7.0);  // centre against 220 km out
  EXPECT_LT(lo[0] - lo[35], 2.0);
}

TEST(Hurricane, Cloud_ClearEye_CloudyEyewallAndBands) {
  const Dataset& d = noisy();
  const auto& q = *d.attributes["QCLOUD"].volume;
  const auto& l = d.labels->voxels();
  std::vector<double> sum(4, 0), n(4, 0);
  for (std::int64_t i = 0; i < q.size(); ++i) {
    sum[l[i]] += q[i];
    n[l[i]] += 1;
  }
  for (int c = 0; c < 4; ++c) sum[c] /= n[c];
  EXPECT_LT(sum[kEye], 0.1 * sum[kEyewall]);
  EXPECT_GT(sum[kBands], 3 * sum[0]);
  EXPECT_GT(sum[kEyewall], sum[kBands]);
}

// The rain bands are three separate spirals, not one body: a single region-growing seed
// reaches one of them, so one-seed extraction is bounded by 2 max / (max + all) — 0.560 at
// the default size (docs/sampling.md quotes these numbers).
TEST(Hurricane, RainBands_ThreeSeparateBodies_OneSeedBound) {
  const Dataset d = make_hurricane({});
  const auto& l = d.labels->voxels();
  Volume<std::uint8_t> bands(l.grid());
  for (std::int64_t i = 0; i < l.size(); ++i) bands[i] = l[i] == kBands;
  std::int32_t count = 0;
  const Volume<std::int32_t> cc = imgproc::label_components(bands.view(), imgproc::Connectivity::c26, &count);
  ASSERT_EQ(count, 3);
  std::vector<std::int64_t> sizes(4, 0);
  for (std::int64_t i = 0; i < cc.size(); ++i) ++sizes[static_cast<std::size_t>(cc[i])];
  std::sort(sizes.begin() + 1, sizes.end());
  const std::int64_t all = sizes[1] + sizes[2] + sizes[3];
  EXPECT_EQ(all, 22206);
  EXPECT_NEAR(2.0 * static_cast<double>(sizes[3]) / static_cast<double>(sizes[3] + all), 0.560, 5e-4);
}

TEST(Hurricane, SameSeed_SameBytes_DifferentSeed_Different) {
  const Dataset a = make(true, 2), b = make(true, 2), c = make(true, 3);
  EXPECT_EQ(a.attributes["QVAPOR"].volume->values(), b.attributes["QVAPOR"].volume->values());
  EXPECT_NE(a.attributes["QVAPOR"].volume->values(), c.attributes["QVAPOR"].volume->values());
}

}  // namespace
}  // namespace mvtf::synth
