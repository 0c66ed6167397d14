// The default method (evidence tuning, leak control, holes) against the reference on the
// four ways real volumes broke the reference (issue: GuideME on real volumes), each made
// small and exact: a partial-volume rim that contaminates f0, a feature at the edge of a
// skull-stripped brain, a leak through a thin neck, a core whose necrosis has CSF's values.
// The stand-in clicks 12 anchors on the truth's outline without snapping.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "mvtf/core/error.hpp"
#include "mvtf/guideme/evaluate.hpp"
#include "mvtf/guideme/evidence.hpp"
#include "mvtf/guideme/guideme.hpp"
#include "mvtf/imgproc/morphology.hpp"

using namespace mvtf;
using namespace mvtf::guideme;

namespace {

constexpr std::int64_t kN = 48;

struct Scene {
  MultiVolume mv;
  LabelVolume truth;
};

// `value(x, y, z)` and `label(x, y, z)` on a 48^3 grid, box-blurred once (partial volume:
// the 3 x 3 x 3 mean; not with `blur` false) plus uniform noise of +-3.
template <class V, class L>
Scene make(V value, L label, bool blur = true) {
  Grid g;
  g.dims = {kN, kN, kN};
  Volume<float> sharp(g), t(g);
  LabelVolume truth(g);
  for (std::int64_t z = 0; z < kN; ++z)
    for (std::int64_t y = 0; y < kN; ++y)
      for (std::int64_t x = 0; x < kN; ++x) {
        sharp(x, y, z) = static_cast<float>(value(double(x), double(y), double(z)));
        truth.voxels()(x, y, z) = label(double(x), double(y), double(z)) ? 1 : 0;
      }
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> noise(-3, 3);
  for (std::int64_t z = 0; z < kN; ++z)
    for (std::int64_t y = 0; y < kN; ++y)
      for (std::int64_t x = 0; x < kN; ++x) {
        double sum = 0;
        int n = 0;
        const int k = blur ? 1 : 0;
        for (int dz = -k; dz <= k; ++dz)
          for (int dy = -k; dy <= k; ++dy)
            for (int dx = -k; dx <= k; ++dx) {
              const std::int64_t u = x + dx, v = y + dy, w = z + dz;
              if (u < 0 || v < 0 || w < 0 || u >= kN || v >= kN || w >= kN) continue;
              sum += sharp(u, v, w);
              ++n;
            }
        t(x, y, z) = static_cast<float>(sum / n) + noise(rng);
      }
  Scene s;
  s.mv.add("T", std::move(t));
  s.truth = std::move(truth);
  return s;
}

double r_of(double x, double y, double z, double cx, double cy, double cz) { return std::hypot(x - cx, y - cy, z - cz); }

std::int64_t ones(const Volume<std::uint8_t>& v) {
  return std::count_if(v.values().begin(), v.values().end(), [](std::uint8_t x) { return x != 0; });
}

EvalResult run(const Scene& s, bool reference) {
  GuideMeInput in;
  in.axis = Axis::Z;
  in.index = largest_label_slice(s.truth, {1}, Axis::Z);
  in.boundary = {"T"};
  GuideMeParams p;
  p.reference = reference;
  AnchorPlacement a;
  a.snap_radius = 0;
  return evaluate_guideme(s.mv, s.truth, {1}, in, a, p);
}

// The default reaches `at_least`; the reference stays below `reference_below` (where the
// scene reproduces its failure) or below the default.
void expect_default_beats_reference(const Scene& s, double at_least, double reference_below) {
  const EvalResult d = run(s, false), r = run(s, true);
  std::printf("[ robust ] default %.4f (%lld voxels), reference %.4f (%lld voxels)\n", d.dice(),
              static_cast<long long>(d.run.extraction.voxels), r.dice(), static_cast<long long>(r.run.extraction.voxels));
  EXPECT_GE(d.dice(), at_least);
  EXPECT_LT(r.dice(), reference_below);
  EXPECT_LT(r.dice(), d.dice());
}

}  // namespace

// 1. A bright feature (200) in brain (100) behind a thin dark sulcus (20): the lasso's
// partial-volume rim holds every value from 20 to 200, so f0 spans the brain's too. Here
// the reference's greedy drops still recover (0.768; on real MRI they did not): the scene
// does not reproduce the failure, it pins that the default is no worse (0.813).
TEST(RobustGuideMe, ContaminatedF0_TheBandKeepsTheBrainOut) {
  const auto feature = [](double x, double y, double z) { return r_of(x, y, z, 24, 24, 24) <= 7; };
  const Scene s = make(
      [&](double x, double y, double z) {
        const double r = r_of(x, y, z, 24, 24, 24);
        return r <= 7 ? 200 : r <= 8.5 ? 20 : r_of(x, y, z, 24, 24, 24) <= 23 ? 100 : 0;
      },
      feature);
  expect_default_beats_reference(s, 0.80, 1.0);
}

// 2. The feature touches the edge of a skull-stripped brain (zero outside x < 30): the lasso
// takes in background, f0 starts at bin 0. As in 1, the reference recovers here (0.830);
// the default 0.877.
TEST(RobustGuideMe, FeatureAtTheBrainsEdge_BackgroundIsNegativeEvidence) {
  const auto feature = [](double x, double y, double z) { return x < 30 && r_of(x, y, z, 26, 24, 24) <= 7; };
  const Scene s = make([&](double x, double y, double z) { return x >= 30 ? 0 : feature(x, y, z) ? 200 : 100; }, feature);
  expect_default_beats_reference(s, 0.85, 1.0);
}

// 3. A good TF, but the feature (r 7) joins a larger body of the same values (r 10) through
// a neck one voxel thick, off the lasso's slice: the dominant component holds both (the
// reference: 0.405, 5593 voxels); the opening cuts the neck (0.998).
TEST(RobustGuideMe, LeakThroughAThinNeck_TheOpeningCutsIt) {
  const auto feature = [](double x, double y, double z) { return r_of(x, y, z, 14, 24, 24) <= 7; };
  const Scene s = make(
      [&](double x, double y, double z) {
        const bool neck = x >= 14 && x <= 34 && y == 24 && z == 28;  // off the lasso's slice
        return feature(x, y, z) || r_of(x, y, z, 34, 24, 24) <= 10 || neck ? 200 : 100;
      },
      feature, false);
  expect_default_beats_reference(s, 0.85, 0.6);
}

// 4. A core: an enhancing rim (200, r 4-8) around a necrosis with CSF's values (20, as a
// ventricle elsewhere has): no interval takes both without the brain (100) between them;
// the lasso says the necrosis is inside, so its hole is filled (0.911; the reference keeps
// the brain: 0.037).
TEST(RobustGuideMe, CoreWithCsfLikeNecrosis_HolesFilled) {
  const auto feature = [](double x, double y, double z) { return r_of(x, y, z, 18, 24, 24) <= 8; };
  const Scene s = make(
      [&](double x, double y, double z) {
        const double r = r_of(x, y, z, 18, 24, 24);
        if (r <= 4) return 20.0;
        if (r <= 8) return 200.0;
        return r_of(x, y, z, 36, 24, 24) <= 5 ? 20.0 : 100.0;
      },
      feature);
  const EvalResult d = run(s, false);
  EXPECT_GT(d.run.extraction.filled_voxels, 0);
  expect_default_beats_reference(s, 0.85, 0.8);
}

// 5. A nested feature: a core (200, r 8) inside its tumour (120, r 12), both cut flat at
// x = 28, where a structure of the core's values begins (200, x >= 28: an enhancing vessel
// or the dura) that the core touches over a disc of radius 6: no neck to cut, and the
// dominant component holds both (0.05, 45 k voxels, warned). With the tumour as the parent the
// feature lies inside it (0.77: the TF, chosen as without a parent, misses part of the core's
// blurred surface); the reference's broader TF does better here (0.91).
TEST(RobustGuideMe, CoreTouchingAStructureOfItsValues_TheParentKeepsItInside) {
  const auto core = [](double x, double y, double z) { return x < 28 && r_of(x, y, z, 22, 24, 24) <= 8; };
  const auto tumour = [](double x, double y, double z) { return x < 28 && r_of(x, y, z, 22, 24, 24) <= 12; };
  const Scene s = make(
      [&](double x, double y, double z) { return core(x, y, z) || x >= 28 ? 200.0 : tumour(x, y, z) ? 120.0 : 60.0; },
      core);
  GuideMeInput in;
  in.axis = Axis::Z;
  in.index = 24;
  in.boundary = {"T"};
  AnchorPlacement a;
  a.snap_radius = 0;
  const EvalResult alone = evaluate_guideme(s.mv, s.truth, {1}, in, a, {});
  GuideMeParams nested;
  auto parent = std::make_shared<Volume<std::uint8_t>>(s.mv.grid());
  for (std::int64_t z = 0; z < kN; ++z)
    for (std::int64_t y = 0; y < kN; ++y)
      for (std::int64_t x = 0; x < kN; ++x) (*parent)(x, y, z) = tumour(double(x), double(y), double(z));
  nested.parent = parent;
  const EvalResult inside = evaluate_guideme(s.mv, s.truth, {1}, in, a, nested);
  std::printf("[ robust ] alone %.4f (%lld voxels), in its parent %.4f (%lld voxels)\n", alone.dice(),
              static_cast<long long>(alone.run.extraction.voxels), inside.dice(),
              static_cast<long long>(inside.run.extraction.voxels));
  EXPECT_LT(alone.dice(), 0.1);
  EXPECT_FALSE(alone.run.warnings.empty());
  EXPECT_GE(inside.dice(), 0.75);
  EXPECT_TRUE(inside.run.warnings.empty());
  EXPECT_EQ(inside.run.extraction.parent_voxels, ones(*parent));
  for (std::int64_t i = 0; i < parent->size(); ++i)
    ASSERT_TRUE(!inside.run.feature[i] || (*parent)[i]) << "voxel " << i << " outside the parent";
  nested.reference = true;  // the reference keeps to the parent too
  const EvalResult ref = evaluate_guideme(s.mv, s.truth, {1}, in, a, nested);
  std::printf("[ robust ] the reference in its parent %.4f\n", ref.dice());
  for (std::int64_t i = 0; i < parent->size(); ++i) ASSERT_TRUE(!ref.run.feature[i] || (*parent)[i]);
}

// A parent the feature cannot lie in: another size, nothing on the lasso's slice, an id
// its label map does not hold; and a result that fills its parent says so.
TEST(RobustGuideMe, BadParents_OneClearErrorEach) {
  const Scene s = make([](double x, double, double) { return x < 24 ? 200.0 : 60.0; },
                       [](double x, double, double) { return x < 24; });
  GuideMeInput in;
  in.axis = Axis::Z;
  in.index = 24;
  in.boundary = {"T"};
  in.anchors = {{4, 4}, {20, 4}, {20, 40}, {4, 40}};
  const auto field_of = [&](const GuideMeParams& p) {
    try {
      (void)run_guideme(s.mv, in, p);
    } catch (const ArgumentError& e) {
      return std::string(e.what());  // "field: message"
    }
    return std::string("no error");
  };
  GuideMeParams p;
  Grid small;
  small.dims = {8, 8, 8};
  p.parent = std::make_shared<Volume<std::uint8_t>>(small, 1);
  EXPECT_EQ(field_of(p).rfind("parent: the parent feature is 8x8x8, the volume 48x48x48", 0), 0u) << field_of(p);
  auto off = std::make_shared<Volume<std::uint8_t>>(s.mv.grid());
  (*off)(10, 10, 3) = 1;
  p.parent = off;
  EXPECT_EQ(field_of(p).rfind("parent: the parent feature has no voxel on z = 24", 0), 0u) << field_of(p);
  Volume<Label> labels(s.mv.grid());
  labels(1, 1, 1) = 3;
  EXPECT_THROW(
      {
        try {
          (void)parent_from_labels(labels, {3, 5}, "--parent");
        } catch (const ArgumentError& e) {
          EXPECT_STREQ(e.what(), "--parent: the parent's label map has no voxel of label 5");
          EXPECT_EQ(e.field(), "--parent");
          throw;
        }
      },
      ArgumentError);
  EXPECT_THROW((void)parent_from_labels(Volume<Label>(s.mv.grid()), {}, "parent"), ArgumentError);
  EXPECT_EQ(ones(*parent_from_labels(labels, {}, "parent")), 1);
  Extraction e;
  e.component = 1;
  e.voxels = 95;
  e.slice_voxels = 10;
  e.parent_voxels = 100;
  const auto w = extraction_warnings(s.mv.grid(), Axis::Z, e, 10);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0], "the feature fills 95 % of its parent: the transfer function does not tell it from the rest of the parent");
}

// The warnings: a result that takes the whole brain says so.
TEST(RobustGuideMe, WholeBrainResult_Warns) {
  Grid g;
  g.dims = {kN, kN, kN};
  Extraction e;
  e.component = 1;
  e.voxels = kN * kN * kN * 6 / 10;
  e.slice_voxels = 400;
  const auto w = extraction_warnings(g, Axis::Z, e, 100);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_NE(w[0].find("60 % of the volume"), std::string::npos) << w[0];
  EXPECT_NE(w[1].find("times the volume its lasso suggests"), std::string::npos) << w[1];
  EXPECT_NE(w[2].find("4.0 times the lasso's area"), std::string::npos) << w[2];
  e.voxels = 500;  // a ball of 100 px cross-section holds 752
  e.slice_voxels = 100;
  EXPECT_TRUE(extraction_warnings(g, Axis::Z, e, 100).empty());
  e.component = 0;
  e.voxels = 0;
  ASSERT_EQ(extraction_warnings(g, Axis::Z, e, 100).size(), 1u);
}

// Exact values: the inside is the lasso less its rim, the band the ring beyond a gap of the
// rim's width, as wide as it must be to hold as many pixels as the inside.
TEST(Evidence, InsideAndBand_ExactOnASquare) {
  Image<std::uint8_t> lasso(20, 20, 0);
  for (int y = 5; y < 11; ++y)
    for (int x = 5; x < 11; ++x) lasso(x, y) = 1;  // 6 x 6
  const SliceEvidence e = slice_evidence(lasso);
  std::int64_t inside = 0, band = 0;
  for (auto v : e.inside.pixels) inside += v;
  for (auto v : e.band.pixels) band += v;
  EXPECT_EQ(inside, 16);  // 4 x 4
  EXPECT_EQ(e.band_width, 2);  // the ring at distance 2: 10 x 10 - 8 x 8 = 36 >= 16
  EXPECT_EQ(band, 36);
  EXPECT_EQ(e.band(3, 3), 1);
  EXPECT_EQ(e.band(4, 4), 0);  // the gap
  EXPECT_THROW(slice_evidence(Image<std::uint8_t>(4, 4, 0)), ArgumentError);
  EvidenceParams bad;
  bad.rim = -1;
  EXPECT_THROW(slice_evidence(lasso, bad), ArgumentError);
}

// The interval: inside values in bins 5..8 (and 2 pixels in bin 1, a rim of another tissue),
// the band in bins 0..2 and 12..15 — the interval is 5..8 widened halfway into the empty
// bins 9..11 and 3..4, so [4, 10]; the 2 contaminating pixels do not pin the low end.
TEST(Evidence, Interval_BandBinsGoFirstAndEndsMoveIntoTheGap) {
  const int w = 16, h = 16;
  Image<std::uint8_t> lasso(w, h, 0);
  for (int y = 4; y < 12; ++y)
    for (int x = 4; x < 12; ++x) lasso(x, y) = 1;
  const SliceEvidence ev = slice_evidence(lasso);
  Image<float> t(w, h, 0);
  int k = 0, j = 0;
  for (int p = 0; p < w * h; ++p) {
    if (ev.inside.pixels[static_cast<std::size_t>(p)]) t.pixels[static_cast<std::size_t>(p)] = (k++ < 2) ? 1.5f : 5.5f + static_cast<float>(k % 4);
    else t.pixels[static_cast<std::size_t>(p)] = (j++ % 2) ? 0.5f + static_cast<float>(j % 3) : 12.5f + static_cast<float>(j % 4);
  }
  TuningParams tp;
  tp.bins = 16;
  const TuningResult r = tune_from_evidence({{"t", {0, 16}, t}}, lasso, tp);
  ASSERT_EQ(r.tf.masks.size(), 1u);
  EXPECT_EQ(r.tf.masks[0].selected_span(), (std::pair<int, int>{4, 10}));
  EXPECT_EQ(r.tf.masks[0].selected_count(), 7);
  TuningParams too_many;
  too_many.bins = EvidenceParams::kMaxBins + 1;
  EXPECT_THROW(tune_from_evidence({{"t", {0, 16}, t}}, lasso, too_many), ArgumentError);
}

TEST(Morphology, ErodeDilateFillDistance_Exact) {
  Grid g;
  g.dims = {5, 5, 1};
  Volume<std::uint8_t> m(g, 0);
  for (int y = 1; y < 4; ++y)
    for (int x = 1; x < 4; ++x) m(x, y, 0) = 1;
  imgproc::erode_cube(m.view());
  EXPECT_EQ(std::count(m.values().begin(), m.values().end(), 1), 1);
  EXPECT_EQ(m(2, 2, 0), 1);
  imgproc::dilate_cube(m.view(), 2);
  EXPECT_EQ(std::count(m.values().begin(), m.values().end(), 1), 25);
  Image<std::uint8_t> ring(5, 5, 1);
  ring(2, 2) = 0;
  EXPECT_EQ(imgproc::fill_holes(ring), 1);
  Image<std::uint8_t> open(5, 5, 0);
  open(2, 2) = 1;
  EXPECT_EQ(imgproc::fill_holes(open), 0);
  const auto d = imgproc::distance_to(open);
  EXPECT_EQ(d(0, 0), 2);
  EXPECT_EQ(d(2, 1), 1);
  EXPECT_EQ(d(2, 2), 0);
  EXPECT_THROW(imgproc::erode_cube(m.view(), -1), ArgumentError);
}
