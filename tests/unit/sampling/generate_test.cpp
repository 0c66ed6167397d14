#include "mvtf/sampling/generate.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <utility>
#include <vector>

#include "mvtf/core/error.hpp"
#include "mvtf/tf/classify.hpp"
#include "mvtf/tf/tf_json.hpp"

namespace mvtf {
namespace {

// A 3-attribute 32×32×4 dataset: the left half (x < 16) has values near (0.2, 0.7, 0.4),
// the right half near (0.8, 0.3, 0.6), each with small noise; plus exact end values so
// every attribute ranges over [0, 1].
MultiVolume two_materials() {
  Grid g;
  g.dims = {32, 32, 4};
  std::mt19937_64 rng(3);
  std::normal_distribution<float> n(0, 0.02f);
  MultiVolume mv(g);
  const float left[3] = {0.2f, 0.7f, 0.4f}, right[3] = {0.8f, 0.3f, 0.6f};
  for (int a = 0; a < 3; ++a) {
    Volume<float> v(g);
    for (std::int64_t z = 0; z < 4; ++z)
      for (std::int64_t y = 0; y < 32; ++y)
        for (std::int64_t x = 0; x < 32; ++x) v(x, y, z) = (x < 16 ? left[a] : right[a]) + n(rng);
    v(0, 0, 0) = 0;
    v(31, 31, 3) = 1;
    mv.add("a" + std::to_string(a), std::move(v));
  }
  return mv;
}

Image<std::uint8_t> left_square() {
  Image<std::uint8_t> m(32, 32);
  for (int y = 8; y < 24; ++y)
    for (int x = 4; x < 12; ++x) m(x, y) = 1;
  return m;
}

TEST(SampleQuery, SliceRegion_ValuesOfTheSelectedVoxels) {
  const MultiVolume mv = two_materials();
  const SampleSet s = query_samples(mv, Axis::Z, 2, left_square(), {"a2", "a0"});
  ASSERT_EQ(s.count(), 16u * 8u);
  EXPECT_EQ(s.attributes, (std::vector<std::string>{"a2", "a0"}));
  EXPECT_EQ(s.voxels[0], (Index3{4, 8, 2}));
  EXPECT_EQ(s.row(0)[0], mv["a2"].volume->operator()(4, 8, 2));
  EXPECT_EQ(s.row(0)[1], mv["a0"].volume->operator()(4, 8, 2));
  const auto h = sample_joint_histograms(mv, {"a2", "a0"}, Axis::Z, 2, left_square(), 64);
  ASSERT_EQ(h.size(), 1u);
  EXPECT_EQ(h[0].total(), 128u);
  EXPECT_THROW(query_samples(mv, Axis::Z, 9, left_square()), ArgumentError);
  EXPECT_THROW(query_samples(mv, Axis::Z, 0, Image<std::uint8_t>(32, 32)), ArgumentError);
}

// Fraction of the left half's voxels the KDE HDTF of the lasso classifies, and how many of
// the right half's.
std::pair<double, std::int64_t> left_coverage(const MultiVolume& mv, const TransferFunction& tf) {
  const Classification c = classify(tf, mv);
  std::int64_t left = 0, right = 0;
  for (std::int64_t z = 0; z < 4; ++z)
    for (std::int64_t y = 0; y < 32; ++y)
      for (std::int64_t x = 0; x < 32; ++x) (x < 16 ? left : right) += c.labels.voxels()(x, y, z) == 3;
  return {left / (16.0 * 32 * 4), right};
}

TEST(KdeTf, LassoOnLeftMaterial_ClassifiesLeftHalfOnly) {
  const MultiVolume mv = two_materials();
  const SampleSet s = query_samples(mv, Axis::Z, 1, left_square());
  const TransferFunction tf = kde_transfer_function({s}, {TfGroup{3, "left", {1, 0, 0}}});
  const auto& hd = std::get<HighDimensionalTF>(tf.kind);
  ASSERT_EQ(hd.groups.size(), 1u);
  ASSERT_EQ(hd.groups[0].pairs.size(), 2u);
  // Normalised: peak 1, nothing at or below the threshold.
  for (const auto& p : hd.groups[0].pairs) {
    EXPECT_FLOAT_EQ(*std::max_element(p.raster.begin(), p.raster.end()), 1.0f);
    for (float v : p.raster) EXPECT_TRUE(v == 0 || v > 0.15f);
  }
  // A Gaussian's density exceeds 0.15 of its peak within Mahalanobis radius √(2 ln(1/0.15)),
  // 85 % of its mass in 2D; both pairs must cover a voxel, so about 3/4 of the material.
  const auto [cov, right] = left_coverage(mv, tf);
  EXPECT_GT(cov, 0.7);
  EXPECT_LT(cov, 0.9);
  EXPECT_EQ(right, 0);
  // A low threshold takes (nearly) all of it, still nothing of the other material.
  KdeTfParams low;
  low.threshold = 0.01;
  const auto [cov_low, right_low] = left_coverage(mv, kde_transfer_function({s}, {TfGroup{3, "left", {}}}, low));
  EXPECT_GT(cov_low, 0.95);
  EXPECT_EQ(right_low, 0);
}

TEST(KdeTf, TwoGroups_SeparatedThroughTheIdMap) {
  const MultiVolume mv = two_materials();
  Image<std::uint8_t> right(32, 32);
  for (int y = 8; y < 24; ++y)
    for (int x = 20; x < 28; ++x) right(x, y) = 1;
  const TransferFunction tf = kde_transfer_function(
      {query_samples(mv, Axis::Z, 1, left_square()), query_samples(mv, Axis::Z, 1, right)},
      {TfGroup{1, "left", {1, 0, 0}}, TfGroup{2, "right", {0, 0, 1}}});
  const Classification c = classify(tf, mv);
  std::int64_t wrong = 0, labelled = 0;
  for (std::int64_t z = 0; z < 4; ++z)
    for (std::int64_t y = 0; y < 32; ++y)
      for (std::int64_t x = 0; x < 32; ++x) {
        const Label l = c.labels.voxels()(x, y, z);
        labelled += l != 0;
        wrong += l != 0 && l != (x < 16 ? 1 : 2);
      }
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(labelled, 0.7 * 32 * 32 * 4);
  // The ID map of pair 0 holds bit 0 where the left group covers, bit 1 for the right.
  const CompiledTF ctf = compile_tf(tf, mv);
  const auto ids = ctf.id_map(0);
  const int bx = static_cast<int>(0.2 * 256), by = static_cast<int>(0.7 * 256);
  EXPECT_EQ(ids[static_cast<std::size_t>(bx + 256 * by)], 1u);
  EXPECT_EQ(ids[static_cast<std::size_t>(static_cast<int>(0.8 * 256) + 256 * static_cast<int>(0.3 * 256))], 2u);
}

TEST(KdeTf, Outlier_FallsAwayBelowThreshold) {
  // 200 samples in a tight cluster and one far away: the outlier's bin is not covered.
  SampleSet s;
  s.attributes = {"x", "y"};
  s.ranges = {Range{0, 1}, Range{0, 1}};
  std::mt19937_64 rng(1);
  std::normal_distribution<float> n(0, 0.01f);
  for (int i = 0; i < 200; ++i) {
    s.values.insert(s.values.end(), {0.3f + n(rng), 0.3f + n(rng)});
    s.voxels.push_back({i, 0, 0});
  }
  s.values.insert(s.values.end(), {0.9f, 0.9f});
  s.voxels.push_back({200, 0, 0});
  const HdGroup g = kde_hdtf_group(s, hdtf_axes(s), TfGroup{1, "c", {}});
  const auto& r = g.pairs[0].raster;
  EXPECT_EQ(r[static_cast<std::size_t>(230 + 256 * 230)], 0.0f);
  EXPECT_GT(r[static_cast<std::size_t>(76 + 256 * 76)], 0.5f);
}

TEST(GmmTf, TwoMaterials_ComponentsClassifyTheSampledMaterial) {
  const MultiVolume mv = two_materials();
  Image<std::uint8_t> both = left_square();
  for (int y = 8; y < 24; ++y)
    for (int x = 20; x < 28; ++x) both(x, y) = 1;
  GmmTfParams p;
  p.gmm.k = 2;
  const GmmTf g = gmm_transfer_function(query_samples(mv, Axis::Z, 1, both), p);
  ASSERT_EQ(g.mixture.components.size(), 2u);
  EXPECT_NEAR(g.mixture.components[0].weight, 0.5, 0.01);
  const auto& ptf = std::get<ProjectedTF>(g.tf.kind);
  ASSERT_EQ(ptf.widgets.size(), 2u);
  EXPECT_EQ(ptf.groups[0].id, 1);
  const Classification c = classify(g.tf, mv);
  // Every voxel of a half gets that half's component; the two halves differ.
  const Label l = c.labels.voxels()(2, 2, 0), r = c.labels.voxels()(30, 2, 0);
  EXPECT_NE(l, 0);
  EXPECT_NE(r, 0);
  EXPECT_NE(l, r);
  std::int64_t agree = 0;
  for (std::int64_t z = 0; z < 4; ++z)
    for (std::int64_t y = 0; y < 32; ++y)
      for (std::int64_t x = 0; x < 32; ++x) agree += c.labels.voxels()(x, y, z) == (x < 16 ? l : r);
  // Within Mahalanobis radius 3 (the widgets' cutoff) lies 98.9 % of a 2D Gaussian.
  EXPECT_GT(agree, 0.975 * 32 * 32 * 4);
  // The TF with its FastMap projection survives JSON.
  const TransferFunction back = tf_from_json(tf_to_json(g.tf));
  EXPECT_EQ(classify(back, mv).labels.voxels().values(), c.labels.voxels().values());
}

// Samples over (x, y) in [0, 1]², one voxel each.
SampleSet samples_xy(const std::vector<std::pair<float, float>>& xy) {
  SampleSet s;
  s.attributes = {"x", "y"};
  s.ranges = {Range{0, 1}, Range{0, 1}};
  for (const auto& [x, y] : xy) {
    s.values.insert(s.values.end(), {x, y});
    s.voxels.push_back({static_cast<std::int64_t>(s.voxels.size()), 0, 0});
  }
  return s;
}

// 900 samples piled at (0.2, 0.2) and a tail of 100 spread along x over [0.3, 0.9].
SampleSet pile_and_tail() {
  std::mt19937_64 rng(5);
  std::normal_distribution<float> n(0, 0.005f);
  std::vector<std::pair<float, float>> xy;
  for (int i = 0; i < 900; ++i) xy.push_back({0.2f + n(rng), 0.2f + n(rng)});
  for (int i = 0; i < 100; ++i) xy.push_back({0.3f + 0.006f * static_cast<float>(i), 0.2f + n(rng)});
  return samples_xy(xy);
}

TEST(SelectionCoverage, BinaryTf_CountsTheSamplesItSelects) {
  // x selected on [0, 0.5), y everywhere: 3 of the 5 samples.
  BinaryAndTF b;
  b.group = {1, "half", {}};
  BinMask mx{"x", {0, 1}, std::vector<std::uint8_t>(4, 0)}, my{"y", {0, 1}, std::vector<std::uint8_t>(4, 1)};
  mx.bins[0] = mx.bins[1] = 1;
  b.masks.masks = {mx, my};
  TransferFunction tf;
  tf.kind = b;
  const SampleSet s = samples_xy({{0.1f, 0.9f}, {0.3f, 0.1f}, {0.49f, 0.5f}, {0.6f, 0.5f}, {0.95f, 0.2f}});
  EXPECT_DOUBLE_EQ(selection_coverage(tf, s), 0.6);
  EXPECT_DOUBLE_EQ(selection_coverage(tf, samples_xy({})), 0.0);
  SampleSet other = s;
  other.attributes = {"x", "z"};
  try {
    selection_coverage(tf, other);
    ADD_FAILURE() << "a TF reading y was evaluated on samples without y";
  } catch (const ArgumentError& e) {
    EXPECT_NE(std::string(e.what()).find("'y'"), std::string::npos) << e.what();
  }
}

TEST(SelectionCoverage, KdeThreshold_DropsTheTailOfASkewedSelection) {
  // 900 samples piled at (0.2, 0.2) and a tail of 100 spread along x over [0.3, 0.9]: the
  // tail's density is far below 0.15 of the pile's peak, so the default TF keeps at most
  // the pile (0.9; its own fringe goes too); with threshold 0 every sample's own bin is
  // covered (1.0). Counted independently: the samples whose bin of the pair map is set.
  const SampleSet s = pile_and_tail();
  const TransferFunction tf = kde_transfer_function({s}, {TfGroup{1, "skewed", {}}});
  const auto& raster = std::get<HighDimensionalTF>(tf.kind).groups[0].pairs[0].raster;
  int pile = 0, tail = 0;
  for (std::size_t i = 0; i < s.count(); ++i) {
    const int bx = bin_of(s.row(i)[0], {0, 1}, 256), by = bin_of(s.row(i)[1], {0, 1}, 256);
    if (raster[static_cast<std::size_t>(bx + 256 * by)] > 0) ++(i < 900 ? pile : tail);
  }
  EXPECT_EQ(tail, 0);
  EXPECT_GT(pile, 850);
  EXPECT_DOUBLE_EQ(selection_coverage(tf, s), (pile + tail) / 1000.0);
  KdeTfParams all;
  all.threshold = 0;
  EXPECT_DOUBLE_EQ(selection_coverage(kde_transfer_function({s}, {TfGroup{1, "skewed", {}}}, all), s), 1.0);
}

// The pile-and-tail set of the test above: the threshold for a share keeps at least that
// share, and the next float up keeps less (it is the largest such threshold); with a
// locked axis the classifier's view of the locked pair counts.
TEST(KdeThresholdKeeping, KeepsTheShare_AndIsTheLargestThatDoes) {
  SampleSet s = pile_and_tail();
  s.attributes.push_back("z");  // a third axis, to be locked, constant over the samples
  s.ranges.push_back({0, 1});
  std::vector<float> values;
  for (std::size_t i = 0; i < s.count(); ++i) values.insert(values.end(), {s.row(i)[0], s.row(i)[1], 0.5f});
  s.values = values;
  for (const bool lock : {false, true}) {
    auto axes = hdtf_axes(s);
    axes[2].locked = lock;
    for (const double keep : {0.5, 0.95, 0.99, 1.0}) {
      KdeTfParams p;
      p.threshold = kde_threshold_keeping(s, axes, keep, p);
      TransferFunction tf;
      HighDimensionalTF hd;
      hd.axes = axes;
      hd.groups = {kde_hdtf_group(s, axes, TfGroup{1, "g", {}}, p)};
      tf.kind = hd;
      EXPECT_GE(selection_coverage(tf, s), keep) << keep << " lock " << lock;
      p.threshold = std::nextafter(static_cast<float>(p.threshold), 2.0f);
      if (p.threshold < 1) {
        std::get<HighDimensionalTF>(tf.kind).groups = {kde_hdtf_group(s, axes, TfGroup{1, "g", {}}, p)};
        EXPECT_LT(selection_coverage(tf, s), keep) << keep << " lock " << lock;
      }
    }
  }
  EXPECT_THROW(kde_threshold_keeping(s, hdtf_axes(s), 0.0), ArgumentError);
  EXPECT_THROW(kde_threshold_keeping(s, hdtf_axes(s), 1.5), ArgumentError);
}

TEST(GmmTf, TooFewSamples_Throws) {
  SampleSet s;
  s.attributes = {"x", "y"};
  s.ranges = {Range{0, 1}, Range{0, 1}};
  s.values = {0.1f, 0.2f, 0.3f, 0.4f};
  s.voxels = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_THROW(gmm_transfer_function(s), ArgumentError);
}

}  // namespace
}  // namespace mvtf
