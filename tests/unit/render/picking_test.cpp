#include "mvtf/render/picking.hpp"

#include <gtest/gtest.h>

namespace mvtf::render {
namespace {

// 1D TF over "d" in [0, 4]: value 1 -> opacity 0.2, value 3 -> opacity 0.9 (box widgets).
TransferFunction two_level_tf() {
  OneDimensionalTF k;
  k.tf.attribute = {"d", Range{0, 4}};
  Widget1D lo, hi;
  lo.shape = BoxShape{0.5f, 1.5f};
  lo.opacity = 0.2f;
  hi.shape = BoxShape{2.5f, 3.5f};
  hi.opacity = 0.9f;
  k.tf.widgets = {lo, hi};
  TransferFunction tf;
  tf.kind = k;
  return tf;
}

// 32³: a translucent wall (value 1) at y = 6..7 and an opaque block (value 3) at
// x 10..19, y 20..23, z 5..25; zero elsewhere.
std::shared_ptr<MultiVolume> scene_volume(Grid& g) {
  g.dims = {32, 32, 32};
  Volume<float> v(g, 0.0f);
  for (std::int64_t z = 0; z < 32; ++z)
    for (std::int64_t y = 0; y < 32; ++y)
      for (std::int64_t x = 0; x < 32; ++x) {
        if (y == 6 || y == 7) v(x, y, z) = 1;
        if (x >= 10 && x <= 19 && y >= 20 && y <= 23 && z >= 5 && z <= 25) v(x, y, z) = 3;
      }
  auto mv = std::make_shared<MultiVolume>(g);
  mv->add("d", std::move(v));
  return mv;
}

Camera pixel_camera(const Grid& g) {
  Camera c = Camera::framing(g, 0, 0, ProjectionKind::orthographic);
  c.ortho_height = static_cast<double>(g.dims[2]);
  return c;
}

TEST(Picking, RayThroughBlock_ReturnsFirstVoxelAboveThreshold) {
  Grid g;
  Renderer r(scene_volume(g));
  r.set_tf(two_level_tf());
  const Camera c = pixel_camera(g);
  // Pixel (12, 31 - 15) looks along +y through column x = 12, z = 15.
  const auto hit = pick(r, c, 32, 32, {12.5, 16.5}, 0.5f);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->voxel, (Index3{12, 20, 15}));
  EXPECT_FLOAT_EQ(hit->opacity, 0.9f);
  // A lower threshold stops at the translucent wall first.
  const auto wall = pick(r, c, 32, 32, {12.5, 16.5}, 0.1f);
  ASSERT_TRUE(wall.has_value());
  EXPECT_EQ(wall->voxel, (Index3{12, 6, 15}));
  // Beside the block only the wall is there, and it is below 0.5.
  EXPECT_FALSE(pick(r, c, 32, 32, {25.5, 16.5}, 0.5f).has_value());
  // Outside the volume.
  EXPECT_FALSE(pick(r, c, 32, 32, {-40, 16.5}, 0.0f).has_value());
}

// A clip plane the frame was drawn with: the wall in front of it is skipped, as the frame
// does not show it ("y>0.5" keeps y beyond the middle of the box: the block, not the wall).
TEST(Picking, ClipPlane_SkipsWhatTheFrameDidNotDraw) {
  Grid g;
  Renderer r(scene_volume(g));
  r.set_tf(two_level_tf());
  const Camera c = pixel_camera(g);
  const auto clip = parse_clip("y>0.5", g, "clip");
  const auto hit = pick(r, c, 32, 32, {12.5, 16.5}, 0.1f, 0.5, clip);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->voxel, (Index3{12, 20, 15}));  // without the clip: the wall at y = 6
  EXPECT_FALSE(pick(r, c, 32, 32, {12.5, 16.5}, 0.1f, 0.5, parse_clip("y<0.1", g, "clip")).has_value());
}

TEST(Picking, FromTheSide_HitsTheBlockFace) {
  Grid g;
  Renderer r(scene_volume(g));
  r.set_tf(two_level_tf());
  // Azimuth 90: the eye on the +x side looking along -x; screen right = +y.
  Camera c = Camera::framing(g, 90, 0, ProjectionKind::orthographic);
  c.ortho_height = 32;
  // Screen x = 21.5 -> y = 21, screen y = 16.5 -> z = 15.
  const auto hit = pick(r, c, 32, 32, {21.5, 16.5}, 0.5f);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->voxel, (Index3{19, 21, 15}));
}

TEST(Picking, Tags_ArePickedByTheirOpacity) {
  Grid g;
  Renderer r(scene_volume(g));
  auto tags = std::make_shared<LabelVolume>(g);
  tags->voxels()(3, 9, 4) = 7;
  r.set_tags(tags, 0.6f);
  const auto hit = pick(r, pixel_camera(g), 32, 32, {3.5, 31 - 4 + 0.5}, 0.5f);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->voxel, (Index3{3, 9, 4}));
}

TEST(BackProject, OrthographicSquare_IsTheExpectedPrism) {
  Grid g;
  g.dims = {32, 24, 32};
  Camera c = Camera::framing(g, 0, 0, ProjectionKind::orthographic);
  c.ortho_height = 32;
  // Voxel (x, ·, z) projects to the screen point (x + 0.5, 31.5 - z).
  const std::vector<imgproc::Point2> square{{8, 12}, {16, 12}, {16, 22}, {8, 22}};
  const Volume<std::uint8_t> m = back_project(square, c, 32, 32, g);
  std::int64_t count = 0;
  for (std::int64_t z = 0; z < 32; ++z)
    for (std::int64_t y = 0; y < 24; ++y)
      for (std::int64_t x = 0; x < 32; ++x) {
        const bool inside = x >= 8 && x <= 15 && z >= 10 && z <= 19;
        ASSERT_EQ(m(x, y, z), inside ? 1 : 0) << x << "," << y << "," << z;
        count += m(x, y, z);
      }
  EXPECT_EQ(count, 8 * 24 * 10);
  EXPECT_THROW(back_project({{0, 0}, {1, 1}}, c, 32, 32, g), ArgumentError);
}

TEST(BackProject, PerspectiveTriangle_MatchesProjectedCentres) {
  Grid g;
  g.dims = {16, 16, 16};
  g.spacing = {1, 1, 2};
  const Camera c = Camera::framing(g, 25, 15);
  const std::vector<imgproc::Point2> tri{{10, 10}, {60, 20}, {30, 55}};
  const Volume<std::uint8_t> m = back_project(tri, c, 64, 64, g);
  const auto sp = c.screen_projection(64, 64);
  std::int64_t n = 0;
  for (std::int64_t z = 0; z < 16; ++z)
    for (std::int64_t y = 0; y < 16; ++y)
      for (std::int64_t x = 0; x < 16; ++x) {
        const Vec3 w = g.world({static_cast<double>(x), static_cast<double>(y), static_cast<double>(z)});
        imgproc::Point2 p;
        const bool in = sp.project({w[0], w[1], w[2]}, p) && imgproc::winding_number(tri, p.x, p.y) != 0;
        ASSERT_EQ(m(x, y, z), in ? 1 : 0);
        n += in;
      }
  EXPECT_GT(n, 100);
}

}  // namespace
}  // namespace mvtf::render
