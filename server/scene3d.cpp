// The studio's 3D view: the library's CPU ray caster (render/raycaster.hpp) with the
// user's groups as tags (§4.5 tag rendering) over a translucent context layer, a 1D TF
// ramp over the context attribute, so the feature is seen inside its surroundings (§5.4).
#include "server/scene3d.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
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
  if (!(v.exaggerate_z >= 0.1 && v.exaggerate_z <= 20))
    throw HttpError(400, "exaggerate_z must lie in [0.1, 20]", "exaggerate_z");
  if (!(v.context >= 0 && v.context <= 20)) throw HttpError(400, "context must lie in [0, 20]", "context");
}

Scene3D::Scene3D(const DatasetState& d)
    : grid_(d.attributes()->grid()),
      volumes_(d.attributes()),
      renderer_(std::make_unique<render::Renderer>(volumes_)) {
  renderer_->set_context(context_tf(*volumes_), 1.0f);
}

std::optional<std::array<double, 4>> Scene3D::clip_plane(const ViewParams& v) const {
  if (v.clip.empty()) return std::nullopt;
  return render::parse_clip(v.clip, display(v), "clip");
}

Grid Scene3D::display(const ViewParams& v) const { return render::display_grid(grid_, v.geometry, v.exaggerate_z); }

render::Camera Scene3D::camera(const ViewParams& v) const {
  render::Camera c = render::Camera::framing(display(v), v.azimuth, v.elevation);
  if (v.z_down) c.up = -Eigen::Vector3d::UnitZ();
  c.zoom(v.zoom);
  return c;
}

guideme::ScreenProjection Scene3D::projection(const ViewParams& v) const {
  return camera(v).screen_projection(v.width, v.height, render::world_to_display(grid_, display(v)));
}

std::array<std::array<double, 2>, 3> Scene3D::axes_on_screen(const ViewParams& v) const {
  const guideme::ScreenProjection p = projection(v);
  const render::Box b = render::world_bounds(grid_);
  const Eigen::Vector3d c = b.center();
  const double r = std::max(b.radius(), 1e-9) * 0.25;
  // A quarter of the radius in the screen's plane: the framing puts the radius at half the
  // width, so this many pixels.
  const double full = p.width / 8;
  std::array<std::array<double, 2>, 3> out{};
  imgproc::Point2 o, e;
  if (!p.project(c, o)) return out;
  for (int k = 0; k < 3; ++k) {
    if (!p.project(c + r * Eigen::Vector3d::Unit(k), e)) continue;
    const double dx = e.x - o.x, dy = e.y - o.y, n = std::hypot(dx, dy);
    // Shorter than a tenth of its length: seen end-on, no direction to draw. Foreshortened
    // axes keep their shorter length, none exceeds 1.
    if (n > 0.1 * full) out[static_cast<std::size_t>(k)] = {dx / std::max(n, full), dy / std::max(n, full)};
  }
  return out;
}

Volume<std::uint8_t> Scene3D::lasso_region(const Volume<std::uint8_t>& allowed,
                                           const std::vector<imgproc::Point2>& polygon, const ViewParams& v) const {
  // The same voxels placed where the frame drew them.
  const VolumeView<const std::uint8_t> placed(allowed.data(), display(v));
  Volume<std::uint8_t> region = screen_lasso_region(placed, polygon, camera(v), v.width, v.height);
  region.grid() = allowed.grid();
  return region;
}

std::shared_lock<std::shared_mutex> Scene3D::renderer_for(const ViewParams& v) {
  const std::tuple<render::Geometry, double, double> want{v.geometry, v.exaggerate_z, v.context};
  for (;;) {
    {
      std::shared_lock lock(mutex_);
      if (want == layout_) return lock;
    }
    // Another layout (another tab may be switching too: check again under the shared lock).
    const Grid grid = display(v);
    std::unique_lock lock(mutex_);
    if (want == layout_) continue;
    auto r = std::make_unique<render::Renderer>(std::make_shared<render::MultiVolumeSource>(volumes_, grid));
    r->set_context(context_tf(*volumes_), static_cast<float>(v.context));
    if (tags_) r->set_tags(tags_, 1.0f, hidden_);
    renderer_ = std::move(r);
    layout_ = want;
  }
}

namespace {
// Copies the voxels of `from` that differ into `to` (same grid), in parallel slabs of 8
// slices; returns one box per 8³ block holding a changed voxel (the renderer's cells).
std::vector<render::VoxelBox> copy_changes(LabelVolume& to, const LabelVolume& from) {
  constexpr std::int64_t kBlock = 8;
  const Index3 dims = from.grid().dims;
  const Label* src = from.voxels().data();
  Label* dst = to.voxels().data();
  const std::int64_t row = dims[0], slab = dims[0] * dims[1];
  const std::int64_t bx = (dims[0] + kBlock - 1) / kBlock, by = (dims[1] + kBlock - 1) / kBlock,
                     bz = (dims[2] + kBlock - 1) / kBlock;
  std::vector<std::uint8_t> dirty(static_cast<std::size_t>(bx * by * bz), 0);
  tbb::parallel_for(std::int64_t{0}, bz, [&](std::int64_t k) {
    for (std::int64_t z = k * kBlock; z < std::min((k + 1) * kBlock, dims[2]); ++z)
      for (std::int64_t y = 0; y < dims[1]; ++y) {
        const Label* s = src + z * slab + y * row;
        Label* t = dst + z * slab + y * row;
        if (std::equal(s, s + row, t)) continue;
        for (std::int64_t x = 0; x < row; ++x)
          if (s[x] != t[x]) {
            t[x] = s[x];
            dirty[static_cast<std::size_t>(x / kBlock + bx * (y / kBlock + by * k))] = 1;
          }
      }
  });
  std::vector<render::VoxelBox> boxes;
  for (std::int64_t k = 0; k < bz; ++k)
    for (std::int64_t j = 0; j < by; ++j)
      for (std::int64_t i = 0; i < bx; ++i)
        if (dirty[static_cast<std::size_t>(i + bx * (j + by * k))])
          boxes.push_back({{i * kBlock, j * kBlock, k * kBlock},
                           {std::min((i + 1) * kBlock, dims[0]) - 1, std::min((j + 1) * kBlock, dims[1]) - 1,
                            std::min((k + 1) * kBlock, dims[2]) - 1}});
  return boxes;
}
}  // namespace

void Scene3D::sync_tags(const DatasetState& d) {
  std::shared_lock labels(d.mutex);
  {
    std::shared_lock mine(mutex_);
    if (d.version == tags_version_) return;
  }
  std::unique_lock lock(mutex_);
  if (d.version == tags_version_) return;
  const std::uint64_t version = d.version;
  hidden_ = d.hidden;
  if (!tags_) {
    tags_ = std::make_shared<LabelVolume>(d.labels);
    labels.unlock();
    renderer_->set_tags(tags_, 1.0f, hidden_);
  } else {
    const std::vector<render::VoxelBox> changed = copy_changes(*tags_, d.labels);
    replace_infos(*tags_, d.labels.infos());
    labels.unlock();
    renderer_->update_tags(changed, hidden_);
  }
  tags_version_ = version;
}

render::Frame Scene3D::render(const DatasetState& d, const ViewParams& v, const Progress& progress) {
  sync_tags(d);
  render::RenderSettings s;
  s.width = v.width;
  s.height = v.height;
  s.coarse_level = v.coarse_level;
  s.background = {0.08f, 0.09f, 0.11f, 1};
  s.clip = clip_plane(v);
  const auto lock = renderer_for(v);
  return render::render_frame(*renderer_, camera(v), s, progress);
}

std::vector<Index3> Scene3D::pick(const DatasetState& d, const ViewParams& v,
                                  const std::vector<imgproc::Point2>& points, float threshold) {
  sync_tags(d);
  const auto clip = clip_plane(v);
  const auto lock = renderer_for(v);
  return screen_seeds(*renderer_, camera(v), v.width, v.height, points, threshold, clip);
}

}  // namespace mvtf::server
