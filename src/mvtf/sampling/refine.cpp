// Feature refinement of §4.4: region growing from seeds restricted to the TF-classified
// voxels (the connected components of imgproc/connected_components that hold a seed),
// the screen-space brush and lasso through the renderer's picking and back-projection
// (render/picking.hpp), the panel-view brush, and the one-voxel morphological closing the
// reference applies after a refinement (imgproc/morphology.hpp).
#include "mvtf/sampling/refine.hpp"

#include <algorithm>
#include <array>

#include "mvtf/core/error.hpp"
#include "mvtf/guideme/extract.hpp"
#include "mvtf/imgproc/morphology.hpp"
#include "mvtf/render/picking.hpp"

namespace mvtf {

Volume<std::uint8_t> classified_mask(const LabelVolume& classification, const std::vector<Label>& groups) {
  const Volume<Label>& v = classification.voxels();
  Volume<std::uint8_t> m(v.grid());
  std::array<bool, 65536> want{};
  for (Label g : groups) want[g] = true;
  for (std::int64_t i = 0; i < v.size(); ++i) m[i] = groups.empty() ? v[i] != 0 : want[v[i]];
  return m;
}

Volume<std::uint8_t> grow_region(VolumeView<const std::uint8_t> allowed, const std::vector<Index3>& seeds,
                                 imgproc::Connectivity connectivity) {
  const Grid& g = allowed.grid();
  for (const Index3& s : seeds)
    if (!g.contains(s[0], s[1], s[2]))
      throw ArgumentError("seed (" + std::to_string(s[0]) + "," + std::to_string(s[1]) + "," + std::to_string(s[2]) +
                              ") is off the grid " + g.describe(),
                          {}, "seed");
  imgproc::ComponentRuns runs;
  runs.build(allowed, connectivity);
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(runs.count()) + 1, 0);
  for (const Index3& s : seeds) keep[static_cast<std::size_t>(runs.label_at(s[0], s[1], s[2]))] = 1;
  keep[0] = 0;
  Volume<std::int32_t> labels(g);
  runs.paint_labels(labels.view());
  Volume<std::uint8_t> out(g);
  for (std::int64_t i = 0; i < out.size(); ++i) out[i] = keep[static_cast<std::size_t>(labels[i])];
  return out;
}

void close_one_voxel(Volume<std::uint8_t>& mask) {
  imgproc::dilate_cube(mask.view());
  imgproc::erode_cube(mask.view(), 1, true);
}

std::vector<Index3> slice_brush_seeds(const Grid& grid, Axis axis, std::int64_t index,
                                      const std::vector<imgproc::Pixel>& stroke, int radius) {
  if (index < 0 || index >= slice_count(grid, axis))
    throw ArgumentError("slice " + std::to_string(index) + " is out of range", {}, "index");
  const auto shape = slice_shape(grid, axis);
  const Image<std::uint8_t> b = brush_selection(stroke, radius, shape[0], shape[1]);
  std::vector<Index3> seeds;
  for (int y = 0; y < b.height; ++y)
    for (int x = 0; x < b.width; ++x)
      if (b(x, y)) seeds.push_back(guideme::slice_to_voxel(axis, index, x, y));
  return seeds;
}

std::vector<Index3> screen_seeds(const render::Renderer& scene, const render::Camera& camera, int width, int height,
                                 const std::vector<imgproc::Point2>& points, float opacity_threshold,
                                 const std::optional<std::array<double, 4>>& clip) {
  std::vector<Index3> seeds;
  for (const auto& p : points)
    if (const auto hit = render::pick(scene, camera, width, height, p, opacity_threshold, 0.5, clip))
      seeds.push_back(hit->voxel);
  return seeds;
}

Volume<std::uint8_t> screen_lasso_region(VolumeView<const std::uint8_t> allowed,
                                         const std::vector<imgproc::Point2>& polygon, const render::Camera& camera,
                                         int width, int height) {
  Volume<std::uint8_t> inside = render::back_project(polygon, camera, width, height, allowed.grid());
  for (std::int64_t i = 0; i < inside.size(); ++i) inside[i] = inside[i] && allowed[i];
  return inside;
}

Refinement::Refinement(const Grid& grid) : labels_(grid) {}

Refinement::Refinement(LabelVolume labels) : labels_(std::move(labels)) {
  // The label table's entries (also groups without voxels yet), then ids without one.
  std::vector<Label> ids;
  for (const LabelInfo& info : labels_.infos())
    if (info.id != 0) ids.push_back(info.id);
  for (Label id : labels_.present_ids()) ids.push_back(id);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  for (Label id : ids) {
    FeatureGroup g;
    g.id = id;
    if (const LabelInfo* info = labels_.info(id)) {
      g.name = info->name;
      g.color = {info->color[0] / 255.0f, info->color[1] / 255.0f, info->color[2] / 255.0f};
    } else {
      g.name = "group " + std::to_string(id);
      const auto c = default_label_color(id);
      g.color = {c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f};
    }
    groups_.push_back(g);
  }
}

const FeatureGroup* Refinement::group(Label id) const {
  for (const auto& g : groups_)
    if (g.id == id) return &g;
  return nullptr;
}

FeatureGroup& Refinement::group_ref(Label id) {
  for (auto& g : groups_)
    if (g.id == id) return g;
  throw ArgumentError("no group " + std::to_string(id), {}, "group");
}

Label Refinement::add_group(const std::string& name, std::optional<Color> color) {
  Label id = 1;
  while (group(id)) {
    if (id == 65535) throw ArgumentError("no free group id", {}, "group");
    ++id;
  }
  FeatureGroup g;
  g.id = id;
  g.name = name;
  if (color) {
    g.color = *color;
  } else {
    const auto c = default_label_color(id);
    g.color = {c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f};
  }
  groups_.push_back(g);
  return id;
}

void Refinement::set_group(const FeatureGroup& group) {
  if (group.id == 0) throw ArgumentError("group id 0 is reserved for unlabelled voxels", {}, "group");
  for (auto& g : groups_)
    if (g.id == group.id) {
      g = group;
      return;
    }
  groups_.push_back(group);
}

void Refinement::set_visible(Label id, bool visible) { group_ref(id).visible = visible; }
void Refinement::set_color(Label id, Color color) { group_ref(id).color = color; }

void Refinement::remove_group(Label id) {
  group_ref(id);
  Volume<Label>& v = labels_.voxels();
  for (std::int64_t i = 0; i < v.size(); ++i)
    if (v[i] == id) v[i] = 0;
  groups_.erase(std::remove_if(groups_.begin(), groups_.end(), [&](const FeatureGroup& g) { return g.id == id; }),
                groups_.end());
}

std::int64_t Refinement::apply(Label id, VolumeView<const std::uint8_t> region, SelectionMode mode, bool closing) {
  group_ref(id);
  Volume<Label>& v = labels_.voxels();
  if (region.dims() != v.dims()) throw ArgumentError("region does not match the label grid", {}, "region");
  for (std::int64_t i = 0; i < v.size(); ++i) {
    const bool in = region[i] != 0;
    switch (mode) {
      case SelectionMode::replace:
        if (v[i] == id && !in) v[i] = 0;
        if (in && v[i] == 0) v[i] = id;
        break;
      case SelectionMode::add:
        if (in && v[i] == 0) v[i] = id;
        break;
      case SelectionMode::remove:
        if (in && v[i] == id) v[i] = 0;
        break;
    }
  }
  if (closing && mode != SelectionMode::remove) {
    Volume<std::uint8_t> m(v.grid());
    for (std::int64_t i = 0; i < v.size(); ++i) m[i] = v[i] == id;
    close_one_voxel(m);
    for (std::int64_t i = 0; i < v.size(); ++i)
      if (m[i] && v[i] == 0) v[i] = id;
  }
  return voxel_count(id);
}

std::int64_t Refinement::voxel_count(Label id) const {
  const Volume<Label>& v = labels_.voxels();
  return std::count(v.values().begin(), v.values().end(), id);
}

LabelVolume Refinement::export_labels(bool visible_only) const {
  LabelVolume out(labels_.grid());
  std::array<bool, 65536> show{};
  for (const auto& g : groups_)
    if (g.visible || !visible_only) {
      show[g.id] = true;
      out.set_info({g.id, g.name, to_rgb8(g.color)});
    }
  const Volume<Label>& v = labels_.voxels();
  for (std::int64_t i = 0; i < v.size(); ++i) out.voxels()[i] = show[v[i]] ? v[i] : 0;
  return out;
}

}  // namespace mvtf
