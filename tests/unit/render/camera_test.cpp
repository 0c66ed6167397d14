#include "mvtf/render/camera.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "mvtf/core/error.hpp"

namespace mvtf::render {
namespace {

Grid cube(std::int64_t n) {
  Grid g;
  g.dims = {n, n, n};
  return g;
}

TEST(Camera, FramingAtAzimuthZero_LooksAlongPlusYWithXRightAndZUp) {
  const Camera c = Camera::framing(cube(32), 0, 0);
  EXPECT_NEAR(c.target.x(), 15.5, 1e-12);
  EXPECT_NEAR(c.target.y(), 15.5, 1e-12);
  EXPECT_NEAR(c.target.z(), 15.5, 1e-12);
  EXPECT_NEAR((c.view_direction() - Eigen::Vector3d(0, 1, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((c.right_axis() - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((c.up_axis() - Eigen::Vector3d(0, 0, 1)).norm(), 0, 1e-12);
  EXPECT_NEAR((c.eye() - c.target).norm(), c.distance, 1e-9);
}

TEST(Camera, Azimuth90_EyeOnPlusXSide) {
  Camera c = Camera::framing(cube(16), 90, 0);
  EXPECT_NEAR((c.view_direction() - Eigen::Vector3d(-1, 0, 0)).norm(), 0, 1e-12);
  c.orbit(0, 90);  // clamped just below the pole
  EXPECT_LT(c.view_direction().z(), -0.999);
}

TEST(Camera, ViewMatrix_MapsTargetToNegativeZAtDistance) {
  const Camera c = Camera::framing(cube(20), 37, 21);
  const Eigen::Vector4d e = c.view() * Eigen::Vector4d(c.target.x(), c.target.y(), c.target.z(), 1);
  EXPECT_NEAR(e.x(), 0, 1e-9);
  EXPECT_NEAR(e.y(), 0, 1e-9);
  EXPECT_NEAR(e.z(), -c.distance, 1e-9);
}

// Every ray, pushed any distance, projects back onto the screen point it was shot through.
TEST(Camera, RayThroughScreenPoint_ProjectsBackToIt) {
  for (ProjectionKind kind : {ProjectionKind::perspective, ProjectionKind::orthographic}) {
    const Camera c = Camera::framing(cube(24), 30, 20, kind);
    const auto sp = c.screen_projection(200, 120);
    for (const auto& [sx, sy] : {std::pair{0.5, 0.5}, {100.0, 60.0}, {199.5, 3.25}, {17.0, 119.0}}) {
      const Ray r = c.ray(sx, sy, 200, 120);
      EXPECT_NEAR(r.direction.norm(), 1, 1e-12);
      const double t = kind == ProjectionKind::perspective ? c.distance : c.scene_radius;
      const Eigen::Vector3d w = r.origin + t * r.direction;
      imgproc::Point2 p;
      ASSERT_TRUE(sp.project(w, p));
      EXPECT_NEAR(p.x, sx, 1e-6);
      EXPECT_NEAR(p.y, sy, 1e-6);
    }
  }
}

TEST(Camera, OrthographicRays_AreParallel) {
  const Camera c = Camera::framing(cube(24), 10, 50, ProjectionKind::orthographic);
  const RayGenerator g(c, 64, 64);
  EXPECT_NEAR((g.pixel(0, 0).direction - g.pixel(63, 63).direction).norm(), 0, 1e-12);
  EXPECT_NEAR((g.pixel(5, 9).direction - c.view_direction()).norm(), 0, 1e-12);
}

TEST(Camera, PanAndZoom_MoveTargetAndNarrowTheView) {
  Camera c = Camera::framing(cube(10), 0, 0, ProjectionKind::orthographic);
  const double h = c.ortho_height;
  const Eigen::Vector3d t = c.target;
  c.pan(0.5, 0);
  EXPECT_NEAR(c.target.x() - t.x(), 0.5 * h, 1e-12);
  c.zoom(2);
  EXPECT_NEAR(c.ortho_height, h / 2, 1e-12);
  EXPECT_THROW(c.zoom(0), ArgumentError);
  EXPECT_THROW(c.screen_projection(0, 10), ArgumentError);
}

TEST(Camera, WorldBounds_FollowSpacingAndOrigin) {
  Grid g;
  g.dims = {10, 20, 5};
  g.spacing = {2, 1, 3};
  g.origin = {100, 0, -7};
  const Box b = world_bounds(g);
  EXPECT_DOUBLE_EQ(b.lo.x(), 99);
  EXPECT_DOUBLE_EQ(b.hi.x(), 119);
  EXPECT_DOUBLE_EQ(b.lo.y(), -0.5);
  EXPECT_DOUBLE_EQ(b.hi.y(), 19.5);
  EXPECT_DOUBLE_EQ(b.lo.z(), -8.5);
  EXPECT_DOUBLE_EQ(b.hi.z(), 6.5);
}

// A seismic survey: 25 m traces, 4 ms samples, rotated 30 degrees about z, shifted.
Grid survey() {
  Grid g;
  g.dims = {40, 30, 20};
  g.spacing = {25, 25, 4};
  g.origin = {1000, -500, 100};
  const double c = std::cos(std::numbers::pi / 6), s = std::sin(std::numbers::pi / 6);
  g.direction = {{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
  return g;
}

TEST(DisplayGeometry, IndexLaysOutUnitVoxelsAndStretchesZ) {
  const Grid d = display_grid(survey(), Geometry::index, 2.5);
  EXPECT_EQ(d.dims, survey().dims);
  EXPECT_EQ(d.spacing, (Vec3{1, 1, 2.5}));
  EXPECT_EQ(d.origin, (Vec3{0, 0, 0}));
  EXPECT_EQ(d.direction, kIdentity3);
  const Grid p = display_grid(survey(), Geometry::physical, 3);
  EXPECT_EQ(p.spacing, (Vec3{25, 25, 12}));
  EXPECT_EQ(p.origin, survey().origin);
  EXPECT_EQ(p.direction, survey().direction);
}

TEST(DisplayGeometry, WorldToDisplay_MapsEachVoxelOntoItsDisplayPlace) {
  const Grid g = survey(), d = display_grid(g, Geometry::index, 2);
  const Eigen::Matrix4d m = world_to_display(g, d);
  for (const Vec3 ijk : {Vec3{0, 0, 0}, Vec3{39, 0, 0}, Vec3{3, 29, 7}, Vec3{12.5, 4.25, 19}}) {
    const Vec3 w = g.world(ijk);
    const Eigen::Vector4d out = m * Eigen::Vector4d(w[0], w[1], w[2], 1);
    EXPECT_NEAR(out.x(), ijk[0], 1e-9);
    EXPECT_NEAR(out.y(), ijk[1], 1e-9);
    EXPECT_NEAR(out.z(), 2 * ijk[2], 1e-9);
    EXPECT_NEAR(out.w(), 1, 1e-12);
  }
}

TEST(DisplayGeometry, ScreenProjectionWithModel_ProjectsDataPointsWhereTheirDisplayPlacesFall) {
  const Grid g = survey(), d = display_grid(g, Geometry::index, 4);
  const Camera cam = Camera::framing(d, 90, 0, ProjectionKind::orthographic);
  const auto on_data = cam.screen_projection(300, 200, world_to_display(g, d));
  const auto on_display = cam.screen_projection(300, 200);
  const Vec3 ijk{20, 10, 15};
  const Vec3 wg = g.world(ijk), wd = d.world(ijk);
  imgproc::Point2 a, b;
  ASSERT_TRUE(on_data.project({wg[0], wg[1], wg[2]}, a));
  ASSERT_TRUE(on_display.project({wd[0], wd[1], wd[2]}, b));
  EXPECT_NEAR(a.x, b.x, 1e-9);
  EXPECT_NEAR(a.y, b.y, 1e-9);
  // Seen from the side (along -x), z is up the screen: 5.5 samples of 4 above the middle.
  EXPECT_NEAR(a.y, 100 - (15 - 9.5) * 4 * 200 / cam.ortho_height, 1e-6);
}

TEST(DisplayGeometry, BadInput_OneErrorEach) {
  EXPECT_EQ(geometry_from_string("index"), Geometry::index);
  EXPECT_EQ(geometry_from_string("physical"), Geometry::physical);
  try {
    geometry_from_string("world");
    FAIL();
  } catch (const ArgumentError& e) {
    EXPECT_NE(std::string(e.what()).find("expected physical or index, got 'world'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(display_grid(survey(), Geometry::index, 0), ArgumentError);
  EXPECT_THROW(display_grid(survey(), Geometry::index, -1), ArgumentError);
  Grid other = survey();
  other.dims[2] = 21;
  EXPECT_THROW(world_to_display(survey(), other), ArgumentError);
}

}  // namespace
}  // namespace mvtf::render
