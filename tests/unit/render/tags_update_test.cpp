// Renderer::update_tags must leave the renderer exactly as a fresh set_tags would: every
// frame (all shadings, coarse and full, several view directions so that the occlusion
// sweeps run both ways along each axis) is compared byte for byte.
#include <gtest/gtest.h>

#include <cmath>

#include "mvtf/render/raycaster.hpp"

namespace mvtf::render {
namespace {

Grid test_grid() {
  Grid g;
  g.dims = {45, 38, 29};  // no multiple of 8: partial macro cells on every axis
  g.spacing = {1, 1.5, 1};
  return g;
}

std::shared_ptr<MultiVolume> context_volume(const Grid& g) {
  Volume<float> v(g);
  for (std::int64_t z = 0; z < g.dims[2]; ++z)
    for (std::int64_t y = 0; y < g.dims[1]; ++y)
      for (std::int64_t x = 0; x < g.dims[0]; ++x)
        v(x, y, z) = 1 + std::sin(0.3f * static_cast<float>(x)) * std::cos(0.2f * static_cast<float>(y + z));
  auto mv = std::make_shared<MultiVolume>(g);
  mv->add("d", std::move(v));
  return mv;
}

TransferFunction context_tf() {
  OneDimensionalTF k;
  k.tf.attribute = {"d", Range{0, 2}};
  Widget1D w;
  w.shape = BoxShape{1.2f, 2.0f};
  w.opacity = 0.05f;
  k.tf.widgets.push_back(w);
  TransferFunction tf;
  tf.kind = k;
  return tf;
}

// Group 1: a ball; group 2: a slab.
LabelVolume initial_labels(const Grid& g) {
  LabelVolume l(g);
  for (std::int64_t z = 0; z < g.dims[2]; ++z)
    for (std::int64_t y = 0; y < g.dims[1]; ++y)
      for (std::int64_t x = 0; x < g.dims[0]; ++x) {
        const double r = std::hypot(x - 20.0, y - 16.0, z - 13.0);
        if (r < 9) l.voxels()(x, y, z) = 1;
        else if (z >= 22 && z <= 24) l.voxels()(x, y, z) = 2;
      }
  l.set_info({1, "ball", {200, 40, 40}});
  l.set_info({2, "slab", {40, 200, 40}});
  return l;
}

// The edit: inside `box`, the ball's upper half is erased and a new group 3 appears.
void edit(LabelVolume& l, const VoxelBox& box) {
  for (std::int64_t z = box.lo[2]; z <= box.hi[2]; ++z)
    for (std::int64_t y = box.lo[1]; y <= box.hi[1]; ++y)
      for (std::int64_t x = box.lo[0]; x <= box.hi[0]; ++x) {
        Label& v = l.voxels()(x, y, z);
        if (v == 1 && z > 13) v = 0;
        else if (v == 0 && (x + y) % 3 == 0) v = 3;
      }
}

struct View {
  double azimuth, elevation;
  Shading shading;
  int coarse;
};

const std::vector<View>& views() {
  static const std::vector<View> v = {
      {30, 20, Shading::occlusion, 0}, {210, -60, Shading::occlusion, 0}, {100, 70, Shading::occlusion, 2},
      {300, 5, Shading::phong, 0},     {30, 20, Shading::none, 2},
  };
  return v;
}

std::vector<std::vector<std::uint8_t>> frames(const Renderer& r, const Grid& g) {
  std::vector<std::vector<std::uint8_t>> out;
  for (const View& v : views()) {
    RenderSettings s;
    s.width = 48;
    s.height = 40;
    s.shading = v.shading;
    s.coarse_level = v.coarse;
    out.push_back(r.render(Camera::framing(g, v.azimuth, v.elevation), s).image.pixels);
  }
  return out;
}

void expect_same_frames(const Renderer& incremental, const Renderer& full, const Grid& g) {
  const auto a = frames(incremental, g), b = frames(full, g);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(a[i] == b[i]) << "view " << i;
}

TEST(TagsUpdate, EditInsideBox_RendersAsAFreshSetTags) {
  const Grid g = test_grid();
  const auto mv = context_volume(g);
  auto labels = std::make_shared<LabelVolume>(initial_labels(g));
  Renderer inc(mv);
  inc.set_context(context_tf(), 1.0f);
  inc.set_tags(labels, 0.8f);
  const auto before = frames(inc, g);  // builds the shading caches and the pyramid
  const VoxelBox box{{9, 5, 8}, {27, 30, 20}};
  edit(*labels, box);
  inc.update_tags(box);

  Renderer full(mv);
  full.set_context(context_tf(), 1.0f);
  full.set_tags(std::make_shared<LabelVolume>(*labels), 0.8f);
  const auto after = frames(full, g);
  for (std::size_t i = 0; i < after.size(); ++i) EXPECT_FALSE(before[i] == after[i]) << "the edit shows in view " << i;
  expect_same_frames(inc, full, g);
}

TEST(TagsUpdate, SecondEditAndHiddenGroup_RendersAsAFreshSetTags) {
  const Grid g = test_grid();
  const auto mv = context_volume(g);
  auto labels = std::make_shared<LabelVolume>(initial_labels(g));
  Renderer inc(mv);
  inc.set_context(context_tf(), 1.0f);
  inc.set_tags(labels);
  frames(inc, g);
  // A one-voxel edit at the grid's far corner (the partial cells), then a colour change
  // with no voxel changed, then a hidden group (a full rescan).
  const VoxelBox corner{{44, 37, 28}, {44, 37, 28}};
  labels->voxels()(44, 37, 28) = 2;
  inc.update_tags(corner);
  frames(inc, g);
  labels->set_info({1, "ball", {10, 10, 250}});
  inc.update_tags(VoxelBox{});
  frames(inc, g);
  inc.update_tags(VoxelBox{}, {2});

  Renderer full(mv);
  full.set_context(context_tf(), 1.0f);
  full.set_tags(std::make_shared<LabelVolume>(*labels), 1.0f, {2});
  expect_same_frames(inc, full, g);
}

TEST(TagsUpdate, NoTags_Throws) {
  const Grid g = test_grid();
  Renderer r(context_volume(g));
  EXPECT_THROW(r.update_tags(VoxelBox{{0, 0, 0}, {1, 1, 1}}), ArgumentError);
}

}  // namespace
}  // namespace mvtf::render
