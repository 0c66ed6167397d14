#include "mvtf/render/camera.hpp"

#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace mvtf::render
