// The render camera: an orbit camera around a target point in world coordinates (the
// Grid's physical coordinates: origin + direction · diag(spacing) · index), with pan and
// zoom, perspective or orthographic projection. It is the one source of the view and
// projection matrices that the ray caster, picking, back-projection and GuideME's
// image-space lasso share, through guideme::ScreenProjection and its convention:
//
//   clip = projection(aspect) · view · (world, 1)          (OpenGL conventions, right-handed
//   ndc  = clip.xyz / clip.w ∈ [-1, 1]³                      eye space, looking down -z)
//   sx = (ndc.x + 1) / 2 · width,   sy = (1 - ndc.y) / 2 · height      (y grows downwards)
//
// Screen coordinates are continuous: image pixel (px, py) covers [px, px+1) × [py, py+1)
// and its ray passes through the screen point (px + 0.5, py + 0.5), as mouse coordinates
// in a browser canvas do.
//
// Orbit parametrisation (degrees), with `up` the world up axis (default +z, so an axial
// CT stack stands upright) and `front` the horizontal direction the camera looks along at
// azimuth 0 (default +y, i.e. the eye sits on the -y side of the target):
//
//   eye = target + distance · ( cos(el)·(-front·cos(az) + side·sin(az)) + sin(el)·up )
//   side = front × up   (azimuth turns the eye counter-clockwise seen from above)
#pragma once

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <string>

#include "mvtf/core/grid.hpp"
#include "mvtf/guideme/refine.hpp"
#include "mvtf/imgproc/polygon.hpp"

namespace mvtf::render {

enum class ProjectionKind { perspective, orthographic };

// A ray in world coordinates: origin + t · direction, direction of unit length
// (perspective: origin at the eye; orthographic: origin on the near plane).
struct Ray {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
};

// The world-space bounding box of a grid: the hull of its 8 corner voxel *centres*
// extended by half a voxel on each side (the region trilinear sampling covers).
struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  Eigen::Vector3d center() const { return (lo + hi) / 2; }
  double radius() const { return (hi - lo).norm() / 2; }
};
Box world_bounds(const Grid& grid);

// A clip plane {n_x, n_y, n_z, d} (RenderSettings::clip) from "y>0.5": keep the part of the
// grid's world box beyond 50 % of its y extent ("<": below it). ArgumentError naming
// `field` (the CLI's --clip, the server's clip) for anything else.
std::array<double, 4> parse_clip(const std::string& s, const Grid& grid, const std::string& field);

// How a grid is laid out in the 3D view. physical: where the file places it (spacing,
// origin, directions); index: unit voxels from the origin, unrotated, for mixed units such
// as metres × milliseconds, where the physical box is a flat slab. z is then stretched by
// exaggerate_z (a seismic section's vertical exaggeration, > 0).
enum class Geometry { physical, index };
Geometry geometry_from_string(const std::string& name);  // "physical" | "index", else ArgumentError
Grid display_grid(const Grid& grid, Geometry geometry, double exaggerate_z = 1);
// World of `grid` -> world of `display` (the same dims; index space in between). A camera
// framed on the display grid, its view_projection right-multiplied by this, projects the
// data's own world points: picking, the screen lasso and the truth's silhouette keep
// working on the data's grid.
Eigen::Matrix4d world_to_display(const Grid& grid, const Grid& display);

class Camera {
 public:
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double azimuth = 0;    // degrees about `up`
  double elevation = 0;  // degrees above the horizontal plane, clamped to (-89.9, 89.9)
  double distance = 1;   // eye to target, world units (> 0)
  ProjectionKind projection_kind = ProjectionKind::perspective;
  double fov_y = 30;        // perspective: vertical field of view, degrees
  double ortho_height = 1;  // orthographic: world height the viewport shows
  // Radius of the scene around `target` the near/far planes must enclose.
  double scene_radius = 1;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d front = Eigen::Vector3d::UnitY();

  // A camera that frames the grid's bounding box at (azimuth, elevation): target at the
  // box centre, the whole box (its bounding sphere) visible in a square viewport.
  static Camera framing(const Grid& grid, double azimuth_deg, double elevation_deg,
                        ProjectionKind kind = ProjectionKind::perspective);

  // Interaction: orbit adds degrees; pan moves target and eye in the view plane by a
  // fraction of the viewport height (dx right, dy up); zoom by factor f > 1 comes closer
  // (perspective: distance / f; orthographic: ortho_height / f). ArgumentError for f <= 0.
  void orbit(double d_azimuth, double d_elevation);
  void pan(double dx, double dy);
  void zoom(double factor);

  Eigen::Vector3d eye() const;
  // Orthonormal camera frame in world coordinates: right, up (on screen), and the unit
  // viewing direction (from the eye towards the target).
  Eigen::Vector3d right_axis() const;
  Eigen::Vector3d up_axis() const;
  Eigen::Vector3d view_direction() const;

  // World -> eye (right-handed, the camera looks down -z).
  Eigen::Matrix4d view() const;
  // Eye -> clip for a viewport aspect (width / height); near/far enclose the sphere of
  // scene_radius around the target (perspective near >= distance·1e-3).
  Eigen::Matrix4d projection(double aspect) const;
  Eigen::Matrix4d view_projection(double aspect) const { return projection(aspect) * view(); }
  double near_plane() const;
  double far_plane() const;

  // What picking, back-projection and GuideME's screen lasso take: view_projection for
  // the viewport's aspect, x0 = y0 = 0. ArgumentError if width or height <= 0.
  guideme::ScreenProjection screen_projection(int width, int height) const;
  // The same for points of another world, mapped into this camera's by `model` first
  // (world_to_display: a camera framed on the display grid projecting the data's points).
  guideme::ScreenProjection screen_projection(int width, int height, const Eigen::Matrix4d& model) const;

  // The ray through screen point (sx, sy) of a width × height viewport (continuous
  // screen coordinates, see above); pixel (px, py)'s ray is ray(px + 0.5, py + 0.5, ...).
  Ray ray(double sx, double sy, int width, int height) const;
};

// Generates the rays of a viewport cheaply: ray(sx, sy) = origin(sx, sy) + t · dir(sx, sy)
// with origin and direction bilinear in (sx, sy) (exact for both projections, since the
// inverse view-projection maps screen lines to world lines), so a tile of pixels costs
// a few multiply-adds per ray instead of a 4x4 inverse.
class RayGenerator {
 public:
  RayGenerator(const Camera& camera, int width, int height);
  Ray operator()(double sx, double sy) const;
  Ray pixel(int px, int py) const { return (*this)(px + 0.5, py + 0.5); }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int width_, height_;
  bool perspective_;
  Eigen::Vector3d eye_;
  // Near-plane and far-plane points at screen (0,0), plus their change per unit sx, sy.
  Eigen::Vector3d near0_, near_dx_, near_dy_, far0_, far_dx_, far_dy_;
};

}  // namespace mvtf::render
