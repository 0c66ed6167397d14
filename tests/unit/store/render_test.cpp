// Out-of-core rendering (§6.1): the ray caster over the brick cache with a budget of 1/20
// of the data. Before any level-0 brick is loaded the frame is exactly the render of the
// pinned coarse level (never garbage); once the bricks the frame needs are resident it
// equals the in-core render pixel for pixel.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "mvtf/render/raycaster.hpp"
#include "mvtf/render/trilinear.hpp"
#include "mvtf/store/build.hpp"
#include "mvtf/store/store_source.hpp"

using namespace mvtf;
using namespace mvtf::store;
namespace fs = std::filesystem;

namespace {

// Samples fixed level-l volumes with the store's level mapping: what a cache holding only
// level l must show.
class LevelSource final : public render::SampleSource {
 public:
  LevelSource(const Grid& g0, std::shared_ptr<const MultiVolume> level, int l) : g0_(g0), mv_(std::move(level)), l_(l) {}
  const Grid& grid() const override { return g0_; }
  int level_count() const override { return l_ + 1; }
  std::size_t attribute_count() const override { return mv_->size(); }
  std::string attribute_name(std::size_t a) const override { return mv_->at(a).name; }
  Range attribute_range(std::size_t) const override { return range_; }
  int sample(const render::Point3f& p, int, const std::size_t* attrs, std::size_t n, float* out) const override {
    const float s = std::ldexp(1.f, l_);
    const render::Point3f q = {(p[0] - (s - 1) / 2) / s, (p[1] - (s - 1) / 2) / s, (p[2] - (s - 1) / 2) / s};
    const render::TrilinearCell c(q, mv_->grid().dims);
    for (std::size_t k = 0; k < n; ++k) out[k] = c.interpolate(mv_->at(attrs[k]).volume->data());
    return l_;
  }
  int resident_level(const render::Point3f&, int) const override { return l_; }
  Range bounds(std::size_t, const Index3&, const Index3&) const override { return range_; }
  Range range_{-10, 10};

 private:
  Grid g0_;
  std::shared_ptr<const MultiVolume> mv_;
  int l_;
};

// `mv` as a store in `dir` (replaced) with chunk³ bricks and no Gaussians, opened.
std::shared_ptr<Store> built_store(const MultiVolume& mv, const fs::path& dir, std::int64_t chunk) {
  fs::remove_all(dir);
  BuildOptions o;
  o.chunk = {chunk, chunk, chunk};
  o.gmm_components = 0;
  build_store(*memory_source(mv), dir.string(), o);
  return std::make_shared<Store>(dir.string());
}

TransferFunction band_tf(const std::string& attribute) {
  OneDimensionalTF k;
  k.tf.attribute = {attribute, Range{-3, 3}};
  k.tf.points = {{-3, Color{0.1f, 0.2f, 1.f}, 1}, {3, Color{1.f, 0.8f, 0.1f}, 1}};
  TransferFunction tf;
  tf.kind = k;
  return tf;
}

}  // namespace

TEST(StoreRender, CacheOneTwentiethOfData_CoarseFirstThenEqualsInCore) {
  // 32 x 32 x 640, two attributes, 16³ bricks: 160 level-0 bricks; a cache of 1/20 of
  // the data holds 8 bricks. Seen from above, with an opaque TF, the rays stop in the
  // top layer of 4 bricks.
  Grid g;
  g.dims = {32, 32, 640};
  auto mv = std::make_shared<MultiVolume>(g);
  for (int a = 0; a < 2; ++a) {
    Volume<float> v(g);
    for (std::int64_t z = 0; z < g.dims[2]; ++z)
      for (std::int64_t y = 0; y < 32; ++y)
        for (std::int64_t x = 0; x < 32; ++x)
          v(x, y, z) = 2.5f * std::sin(0.35f * x + 0.2f * a) * std::cos(0.27f * y) + 0.001f * z;
    mv->add(a ? "b" : "a", std::move(v));
  }
  const fs::path dir = fs::temp_directory_path() / ("mvtf_render_" + std::to_string(::getpid()));
  auto store = built_store(*mv, dir, 16);
  const std::uint64_t data_bytes = static_cast<std::uint64_t>(g.voxel_count()) * 2 * 4;

  render::Camera cam;
  cam.target = Eigen::Vector3d(15.5, 15.5, 639);
  cam.elevation = 89.9;
  cam.distance = 1000;
  cam.scene_radius = 700;
  cam.projection_kind = render::ProjectionKind::orthographic;
  cam.ortho_height = 34;
  render::RenderSettings rs;
  rs.width = rs.height = 48;
  rs.shading = render::Shading::none;
  rs.background = {0, 0, 0, 1};

  render::Renderer incore(std::static_pointer_cast<const MultiVolume>(mv));
  incore.set_tf(band_tf("a"));
  const render::Frame want = incore.render(cam, rs);

  auto cache = std::make_shared<BrickCache>(store, CacheOptions{data_bytes / 20, 0, 0.125});
  const CacheStats st = cache->stats();
  EXPECT_EQ(st.slots, 8u);
  const int pinned = st.pinned_finest_level;
  ASSERT_GT(pinned, 0);
  auto source = std::make_shared<CachedStoreSource>(cache);
  render::Renderer out_of_core(std::static_pointer_cast<const render::SampleSource>(source));
  out_of_core.set_tf(band_tf("a"));

  // Frame 1: nothing loaded yet (no loader threads): the pinned level, exactly.
  const render::Frame first = out_of_core.render(cam, rs);
  EXPECT_EQ(first.level_used, pinned);
  LevelSource coarse(g, std::make_shared<MultiVolume>(store->read_level(pinned)), pinned);
  coarse.range_ = {-3, 3.7f};
  render::Renderer coarse_renderer(std::shared_ptr<const render::SampleSource>(&coarse, [](auto*) {}));
  coarse_renderer.set_tf(band_tf("a"));
  EXPECT_EQ(first.image.pixels, coarse_renderer.render(cam, rs).image.pixels);
  EXPECT_NE(first.image.pixels, want.image.pixels);

  // Load what the frame asked for, render again, until it is fully refined.
  render::Frame f = first;
  int frames = 1;
  while (f.level_used > 0 && frames < 10) {
    cache->begin_frame();
    cache->load_pending();
    f = out_of_core.render(cam, rs);
    ++frames;
  }
  EXPECT_EQ(f.level_used, 0);
  EXPECT_EQ(f.image.pixels, want.image.pixels);
  EXPECT_LE(cache->stats().resident, 8u);
  fs::remove_all(dir);
}

namespace {

// 64³, two attributes, 8³ bricks: levels 0..3 (512, 64, 8, 1 bricks).
struct LevelFixture {
  std::shared_ptr<MultiVolume> mv;
  fs::path dir;
  std::shared_ptr<Store> store;
  explicit LevelFixture(const std::string& name) {
    Grid g;
    g.dims = {64, 64, 64};
    mv = std::make_shared<MultiVolume>(g);
    for (int a = 0; a < 2; ++a) {
      Volume<float> v(g);
      for (std::int64_t z = 0; z < 64; ++z)
        for (std::int64_t y = 0; y < 64; ++y)
          for (std::int64_t x = 0; x < 64; ++x)
            v(x, y, z) = 2.5f * std::sin(0.21f * x + 0.3f * a) * std::cos(0.17f * y) + 0.02f * z - 0.6f;
      mv->add(a ? "b" : "a", std::move(v));
    }
    dir = fs::temp_directory_path() / ("mvtf_render_" + name + "_" + std::to_string(::getpid()));
    store = built_store(*mv, dir, 8);
  }
  ~LevelFixture() { fs::remove_all(dir); }
};

// Resident bricks of each level (what the rays asked for, once load_pending served it).
std::vector<std::int64_t> resident_per_level(const BrickCache& cache) {
  std::vector<std::int64_t> n;
  for (int l = 0; l < cache.store().levels(); ++l) {
    n.push_back(0);
    for (std::int64_t b = 0; b < cache.store().info().brick_count(l); ++b) n.back() += cache.resident(l, b);
  }
  return n;
}

TransferFunction translucent_tf(const std::string& attribute) {
  TransferFunction tf = band_tf(attribute);
  auto& k = std::get<OneDimensionalTF>(tf.kind);
  for (auto& p : k.tf.points) p.opacity = 0.05f;
  return tf;
}

}  // namespace

TEST(StoreRender, FootprintOfFourVoxels_RequestsLevelTwoOnly_ThenEqualsLevelTwoRender) {
  LevelFixture fx("footprint");
  ASSERT_EQ(fx.store->levels(), 4);
  // Every brick fits; only the coarsest level is pinned, and no loader runs.
  auto cache = std::make_shared<BrickCache>(fx.store, CacheOptions{std::uint64_t{4} << 20, 0, 0.0});
  EXPECT_EQ(resident_per_level(*cache), (std::vector<std::int64_t>{0, 0, 0, 1}));
  auto source = std::make_shared<CachedStoreSource>(cache);
  render::Renderer r(std::static_pointer_cast<const render::SampleSource>(source));
  r.set_tf(translucent_tf("a"));

  // Orthographic, 16 rows over 80 voxels: a pixel covers 5 voxels, so level 2 (4-voxel
  // voxels) is the finest needed.
  render::Camera cam = render::Camera::framing(fx.mv->grid(), 30, 20, render::ProjectionKind::orthographic);
  cam.ortho_height = 80;
  render::RenderSettings rs;
  rs.width = rs.height = 16;
  rs.shading = render::Shading::none;
  const render::Frame first = r.render(cam, rs);
  EXPECT_EQ(first.level_used, 3);  // the pinned level answered
  EXPECT_GT(first.coarser_reads, 0u);
  cache->load_pending();
  const std::vector<std::int64_t> loaded = resident_per_level(*cache);
  EXPECT_EQ(loaded[0], 0);
  EXPECT_EQ(loaded[1], 0);
  EXPECT_GT(loaded[2], 0);
  EXPECT_EQ(cache->stats().loads, static_cast<std::uint64_t>(loaded[2]));

  cache->begin_frame();
  const render::Frame refined = r.render(cam, rs);
  EXPECT_EQ(refined.coarser_reads, 0u);
  EXPECT_EQ(refined.level_used, 2);
  EXPECT_EQ(resident_per_level(*cache), loaded);  // nothing more was asked for
  // The same frame as a source holding level 2 alone (same footprint, so the same steps).
  LevelSource level2(fx.mv->grid(), std::make_shared<MultiVolume>(fx.store->read_level(2)), 2);
  level2.range_ = fx.store->info().ranges[0];
  render::Renderer lr(std::shared_ptr<const render::SampleSource>(&level2, [](auto*) {}));
  lr.set_tf(translucent_tf("a"));
  const render::Frame want = lr.render(cam, rs);
  EXPECT_EQ(refined.image.pixels, want.image.pixels);
  EXPECT_EQ(refined.samples, want.samples);
}

TEST(StoreRender, PerspectiveRays_CoarsenWithDistance_NeverFinerThanFootprint) {
  LevelFixture fx("perspective");
  auto cache = std::make_shared<BrickCache>(fx.store, CacheOptions{std::uint64_t{4} << 20, 0, 0.0});
  auto source = std::make_shared<CachedStoreSource>(cache);
  render::Renderer r(std::static_pointer_cast<const render::SampleSource>(source));
  r.set_tf(translucent_tf("a"));
  // Looking along +y from y = -32.5 with 8 rows over a 30° field: a pixel covers
  // k t = 2 tan(15°) / 8 · t = 0.067 t voxels at distance t, 2 voxels (level 1) from
  // t = 29.9 on and 4 voxels (level 2) from t = 59.7. The box's near face is at t = 32:
  // level 1 up to y = 27.2 on the central ray (less off axis), level 2 beyond.
  render::Camera cam;
  cam.target = Eigen::Vector3d(31.5, 31.5, 31.5);
  cam.azimuth = 0;
  cam.elevation = 0;
  cam.distance = 64;
  cam.scene_radius = 60;
  cam.fov_y = 30;
  render::RenderSettings rs;
  rs.width = rs.height = 8;
  rs.shading = render::Shading::none;
  rs.termination = 1;  // every ray runs through the whole box
  r.render(cam, rs);
  cache->load_pending();
  const std::vector<std::int64_t> loaded = resident_per_level(*cache);
  EXPECT_EQ(loaded[0], 0);
  EXPECT_GT(loaded[1], 0);
  EXPECT_GT(loaded[2], 0);
  EXPECT_EQ(loaded[3], 1);
  // Level-1 voxels sampled lie at y <= 27.2, i.e. level-1 voxel y <= 13.4 + 1: bricks of
  // 8 level-1 voxels with y index 0 or 1 only.
  const Index3 nb = fx.store->info().bricks(1);
  for (std::int64_t b = 0; b < fx.store->info().brick_count(1); ++b)
    if (cache->resident(1, b)) {
      EXPECT_LT((b / nb[0]) % nb[1], 2) << "level-1 brick " << b;
    }
  cache->begin_frame();
  const render::Frame refined = r.render(cam, rs);
  EXPECT_EQ(refined.coarser_reads, 0u);
  EXPECT_EQ(refined.level_used, 2);
}
