#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "mvtf/core/error.hpp"
#include "mvtf/guideme/evaluate.hpp"
#include "mvtf/guideme/extract.hpp"
#include "mvtf/guideme/guideme.hpp"
#include "mvtf/guideme/refine.hpp"
#include "mvtf/render/camera.hpp"

using namespace mvtf;
using namespace mvtf::guideme;

namespace {

// Two balls of the same value 1 in a background of 0 (attribute "v" over [0, 1]): A at
// (8, 8, 8) r 5, B at (24, 8, 8) r 4, apart, so two 26-connected components.
MultiVolume two_balls() {
  Grid g;
  g.dims = {32, 16, 16};
  Volume<float> v(g, 0.0f);
  for (std::int64_t z = 0; z < 16; ++z)
    for (std::int64_t y = 0; y < 16; ++y)
      for (std::int64_t x = 0; x < 32; ++x) {
        if (std::hypot(x - 8.0, y - 8.0, z - 8.0) <= 5) v(x, y, z) = 1;
        if (std::hypot(x - 24.0, y - 8.0, z - 8.0) <= 4) v(x, y, z) = 1;
      }
  MultiVolume mv;
  mv.add("v", std::move(v));
  return mv;
}

BinaryTF select_ones(const MultiVolume& mv) {
  BinaryTF tf;
  tf.masks.push_back(BinaryTF::full_mask(mv, "v", 4, false));
  tf.masks[0].bins[3] = 1;  // values in [0.75, 1]
  return tf;
}

}  // namespace

TEST(ExtractFeature, LassoOnOneBall_KeepsOnlyThatBall) {
  const MultiVolume mv = two_balls();
  const BinaryTF tf = select_ones(mv);
  for (Axis axis : {Axis::Z, Axis::Y}) {
    // On slice 8 the lasso covers most of ball B's disc (columns x 20..28) and a sliver
    // of A's: B has the most votes.
    const auto [w, h] = slice_shape(mv.grid(), axis);
    Image<std::uint8_t> lasso(w, h, 0);
    for (int y = 4; y <= 12; ++y)
      for (int x = 12; x <= 28; ++x) lasso(x, y) = 1;
    Extraction info;
    const auto feature = extract_feature(mv, tf, axis, 8, lasso, imgproc::Connectivity::c26, &info);
    EXPECT_EQ(info.component_count, 2);
    EXPECT_EQ(info.component, 2);  // B's first voxel comes after A's in memory order
    std::int64_t b = 0;
    for (std::int64_t z = 0; z < 16; ++z)
      for (std::int64_t y = 0; y < 16; ++y)
        for (std::int64_t x = 0; x < 32; ++x) {
          const bool in_b = std::hypot(x - 24.0, y - 8.0, z - 8.0) <= 4;
          EXPECT_EQ(feature(x, y, z), in_b ? 1 : 0);
          b += in_b;
        }
    EXPECT_EQ(info.voxels, b);
  }
}

// The dominant component is 26-connected by default (GuideMeParams, the CLI's
// --connectivity 26): two cubes touching at one corner are one feature; 6-connected, two.
TEST(ExtractFeature, DefaultConnectivity_JoinsCubesTouchingAtACorner) {
  Grid g;
  g.dims = {12, 12, 12};
  Volume<float> v(g, 0.0f);
  for (std::int64_t z = 0; z < 12; ++z)
    for (std::int64_t y = 0; y < 12; ++y)
      for (std::int64_t x = 0; x < 12; ++x)
        if ((x < 6 && y < 6 && z < 6) || (x >= 6 && y >= 6 && z >= 6)) v(x, y, z) = 1;
  MultiVolume mv;
  mv.add("v", std::move(v));
  const BinaryTF tf = select_ones(mv);
  Image<std::uint8_t> lasso(12, 12, 0);
  for (int y = 1; y <= 4; ++y)
    for (int x = 1; x <= 4; ++x) lasso(x, y) = 1;  // on slice z = 2, inside the first cube
  std::int64_t voxels = 0;
  for (const auto& [c, components, expected] : {std::tuple{GuideMeParams{}.connectivity, 1, 2 * 216},
                                               std::tuple{imgproc::Connectivity::c6, 2, 216}}) {
    Extraction info;
    const auto feature = extract_feature(mv, tf, Axis::Z, 2, lasso, c, &info);
    EXPECT_EQ(info.component_count, components);
    voxels = 0;
    for (std::int64_t i = 0; i < feature.size(); ++i) voxels += feature[i];
    EXPECT_EQ(voxels, expected);
  }
}

TEST(ExtractFeature, SliceToVoxel_FollowsSliceLayout) {
  EXPECT_EQ(slice_to_voxel(Axis::X, 3, 1, 2), (Index3{3, 1, 2}));
  EXPECT_EQ(slice_to_voxel(Axis::Y, 3, 1, 2), (Index3{1, 3, 2}));
  EXPECT_EQ(slice_to_voxel(Axis::Z, 3, 1, 2), (Index3{1, 2, 3}));
}

TEST(ExtractFeature, BadInput_Throws) {
  const MultiVolume mv = two_balls();
  const BinaryTF tf = select_ones(mv);
  EXPECT_THROW(extract_feature(mv, tf, Axis::Z, 16, Image<std::uint8_t>(32, 16, 1)), ArgumentError);
  EXPECT_THROW(extract_feature(mv, tf, Axis::Z, 8, Image<std::uint8_t>(16, 16, 1)), ArgumentError);
}

namespace {
// World x, y in [0, 10] -> NDC [-1, 1]; z likewise; a 100 x 100 viewport: sx = 10 x,
// sy = 100 - 10 y.
ScreenProjection ortho10() {
  ScreenProjection cam;
  cam.view_projection.setIdentity();
  for (int i = 0; i < 3; ++i) {
    cam.view_projection(i, i) = 0.2;
    cam.view_projection(i, 3) = -1;
  }
  cam.width = cam.height = 100;
  return cam;
}
}  // namespace

TEST(RefineScreenLasso, KeepAndRemove_SplitAtProjectedPolygon) {
  Grid g;
  g.dims = {10, 10, 10};
  const std::vector<imgproc::Point2> left_half{{-1, -1}, {45, -1}, {45, 101}, {-1, 101}};  // x <= 4
  LabelVolume keep{Volume<Label>(g, 3)};
  keep.voxels()(0, 0, 0) = 5;  // another label: untouched
  EXPECT_EQ(refine_with_screen_lasso(keep, 3, ortho10(), left_half, RefineMode::keep), 500);
  LabelVolume remove{Volume<Label>(g, 3)};
  EXPECT_EQ(refine_with_screen_lasso(remove, 3, ortho10(), left_half, RefineMode::remove), 500);
  for (std::int64_t z = 0; z < 10; ++z)
    for (std::int64_t y = 0; y < 10; ++y)
      for (std::int64_t x = 0; x < 10; ++x) {
        if (x == 0 && y == 0 && z == 0) {
          EXPECT_EQ(keep.voxels()(x, y, z), 5);
        } else {
          EXPECT_EQ(keep.voxels()(x, y, z), x <= 4 ? 3 : 0);
        }
        EXPECT_EQ(remove.voxels()(x, y, z), x <= 4 ? 0 : 3);
      }
}

TEST(RefineScreenLasso, UsesGridSpacingAndSkipsVoxelsOffScreen) {
  // Spacing 2 along y: voxel j sits at world y = 2j, screen sy = 100 - 20 j. The band
  // sy in (50, 90) holds j = 1, 2. Voxels with world z > 10 fall outside the depth range.
  Grid g;
  g.dims = {2, 5, 8};
  g.spacing = {1, 2, 2};
  LabelVolume l{Volume<Label>(g, 1)};
  const std::vector<imgproc::Point2> band{{-10, 50}, {200, 50}, {200, 90}, {-10, 90}};
  refine_with_screen_lasso(l, 1, ortho10(), band, RefineMode::keep);
  for (std::int64_t z = 0; z < 8; ++z)
    for (std::int64_t y = 0; y < 5; ++y)
      for (std::int64_t x = 0; x < 2; ++x)
        EXPECT_EQ(l.voxels()(x, y, z), (y == 1 || y == 2) && 2 * z <= 10 ? 1 : 0) << x << y << z;
  imgproc::Point2 s;
  EXPECT_TRUE(ortho10().project({5, 5, 5}, s));
  EXPECT_DOUBLE_EQ(s.x, 50);
  EXPECT_DOUBLE_EQ(s.y, 50);
  EXPECT_FALSE(ortho10().project({5, 5, 11}, s));
}

TEST(RefineScreenLasso, BadInput_Throws) {
  Grid g;
  g.dims = {2, 2, 2};
  LabelVolume l{Volume<Label>(g, 1)};
  EXPECT_THROW(refine_with_screen_lasso(l, 1, ortho10(), {{0, 0}, {1, 1}}, RefineMode::keep), ArgumentError);
  EXPECT_THROW(refine_with_screen_lasso(l, 0, ortho10(), {{0, 0}, {1, 1}, {0, 1}}, RefineMode::keep),
               ArgumentError);
  ScreenProjection flat = ortho10();
  flat.width = 0;
  EXPECT_THROW(refine_with_screen_lasso(l, 1, flat, {{0, 0}, {1, 1}, {0, 1}}, RefineMode::keep), ArgumentError);
}

namespace {
// Truth label 4: the box x 2..5, y 3..7, z 0..4 of a 10^3 grid. Through ortho10 a voxel
// (x, y) covers the screen square [10x - 5, 10x + 5] x [95 - 10y, 105 - 10y].
LabelVolume box_truth() {
  Grid g;
  g.dims = {10, 10, 10};
  LabelVolume t(g);
  for (std::int64_t z = 0; z <= 4; ++z)
    for (std::int64_t y = 3; y <= 7; ++y)
      for (std::int64_t x = 2; x <= 5; ++x) t.voxels()(x, y, z) = 4;
  return t;
}
}  // namespace

TEST(TruthSilhouette, Box_ThePixelsItsVoxelSquaresCover) {
  // x 2..5 covers sx [15, 55]: pixel centres 15.5 .. 54.5; y 3..7 covers sy [25, 75].
  const auto sil = truth_silhouette(box_truth(), {4}, ortho10());
  ASSERT_EQ(sil.width, 100);
  ASSERT_EQ(sil.height, 100);
  std::int64_t n = 0;
  for (auto v : sil.pixels) n += v;
  EXPECT_EQ(n, 40 * 50);
  EXPECT_EQ(sil(15, 25), 1);
  EXPECT_EQ(sil(54, 74), 1);
  EXPECT_EQ(sil(14, 25), 0);
  EXPECT_EQ(sil(55, 74), 0);
  EXPECT_EQ(sil(15, 24), 0);
  EXPECT_EQ(sil(15, 75), 0);
}

TEST(RefineAgainstTruth, KeepsWhatProjectsIntoTheOutlineAndScoresIt) {
  const LabelVolume truth = box_truth();
  Volume<std::uint8_t> feature(truth.grid(), 0);
  for (std::int64_t i = 0; i < feature.size(); ++i) feature[i] = truth.voxels()[i] == 4;
  for (std::int64_t z = 0; z < 10; ++z)
    for (std::int64_t y = 0; y < 10; ++y) feature(8, y, z) = 1;  // outside the outline: 100 voxels
  feature(3, 5, 8) = 1;                                            // behind the box in this view: stays
  // One click per contour pixel (2 (40 + 50) - 4 = 176): the polygon is the outline itself,
  // through the centres of its pixels, and holds every box voxel's centre.
  AnchorPlacement p;
  p.count = 176;
  const ScreenRefinement r = refine_against_truth(feature, truth, {4}, ortho10(), p);
  EXPECT_EQ(r.polygon.size(), 176u);
  for (const auto& q : r.polygon) {
    EXPECT_TRUE(q.x == 15.5 || q.x == 54.5 || q.y == 25.5 || q.y == 74.5) << q.x << "," << q.y;
    EXPECT_TRUE(q.x >= 15.5 && q.x <= 54.5 && q.y >= 25.5 && q.y <= 74.5) << q.x << "," << q.y;
  }
  EXPECT_EQ(r.removed, 100);
  EXPECT_EQ(r.confusion.tp, 100);
  EXPECT_EQ(r.confusion.fp, 1);
  EXPECT_EQ(r.confusion.fn, 0);
  EXPECT_EQ(feature(8, 0, 0), 0);
  EXPECT_EQ(feature(3, 5, 8), 1);
  EXPECT_DOUBLE_EQ(r.dice(), 200.0 / 201.0);
}

TEST(RefineAgainstTruth, FewClicksCutTheCornersOnly) {
  // Four clicks, one per side in turn, make a quadrilateral inside the outline: voxels
  // near the box's corners may go, the centre column stays.
  const LabelVolume truth = box_truth();
  Volume<std::uint8_t> feature(truth.grid(), 0);
  for (std::int64_t i = 0; i < feature.size(); ++i) feature[i] = truth.voxels()[i] == 4;
  AnchorPlacement p;
  p.count = 4;
  const ScreenRefinement r = refine_against_truth(feature, truth, {4}, ortho10(), p);
  EXPECT_EQ(r.polygon.size(), 4u);
  EXPECT_EQ(r.confusion.fp, 0);
  EXPECT_EQ(r.confusion.tp + r.confusion.fn, 100);
  EXPECT_EQ(r.removed, r.confusion.fn);
  EXPECT_EQ(feature(3, 5, 2), 1);
  EXPECT_LT(r.removed, 50);
}

TEST(RefineAgainstTruth, BadInput_Throws) {
  const LabelVolume truth = box_truth();
  Volume<std::uint8_t> feature(truth.grid(), 1);
  AnchorPlacement p;
  p.count = 2;
  EXPECT_THROW(refine_against_truth(feature, truth, {4}, ortho10(), p), ArgumentError);  // < 3 clicks
  p.count = 177;
  EXPECT_THROW(refine_against_truth(feature, truth, {4}, ortho10(), p), ArgumentError);  // > contour
  p.count = 12;
  EXPECT_THROW(refine_against_truth(feature, truth, {9}, ortho10(), p), ArgumentError);  // absent label
  Grid g2;
  g2.dims = {2, 2, 2};
  Volume<std::uint8_t> small(g2, 1);
  EXPECT_THROW(refine_against_truth(small, truth, {4}, ortho10(), p), ArgumentError);  // other grid
}

TEST(TruthSilhouette, EyeInsideTheTruth_CoversTheViewWithoutOverflow) {
  // Zoomed in until the eye sits inside the box: corners next to the eye project far off
  // screen, those behind it not at all; every pixel is covered, none written outside.
  Grid g;
  g.dims = {10, 10, 10};
  const LabelVolume truth{Volume<Label>(g, 4)};
  render::Camera cam = render::Camera::framing(g, 0, 0);
  cam.zoom(cam.distance / 0.3);  // eye 0.3 voxels in front of the centre
  const auto sil = truth_silhouette(truth, {4}, cam.screen_projection(64, 48));
  ASSERT_EQ(sil.width, 64);
  ASSERT_EQ(sil.height, 48);
  for (auto v : sil.pixels) EXPECT_EQ(v, 1);
}

TEST(AgreementSlice, ClassesOfEachPixel_ExactOnASmallVolume) {
  // A 3x2x2 volume; slice z = 1: feature on x = 0, 1 of row 0; truth labels 2 (an id) and
  // 5 (another label), with 0 as background.
  Grid g;
  g.dims = {3, 2, 2};
  Volume<std::uint8_t> feature(g, 0);
  LabelVolume truth(g);
  feature(0, 0, 1) = feature(1, 0, 1) = 1;
  truth.voxels()(1, 0, 1) = 2;
  truth.voxels()(2, 0, 1) = 2;
  truth.voxels()(0, 1, 1) = 5;
  const auto a = agreement_slice(feature, truth, {2, 3}, Axis::Z, 1);
  ASSERT_EQ(a.width, 3);
  ASSERT_EQ(a.height, 2);
  EXPECT_EQ(a.pixels, (std::vector<std::uint8_t>{2, 1, 3, 0, 0, 0}));
  // Along x, slice 1 is (y, z): only (1, 0, 1) is in it, both.
  EXPECT_EQ(agreement_slice(feature, truth, {2}, Axis::X, 1).pixels, (std::vector<std::uint8_t>{0, 0, 1, 0}));
  EXPECT_THROW(agreement_slice(feature, truth, {2}, Axis::Z, 2), ArgumentError);
  EXPECT_THROW(agreement_slice(Volume<std::uint8_t>(Grid{}), truth, {2}, Axis::Z, 0), ArgumentError);
}

TEST(CheckViewport, SidesInOneTo8192) {
  EXPECT_NO_THROW(check_viewport(1, 8192, "viewport"));
  for (auto [w, h] : std::vector<std::pair<double, double>>{{0, 10}, {10, 8193}, {std::nan(""), 4}}) {
    try {
      check_viewport(w, h, "--viewport");
      FAIL() << w << "x" << h;
    } catch (const ArgumentError& e) {
      EXPECT_NE(std::string(e.what()).find("viewport sides must be in [1, 8192]"), std::string::npos) << e.what();
    }
  }
}
