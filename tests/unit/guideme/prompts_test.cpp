// Corrective prompts (guideme/prompts.hpp) and their stand-in (evaluate.hpp's
// correction_prompt): each prompt kind does what it says on a scene made for it, and every
// bad prompt gets one clear error.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mvtf/core/error.hpp"
#include "mvtf/guideme/evaluate.hpp"
#include "mvtf/guideme/prompts.hpp"

using namespace mvtf;
using namespace mvtf::guideme;

namespace {

constexpr std::int64_t kN = 40;

struct Scene {
  MultiVolume mv;
  LabelVolume truth;
};

// Value 200 where `bright`, 100 elsewhere, noise +-3; truth 1 where `feature`.
template <class B, class F>
Scene make(B bright, F feature) {
  Grid g;
  g.dims = {kN, kN, kN};
  Volume<float> t(g);
  LabelVolume truth(g);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> noise(-3, 3);
  for (std::int64_t z = 0; z < kN; ++z)
    for (std::int64_t y = 0; y < kN; ++y)
      for (std::int64_t x = 0; x < kN; ++x) {
        t(x, y, z) = (bright(double(x), double(y), double(z)) ? 200.0f : 100.0f) + noise(rng);
        truth.voxels()(x, y, z) = feature(double(x), double(y), double(z)) ? 1 : 0;
      }
  Scene s;
  s.mv.add("T", std::move(t));
  s.truth = std::move(truth);
  return s;
}

bool ball(double x, double y, double z, double cx, double r) { return std::hypot(x - cx, y - 20, z - 20) <= r; }

// The first prompt: the stand-in's 12 clicks on the truth's outline on slice z = 20.
Prompt first_lasso(const Scene& s) {
  const auto truth_slice = extract_slice<Label>(s.truth.voxels().view(), Axis::Z, 20);
  AnchorPlacement a;
  a.snap_radius = 0;
  Image<float> flat(static_cast<int>(kN), static_cast<int>(kN), 0);
  Prompt p;
  p.axis = Axis::Z;
  p.index = 20;
  p.points = place_truth_anchors(truth_slice, {1}, flat, a);
  return p;
}

double dice(const PromptSession& s, const LabelVolume& truth) { return score_feature(s.result().feature, truth, {1}).dice(); }

// A square lasso of half-width r around (cx, cy).
std::vector<Pixel> square(int cx, int cy, int r) { return {{cx - r, cy - r}, {cx + r, cy - r}, {cx + r, cy + r}, {cx - r, cy + r}}; }

}  // namespace

// The feature (r 7 at x 10) joins a distractor of its values (r 7 at x 30) through a tube 5
// voxels thick, which the opening does not cut; an exclude lasso around the tube's
// cross-section on the x slice through its middle does. The tube lies off the lasso's slice.
TEST(Prompts, ExcludeLassoOnANeck_CutsTheDistractorOff) {
  const auto feature = [](double x, double y, double z) { return ball(x, y, z, 10, 7); };
  const Scene s = make(
      [&](double x, double y, double z) {
        return feature(x, y, z) || ball(x, y, z, 30, 7) || (x >= 10 && x <= 30 && std::abs(y - 20) <= 2 && std::abs(z - 25) <= 2);
      },
      feature);
  PromptSession session(s.mv, {"T"}, {}, first_lasso(s));
  const double before = dice(session, s.truth);
  Prompt cut;
  cut.kind = PromptKind::exclude;
  cut.axis = Axis::X;
  cut.index = 20;
  cut.points = square(20, 25, 4);  // columns y, rows z
  session.add(cut);
  std::printf("[ prompts ] neck: %.4f -> %.4f, %.1f ms\n", before, dice(session, s.truth), session.last_update_ms());
  EXPECT_LT(before, 0.7);
  EXPECT_GT(dice(session, s.truth), 0.95);
  EXPECT_TRUE(session.result().warnings.empty());
}

// A feature in two parts (r 6 at x 10 and at x 30, unconnected): the first lasso finds one;
// an include stroke on the other adds it.
TEST(Prompts, IncludeStroke_AddsAnUnconnectedPart) {
  const auto feature = [](double x, double y, double z) { return ball(x, y, z, 10, 6) || ball(x, y, z, 30, 6); };
  const Scene s = make(feature, feature);
  const auto outline = [&] {
    Prompt p;
    p.axis = Axis::Z;
    p.index = 20;
    p.points = square(10, 20, 6);
    return p;
  }();
  PromptSession session(s.mv, {"T"}, {}, outline);
  const double before = dice(session, s.truth);
  Prompt stroke;
  stroke.shape = PromptShape::stroke;
  stroke.axis = Axis::Y;
  stroke.index = 20;
  stroke.points = {{28, 20}, {32, 20}};  // columns x, rows z
  session.add(stroke);
  std::printf("[ prompts ] second part: %.4f -> %.4f\n", before, dice(session, s.truth));
  EXPECT_LT(before, 0.7);
  EXPECT_GT(dice(session, s.truth), 0.9);
  ASSERT_EQ(session.prompts().size(), 2u);
}

// The stand-in: the largest error region is the false positive ball; it gets an exclude lasso
// on its largest z slice. A feature equal to the truth needs no prompt.
TEST(Prompts, CorrectionStandIn_ExcludesTheLargestFalsePositive) {
  Grid g;
  g.dims = {kN, kN, kN};
  LabelVolume truth(g);
  Volume<std::uint8_t> feature(g);
  for (std::int64_t z = 0; z < kN; ++z)
    for (std::int64_t y = 0; y < kN; ++y)
      for (std::int64_t x = 0; x < kN; ++x) {
        const bool t = ball(double(x), double(y), double(z), 10, 6);
        truth.voxels()(x, y, z) = t;
        feature(x, y, z) = t || std::hypot(x - 30.0, y - 20.0, z - 25.0) <= 5 || (x == 20 && y == 5 && z == 5);
      }
  const auto p = correction_prompt(feature, truth, {1}, Axis::Z, {});
  ASSERT_TRUE(p);
  EXPECT_EQ(p->kind, PromptKind::exclude);
  EXPECT_EQ(p->shape, PromptShape::lasso);
  EXPECT_EQ(p->index, 25);
  EXPECT_EQ(p->points.size(), 12u);
  for (const auto& q : p->points) EXPECT_LE(std::hypot(q.x - 30.0, q.y - 20.0), 5.01);
  for (std::int64_t i = 0; i < feature.size(); ++i) feature[i] = truth.voxels()[i] != 0;
  EXPECT_FALSE(correction_prompt(feature, truth, {1}, Axis::Z, {}));
}

TEST(Prompts, BadPrompts_OneClearErrorEach) {
  Grid g;
  g.dims = {kN, kN, kN};
  const auto message = [&](const Prompt& p, bool first) {
    try {
      check_prompt(g, p, first, "prompts[1]");
    } catch (const ArgumentError& e) {
      EXPECT_EQ(e.field(), "prompts[1]");
      return std::string(e.what());
    }
    return std::string();
  };
  Prompt ok;
  ok.index = 20;
  ok.points = square(20, 20, 5);
  EXPECT_EQ(message(ok, true), "");
  Prompt p = ok;
  p.kind = PromptKind::exclude;
  EXPECT_NE(message(p, true).find("first prompt must be an include lasso"), std::string::npos);
  p = ok;
  p.index = 40;
  EXPECT_NE(message(p, false).find("slice 40 is not on the z axis (0..39)"), std::string::npos);
  p = ok;
  p.points.push_back({40, 3});
  EXPECT_NE(message(p, false).find("point (40,3) is off the 40x40 slice"), std::string::npos);
  p = ok;
  p.points = {{1, 1}, {5, 5}};
  EXPECT_NE(message(p, false).find("at least 3 points, got 2"), std::string::npos);
  p = ok;
  p.points = {{10, 10}, {20, 20}, {20, 10}, {10, 20}};  // a figure eight
  EXPECT_NE(message(p, false).find("crosses itself"), std::string::npos);
  p = ok;
  p.points = {{10, 10}, {11, 10}, {12, 10}};  // collinear: no pixel inside
  EXPECT_NE(message(p, false).find("encloses no pixel"), std::string::npos);
  p = ok;
  p.shape = PromptShape::stroke;
  p.points.clear();
  EXPECT_NE(message(p, false).find("at least one point"), std::string::npos);
  p.points = {{3, 3}};
  p.radius = 65;
  EXPECT_NE(message(p, false).find("radius must be in [0, 64]"), std::string::npos);
  EXPECT_THROW(parse_prompt_kind("keep", "kind"), ArgumentError);
  EXPECT_THROW(parse_prompt_shape("brush", "shape"), ArgumentError);
}
