#include <gtest/gtest.h>

#include <vector>

#include "mvtf/analysis/metrics.hpp"

using namespace mvtf;

namespace {
Volume<Label> labels(std::vector<Label> v) {
  Grid g;
  g.dims = {static_cast<std::int64_t>(v.size()), 1, 1};
  return Volume<Label>(g, std::move(v));
}
}  // namespace

TEST(Metrics, CompareLabels_HandCountedExample) {
  //            truth: 0 1 1 1 2 2 0 0
  //           result: 0 1 1 0 2 1 2 0
  auto truth = labels({0, 1, 1, 1, 2, 2, 0, 0});
  auto result = labels({0, 1, 1, 0, 2, 1, 2, 0});
  auto a = compare_labels(result.view(), truth.view());
  ASSERT_EQ(a.per_label.size(), 2u);
  const auto& l1 = a.per_label[0].counts;  // tp 2, fp 1 (voxel 5), fn 1 (voxel 3)
  EXPECT_EQ(l1.tp, 2);
  EXPECT_EQ(l1.fp, 1);
  EXPECT_EQ(l1.fn, 1);
  EXPECT_EQ(l1.tn, 4);
  EXPECT_DOUBLE_EQ(l1.dice(), 4.0 / 6.0);
  EXPECT_DOUBLE_EQ(l1.jaccard(), 2.0 / 4.0);
  const auto& l2 = a.per_label[1].counts;  // tp 1 (voxel 4), fp 1 (voxel 6), fn 1 (voxel 5)
  EXPECT_DOUBLE_EQ(l2.dice(), 2.0 / 4.0);
  EXPECT_DOUBLE_EQ(a.mean_dice, (4.0 / 6.0 + 0.5) / 2);
  // foreground: result fg {1,2,4,5,6}, truth fg {1,2,3,4,5}: tp 4, fp 1, fn 1, tn 2
  EXPECT_EQ(a.foreground.tp, 4);
  EXPECT_EQ(a.foreground.fp, 1);
  EXPECT_EQ(a.foreground.fn, 1);
  EXPECT_EQ(a.foreground.tn, 2);
  EXPECT_EQ((a.matrix.at({1, 2})), 1);
  EXPECT_EQ((a.matrix.at({0, 1})), 1);
}

TEST(Metrics, EmptyMasks_PerfectAgreement) {
  auto z = labels({0, 0, 0});
  auto a = compare_labels(z.view(), z.view());
  EXPECT_TRUE(a.per_label.empty());
  EXPECT_DOUBLE_EQ(a.foreground.dice(), 1.0);
}

TEST(Metrics, LabelPair_DifferentIds) {
  auto truth = labels({3, 3, 0, 3});
  auto result = labels({1, 0, 0, 1});
  auto c = compare_label_pair(result.view(), 1, truth.view(), 3);
  EXPECT_EQ(c.tp, 2);
  EXPECT_EQ(c.fn, 1);
  EXPECT_EQ(c.fp, 0);
  EXPECT_DOUBLE_EQ(c.dice(), 0.8);
}

TEST(Metrics, LabelSets_UnionOfTruthIds) {
  // A core (truth 8 rim + 9 necrosis) extracted as 1; truth 7 (edema) is outside the set.
  auto truth = labels({8, 9, 7, 0, 9, 8});
  auto result = labels({1, 1, 1, 1, 0, 2});
  const std::vector<Label> r{1}, t{8, 9};
  auto c = compare_label_sets(result.view(), r, truth.view(), t);
  EXPECT_EQ(c.tp, 2);
  EXPECT_EQ(c.fp, 2);
  EXPECT_EQ(c.fn, 2);
  EXPECT_EQ(c.tn, 0);
  const std::vector<Label> both{1, 2};
  auto d = compare_label_sets(result.view(), both, truth.view(), t);
  EXPECT_EQ(d.tp, 3);
  EXPECT_EQ(d.fn, 1);
  EXPECT_DOUBLE_EQ(d.dice(), 6.0 / 9.0);
}

TEST(Metrics, DifferentSizes_Throws) {
  auto a = labels({0, 1});
  auto b = labels({0, 1, 1});
  EXPECT_THROW(compare_labels(a.view(), b.view()), ArgumentError);
}
