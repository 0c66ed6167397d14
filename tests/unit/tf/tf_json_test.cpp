// TF JSON: exact round trip of every kind, and the error texts of malformed or
// out-of-range files.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "mvtf/tf/tf_json.hpp"

using namespace mvtf;
using nlohmann::json;

namespace {

Widget2D widget(Shape2D s, Color c = {0.1f, 0.2f, 0.3f}) {
  Widget2D w;
  w.shape = std::move(s);
  w.color = c;
  w.opacity = 1.0f / 3;
  w.falloff = std::holds_alternative<GaussianShape>(w.shape) ? 0.0f : 0.15f;
  return w;
}

Tf1D tf1d(const std::string& attr) {
  Tf1D t;
  t.attribute = {attr, Range{-1.5f, 2.0f / 3}};
  t.points = {{-1.0f, {0, 0, 0}, 0}, {0.1f, {0.7f, 0.7f, 0.7f}, 0.3f}, {0.6f, {1, 1, 1}, 1}};
  Widget1D box, tent, gauss;
  box.shape = BoxShape{0.1f, 0.2f};
  tent.shape = TentShape{-0.3f, 0.0f, 0.45f};
  tent.color = {1, 0, 0};
  gauss.shape = Gaussian1DShape{0.33f, 0.07f, 2.5f};
  gauss.opacity = 0.9f;
  t.widgets = {box, tent, gauss};
  return t;
}

HighDimensionalTF hdtf() {
  HighDimensionalTF hd;
  hd.axes = {{{"amp", Range{-1, 1}}, true}, {{"semb", std::nullopt}, false}, {{"phase", Range{0, 6.2831855f}}, false}};
  HdGroup g1;
  g1.info = {3, "channel", {0.9f, 0.1f, 0.1f}};
  g1.opacity = 0.75f;
  PairMap all;
  all.all = true;
  PairMap lasso;
  lasso.widgets = {widget(PolygonShape{{{0.1f, 0.2f}, {0.5f, 0.25f}, {0.4f, 0.9f}, {0.05f, 0.6f}}}),
                   widget(TriangleShape{{{{0, 0}, {1, 0}, {0.5f, 1}}}})};
  lasso.raster.assign(16 * 16, 0.0f);
  lasso.raster[5 + 16 * 7] = 0.125f;
  lasso.raster[15 + 16 * 15] = 1.0f / 7;
  g1.pairs = {all, lasso};
  HdGroup g2;
  g2.info = {9, "salt", {0.2f, 0.2f, 1}};
  g2.pairs = {lasso, all};
  hd.groups = {g1, g2};
  return hd;
}

std::vector<TransferFunction> every_kind() {
  std::vector<TransferFunction> out;
  auto add = [&](TfKind k, const std::string& name) {
    TransferFunction t;
    t.name = name;
    t.bins = 16;
    t.kind = std::move(k);
    out.push_back(std::move(t));
  };
  OneDimensionalTF o;
  o.group = {1, "bone", {1, 1, 0.9f}};
  o.tf = tf1d("x");
  add(o, "one");
  TwoDimensionalTF d;
  d.x = {"x", Range{0, 255}};
  d.y = {"grad", std::nullopt};
  d.groups = {{1, "a", {1, 0, 0}}, {4, "b", {0, 1, 0}}};
  d.widgets = {{1, widget(RectangleShape{{1.5f, 2.25f}, {100.1f, 30}})},
               {4, widget(EllipseShape{{50, 60}, {10.5f, 3.3f}, 33.3f})},
               {4, widget(GaussianShape{{70, 80}, 4.5f, -1.1f, 2.2f, 2.0f})}};
  add(d, "two");
  CombinedTF c;
  c.primary = {"x", Range{0, 1}};
  c.secondary = {"grad", Range{0, 0.5f}};
  c.groups = {{2, "lung", {0.5f, 0.5f, 1}}};
  c.entries = {{2, widget(RectangleShape{{0.1f, 0}, {0.3f, 0.2f}}), tf1d("occlusion")}};
  add(c, "combined");
  add(hdtf(), "hd");
  BinaryAndTF b;
  b.group = {6, "tumour", {1, 0, 0}};
  b.opacity = 0.6f;
  b.masks.masks.push_back({"T1", Range{0, 1000}, std::vector<std::uint8_t>(256, 0)});
  b.masks.masks.push_back({"T2", Range{-5, 5.5f}, std::vector<std::uint8_t>(64, 1)});
  for (int i = 10; i < 20; ++i) b.masks.masks[0].bins[static_cast<std::size_t>(i)] = 1;
  b.masks.masks[0].bins[200] = 1;
  b.masks.masks[1].bins[0] = 0;
  add(b, "binary");
  VisibilityAppearanceTF va;
  va.visibility = hdtf();
  va.appearance = tf1d("amp");
  add(va, "visapp");
  ProjectedTF p;
  p.attributes = {"a", "b", "c"};
  p.projection = std::make_shared<AffineProjection>(std::vector<std::array<float, 2>>{{0.1f, 0.2f}, {-0.3f, 1}, {2, 0}},
                                                    std::array<float, 2>{0.5f, -0.25f});
  p.u_range = {-3, 3.5f};
  p.v_range = {-1, 1};
  p.groups = {{1, "dome", {1, 1, 0}}};
  p.widgets = {{1, widget(GaussianShape{{0.3f, -0.1f}, 0.02f, 0.001f, 0.03f, 3})}};
  add(p, "projected");
  return out;
}

std::string error_of(const std::string& text) {
  try {
    tf_from_string(text, "t.json");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "no error";
}

// A valid 2D TF with one widget, as text to break.
json valid_2d() {
  return json::parse(R"({"mvtf_tf": 1, "kind": "2d", "bins": 64,
    "x": {"name": "a", "range": [0, 1]}, "y": {"name": "b"},
    "groups": [{"id": 1, "name": "g", "color": [1, 0, 0]}],
    "widgets": [{"group": 1, "shape": "rectangle", "min": [0, 0], "max": [0.5, 0.5],
                 "color": [1, 1, 1], "opacity": 0.5, "falloff": 0.1}]})");
}

}  // namespace

TEST(TfJson, EveryKind_RoundTripsExactly) {
  for (const TransferFunction& tf : every_kind()) {
    const std::string text = tf_to_string(tf);
    const TransferFunction back = tf_from_string(text, "mem");
    EXPECT_TRUE(back == tf) << tf.name;
    EXPECT_EQ(tf_to_string(back), text) << tf.name;
    EXPECT_EQ(json::parse(text)["kind"], kind_name(tf.kind));
  }
}

TEST(TfJson, FloatsAreShortestDecimals) {
  const auto tfs = every_kind();
  const json j = tf_to_json(tfs[0]);
  EXPECT_EQ(j["tf"]["points"][1]["value"].dump(), "0.1");
  EXPECT_EQ(j["tf"]["widgets"][2]["sigma"].dump(), "0.07");
  EXPECT_EQ(j["tf"]["attribute"]["range"][1].dump(), "0.6666667");
  EXPECT_EQ(static_cast<float>(j["tf"]["attribute"]["range"][1].get<double>()), 2.0f / 3);
}

TEST(TfJson, BinaryMasks_WrittenAsRuns) {
  const json j = tf_to_json(every_kind()[4]);
  EXPECT_EQ(j["masks"][0]["selected"], json::parse("[[10, 19], [200, 200]]"));
  EXPECT_EQ(j["masks"][1]["selected"], json::parse("[[1, 63]]"));
  EXPECT_EQ(j["masks"][1]["bins"], 64);
}

TEST(TfJson, WriteAndReadFile) {
  const auto path = (std::filesystem::temp_directory_path() / "mvtf_tf_json_test.json").string();
  const TransferFunction tf = every_kind()[3];
  write_tf(path, tf);
  EXPECT_TRUE(read_tf(path) == tf);
  std::remove(path.c_str());
  EXPECT_THROW(read_tf(path), IoError);
}

TEST(TfJson, GroupWithoutColour_GetsTheLabelPalette) {
  json j = valid_2d();
  j["groups"][0].erase("color");
  const TransferFunction tf = tf_from_json(j);
  const auto c = default_label_color(1);
  EXPECT_EQ(to_rgb8(std::get<TwoDimensionalTF>(tf.kind).groups[0].color), c);
}

TEST(TfJson, Errors_NameFileAndField) {
  EXPECT_EQ(error_of("{").rfind("t.json: invalid JSON (", 0), 0u);
  // A number past double's range is the parser's out_of_range, not its parse_error: it
  // escaped as a foreign exception (found by fuzz_tf_json).
  EXPECT_EQ(error_of(R"({"mvtf_tf": 1e999})").rfind("t.json: invalid JSON (", 0), 0u);
  EXPECT_EQ(error_of("[1, 2]"), "t.json: a TF file must hold a JSON object");
  EXPECT_EQ(error_of(R"({"kind": "2d"})"), "t.json: mvtf_tf: not an mvtf TF file (no \"mvtf_tf\" version member)");
  EXPECT_EQ(error_of(R"({"mvtf_tf": 2, "kind": "2d"})"),
            "t.json: mvtf_tf: unsupported TF file version 2 (this build reads version 1)");
  EXPECT_EQ(error_of(R"({"mvtf_tf": 1, "kind": "3d"})"),
            "t.json: kind: unknown TF kind '3d' (expected: 1d, 2d, combined, hdtf, binary, visibility_appearance, "
            "projected)");

  json j = valid_2d();
  j["widgets"][0]["opacity"] = 1.5;
  EXPECT_EQ(error_of(j.dump()), "t.json: widgets[0].opacity: must be in [0, 1]");
  j = valid_2d();
  j["widgets"][0]["colour"] = json::array({1, 0, 0});
  EXPECT_EQ(error_of(j.dump()),
            "t.json: widgets[0]: unknown key 'colour' (expected: shape, color, opacity, falloff, group, min, max)");
  j = valid_2d();
  j["widgets"][0]["group"] = 2;
  EXPECT_EQ(error_of(j.dump()), "t.json: widgets[0].group: refers to group 2, which is not in \"groups\"");
  j = valid_2d();
  j["widgets"][0]["max"] = json::array({0.5, "x"});
  EXPECT_EQ(error_of(j.dump()), "t.json: widgets[0].max[1]: must be a number");
  j = valid_2d();
  j["widgets"][0]["min"] = json::array({0.6, 0});
  EXPECT_EQ(error_of(j.dump()), "t.json: widgets[0]: rectangle needs min < max in both coordinates");
  j = valid_2d();
  j["bins"] = 0;
  EXPECT_EQ(error_of(j.dump()), "t.json: bins: must be in [1, 4096]");
  j = valid_2d();
  j["x"]["range"] = json::array({1, 0});
  EXPECT_EQ(error_of(j.dump()), "t.json: x.range: range must be finite with min < max");
  j = valid_2d();
  j["groups"][0]["id"] = 0;
  EXPECT_EQ(error_of(j.dump()), "t.json: groups[0].id: must be in [1, 65535]");
  j = valid_2d();
  j["widgets"][0]["shape"] = "star";
  EXPECT_EQ(error_of(j.dump()),
            "t.json: widgets[0].shape: unknown 2D widget shape 'star' (expected: rectangle, ellipse, triangle, polygon, "
            "gaussian)");
  j = valid_2d();
  j["widgets"][0] = json::parse(
      R"({"group": 1, "shape": "gaussian", "mean": [0, 0], "covariance": [[1, 0.5], [0.4, 1]]})");
  EXPECT_EQ(error_of(j.dump()), "t.json: widgets[0].covariance: must be symmetric (sxy appears twice)");
  j["widgets"][0]["covariance"] = json::parse("[[1, 2], [2, 1]]");
  EXPECT_EQ(error_of(j.dump()), "t.json: widgets[0].covariance: covariance must be symmetric positive definite");
}

TEST(TfJson, HdtfErrors) {
  json j = tf_to_json(every_kind()[3]);
  j["groups"][0]["pairs"].erase(1);
  EXPECT_EQ(error_of(j.dump()),
            "t.json: groups[0].pairs: expected 2 pair maps (one per adjacent axis pair), got 1");
  j = tf_to_json(every_kind()[3]);
  j["groups"][0]["pairs"][1]["raster"].push_back(json::array({16, 0, 0.5}));
  EXPECT_EQ(error_of(j.dump()), "t.json: groups[0].pairs[1].raster[2][0]: must be in [0, 15]");
  j = tf_to_json(every_kind()[3]);
  j["groups"][0]["pairs"][1]["raster"].push_back(json::array({5, 7, 0.5}));
  EXPECT_EQ(error_of(j.dump()), "t.json: groups[0].pairs[1].raster[2]: bin (5, 7) is listed twice");
  j = tf_to_json(every_kind()[3]);
  j["groups"][1]["id"] = 3;
  EXPECT_EQ(error_of(j.dump()), "t.json: groups[1].id: group id 3 is used twice");
  j = tf_to_json(every_kind()[3]);
  j["axes"][2]["name"] = "amp";
  EXPECT_EQ(error_of(j.dump()), "t.json: axes[2].name: attribute 'amp' appears twice in the axis order");
  j = tf_to_json(every_kind()[3]);
  j["groups"][0]["pairs"][0]["widgets"] = json::parse(R"([{"shape": "rectangle", "min": [0, 0], "max": [1, 1]}])");
  EXPECT_EQ(error_of(j.dump()), "t.json: groups[0].pairs[0]: a pair map with \"all\": true has no widgets or raster");
}

TEST(TfJson, OtherKindErrors) {
  json j = tf_to_json(every_kind()[2]);
  j["entries"][0]["tertiary"]["attribute"]["name"] = "x";
  EXPECT_EQ(error_of(j.dump()),
            "t.json: entries[0].tertiary.attribute.name: the tertiary attribute must differ from the primary and "
            "secondary (eq. 3.2)");
  j = tf_to_json(every_kind()[4]);
  j["masks"][0]["selected"] = json::parse("[[10, 19], [15, 30]]");
  EXPECT_EQ(error_of(j.dump()), "t.json: masks[0].selected[1]: runs must be ascending and not overlap");
  j = tf_to_json(every_kind()[6]);
  j["projection"]["type"] = "tsne";
  EXPECT_EQ(error_of(j.dump()), "t.json: projection.type: unknown projection type 'tsne' (known: affine)");
  j = tf_to_json(every_kind()[6]);
  j["attributes"].erase(2);
  EXPECT_EQ(error_of(j.dump()), "t.json: projection: projection reads 3 values but the TF lists 2 attributes");
  j = tf_to_json(every_kind()[0]);
  j["tf"]["widgets"][1]["peak"] = 5;
  EXPECT_EQ(error_of(j.dump()), "t.json: tf.widgets[1]: tent needs lo <= peak <= hi and lo < hi");
  j = tf_to_json(every_kind()[0]);
  j["tf"]["points"][0]["value"] = 1e39;
  EXPECT_EQ(error_of(j.dump()), "t.json: tf.points[0].value: is out of the float range");
}
