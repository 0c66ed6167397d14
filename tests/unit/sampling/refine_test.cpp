#include "mvtf/sampling/refine.hpp"

#include <gtest/gtest.h>

#include "mvtf/core/error.hpp"
#include "mvtf/render/camera.hpp"
#include "mvtf/render/raycaster.hpp"

namespace mvtf {
namespace {

Grid grid(std::int64_t n) {
  Grid g;
  g.dims = {n, n, n};
  return g;
}

// Two blobs of classified voxels (id 1) that do not touch, and one of id 2 beside the first.
LabelVolume blobs() {
  LabelVolume l(grid(16));
  for (std::int64_t z = 2; z < 6; ++z)
    for (std::int64_t y = 2; y < 6; ++y)
      for (std::int64_t x = 2; x < 6; ++x) {
        l.voxels()(x, y, z) = 1;
        l.voxels()(x + 8, y + 8, z + 8) = 1;
        l.voxels()(x + 4, y, z) = 2;  // touches the first blob face to face
      }
  return l;
}

std::int64_t count(const Volume<std::uint8_t>& m) {
  std::int64_t n = 0;
  for (auto v : m.values()) n += v != 0;
  return n;
}

TEST(RegionGrowing, SeedInOneBlob_ReturnsThatBlobOnly) {
  const auto allowed = classified_mask(blobs(), {1});
  EXPECT_EQ(count(allowed), 128);
  const auto r = grow_region(allowed, {{3, 3, 3}});
  EXPECT_EQ(count(r), 64);
  EXPECT_TRUE(r(2, 2, 2));
  EXPECT_FALSE(r(10, 10, 10));
  EXPECT_EQ(count(grow_region(allowed, {{3, 3, 3}, {12, 12, 12}})), 128);
  EXPECT_EQ(count(grow_region(allowed, {{0, 0, 0}})), 0);  // a seed off the classified voxels
  EXPECT_THROW(grow_region(allowed, {{16, 0, 0}}), ArgumentError);
  // Any group: the id-2 blob joins the first.
  EXPECT_EQ(count(grow_region(classified_mask(blobs()), {{3, 3, 3}})), 128);
}

TEST(Closing, FillsOneVoxelHoleAndGapKeepsTheRest) {
  Volume<std::uint8_t> m(grid(10));
  for (std::int64_t z = 2; z < 8; ++z)
    for (std::int64_t y = 2; y < 8; ++y)
      for (std::int64_t x = 2; x < 8; ++x) m(x, y, z) = 1;
  m(4, 4, 4) = 0;                                   // hole
  for (std::int64_t y = 2; y < 8; ++y) m(5, y, 2) = 0;  // one-voxel groove on the face
  Volume<std::uint8_t> c = m;
  close_one_voxel(c);
  EXPECT_TRUE(c(4, 4, 4));
  EXPECT_TRUE(c(5, 3, 2));
  EXPECT_EQ(count(c), 216);  // exactly the cube again: closing adds nothing outside it
  // A voxel on the border stays (outside counts as full for the erosion).
  Volume<std::uint8_t> b(grid(4));
  b(0, 0, 0) = 1;
  close_one_voxel(b);
  EXPECT_EQ(count(b), 1);
}

TEST(Refinement, Modes_NewAddRemoveWithClosing) {
  Refinement r(grid(16));
  const Label a = r.add_group("channel");
  const Label b = r.add_group("salt", Color{1, 1, 0});
  EXPECT_EQ(a, 1);
  EXPECT_EQ(b, 2);
  Volume<std::uint8_t> box(grid(16));
  for (std::int64_t z = 0; z < 4; ++z)
    for (std::int64_t y = 0; y < 4; ++y)
      for (std::int64_t x = 0; x < 4; ++x) box(x, y, z) = 1;
  box(1, 1, 1) = 0;  // closed by the refinement
  EXPECT_EQ(r.apply(a, box, SelectionMode::replace), 64);
  // Group b cannot take a's voxels.
  EXPECT_EQ(r.apply(b, box, SelectionMode::add), 0);
  Volume<std::uint8_t> slab(grid(16));
  for (std::int64_t y = 0; y < 16; ++y)
    for (std::int64_t x = 0; x < 16; ++x) slab(x, y, 0) = 1;
  EXPECT_EQ(r.apply(a, slab, SelectionMode::remove), 48);
  EXPECT_EQ(r.apply(b, slab, SelectionMode::add), 256);  // a's slab voxels were freed
  // new replaces the group's voxels.
  Volume<std::uint8_t> one(grid(16));
  one(8, 8, 8) = 1;
  EXPECT_EQ(r.apply(a, one, SelectionMode::replace), 1);
  EXPECT_EQ(r.voxel_count(b), 256);
  EXPECT_THROW(r.apply(7, one, SelectionMode::add), ArgumentError);
}

TEST(Refinement, Export_VisibleGroupsNamedAndColoured) {
  Refinement r(blobs());
  ASSERT_EQ(r.groups().size(), 2u);
  EXPECT_EQ(r.groups()[0].name, "group 1");
  r.set_group({1, "channel", Color{1, 0, 0}, true});
  r.set_visible(2, false);
  const LabelVolume out = r.export_labels();
  EXPECT_EQ(out.present_ids(), (std::vector<Label>{1}));
  ASSERT_NE(out.info(1), nullptr);
  EXPECT_EQ(out.info(1)->name, "channel");
  EXPECT_EQ(out.info(1)->color, (std::array<std::uint8_t, 3>{255, 0, 0}));
  EXPECT_EQ(r.export_labels(false).present_ids(), (std::vector<Label>{1, 2}));
  r.remove_group(1);
  EXPECT_EQ(r.voxel_count(1), 0);
  EXPECT_EQ(r.groups().size(), 1u);
}

TEST(Refinement, SliceBrush_SeedsOnThatSlice) {
  const auto seeds = slice_brush_seeds(grid(16), Axis::Y, 5, {{3, 7}}, 1);
  ASSERT_EQ(seeds.size(), 5u);
  for (const auto& s : seeds) EXPECT_EQ(s[1], 5);
  EXPECT_NE(std::find(seeds.begin(), seeds.end(), Index3{3, 5, 7}), seeds.end());
  EXPECT_THROW(slice_brush_seeds(grid(16), Axis::Y, 16, {{3, 7}}, 1), ArgumentError);
}

// The 3D view: a classified cube in the middle of the volume, seen along the framing
// camera; a click on the image centre picks a voxel of the cube, and a screen lasso over
// the whole viewport keeps exactly the classified voxels.
TEST(Refinement, ScreenSeedAndLasso_ThroughRendererPicking) {
  const Grid g = grid(16);
  auto mv = std::make_shared<MultiVolume>(g);
  Volume<float> v(g, 0.0f);
  Volume<std::uint8_t> allowed(g);
  for (std::int64_t z = 5; z < 11; ++z)
    for (std::int64_t y = 5; y < 11; ++y)
      for (std::int64_t x = 5; x < 11; ++x) v(x, y, z) = 1, allowed(x, y, z) = 1;
  mv->add("v", std::move(v));
  render::Renderer scene(mv);
  auto tags = std::make_shared<LabelVolume>(g);
  for (std::int64_t i = 0; i < allowed.size(); ++i) tags->voxels()[i] = allowed[i];
  scene.set_tags(tags);
  const render::Camera cam = render::Camera::framing(g, 30, 20);
  const auto seeds = screen_seeds(scene, cam, 64, 64, {{32, 32}, {0.5, 0.5}}, 0.1f);
  ASSERT_EQ(seeds.size(), 1u);  // the corner ray misses the cube
  EXPECT_TRUE(allowed(seeds[0][0], seeds[0][1], seeds[0][2]));
  EXPECT_EQ(count(grow_region(allowed, seeds)), 216);
  const auto all = screen_lasso_region(allowed, {{0, 0}, {64, 0}, {64, 64}, {0, 64}}, cam, 64, 64);
  EXPECT_EQ(all.values(), allowed.values());
  const auto none = screen_lasso_region(allowed, {{0, 0}, {4, 0}, {4, 4}, {0, 4}}, cam, 64, 64);
  EXPECT_EQ(count(none), 0);
}

}  // namespace
}  // namespace mvtf
