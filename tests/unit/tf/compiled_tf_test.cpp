// The compiled evaluator of every TF kind against the kinds' definitions
// (transfer_function.hpp): HDTF ID-map OR/AND semantics with overlapping groups and
// locked axes, the combined TF against the two-step evaluation of eqs. 3.1–3.2, binary,
// projected and visibility + appearance TFs, and sample() against block evaluation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "mvtf/tf/classify.hpp"
#include "mvtf/tf/compiled_tf.hpp"

using namespace mvtf;

namespace {

Grid line_grid(std::int64_t n) {
  Grid g;
  g.dims = {n, 1, 1};
  return g;
}

// Attributes from columns of values (one voxel per row).
MultiVolume volume_of(const std::vector<std::string>& names, const std::vector<std::vector<float>>& rows) {
  MultiVolume mv;
  for (std::size_t a = 0; a < names.size(); ++a) {
    std::vector<float> v;
    for (const auto& r : rows) v.push_back(r[a]);
    mv.add(names[a], Volume<float>(line_grid(static_cast<std::int64_t>(rows.size())), v));
  }
  return mv;
}

Widget2D rect(float x0, float y0, float x1, float y1, float opacity = 1, float falloff = 0) {
  Widget2D w;
  w.shape = RectangleShape{{x0, y0}, {x1, y1}};
  w.opacity = opacity;
  w.falloff = falloff;
  return w;
}

PairMap pair_of(Widget2D w) {
  PairMap m;
  m.widgets.push_back(w);
  return m;
}

HdAxis axis(const std::string& n, float lo = 0, float hi = 4, bool locked = false) {
  return {{n, Range{lo, hi}}, locked};
}

// Three axes a, b, c over [0, 4] in 4 bins (bin k = [k, k+1)). Group 1 (id 10) covers a
// in bins 0-1 and c in bins 0-1, group 2 (id 20) a in bins 1-2 and c in bins 1-2; b is
// free in both.
TransferFunction overlapping_hdtf() {
  HighDimensionalTF hd;
  hd.axes = {axis("a"), axis("b"), axis("c")};
  HdGroup g1;
  g1.info = {10, "one", {1, 0, 0}};
  g1.opacity = 0.5f;
  g1.pairs = {pair_of(rect(0, 0, 2, 4)), pair_of(rect(0, 0, 4, 2))};
  HdGroup g2;
  g2.info = {20, "two", {0, 1, 0}};
  g2.pairs = {pair_of(rect(1, 0, 3, 4)), pair_of(rect(0, 1, 4, 3))};
  hd.groups = {g1, g2};
  TransferFunction tf;
  tf.bins = 4;
  tf.kind = hd;
  return tf;
}

Label label_at(const CompiledTF& c, std::vector<float> values) { return c.sample(values.data()).group; }

}  // namespace

TEST(QuantizeValues, MatchesBinOf_IncludingEdgesNanAndInfinity) {
  const Range r{-1, 3};
  std::vector<float> v = {-2, -1, -0.999f, 0, 0.5f, 1, 2.9999f, 3, 3.5f, 1e30f,
                          std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                          -std::numeric_limits<float>::infinity()};
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.5f, 3.5f);
  for (int i = 0; i < 2000; ++i) v.push_back(u(rng));
  for (int bins : {1, 7, 256, 1000}) {
    std::vector<std::uint16_t> q(v.size());
    quantize_values(v.data(), v.size(), r, bins, q.data());
    for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(q[i], bin_of(v[i], r, bins)) << v[i] << " bins " << bins;
  }
  EXPECT_EQ(bin_of(std::numeric_limits<float>::infinity(), r, 256), 255);
  EXPECT_EQ(bin_of(1e30f, r, 256), 255);
}

TEST(HDTF, IdMap_IsBitwiseOrOfGroupCoverage) {
  const CompiledTF c = compile_tf(overlapping_hdtf());
  const auto m0 = c.id_map(0);  // pair (a, b), index bin_a + 4 bin_b
  ASSERT_EQ(m0.size(), 16u);
  for (int bb = 0; bb < 4; ++bb) {
    EXPECT_EQ(m0[0 + 4 * bb], 0b01u);
    EXPECT_EQ(m0[1 + 4 * bb], 0b11u);  // both groups cover a-bin 1
    EXPECT_EQ(m0[2 + 4 * bb], 0b10u);
    EXPECT_EQ(m0[3 + 4 * bb], 0b00u);
  }
  const auto m1 = c.id_map(1);  // pair (b, c)
  EXPECT_EQ(m1[2 + 4 * 0], 0b01u);
  EXPECT_EQ(m1[2 + 4 * 1], 0b11u);
  EXPECT_EQ(m1[2 + 4 * 2], 0b10u);
  EXPECT_EQ(m1[2 + 4 * 3], 0b00u);
  EXPECT_TRUE(c.id_map(2).empty());
}

TEST(HDTF, Membership_NeedsTheSameGroupBitInEveryPair) {
  const CompiledTF c = compile_tf(overlapping_hdtf());
  EXPECT_EQ(label_at(c, {0.5f, 2, 0.5f}), 10);
  EXPECT_EQ(label_at(c, {2.5f, 2, 2.5f}), 20);
  EXPECT_EQ(label_at(c, {1.5f, 2, 1.5f}), 10);  // both groups: the first listed wins
  EXPECT_EQ(label_at(c, {1.5f, 2, 2.5f}), 20);  // a-bin 1 is shared, c-bin 2 only group 2's
  // Every pair's ID map is non-zero here (pair 0 only group 1, pair 1 only group 2), but
  // no single group covers both: not classified.
  EXPECT_EQ(label_at(c, {0.5f, 2, 2.5f}), 0);
  EXPECT_EQ(label_at(c, {3.5f, 2, 0.5f}), 0);
}

TEST(HDTF, GroupOrder_DecidesOverlaps) {
  TransferFunction tf = overlapping_hdtf();
  auto& hd = std::get<HighDimensionalTF>(tf.kind);
  std::swap(hd.groups[0], hd.groups[1]);
  const CompiledTF c = compile_tf(tf);
  EXPECT_EQ(label_at(c, {1.5f, 2, 1.5f}), 20);
  EXPECT_EQ(label_at(c, {0.5f, 2, 0.5f}), 10);
}

TEST(HDTF, Rgba_GroupColourTimesMinPairOpacity) {
  TransferFunction tf = overlapping_hdtf();
  auto& hd = std::get<HighDimensionalTF>(tf.kind);
  hd.groups[0].pairs[1].widgets[0].opacity = 0.8f;  // group 1: opacity 0.5 · min(1, 0.8)
  const CompiledTF c = compile_tf(tf);
  const std::vector<float> v = {0.5f, 2, 0.5f};
  const TfSample s = c.sample(v.data());
  EXPECT_EQ(s.group, 10);
  EXPECT_EQ(s.rgba, (Rgba{1, 0, 0, 0.4f}));
}

TEST(HDTF, LockedAxis_PassesItsWholeRange) {
  // One group: b in bin 2 in both pairs, a in bin 0, c in bin 3.
  HighDimensionalTF hd;
  hd.axes = {axis("a"), axis("b"), axis("c")};
  HdGroup g;
  g.info = {1, "g", {}};
  g.pairs = {pair_of(rect(0, 2, 1, 3)), pair_of(rect(2, 3, 3, 4))};
  hd.groups = {g};
  TransferFunction tf;
  tf.bins = 4;
  tf.kind = hd;
  const CompiledTF unlocked = compile_tf(tf);
  EXPECT_EQ(label_at(unlocked, {0.5f, 2.5f, 3.5f}), 1);
  EXPECT_EQ(label_at(unlocked, {0.5f, 0.5f, 3.5f}), 0);
  std::get<HighDimensionalTF>(tf.kind).axes[1].locked = true;
  const CompiledTF locked = compile_tf(tf);
  for (float b : {0.5f, 1.5f, 2.5f, 3.5f}) EXPECT_EQ(label_at(locked, {0.5f, b, 3.5f}), 1) << b;
  EXPECT_EQ(label_at(locked, {1.5f, 2.5f, 3.5f}), 0);  // a still constrains
  EXPECT_EQ(label_at(locked, {0.5f, 2.5f, 2.5f}), 0);  // c still constrains
}

TEST(HDTF, PairMapAllAndRaster) {
  HighDimensionalTF hd;
  hd.axes = {axis("a"), axis("b"), axis("c")};
  HdGroup g;
  g.info = {3, "g", {}};
  PairMap all;
  all.all = true;
  PairMap raster;
  raster.raster.assign(16, 0.0f);
  raster.raster[1 + 4 * 2] = 0.25f;  // b-bin 1, c-bin 2
  g.pairs = {all, raster};
  hd.groups = {g};
  TransferFunction tf;
  tf.bins = 4;
  tf.kind = hd;
  const CompiledTF c = compile_tf(tf);
  std::vector<float> v = {3.5f, 1.5f, 2.5f};
  EXPECT_EQ(c.sample(v.data()).group, 3);
  EXPECT_FLOAT_EQ(c.sample(v.data()).rgba.a, 0.25f);
  v[2] = 1.5f;
  EXPECT_EQ(c.sample(v.data()).group, 0);
}

TEST(HDTF, FortyGroups_UseWideMasks) {
  // Group g covers a in [g - 0.5, g + 0.5]: bins g - 1 and g (bin k is [k, k+1)).
  HighDimensionalTF hd;
  hd.axes = {axis("a", 0, 40), axis("b", 0, 40)};
  for (int g = 0; g < 40; ++g) {
    HdGroup grp;
    grp.info = {static_cast<Label>(100 + g), "", {}};
    grp.pairs = {pair_of(rect(static_cast<float>(g) - 0.5f, 0, static_cast<float>(g) + 0.5f, 17))};
    hd.groups.push_back(grp);
  }
  TransferFunction tf;
  tf.bins = 40;
  tf.kind = hd;
  const CompiledTF c = compile_tf(tf);
  EXPECT_EQ(c.id_map(0)[39 + 40 * 3], std::uint64_t{1} << 39);
  EXPECT_EQ(c.id_map(0)[16 + 40 * 3], (std::uint64_t{1} << 16) | (std::uint64_t{1} << 17));
  EXPECT_EQ(label_at(c, {39.5f, 3}), 139);
  EXPECT_EQ(label_at(c, {16.5f, 3}), 116);
  EXPECT_EQ(label_at(c, {0.5f, 3}), 100);
  EXPECT_EQ(label_at(c, {16.5f, 20}), 0);
}

TEST(CombinedTF, EqualsTwoStepEvaluationOfEq31And32) {
  // A small random volume with primary p, secondary q and tertiary r, s.
  const Grid g = [] {
    Grid gg;
    gg.dims = {6, 5, 4};
    return gg;
  }();
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0, 1);
  MultiVolume mv;
  for (const char* n : {"p", "q", "r", "s"}) {
    Volume<float> v(g);
    for (auto& x : v.values()) x = u(rng);
    mv.add(n, std::move(v));
  }
  CombinedTF ct;
  ct.primary = {"p", Range{0, 1}};
  ct.secondary = {"q", Range{0, 1}};
  ct.groups = {{1, "low", {1, 0, 0}}, {2, "high", {0, 0, 1}}};
  Widget2D e0 = rect(0, 0, 0.6f, 0.7f, 0.9f, 0.3f);
  e0.color = {1, 0.5f, 0};
  Widget2D e1;
  e1.shape = EllipseShape{{0.6f, 0.5f}, {0.35f, 0.25f}, 30};
  e1.color = {0, 1, 1};
  e1.opacity = 0.7f;
  e1.falloff = 0.5f;
  Tf1D t0;
  t0.attribute = {"r", Range{0, 1}};
  t0.points = {{0.2f, {1, 1, 1}, 0}, {0.8f, {0.5f, 0.5f, 1}, 1}};
  Tf1D t1;
  t1.attribute = {"s", Range{0, 1}};
  Widget1D box;
  box.shape = BoxShape{0.3f, 0.9f};
  box.color = {1, 0, 1};
  box.opacity = 0.6f;
  t1.widgets = {box};
  ct.entries = {{1, e0, t0}, {2, e1, t1}};
  TransferFunction tf;
  tf.bins = 16;
  tf.kind = ct;

  const Classification out = classify(tf, mv, {.rgba = true, .progress = {}});
  const int B = tf.bins;
  const Range unit{0, 1};
  auto centre = [&](float v) { return bin_center(unit, B, bin_of(v, unit, B)); };
  int in_c0 = 0, in_w = 0;
  for (std::int64_t i = 0; i < g.voxel_count(); ++i) {
    const double yp = centre((*mv["p"].volume)[i]), yq = centre((*mv["q"].volume)[i]);
    // Eq. 3.1: the classified sets C_j of the 2D widgets.
    const bool c0 = e0.opacity_at(yp, yq) > 0, c1 = e1.opacity_at(yp, yq) > 0;
    // Eq. 3.2: within C_j, the entry's 1D TF over its tertiary attribute.
    const Rgba f0 = t0.evaluate(centre((*mv["r"].volume)[i]));
    const Rgba f1 = t1.evaluate(centre((*mv["s"].volume)[i]));
    const double a0 = c0 ? e0.opacity_at(yp, yq) * static_cast<double>(f0.a) : 0.0;
    const double a1 = c1 ? e1.opacity_at(yp, yq) * static_cast<double>(f1.a) : 0.0;
    const Label expect = a0 > 0 && a0 >= a1 ? 1 : (a1 > 0 ? 2 : 0);
    in_c0 += c0;
    in_w += expect != 0;
    ASSERT_EQ(out.labels.voxels()[i], expect) << "voxel " << i;
    Rgba want{};
    if (a0 + a1 > 0) {
      const double s = a0 + a1;
      want = {static_cast<float>((a0 * e0.color.r * f0.r + a1 * e1.color.r * f1.r) / s),
              static_cast<float>((a0 * e0.color.g * f0.g + a1 * e1.color.g * f1.g) / s),
              static_cast<float>((a0 * e0.color.b * f0.b + a1 * e1.color.b * f1.b) / s),
              static_cast<float>(std::max(a0, a1))};
    }
    const Rgba8 got = (*out.rgba)[i], w8 = to_rgba8(want);
    EXPECT_NEAR(got.r, w8.r, 1);
    EXPECT_NEAR(got.g, w8.g, 1);
    EXPECT_NEAR(got.b, w8.b, 1);
    EXPECT_NEAR(got.a, w8.a, 1);
  }
  // The volume exercises both steps: voxels in C_0, and some of them removed by eq. 3.2.
  EXPECT_GT(in_c0, 10);
  EXPECT_GT(in_w, 5);
  EXPECT_EQ(out.labels.info(2)->name, "high");
}

TEST(BinaryAndTF, MatchesBinaryTFClassify) {
  std::vector<std::vector<float>> rows;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0, 10);
  for (int i = 0; i < 300; ++i) rows.push_back({u(rng), u(rng)});
  const MultiVolume mv = volume_of({"a", "b"}, rows);
  BinaryAndTF bt;
  bt.group = {7, "sel", {0, 1, 0}};
  bt.opacity = 0.5f;
  bt.masks.masks.push_back(BinaryTF::full_mask(mv, "a", 32));
  bt.masks.masks.push_back(BinaryTF::full_mask(mv, "b", 20));
  for (int b = 0; b < 10; ++b) bt.masks.masks[0].bins[static_cast<std::size_t>(b)] = 0;
  for (int b = 15; b < 20; ++b) bt.masks.masks[1].bins[static_cast<std::size_t>(b)] = 0;
  TransferFunction tf;
  tf.kind = bt;
  const auto ref = bt.masks.classify(mv);
  const auto out = classify(tf, mv, {.rgba = true, .progress = {}});
  int selected = 0;
  for (std::int64_t i = 0; i < ref.size(); ++i) {
    ASSERT_EQ(out.labels.voxels()[i], ref[i] ? 7 : 0);
    EXPECT_EQ((*out.rgba)[i], ref[i] ? (Rgba8{0, 255, 0, 128}) : Rgba8{});
    selected += ref[i];
  }
  EXPECT_GT(selected, 50);
  EXPECT_LT(selected, 250);
}

TEST(ProjectedTF, GaussianInProjectedSpace) {
  // u = a + b, v = a - b; a Gaussian at (2, 0) with Σ = I.
  ProjectedTF pt;
  pt.attributes = {"a", "b"};
  pt.projection = std::make_shared<AffineProjection>(std::vector<std::array<float, 2>>{{1, 1}, {1, -1}},
                                                     std::array<float, 2>{0, 0});
  pt.u_range = {-4, 4};
  pt.v_range = {-4, 4};
  pt.groups = {{5, "blob", {1, 1, 0}}};
  Widget2D gw;
  gw.shape = GaussianShape{{2, 0}, 1, 0, 1, 2};
  pt.widgets = {{5, gw}};
  TransferFunction tf;
  tf.bins = 64;
  tf.kind = pt;
  const CompiledTF c = compile_tf(tf);
  std::vector<std::vector<float>> rows;
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> u(-1.5f, 2.5f);
  for (int i = 0; i < 500; ++i) rows.push_back({u(rng), u(rng)});
  const MultiVolume mv = volume_of({"a", "b"}, rows);
  std::vector<Label> labels(rows.size());
  const float* cols[2] = {mv["a"].volume->data(), mv["b"].volume->data()};
  c.evaluate(cols, rows.size(), labels.data(), nullptr, nullptr);
  int inside = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const float pu = rows[i][0] + rows[i][1], pv = rows[i][0] - rows[i][1];
    const double cu = bin_center(pt.u_range, 64, bin_of(pu, pt.u_range, 64));
    const double cv = bin_center(pt.v_range, 64, bin_of(pv, pt.v_range, 64));
    const bool in = gw.opacity_at(cu, cv) > 0;
    inside += in;
    ASSERT_EQ(labels[i], in ? 5 : 0) << i;
  }
  EXPECT_GT(inside, 20);
}

TEST(VisibilityAppearanceTF, VisibilityFromIdMaps_ColourFromAppearance) {
  VisibilityAppearanceTF va;
  va.visibility = std::get<HighDimensionalTF>(overlapping_hdtf().kind);
  va.appearance.attribute = {"amp", Range{0, 1}};
  va.appearance.points = {{0, {0, 0, 0}, 0}, {1, {1, 1, 1}, 1}};
  TransferFunction tf;
  tf.bins = 4;
  tf.kind = va;
  const CompiledTF c = compile_tf(tf);
  ASSERT_EQ(c.inputs().size(), 4u);
  std::vector<float> v = {0.5f, 2, 0.5f, 0.6f};  // amp bin 2, centre 0.625
  TfSample s = c.sample(v.data());
  EXPECT_EQ(s.group, 10);
  EXPECT_FLOAT_EQ(s.rgba.a, 0.625f);
  EXPECT_FLOAT_EQ(s.rgba.r, 0.625f);
  v[2] = 2.5f;  // not visible
  s = c.sample(v.data());
  EXPECT_EQ(s.group, 0);
  EXPECT_EQ(s.rgba, Rgba{});
}

TEST(CompiledTF, SampleEqualsBlockEvaluation_EveryKind) {
  std::vector<std::vector<float>> rows;
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> u(-0.5f, 4.5f);
  for (int i = 0; i < 3000; ++i) rows.push_back({u(rng), u(rng), u(rng), u(rng) / 4});
  const MultiVolume mv = volume_of({"a", "b", "c", "amp"}, rows);

  std::vector<TransferFunction> tfs;
  tfs.push_back(overlapping_hdtf());
  {
    TransferFunction t;
    OneDimensionalTF o;
    o.group = {2, "x", {}};
    o.tf.attribute = {"b", std::nullopt};
    Widget1D w;
    w.shape = TentShape{1, 2, 3};
    o.tf.widgets = {w};
    t.kind = o;
    tfs.push_back(t);
  }
  {
    TransferFunction t;
    TwoDimensionalTF d;
    d.x = {"a", std::nullopt};
    d.y = {"c", Range{0, 4}};
    d.groups = {{1, "", {}}, {2, "", {}}};
    Widget2D tri;
    tri.shape = TriangleShape{{{{0, 0}, {4, 0}, {2, 4}}}};
    tri.falloff = 0.4f;
    d.widgets = {{1, rect(0, 0, 2, 2, 0.5f, 0.2f)}, {2, tri}};
    t.kind = d;
    tfs.push_back(t);
  }
  {
    TransferFunction t;
    VisibilityAppearanceTF va;
    va.visibility = std::get<HighDimensionalTF>(overlapping_hdtf().kind);
    va.appearance.attribute = {"amp", std::nullopt};
    va.appearance.points = {{0, {0, 0, 0}, 0}, {1, {1, 1, 1}, 1}};
    t.kind = va;
    tfs.push_back(t);
  }
  for (const auto& tf : tfs) {
    const CompiledTF c = compile_tf(tf, mv);
    const auto idx = c.input_indices(mv);
    std::vector<const float*> cols;
    for (auto i : idx) cols.push_back(mv.at(i).volume->data());
    std::vector<Label> labels(rows.size());
    std::vector<Rgba8> rgba(rows.size());
    std::vector<std::uint8_t> vis(rows.size());
    c.evaluate(cols.data(), rows.size(), labels.data(), rgba.data(), vis.data());
    int classified = 0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      std::vector<float> v;
      for (auto k : idx) v.push_back(rows[i][k]);
      const TfSample s = c.sample(v.data());
      ASSERT_EQ(labels[i], s.group) << c.kind() << " voxel " << i;
      ASSERT_EQ(rgba[i], to_rgba8(s.rgba)) << c.kind() << " voxel " << i;
      ASSERT_EQ(vis[i], s.rgba.a > 0 ? 1 : 0) << c.kind();
      classified += s.group != 0;
    }
    EXPECT_GT(classified, 30) << c.kind();
  }
}

TEST(CompiledTF, MissingRangeWithoutDataset_Throws) {
  TransferFunction t;
  OneDimensionalTF o;
  o.tf.attribute = {"b", std::nullopt};
  t.kind = o;
  try {
    compile_tf(t);
    FAIL();
  } catch (const ArgumentError& e) {
    EXPECT_EQ(std::string(e.what()),
              "tf.attribute.range: no range given, and no dataset to take the attribute's range from");
  }
}

TEST(CompiledTF, UnknownAttribute_ListsTheDatasetsAttributes) {
  const MultiVolume mv = volume_of({"a", "b"}, {{0, 1}, {1, 2}});
  TransferFunction t;
  OneDimensionalTF o;
  o.tf.attribute = {"zz", std::nullopt};
  t.kind = o;
  try {
    compile_tf(t, mv);
    FAIL();
  } catch (const ArgumentError& e) {
    EXPECT_EQ(std::string(e.what()), "tf.attribute: dataset has no attribute 'zz' (have: a, b)");
  }
}

TEST(Classify, LabelTableFromGroups_AndWrongOutputGridThrows) {
  const MultiVolume mv = volume_of({"a", "b", "c"}, {{0.5f, 1, 0.5f}, {2.5f, 1, 2.5f}, {3.5f, 1, 3.5f}});
  const Classification out = classify(overlapping_hdtf(), mv);
  EXPECT_EQ(out.labels.voxels().values(), (std::vector<Label>{10, 20, 0}));
  ASSERT_EQ(out.labels.infos().size(), 2u);
  EXPECT_EQ(out.labels.info(10)->name, "one");
  EXPECT_EQ(out.labels.info(10)->color, (std::array<std::uint8_t, 3>{255, 0, 0}));
  EXPECT_FALSE(out.rgba.has_value());
  Volume<Label> wrong(line_grid(2));
  EXPECT_THROW(classify(compile_tf(overlapping_hdtf()), mv, wrong.view()), ArgumentError);
}

// An HDTF over a, b, c, d whose first and last pairs cover every bin ("all", and a raster
// over the whole map), so only pair (b, c) decides: a and d are not read for labels (null
// columns here), and the labels and colours are still the TF's.
TEST(HDTF, PairsCoveringEveryBin_AreSkippedAndTheirAttributesNotRead) {
  HighDimensionalTF hd;
  hd.axes = {axis("a"), axis("b"), axis("c"), axis("d")};
  HdGroup g;
  g.info = {7, "g", {}};
  PairMap all;
  all.all = true;
  PairMap full;
  full.raster.assign(16, 0.5f);
  g.pairs = {all, pair_of(rect(1, 1, 3, 3)), full};
  hd.groups = {g};
  TransferFunction tf;
  tf.bins = 4;
  tf.kind = hd;
  const CompiledTF c = compile_tf(tf);
  EXPECT_FALSE(c.label_input(0));
  EXPECT_TRUE(c.label_input(1));
  EXPECT_TRUE(c.label_input(2));
  EXPECT_FALSE(c.label_input(3));
  EXPECT_FALSE(c.label_input(4));  // no such input
  std::vector<float> a = {0.5f, 3.5f, 1.5f, 2.5f}, b = {1.5f, 2.5f, 0.5f, 2.5f}, cc = {1.5f, 2.5f, 2.5f, 3.5f},
                     d = {3.5f, 0.5f, 1.5f, 2.5f};
  const float* labels_only[] = {nullptr, b.data(), cc.data(), nullptr};
  std::vector<Label> labels(4);
  c.evaluate(labels_only, 4, labels.data(), nullptr, nullptr);
  EXPECT_EQ(labels, (std::vector<Label>{7, 7, 0, 0}));
  const float* cols[] = {a.data(), b.data(), cc.data(), d.data()};
  std::vector<Rgba8> rgba(4);
  c.evaluate(cols, 4, labels.data(), rgba.data(), nullptr);
  EXPECT_EQ(labels, (std::vector<Label>{7, 7, 0, 0}));
  EXPECT_EQ(rgba[0].a, 128);  // opacity 1 · min over the pairs: the full raster's 0.5
  EXPECT_EQ(rgba[2].a, 0);
}

// classify() with a BinCache gives the labels of the plain classifier, for up to 256 bins
// (one-byte bins) and more (two-byte); an entry is reused for the same quantization, the
// least recently used one goes beyond the limit, and a freed attribute's entry is dropped.
TEST(Classify, BinCache_SameLabelsAsPlainClassify_AndEntriesReused) {
  std::vector<std::vector<float>> rows;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.5f, 4.5f);
  for (int i = 0; i < 5000; ++i) rows.push_back({u(rng), u(rng), u(rng)});
  const MultiVolume mv = volume_of({"a", "b", "c"}, rows);
  BinCache cache(8);
  for (int bins : {4, 300}) {
    TransferFunction tf = overlapping_hdtf();
    tf.bins = bins;
    const CompiledTF c = compile_tf(tf, mv);
    Volume<Label> plain(mv.grid()), cached(mv.grid());
    classify(c, mv, plain.view());
    classify(c, mv, cached.view(), cache);
    EXPECT_EQ(cached.values(), plain.values()) << bins;
    EXPECT_GT(std::count(plain.values().begin(), plain.values().end(), Label{10}), 100) << bins;
    EXPECT_GT(std::count(plain.values().begin(), plain.values().end(), Label{20}), 100) << bins;
  }
  EXPECT_EQ(cache.size(), 6u);  // a, b, c at two bin counts
  const auto narrow = cache.bins(mv.at(0).volume, Range{0, 4}, 4);
  EXPECT_EQ(cache.size(), 6u);  // found, not added
  ASSERT_NE(narrow.u8, nullptr);
  EXPECT_EQ(narrow.u16, nullptr);
  for (std::size_t i = 0; i < 50; ++i) ASSERT_EQ(narrow.u8[i], bin_of(rows[i][0], Range{0, 4}, 4)) << i;
  const auto wide = cache.bins(mv.at(0).volume, Range{0, 4}, 300);
  ASSERT_NE(wide.u16, nullptr);
  for (std::size_t i = 0; i < 50; ++i) ASSERT_EQ(wide.u16[i], bin_of(rows[i][0], Range{0, 4}, 300)) << i;

  BinCache two(2);
  const std::uint8_t* a = two.bins(mv.at(0).volume, Range{0, 4}, 4).u8;
  two.bins(mv.at(1).volume, Range{0, 4}, 4);
  EXPECT_EQ(two.bins(mv.at(0).volume, Range{0, 4}, 4).u8, a);  // a used last: b goes next
  two.bins(mv.at(2).volume, Range{0, 4}, 4);
  EXPECT_EQ(two.size(), 2u);
  EXPECT_EQ(two.bins(mv.at(0).volume, Range{0, 4}, 4).u8, a);  // kept, not rebuilt
  {
    MultiVolume tmp = volume_of({"x"}, {{1.5f}, {2.5f}});
    EXPECT_EQ(two.bins(tmp.at(0).volume, Range{0, 4}, 4).u8[1], 2);
  }
  EXPECT_EQ(two.size(), 2u);
  two.bins(mv.at(0).volume, Range{0, 4}, 4);
  EXPECT_EQ(two.size(), 1u);  // x's entry dropped with its volume
  EXPECT_THROW(two.bins(mv.at(0).volume, Range{0, 4}, 0), ArgumentError);
}

// A TF that reads more attributes than the cache keeps: the third input evicts the first
// while the classification still reads it. Its bins must outlive the eviction (each is
// 240 KB, beyond malloc's mmap threshold, so freed bins would be unmapped, not stale).
TEST(Classify, BinCache_SmallerThanTheTfsInputs_SameLabels) {
  std::vector<std::vector<float>> rows;
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-0.5f, 4.5f);
  for (int i = 0; i < 240000; ++i) rows.push_back({u(rng), u(rng), u(rng)});
  const MultiVolume mv = volume_of({"a", "b", "c"}, rows);
  const CompiledTF c = compile_tf(overlapping_hdtf(), mv);
  BinCache two(2);
  Volume<Label> plain(mv.grid()), cached(mv.grid());
  classify(c, mv, plain.view());
  classify(c, mv, cached.view(), two);
  EXPECT_EQ(two.size(), 2u);
  EXPECT_EQ(cached.values(), plain.values());
  EXPECT_GT(std::count(plain.values().begin(), plain.values().end(), Label{10}), 1000);
}
