// Picking (§4.4.1: a voxel along the ray is seeded when its opacity exceeds a threshold)
// marches the camera ray through the volume in index space and tests the voxel nearest to
// each sample; back-projection (§4.4.2, §5.4) is guideme::refine_with_screen_lasso run in
// keep mode on an all-ones label volume, so the 3D lasso and GuideME's image-space lasso
// select exactly the same voxels.
#include "mvtf/render/picking.hpp"

#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "mvtf/core/error.hpp"
#include "mvtf/guideme/refine.hpp"

namespace mvtf::render {

std::optional<PickHit> pick(const Renderer& scene, const Camera& camera, int width, int height, imgproc::Point2 screen,
                            float opacity_threshold, double step_voxels,
                            const std::optional<std::array<double, 4>>& clip) {
  if (width <= 0 || height <= 0) throw ArgumentError("viewport has no area", {}, "viewport");
  if (!(step_voxels > 0) || !std::isfinite(step_voxels)) throw ArgumentError("step must be positive", {}, "step");
  const Grid& g = scene.source().grid();
  Eigen::Matrix3d i2w;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      i2w(r, c) = g.direction[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)] *
                  g.spacing[static_cast<std::size_t>(c)];
  const Eigen::Matrix3d w2i = i2w.inverse();
  const Eigen::Vector3d origin(g.origin[0], g.origin[1], g.origin[2]);
  const Ray ray = camera.ray(screen.x, screen.y, width, height);
  const Eigen::Vector3d o = w2i * (ray.origin - origin), d = w2i * ray.direction;
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double lo = -0.5, hi = static_cast<double>(g.dims[static_cast<std::size_t>(a)]) - 0.5;
    if (std::abs(d[a]) < 1e-300) {
      if (o[a] < lo || o[a] > hi) return std::nullopt;
      continue;
    }
    double ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (!(t1 > t0)) return std::nullopt;
  const double min_spacing = std::min({g.spacing[0], g.spacing[1], g.spacing[2]});
  const double D = step_voxels * min_spacing;
  Index3 previous{-1, -1, -1};
  for (double t = t0 + D / 2; t < t1; t += D) {
    const Eigen::Vector3d p = o + t * d;
    Index3 v;
    for (int a = 0; a < 3; ++a)
      v[static_cast<std::size_t>(a)] = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::lround(p[a])), 0,
                                                                g.dims[static_cast<std::size_t>(a)] - 1);
    if (v == previous) continue;
    if (clip) {
      const Eigen::Vector3d w = ray.origin + t * ray.direction;
      if ((*clip)[0] * w[0] + (*clip)[1] * w[1] + (*clip)[2] * w[2] + (*clip)[3] < 0) continue;
    }
    previous = v;
    const float a = scene.voxel_rgba(v).a;
    if (a > opacity_threshold) {
      PickHit hit;
      hit.voxel = v;
      hit.world = ray.origin + t * ray.direction;
      hit.t = t;
      hit.opacity = a;
      return hit;
    }
  }
  return std::nullopt;
}

Volume<std::uint8_t> back_project(const std::vector<imgproc::Point2>& polygon, const Camera& camera, int width,
                                  int height, const Grid& grid) {
  LabelVolume all(Volume<Label>(grid, Label{1}));
  guideme::refine_with_screen_lasso(all, 1, camera.screen_projection(width, height), polygon,
                                    guideme::RefineMode::keep);
  Volume<std::uint8_t> mask(grid, 0);
  const auto& v = all.voxels();
  for (std::int64_t i = 0; i < mask.size(); ++i) mask[i] = v[i] ? 1 : 0;
  return mask;
}

}  // namespace mvtf::render
