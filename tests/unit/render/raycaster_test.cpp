#include "mvtf/render/raycaster.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "mvtf/render/scene.hpp"

namespace mvtf::render {
namespace {

std::shared_ptr<MultiVolume> volume(const Grid& g,
                                    const std::function<float(std::int64_t, std::int64_t, std::int64_t)>& f,
                                    const std::string& name = "d") {
  Volume<float> v(g);
  for (std::int64_t z = 0; z < g.dims[2]; ++z)
    for (std::int64_t y = 0; y < g.dims[1]; ++y)
      for (std::int64_t x = 0; x < g.dims[0]; ++x) v(x, y, z) = f(x, y, z);
  auto mv = std::make_shared<MultiVolume>(g);
  mv->add(name, std::move(v));
  return mv;
}

// 1D TF: opacity `alpha` (white) for values in [lo, hi] over the range [0, 2].
TransferFunction box_tf(float lo, float hi, float alpha, const std::string& name = "d") {
  OneDimensionalTF k;
  k.tf.attribute = {name, Range{0, 2}};
  Widget1D w;
  w.shape = BoxShape{lo, hi};
  w.opacity = alpha;
  k.tf.widgets.push_back(w);
  TransferFunction tf;
  tf.kind = k;
  return tf;
}

RenderSettings plain(int w, int h) {
  RenderSettings s;
  s.width = w;
  s.height = h;
  s.shading = Shading::none;
  s.background = {0, 0, 0, 0};
  s.termination = 1;
  return s;
}

// An orthographic camera looking along +y at a grid of spacing 1, one pixel per voxel:
// pixel (px, py) <-> voxel column x = px, z = nz - 1 - py.
Camera pixel_camera(const Grid& g) {
  Camera c = Camera::framing(g, 0, 0, ProjectionKind::orthographic);
  c.ortho_height = static_cast<double>(g.dims[2]);
  return c;
}

std::uint8_t alpha_at(const Frame& f, int x, int y) {
  return f.image.pixels
      [(static_cast<std::size_t>(y) * static_cast<std::size_t>(f.image.width) + static_cast<std::size_t>(x)) * 4 + 3];
}

TEST(Raycaster, ConstantSlab_CompositesToAnalyticOpacity) {
  for (const double step : {0.5, 0.3, 1.0, 0.77}) {
    for (const double sy : {1.0, 2.0}) {
      Grid g;
      g.dims = {8, 20, 8};
      g.spacing = {1, sy, 1};
      Renderer r(volume(g, [](auto, auto, auto) { return 1.0f; }));
      r.set_tf(box_tf(0.5f, 1.5f, 0.1f));
      RenderSettings s = plain(8, 8);
      s.step = step;
      const Frame f = r.render(pixel_camera(g), s);
      // Path length 20 * sy world units = 20 * sy voxels of the smallest spacing (1).
      const double expected = 1 - std::pow(0.9, 20 * sy);
      EXPECT_NEAR(alpha_at(f, 4, 4) / 255.0, expected, 0.6 / 255) << "step " << step << " spacing " << sy;
      EXPECT_EQ(f.image.pixels[(4 * 8 + 4) * 4], 255);  // white, straight alpha
    }
  }
}

// An opaque surface across a linear ramp (v = y / 39, opaque from v = 0.5 on, colour 0 -> 1
// over the next 0.02 = 0.78 voxel), seen head-on: without jittered ray starts every pixel
// would hit the same sample depth (a flat colour, and on curved surfaces the wood-grain
// rings); with them the hit depth varies by up to one step, and never by more.
TEST(Raycaster, JitteredRayStarts_HitDepthVariesWithinOneStep) {
  Grid g;
  g.dims = {8, 40, 8};
  Renderer r(volume(g, [](auto, auto y, auto) { return static_cast<float>(y) / 39.0f; }));
  OneDimensionalTF k;
  k.tf.attribute = {"d", Range{0, 1}};
  k.tf.points = {{0.499f, {0, 0, 0}, 0}, {0.5f, {0, 0, 0}, 1}, {0.52f, {1, 1, 1}, 1}};
  TransferFunction tf;
  tf.kind = k;
  tf.bins = 4096;
  r.set_tf(tf);
  const Frame f = r.render(pixel_camera(g), plain(8, 8));
  std::set<int> reds;
  for (int py = 0; py < 8; ++py)
    for (int px = 0; px < 8; ++px) {
      EXPECT_EQ(alpha_at(f, px, py), 255);
      const int red = f.image.pixels[(static_cast<std::size_t>(py) * 8 + static_cast<std::size_t>(px)) * 4];
      // The first sample at or past v = 0.5 lies within one step (0.5 voxel, Δv = 0.0128):
      // colour at most 0.0128 / 0.02 = 0.64.
      EXPECT_LE(red, static_cast<int>(0.64 * 255) + 2) << px << "," << py;
      reds.insert(red);
    }
  EXPECT_GE(reds.size(), 8u);
}

TEST(Raycaster, ClipPlane_ShortensThePathToTheKeptHalfSpace) {
  Grid g;
  g.dims = {8, 20, 8};
  Renderer r(volume(g, [](auto, auto, auto) { return 1.0f; }));
  r.set_tf(box_tf(0.5f, 1.5f, 0.1f));
  RenderSettings s = plain(8, 8);
  s.clip = std::array<double, 4>{0, 1, 0, -9.5};  // keep y >= 9.5: 10 of the 20 voxels
  const Frame f = r.render(pixel_camera(g), s);
  EXPECT_NEAR(alpha_at(f, 4, 4) / 255.0, 1 - std::pow(0.9, 10), 0.6 / 255);
  s.clip = std::array<double, 4>{0, 1, 0, -100};  // nothing kept
  EXPECT_EQ(alpha_at(r.render(pixel_camera(g), s), 4, 4), 0);
}

TEST(Raycaster, OrthographicBox_HasExactSilhouette) {
  Grid g;
  g.dims = {32, 32, 32};
  auto in_box = [](std::int64_t x, std::int64_t y, std::int64_t z) {
    return x >= 8 && x <= 15 && y >= 4 && y <= 27 && z >= 10 && z <= 19;
  };
  Renderer r(volume(g, [&](auto x, auto y, auto z) { return in_box(x, y, z) ? 1.0f : 0.0f; }));
  r.set_tf(box_tf(0.5f, 1.5f, 1.0f));
  const Frame f = r.render(pixel_camera(g), plain(32, 32));
  for (int py = 0; py < 32; ++py)
    for (int px = 0; px < 32; ++px) {
      const int z = 31 - py;
      const bool inside = px >= 8 && px <= 15 && z >= 10 && z <= 19;
      EXPECT_EQ(alpha_at(f, px, py), inside ? 255 : 0) << px << "," << py;
    }
}

TEST(Raycaster, EmptySpaceSkipping_SameImageFewerSamples) {
  Grid g;
  g.dims = {40, 40, 40};
  auto mv = volume(g, [](auto x, auto y, auto z) {
    const double r = std::hypot(x - 25.0, y - 18.0, z - 20.0);
    return static_cast<float>(std::max(0.0, 1.2 - r / 8));
  });
  Renderer r(mv);
  r.set_tf(box_tf(0.6f, 2.0f, 0.3f));
  const Camera c = Camera::framing(g, 30, 20);
  RenderSettings s = plain(48, 48);
  s.shading = Shading::occlusion;
  const Frame skip = r.render(c, s);
  s.empty_space_skipping = false;
  const Frame full = r.render(c, s);
  EXPECT_EQ(skip.image.pixels, full.image.pixels);
  EXPECT_LT(skip.samples * 3, full.samples);
}

TEST(Raycaster, SameFrame_WhateverTheThreadCount) {
  Grid g;
  g.dims = {24, 24, 24};
  auto mv = volume(g, [](auto x, auto y, auto z) { return static_cast<float>((x * 7 + y * 3 + z * 5) % 17) / 8.5f; });
  Renderer r(mv);
  r.set_tf(box_tf(0.9f, 1.4f, 0.4f));
  RenderSettings s = plain(40, 30);
  s.shading = Shading::phong;
  const Camera c = Camera::framing(g, 10, 35);
  const Frame a = r.render(c, s);
  Frame b;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    b = r.render(c, s);
  }
  EXPECT_EQ(a.image.pixels, b.image.pixels);
  EXPECT_EQ(a.samples, b.samples);
}

TEST(Raycaster, Tags_LargestNeighbourTagAboveHalf) {
  Grid g;
  g.dims = {8, 8, 8};
  Renderer r(volume(g, [](auto, auto, auto) { return 0.0f; }));
  auto tags = std::make_shared<LabelVolume>(g);
  tags->voxels()(3, 3, 3) = 2;
  tags->voxels()(4, 3, 3) = 5;
  tags->set_info({2, "two", {255, 0, 0}});
  tags->set_info({5, "five", {0, 0, 255}});
  r.set_tags(tags, 0.75f);
  // At voxel 3 itself the larger tag 5 of its neighbour has weight 0: nothing (§4.5's
  // simplification favours the largest tag of the neighbourhood).
  EXPECT_EQ(r.sample_rgba({3.0f, 3, 3}).a, 0);
  EXPECT_EQ(r.sample_rgba({3.45f, 3, 3}).a, 0);  // tag 5 weighs 0.45
  const Rgba five = r.sample_rgba({3.6f, 3, 3});
  EXPECT_FLOAT_EQ(five.a, 0.75f);
  EXPECT_FLOAT_EQ(five.b, 1.0f);
  EXPECT_EQ(r.sample_rgba({4.0f, 3.45f, 3}).b, 1.0f);  // weight 0.55 > 0.5
  EXPECT_EQ(r.sample_rgba({4.0f, 3.55f, 3}).a, 0);     // weight 0.45
  // The voxel itself is what picking sees: its own tag.
  EXPECT_FLOAT_EQ(r.voxel_rgba({3, 3, 3}).r, 1.0f);
  // Hidden tags drop out before the maximum is taken: tag 2 then shows at voxel 3.
  r.set_tags(tags, 1.0f, {5});
  EXPECT_FLOAT_EQ(r.sample_rgba({3.2f, 3, 3}).r, 1.0f);
  EXPECT_EQ(r.sample_rgba({4.0f, 3, 3}).a, 0);
}

TEST(Raycaster, TagsOverContext_TagColourWinsContextFillsTheRest) {
  Grid g;
  g.dims = {16, 16, 16};
  Renderer r(volume(g, [](auto, auto, auto) { return 1.0f; }));
  auto tags = std::make_shared<LabelVolume>(g);
  tags->voxels()(8, 8, 8) = 1;
  tags->set_info({1, "t", {0, 255, 0}});
  r.set_tags(tags);
  r.set_context(box_tf(0.5f, 1.5f, 0.5f), 0.2f);
  EXPECT_FLOAT_EQ(r.sample_rgba({8, 8, 8}).g, 1.0f);
  EXPECT_FLOAT_EQ(r.sample_rgba({8, 8, 8}).a, 1.0f);
  const Rgba ctx = r.sample_rgba({2, 2, 2});
  EXPECT_FLOAT_EQ(ctx.a, 0.1f);
  EXPECT_FLOAT_EQ(ctx.r, 1.0f);
}

TEST(Raycaster, CancelledToken_ThrowsCancelled) {
  Grid g;
  g.dims = {16, 16, 16};
  Renderer r(volume(g, [](auto, auto, auto) { return 1.0f; }));
  r.set_tf(box_tf(0.5f, 1.5f, 0.1f));
  LatestFrame latest;
  const auto first = latest.next();
  const auto second = latest.next();
  EXPECT_TRUE(first->load());
  EXPECT_FALSE(second->load());
  EXPECT_THROW(r.render(Camera::framing(g, 0, 0), plain(16, 16), Progress({}, first.get())), Cancelled);
  EXPECT_NO_THROW(r.render(Camera::framing(g, 0, 0), plain(16, 16), Progress({}, second.get())));
}

TEST(LatestFrame, NumberedRequests_ALateOlderOneCannotCancelTheNewer) {
  LatestFrame latest;
  const auto third = latest.next(3);
  const auto second = latest.next(2);  // reached the server after the third
  EXPECT_TRUE(second->load());
  EXPECT_FALSE(third->load());
  const auto fourth = latest.next(4);
  EXPECT_TRUE(third->load());
  EXPECT_FALSE(fourth->load());
  const auto unnumbered = latest.next();  // always the newest
  EXPECT_TRUE(fourth->load());
  EXPECT_FALSE(unnumbered->load());
}

TEST(Raycaster, CoarseLevel_FullSizeImageFromFewerSamples) {
  Grid g;
  g.dims = {32, 32, 32};
  Renderer r(volume(g, [](auto x, auto, auto) { return x > 10 ? 1.0f : 0.0f; }));
  r.set_tf(box_tf(0.5f, 1.5f, 0.2f));
  RenderSettings s = plain(64, 64);
  const Frame fine = r.render(Camera::framing(g, 20, 20), s);
  s.coarse_level = 2;
  const Frame coarse = r.render(Camera::framing(g, 20, 20), s);
  EXPECT_EQ(coarse.image.width, 64);
  EXPECT_EQ(coarse.image.height, 64);
  EXPECT_LT(coarse.samples * 16, fine.samples);
  EXPECT_EQ(coarse.level_used, 2);  // read from the renderer's in-core pyramid
  EXPECT_EQ(fine.level_used, 0);
}

TEST(Raycaster, BadSettings_ThrowArgumentError) {
  Grid g;
  g.dims = {4, 4, 4};
  Renderer r(volume(g, [](auto, auto, auto) { return 1.0f; }));
  RenderSettings s = plain(0, 4);
  EXPECT_THROW(r.render(Camera::framing(g, 0, 0), s), ArgumentError);
  s = plain(4, 4);
  s.step = 0;
  EXPECT_THROW(r.render(Camera::framing(g, 0, 0), s), ArgumentError);
  EXPECT_THROW(r.set_tf(box_tf(0, 1, 1, "missing")), ArgumentError);
  Grid other;
  other.dims = {5, 4, 4};
  EXPECT_THROW(r.set_tags(std::make_shared<LabelVolume>(other)), ArgumentError);
  EXPECT_THROW(shading_from_string("toon"), ArgumentError);
}

// A source that is not the in-core one goes through the virtual interface and reports
// the level it answered from.
class CoarseOnlySource final : public SampleSource {
 public:
  explicit CoarseOnlySource(std::shared_ptr<const MultiVolume> mv) : in_(std::move(mv)) {}
  const Grid& grid() const override { return in_.grid(); }
  int level_count() const override { return 3; }
  std::size_t attribute_count() const override { return in_.attribute_count(); }
  std::string attribute_name(std::size_t a) const override { return in_.attribute_name(a); }
  Range attribute_range(std::size_t a) const override { return in_.attribute_range(a); }
  int sample(const Point3f& p, int level, const std::size_t* attrs, std::size_t n, float* out) const override {
    in_.sample(p, 0, attrs, n, out);
    return std::max(level, 1);
  }
  int resident_level(const Point3f&, int level) const override { return std::max(level, 1); }
  Range bounds(std::size_t a, const Index3& lo, const Index3& hi) const override { return in_.bounds(a, lo, hi); }

 private:
  MultiVolumeSource in_;
};

TEST(Raycaster, GenericSource_SameImageAsInCoreAndReportsLevel) {
  Grid g;
  g.dims = {20, 20, 20};
  auto mv = volume(g, [](auto x, auto y, auto z) { return static_cast<float>(x + y + z) / 30.0f; });
  Renderer a(mv), b(std::make_shared<CoarseOnlySource>(mv));
  a.set_tf(box_tf(1.0f, 1.6f, 0.3f));
  b.set_tf(box_tf(1.0f, 1.6f, 0.3f));
  const RenderSettings s = plain(24, 24);
  const Frame fa = a.render(Camera::framing(g, 45, 30), s), fb = b.render(Camera::framing(g, 45, 30), s);
  EXPECT_EQ(fa.image.pixels, fb.image.pixels);
  EXPECT_EQ(fa.level_used, 0);
  EXPECT_EQ(fb.level_used, 1);
}

TEST(Raycaster, ContextTf_SignedRangeIsOpaqueAtBothEnds) {
  const TransferFunction tf = context_tf("amp", Range{-2, 2});
  const CompiledTF c = compile_tf(tf);
  float lo = -2, mid = 0, hi = 2;
  EXPECT_GT(c.sample(&lo).rgba.a, 0.5f);
  EXPECT_LT(c.sample(&mid).rgba.a, 0.01f);  // the bin centre next to 0
  EXPECT_GT(c.sample(&hi).rgba.a, 0.5f);
  const CompiledTF p = compile_tf(context_tf("ct", Range{0, 10}));
  float zero = 0, ten = 10;
  EXPECT_EQ(p.sample(&zero).rgba.a, 0.0f);
  EXPECT_GT(p.sample(&ten).rgba.a, 0.5f);
}

// Three smooth attributes whose joint values vary across the volume, so a multivariate TF
// selects a compact region and most cells are skippable.
std::shared_ptr<MultiVolume> three_attributes(const Grid& g) {
  auto mv = std::make_shared<MultiVolume>(g);
  const char* names[] = {"a", "b", "c"};
  for (int k = 0; k < 3; ++k) {
    Volume<float> v(g);
    for (std::int64_t z = 0; z < g.dims[2]; ++z)
      for (std::int64_t y = 0; y < g.dims[1]; ++y)
        for (std::int64_t x = 0; x < g.dims[0]; ++x) {
          const double c[3] = {static_cast<double>(x), static_cast<double>(y), static_cast<double>(z)};
          v(x, y, z) = static_cast<float>(c[k] / static_cast<double>(g.dims[static_cast<std::size_t>(k)]) +
                                          0.1 * std::sin(0.3 * c[(k + 1) % 3]));
        }
    mv->add(names[k], std::move(v));
  }
  return mv;
}

Widget2D rect(float x0, float y0, float x1, float y1) {
  Widget2D w;
  w.shape = RectangleShape{{x0, y0}, {x1, y1}};
  w.opacity = 0.6f;
  return w;
}

// The bin-space cell tests are conservative: with skipping on, the frame is identical.
// (The generic source also keeps the in-core voxel test out, so the clauses alone decide.)
TEST(Raycaster, MultivariateTfs_SkippingLeavesTheFrameUnchanged) {
  Grid g;
  g.dims = {40, 36, 32};
  auto mv = three_attributes(g);
  TransferFunction two_d;
  {
    TwoDimensionalTF k;
    k.x = {"a", Range{-0.2f, 1.2f}};
    k.y = {"c", Range{-0.2f, 1.2f}};
    k.groups = {{1, "g", {1, 0.5f, 0}}};
    k.widgets = {{1, rect(0.55f, 0.1f, 0.8f, 0.4f)}};
    two_d.kind = k;
  }
  TransferFunction hd;
  {
    HighDimensionalTF k;
    for (const char* n : {"a", "b", "c"}) k.axes.push_back({AttributeAxis{n, Range{-0.2f, 1.2f}}, false});
    HdGroup grp;
    grp.info = {1, "g", {0.2f, 0.6f, 1}};
    grp.opacity = 0.7f;
    grp.pairs = {PairMap{false, {rect(0.2f, 0.5f, 0.5f, 0.9f)}, {}},
                 PairMap{false, {rect(0.5f, 0.2f, 0.9f, 0.6f)}, {}}};
    k.groups = {grp};
    hd.kind = k;
  }
  for (const TransferFunction& tf : {two_d, hd}) {
    Renderer r(std::make_shared<CoarseOnlySource>(mv));
    r.set_tf(tf);
    const Camera c = Camera::framing(g, 40, 25);
    RenderSettings s = plain(40, 40);
    const Frame skip = r.render(c, s);
    s.empty_space_skipping = false;
    const Frame full = r.render(c, s);
    EXPECT_EQ(skip.image.pixels, full.image.pixels) << kind_name(tf.kind);
    EXPECT_LT(skip.samples * 2, full.samples) << kind_name(tf.kind);
    std::size_t lit = 0;
    for (std::size_t i = 3; i < skip.image.pixels.size(); i += 4) lit += skip.image.pixels[i] > 0;
    EXPECT_GT(lit, 50u) << kind_name(tf.kind);
  }
}

// Blinn-Phong headlight (no specular) on a smooth tilted layer (a 6-voxel ramp across a
// plane, opacity linear in the value, so the opacity gradient is the plane's normal): a layer
// facing the eye keeps its colour (ambient + diffuse = 1), one at 60 degrees gets ambient +
// diffuse cos 60 = 0.675 of it, one at 45 degrees 0.81, as PhongParams says. An inverted or
// dropped diffuse term fails them.
TEST(Raycaster, Phong_DiffuseFollowsTheAngleToTheEye) {
  Grid g;
  g.dims = {32, 32, 32};
  const auto shaded_ratio = [&](double tan_tilt) {
    const double norm = std::sqrt(1 + tan_tilt * tan_tilt);
    Renderer r(volume(g, [&](auto x, auto y, auto) {
      const double d = (static_cast<double>(y) - 16 + tan_tilt * (static_cast<double>(x) - 16)) / norm;
      return static_cast<float>(std::clamp(d / 6 + 0.5, 0.0, 1.0));
    }));
    OneDimensionalTF k;
    k.tf.attribute = {"d", Range{0, 2}};
    Widget1D w;
    w.shape = TentShape{0, 2, 2};
    w.opacity = 0.5f;
    k.tf.widgets.push_back(w);
    TransferFunction tf;
    tf.kind = k;
    r.set_tf(tf);
    RenderSettings s = plain(32, 32);
    s.phong = {0.35f, 0.65f, 0.0f, 24};
    const Camera c = pixel_camera(g);
    const Frame flat = r.render(c, s);
    s.shading = Shading::phong;
    const Frame lit = r.render(c, s);
    const std::size_t centre = (16u * 32u + 16u) * 4u;  // the red channel at the centre pixel
    EXPECT_GT(flat.image.pixels[centre], 100);
    return static_cast<double>(lit.image.pixels[centre]) / flat.image.pixels[centre];
  };
  EXPECT_NEAR(shaded_ratio(0), 1.0, 0.02);
  EXPECT_NEAR(shaded_ratio(1), 0.35 + 0.65 * std::sqrt(0.5), 0.03);
  EXPECT_NEAR(shaded_ratio(std::sqrt(3.0)), 0.35 + 0.65 * 0.5, 0.03);
}

}  // namespace
}  // namespace mvtf::render
