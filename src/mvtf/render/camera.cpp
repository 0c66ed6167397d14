// Orbit camera with OpenGL-convention view/projection matrices (gluLookAt, gluPerspective,
// glOrtho), shared with guideme::ScreenProjection. Rays are unprojected from the near and
// far planes through the inverse view-projection, so the rays the ray caster shoots and
// the points ScreenProjection::project maps are exact inverses of each other.
#include "mvtf/render/camera.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "mvtf/core/error.hpp"

namespace mvtf::render {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Vector3d to_eigen(const Vec3& v) { return {v[0], v[1], v[2]}; }

// The horizontal frame: unit up, unit front orthogonal to it, side = front × up.
void horizontal_frame(const Eigen::Vector3d& up_in, const Eigen::Vector3d& front_in, Eigen::Vector3d& up,
                      Eigen::Vector3d& front, Eigen::Vector3d& side) {
  up = up_in.norm() > 0 ? up_in.normalized() : Eigen::Vector3d::UnitZ();
  front = front_in - front_in.dot(up) * up;
  if (front.norm() < 1e-9) {
    // front parallel to up: take any horizontal direction, deterministically.
    front = std::abs(up.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    front = front - front.dot(up) * up;
  }
  front.normalize();
  side = front.cross(up);
}

}  // namespace

Box world_bounds(const Grid& g) {
  Box b;
  b.lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  b.hi = -b.lo;
  for (int c = 0; c < 8; ++c) {
    const Vec3 ijk{(c & 1) ? g.dims[0] - 0.5 : -0.5, (c & 2) ? g.dims[1] - 0.5 : -0.5,
                   (c & 4) ? g.dims[2] - 0.5 : -0.5};
    const Eigen::Vector3d w = to_eigen(g.world(ijk));
    b.lo = b.lo.cwiseMin(w);
    b.hi = b.hi.cwiseMax(w);
  }
  return b;
}

Geometry geometry_from_string(const std::string& name) {
  if (name == "physical") return Geometry::physical;
  if (name == "index") return Geometry::index;
  throw ArgumentError("expected physical or index, got '" + name + "'", {}, "geometry");
}

Grid display_grid(const Grid& grid, Geometry geometry, double exaggerate_z) {
  if (!(exaggerate_z > 0) || !std::isfinite(exaggerate_z))
    throw ArgumentError("the z exaggeration must be positive", {}, "exaggerate_z");
  Grid d = grid;
  if (geometry == Geometry::index) {
    d.spacing = {1, 1, 1};
    d.origin = {0, 0, 0};
    d.direction = kIdentity3;
  }
  d.spacing[2] *= exaggerate_z;
  return d;
}

namespace {
Eigen::Matrix4d index_to_world(const Grid& g) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = g.direction[r][c] * g.spacing[c];
    m(r, 3) = g.origin[r];
  }
  return m;
}
}  // namespace

Eigen::Matrix4d world_to_display(const Grid& grid, const Grid& display) {
  if (grid.dims != display.dims)
    throw ArgumentError("display grid " + display.describe() + " does not match " + grid.describe(), {}, "grid");
  return index_to_world(display) * index_to_world(grid).inverse();
}

Camera Camera::framing(const Grid& grid, double azimuth_deg, double elevation_deg, ProjectionKind kind) {
  Camera c;
  const Box box = world_bounds(grid);
  c.target = box.center();
  c.scene_radius = std::max(box.radius(), 1e-9);
  c.azimuth = azimuth_deg;
  c.elevation = elevation_deg;
  c.projection_kind = kind;
  // The bounding sphere fills the vertical field of view with a 5% margin.
  c.distance = c.scene_radius * 1.05 / std::sin(c.fov_y * kDeg / 2);
  c.ortho_height = 2 * c.scene_radius * 1.05;
  return c;
}

void Camera::orbit(double d_azimuth, double d_elevation) {
  azimuth += d_azimuth;
  elevation += d_elevation;
}

void Camera::pan(double dx, double dy) {
  const double h =
      projection_kind == ProjectionKind::orthographic ? ortho_height : 2 * distance * std::tan(fov_y * kDeg / 2);
  target += (dx * right_axis() + dy * up_axis()) * h;
}

void Camera::zoom(double factor) {
  if (!(factor > 0) || !std::isfinite(factor)) throw ArgumentError("zoom factor must be positive", {}, "zoom");
  if (projection_kind == ProjectionKind::orthographic)
    ortho_height /= factor;
  else
    distance /= factor;
}

Eigen::Vector3d Camera::eye() const { return target - distance * view_direction(); }

Eigen::Vector3d Camera::view_direction() const {
  Eigen::Vector3d u, f, s;
  horizontal_frame(up, front, u, f, s);
  const double el = std::clamp(elevation, -89.9, 89.9) * kDeg, az = azimuth * kDeg;
  const Eigen::Vector3d to_eye = std::cos(el) * (-f * std::cos(az) + s * std::sin(az)) + std::sin(el) * u;
  return -to_eye.normalized();
}

Eigen::Vector3d Camera::right_axis() const {
  Eigen::Vector3d u, f, s;
  horizontal_frame(up, front, u, f, s);
  return view_direction().cross(u).normalized();
}

Eigen::Vector3d Camera::up_axis() const { return right_axis().cross(view_direction()); }

Eigen::Matrix4d Camera::view() const {
  const Eigen::Vector3d r = right_axis(), u = up_axis(), d = view_direction(), e = eye();
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = r.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -d.transpose();
  m(0, 3) = -r.dot(e);
  m(1, 3) = -u.dot(e);
  m(2, 3) = d.dot(e);
  return m;
}

double Camera::near_plane() const {
  const double n = distance - scene_radius * 1.01;
  if (projection_kind == ProjectionKind::orthographic) return n;
  return std::max(n, distance * 1e-3);
}

double Camera::far_plane() const { return distance + scene_radius * 1.01; }

Eigen::Matrix4d Camera::projection(double aspect) const {
  if (!(aspect > 0) || !std::isfinite(aspect)) throw ArgumentError("aspect must be positive", {}, "aspect");
  const double n = near_plane(), f = far_plane();
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  if (projection_kind == ProjectionKind::perspective) {
    const double t = 1.0 / std::tan(fov_y * kDeg / 2);
    p(0, 0) = t / aspect;
    p(1, 1) = t;
    p(2, 2) = -(f + n) / (f - n);
    p(2, 3) = -2 * f * n / (f - n);
    p(3, 2) = -1;
  } else {
    const double top = ortho_height / 2, right = top * aspect;
    p(0, 0) = 1 / right;
    p(1, 1) = 1 / top;
    p(2, 2) = -2 / (f - n);
    p(2, 3) = -(f + n) / (f - n);
    p(3, 3) = 1;
  }
  return p;
}

guideme::ScreenProjection Camera::screen_projection(int width, int height) const {
  if (width <= 0 || height <= 0) throw ArgumentError("viewport has no area", {}, "viewport");
  guideme::ScreenProjection s;
  s.view_projection = view_projection(static_cast<double>(width) / height);
  s.x0 = 0;
  s.y0 = 0;
  s.width = width;
  s.height = height;
  return s;
}

guideme::ScreenProjection Camera::screen_projection(int width, int height, const Eigen::Matrix4d& model) const {
  guideme::ScreenProjection s = screen_projection(width, height);
  s.view_projection = s.view_projection * model;
  return s;
}

Ray Camera::ray(double sx, double sy, int width, int height) const {
  return RayGenerator(*this, width, height)(sx, sy);
}

RayGenerator::RayGenerator(const Camera& camera, int width, int height)
    : width_(width), height_(height), perspective_(camera.projection_kind == ProjectionKind::perspective) {
  if (width <= 0 || height <= 0) throw ArgumentError("viewport has no area", {}, "viewport");
  eye_ = camera.eye();
  const Eigen::Matrix4d inv = camera.view_projection(static_cast<double>(width) / height).inverse();
  auto unproject = [&](double sx, double sy, double z) {
    const Eigen::Vector4d ndc(2 * sx / width - 1, 1 - 2 * sy / height, z, 1);
    const Eigen::Vector4d w = inv * ndc;
    return Eigen::Vector3d(w.head<3>() / w.w());
  };
  near0_ = unproject(0, 0, -1);
  near_dx_ = unproject(1, 0, -1) - near0_;
  near_dy_ = unproject(0, 1, -1) - near0_;
  far0_ = unproject(0, 0, 1);
  far_dx_ = unproject(1, 0, 1) - far0_;
  far_dy_ = unproject(0, 1, 1) - far0_;
}

Ray RayGenerator::operator()(double sx, double sy) const {
  const Eigen::Vector3d n = near0_ + sx * near_dx_ + sy * near_dy_;
  const Eigen::Vector3d f = far0_ + sx * far_dx_ + sy * far_dy_;
  Ray r;
  r.direction = (f - n).normalized();
  r.origin = perspective_ ? eye_ : n;
  return r;
}

std::array<double, 4> parse_clip(const std::string& s, const Grid& grid, const std::string& field) {
  const auto bad = [&] {
    return ArgumentError("expected AXIS>FRACTION or AXIS<FRACTION (e.g. y>0.5), got '" + s + "'", {}, field);
  };
  if (s.size() < 3 || (s[1] != '<' && s[1] != '>')) throw bad();
  const int axis = s[0] == 'x' ? 0 : s[0] == 'y' ? 1 : s[0] == 'z' ? 2 : -1;
  if (axis < 0) throw bad();
  double frac = 0;
  try {
    std::size_t used = 0;
    frac = std::stod(s.substr(2), &used);
    if (used != s.size() - 2) throw bad();
  } catch (const std::logic_error&) {
    throw bad();
  }
  if (!std::isfinite(frac)) throw bad();
  const Box b = world_bounds(grid);
  const double v = b.lo[axis] + frac * (b.hi[axis] - b.lo[axis]);
  std::array<double, 4> plane{0, 0, 0, 0};
  plane[static_cast<std::size_t>(axis)] = s[1] == '>' ? 1 : -1;
  plane[3] = s[1] == '>' ? -v : v;
  return plane;
}

}  // namespace mvtf::render
