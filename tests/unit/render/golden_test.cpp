// Golden-image comparisons (Inviwo's habit): each synth dataset rendered small and
// deterministically, compared with tests/data/golden/<name>.png.
//
// Tolerance: a channel may differ by at most 2 (of 255) on all but 0.5% of the values,
// and the mean absolute difference must stay below 0.25. Renders are deterministic on
// one build (tile order and thread count do not matter), so the tolerance only absorbs
// floating-point differences between compilers and flags (FMA contraction, vector width).
// Regenerate with MVTF_UPDATE_GOLDEN=1 after an intended change and look at the images.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "mvtf/io/image.hpp"
#include "mvtf/render/raycaster.hpp"
#include "mvtf/render/scene.hpp"
#include "mvtf/synth/synth.hpp"
#include "mvtf/tf/tf_json.hpp"

namespace mvtf::render {
namespace {

struct Case {
  std::string dataset;
  Index3 size;
  std::string context;
  std::vector<Label> visible;  // tags drawn
  std::string tf_file;         // docs/examples/..., or empty: tags + context
  double elevation = 20;
  bool flip_up = false;  // seismic: z is time, downwards
};

Frame render_case(const Case& c) {
  synth::SynthOptions o;
  o.size = c.size;
  const Dataset d = synth::make_dataset(c.dataset, o);
  auto mv = std::make_shared<MultiVolume>(d.attributes);
  Renderer r(mv);
  if (c.tf_file.empty()) {
    auto tags = std::make_shared<LabelVolume>(*d.labels);
    std::vector<Label> hidden;
    for (Label id : tags->present_ids())
      if (std::find(c.visible.begin(), c.visible.end(), id) == c.visible.end()) hidden.push_back(id);
    r.set_tags(tags, 1.0f, hidden);
    r.set_context(context_tf(c.context, (*mv)[c.context].range), 0.12f);
  } else {
    r.set_tf(read_tf(std::string(MVTF_SOURCE_DIR) + "/docs/examples/" + c.tf_file));
  }
  Camera cam = Camera::framing(mv->grid(), 30, c.elevation);
  if (c.flip_up) cam.up = -Eigen::Vector3d::UnitZ();
  RenderSettings s;
  s.width = s.height = 96;
  s.background = {0.08f, 0.08f, 0.1f, 1};
  return r.render(cam, s);
}

void check_golden(const std::string& name, const Frame& f) {
  const std::string path = std::string(MVTF_SOURCE_DIR) + "/tests/data/golden/" + name + ".png";
  if (std::getenv("MVTF_UPDATE_GOLDEN")) {
    io::write_png(path, f.image);
    GTEST_SKIP() << "wrote " << path;
  }
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " missing; run with MVTF_UPDATE_GOLDEN=1";
  const io::Raster g = io::read_png(path);
  ASSERT_EQ(g.width, f.image.width);
  ASSERT_EQ(g.height, f.image.height);
  ASSERT_EQ(g.channels, 4);
  std::size_t off = 0;
  double sum = 0;
  for (std::size_t i = 0; i < g.pixels.size(); ++i) {
    const int diff = std::abs(static_cast<int>(g.pixels[i]) - static_cast<int>(f.image.pixels[i]));
    sum += diff;
    if (diff > 2) ++off;
  }
  EXPECT_LE(static_cast<double>(off), 0.005 * static_cast<double>(g.pixels.size())) << name;
  EXPECT_LT(sum / static_cast<double>(g.pixels.size()), 0.25) << name;
  // The image shows something: a golden of an empty frame would prove nothing.
  std::size_t lit = 0;
  for (std::size_t i = 0; i < g.pixels.size(); i += 4)
    if (g.pixels[i] > 40 || g.pixels[i + 1] > 40 || g.pixels[i + 2] > 40) ++lit;
  EXPECT_GT(lit, g.pixels.size() / 4 / 100) << name;
}

TEST(GoldenRender, ShellsTags_MatchGolden) {
  check_golden("shells-tags", render_case({"shells", {48, 48, 48}, "value", {4, 5, 6}, "", 20, false}));
}
TEST(GoldenRender, TumorTags_MatchGolden) {
  check_golden("tumor-tags", render_case({"tumor", {64, 86, 70}, "T1", {7, 8, 9}, "", 20, false}));
}
TEST(GoldenRender, SeismicTags_MatchGolden) {
  check_golden("seismic-tags", render_case({"seismic", {64, 64, 48}, "amplitude", {1, 2, 3}, "", 20, true}));
}
TEST(GoldenRender, HurricaneTags_MatchGolden) {
  check_golden("hurricane-tags", render_case({"hurricane", {64, 64, 24}, "pressure", {1, 2, 3}, "", 35, false}));
}
TEST(GoldenRender, TumorHdtf_MatchGolden) {
  check_golden("tumor-hdtf", render_case({"tumor", {64, 86, 70}, "", {}, "tumor-hdtf.json", 20, false}));
}
TEST(GoldenRender, SeismicVisibilityAppearance_MatchGolden) {
  check_golden("seismic-visibility",
               render_case({"seismic", {64, 64, 48}, "", {}, "seismic-visibility.json", 20, true}));
}
TEST(GoldenRender, HurricaneProjected_MatchGolden) {
  check_golden("hurricane-projected",
               render_case({"hurricane", {64, 64, 24}, "", {}, "hurricane-projected.json", 35, false}));
}

}  // namespace
}  // namespace mvtf::render
