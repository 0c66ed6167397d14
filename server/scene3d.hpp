// The studio's 3D view (§5.4): one Renderer per dataset (render/raycaster.hpp) drawing the
// user's groups as tags in their colours over the context attribute rendered
// translucently, through the orbit camera (render/camera.hpp) that the image-space lasso
// then uses to project voxels, so a lasso drawn on a frame selects what that frame shows.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>
#include <shared_mutex>

#include "mvtf/render/raycaster.hpp"
#include "server/studio.hpp"

namespace mvtf::server {

// What the client sends for a frame and for a lasso drawn on it.
struct ViewParams {
  double azimuth = 30, elevation = 20;  // degrees
  double zoom = 1;                      // > 0; 1 frames the whole volume
  int width = 512, height = 512;
  int coarse_level = 0;                 // progressive: 2 while orbiting, 0 at rest
  // How the volume is laid out (render::display_grid): physical, or index (unit voxels,
  // for mixed units such as a survey's metres x milliseconds), z stretched by exaggerate_z.
  render::Geometry geometry = render::Geometry::physical;
  double exaggerate_z = 1;
  bool z_down = false;  // z points down the screen (a seismic time or depth axis)
  // The context's opacity, times its default (1: a haze the groups show through; 0: none).
  double context = 1;
  std::string clip{};  // "y>0.5" (render::parse_clip) keeps the volume beyond a plane; "": all
};

class Scene3D {
 public:
  explicit Scene3D(const DatasetState& d);

  // The camera frames the view's layout of the volume (display_grid); projection maps the
  // data's own world points through it (world_to_display), so the image-space lasso and
  // the screen points act on the data's grid whatever the layout.
  Grid display(const ViewParams& v) const;
  render::Camera camera(const ViewParams& v) const;
  guideme::ScreenProjection projection(const ViewParams& v) const;
  // Where the world's x, y and z axes point on frame `v` (screen pixels, y down, unit
  // length; 0, 0 for one seen end-on), for the orientation marker.
  std::array<std::array<double, 2>, 3> axes_on_screen(const ViewParams& v) const;
  // The frame (RGBA) with the dataset's current groups; Cancelled through `progress`.
  render::Frame render(const DatasetState& d, const ViewParams& v, const Progress& progress);
  // §4.4.1: for each screen point of frame `v`, the first voxel along its ray whose opacity
  // as drawn (the groups' tags over the context) exceeds `threshold` (screen_seeds).
  std::vector<Index3> pick(const DatasetState& d, const ViewParams& v, const std::vector<imgproc::Point2>& points,
                           float threshold);
  // §4.4.2: the voxels of `allowed` (the data's grid) inside the back-projection of the
  // polygon drawn on frame `v`.
  Volume<std::uint8_t> lasso_region(const Volume<std::uint8_t>& allowed, const std::vector<imgproc::Point2>& polygon,
                                    const ViewParams& v) const;

 private:
  void sync_tags(const DatasetState& d);
  // The view's clip plane in its layout (render::parse_clip), none without one: the frame
  // and the pick on it cut the volume alike.
  std::optional<std::array<double, 4>> clip_plane(const ViewParams& v) const;
  // The renderer on the view's layout, shared-locked (a new renderer with the context and
  // the tags when the layout changes; the frames of one layout share one).
  std::shared_lock<std::shared_mutex> renderer_for(const ViewParams& v);

  Grid grid_;
  std::shared_ptr<const MultiVolume> volumes_;
  std::shared_mutex mutex_;  // set_* and tags_ writes exclusive, render shared (raycaster.hpp's rule)
  std::tuple<render::Geometry, double, double> layout_{render::Geometry::physical, 1.0, 1.0};  // the renderer's (and its context)
  std::unique_ptr<render::Renderer> renderer_;
  // The renderer's copy of the groups, brought up to date in place by each sync (only the
  // voxels that differ are written, and the renderer rescans only around them).
  std::shared_ptr<LabelVolume> tags_;
  std::vector<Label> hidden_;  // the groups the tags hide
  std::uint64_t tags_version_ = ~std::uint64_t{0};
};

// Bounds and defaults of ViewParams, ArgumentError naming the field otherwise.
void check_view(const ViewParams& v, int max_side);

}  // namespace mvtf::server
