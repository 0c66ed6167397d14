// The studio's 3D view: the library's CPU ray caster (render/raycaster.hpp) with the
// user's groups as tags (§4.5 tag rendering) over a translucent context layer, a 1D TF
// ramp over the context attribute, so the feature is seen inside its surroundings (§5.4).
#include "server/scene3d.hpp"

#include <cmath>
#include <mutex>

#include "mvtf/sampling/refine.hpp"
#include "server/errors.hpp"

namespace mvtf::server {

namespace {
TransferFunction context_tf(const MultiVolume& mv) {
  const Attribute& a = mv.at(mv.context_index());
  const float lo = a.range.min, w = a.range.width() > 0 ? a.range.width() : 1.0f;
  OneDimensionalTF one;
  one.group = {1, "context", {0.8f, 0.8f, 0.8f}};
  one.tf.attribute = {a.name, a.range};
  // Opacity per voxel: a ray crosses ~100 voxels of tissue, so even 0.004 leaves the
  // context a haze that the tags show through (absent below a quarter of the range: air).
  one.tf.points = {{lo, {0.6f, 0.6f, 0.65f}, 0.0f},
                   {lo + 0.25f * w, {0.7f, 0.7f, 0.72f}, 0.0f},
                   {lo + 0.5f * w, {0.8f, 0.8f, 0.8f}, 0.002f},
                   {lo + w, {0.95f, 0.95f, 0.95f}, 0.006f}};
  TransferFunction tf;
  tf.name = "context";
  tf.kind = one;
  return tf;
}
}  // namespace

void check_view(const ViewParams& v, int max_side) {
  if (!std::isfinite(v.azimuth) || !std::isfinite(v.elevation)) throw HttpError(400, "angles must be finite", "azimuth");
  if (!(v.zoom > 0.05 && v.zoom < 50)) throw HttpError(400, "zoom must lie in (0.05, 50)", "zoom");
  if (v.width < 1 || v.height < 1 || v.width > max_side || v.height > max_side)
    throw HttpError(400, "frame size must be 1.." + std::to_string(max_side), "width");
  if (v.coarse_level < 0 || v.coarse_level > 4) throw HttpError(400, "level must be 0..4", "level");
}

Scene3D::Scene3D(const DatasetState& d)
    : grid_(d.attributes()->grid()), renderer_(d.attributes()) {
  renderer_.set_context(context_tf(*d.attributes()), 1.0f);
}

render::Camera Scene3D::camera(const ViewParams& v) const {
  render::Camera c = render::Camera::framing(grid_, v.azimuth, v.elevation);
  c.zoom(v.zoom);
  return c;
}

guideme::ScreenProjection Scene3D::projection(const ViewParams& v) const {
  return camera(v).screen_projection(v.width, v.height);
}

void Scene3D::sync_tags(const DatasetState& d) {
  std::shared_ptr<LabelVolume> tags;
  std::vector<Label> hidden;
  std::uint64_t version = 0;
  {
    std::shared_lock lock(d.mutex);
    {
      std::shared_lock mine(mutex_);
      if (d.version == tags_version_) return;
    }
    tags = std::make_shared<LabelVolume>(d.labels);
    hidden = d.hidden;
    version = d.version;
  }
  std::unique_lock lock(mutex_);
  if (version == tags_version_) return;
  renderer_.set_tags(std::move(tags), 1.0f, std::move(hidden));
  tags_version_ = version;
}

render::Frame Scene3D::render(const DatasetState& d, const ViewParams& v, const Progress& progress) {
  sync_tags(d);
  render::RenderSettings s;
  s.width = v.width;
  s.height = v.height;
  s.coarse_level = v.coarse_level;
  s.background = {0.08f, 0.09f, 0.11f, 1};
  std::shared_lock lock(mutex_);
  return render::render_frame(renderer_, camera(v), s, progress);
}

std::vector<Index3> Scene3D::pick(const DatasetState& d, const ViewParams& v,
                                  const std::vector<imgproc::Point2>& points, float threshold) {
  sync_tags(d);
  std::shared_lock lock(mutex_);
  return screen_seeds(renderer_, camera(v), v.width, v.height, points, threshold);
}

}  // namespace mvtf::server
