// Picking and back-projection on the rendered image (§4.4.1 screen-space brush, §4.4.2
// screen-space lasso, §5.4 image-space lasso). Screen coordinates are the camera's
// (camera.hpp): continuous, y down, pixel (px, py) centred at (px + 0.5, py + 0.5).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "mvtf/core/volume.hpp"
#include "mvtf/imgproc/polygon.hpp"
#include "mvtf/render/camera.hpp"
#include "mvtf/render/raycaster.hpp"

namespace mvtf::render {

struct PickHit {
  Index3 voxel{0, 0, 0};                            // the voxel whose opacity exceeded the threshold
  Eigen::Vector3d world = Eigen::Vector3d::Zero();  // the ray sample that reached it
  double t = 0;                                     // its distance along the ray (world units)
  float opacity = 0;                                // voxel_rgba(voxel).a
};

// §4.4.1: casts the ray through `screen` of a width x height viewport and returns the
// first voxel along it (the voxel nearest to each sample, samples step_voxels apart in
// voxels of the smallest spacing) whose classified opacity (Renderer::voxel_rgba: tags,
// TF, context as rendered) exceeds opacity_threshold; nullopt when the ray misses the
// volume or no voxel exceeds it. A clip plane (RenderSettings::clip) skips the samples the
// frame did not draw, so a click on a clipped frame picks what it shows. ArgumentError for a
// viewport without area or a step <= 0.
std::optional<PickHit> pick(const Renderer& scene, const Camera& camera, int width, int height, imgproc::Point2 screen,
                            float opacity_threshold, double step_voxels = 0.5,
                            const std::optional<std::array<double, 4>>& clip = std::nullopt);

// §4.4.2 / §5.4: 1 at every voxel of `grid` whose centre projects inside the closed screen
// polygon (nonzero winding) and lies between the near and far planes, 0 elsewhere: the
// voxels of the polygon's back-projected prism (orthographic) or frustum (perspective).
// The same inside test as guideme::refine_with_screen_lasso (it is used to compute it).
// ArgumentError for fewer than three points or a viewport without area.
Volume<std::uint8_t> back_project(const std::vector<imgproc::Point2>& polygon, const Camera& camera, int width,
                                  int height, const Grid& grid);

}  // namespace mvtf::render
