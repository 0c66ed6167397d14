#include <gtest/gtest.h>
#include <limits>

#include "mvtf/core/grid.hpp"
#include "mvtf/core/multivolume.hpp"
#include "mvtf/core/volume.hpp"

using namespace mvtf;

TEST(Grid, Offset_XFastest) {
  Grid g;
  g.dims = {4, 3, 2};
  EXPECT_EQ(g.offset(1, 0, 0), 1);
  EXPECT_EQ(g.offset(0, 1, 0), 4);
  EXPECT_EQ(g.offset(0, 0, 1), 12);
  EXPECT_EQ(g.offset(3, 2, 1), 23);
}

TEST(Grid, CheckedByteCount_OverflowAndLimit_Throw) {
  EXPECT_EQ(checked_byte_count({2, 3, 4}, 2, 4), 192u);
  try {
    checked_byte_count({1ll << 40, 1ll << 40, 1ll << 40}, 1, 1, "a.nrrd");
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_STREQ(e.what(), "a.nrrd: sizes: dimensions overflow a 64-bit byte count");
  }
  EXPECT_THROW(checked_byte_count({100000, 100000, 1000}, 1, 4), FormatError);
  EXPECT_THROW(checked_byte_count({0, 3, 4}, 1, 4), FormatError);
  EXPECT_THROW(checked_byte_count({-2, 3, 4}, 1, 4), FormatError);
}

TEST(Grid, World_AppliesDirectionAndSpacing) {
  Grid g;
  g.dims = {2, 2, 2};
  g.spacing = {2, 3, 4};
  g.origin = {10, 20, 30};
  g.direction = {{{-1, 0, 0}, {0, -1, 0}, {0, 0, 1}}};
  auto w = g.world({1, 1, 1});
  EXPECT_DOUBLE_EQ(w[0], 8);
  EXPECT_DOUBLE_EQ(w[1], 17);
  EXPECT_DOUBLE_EQ(w[2], 34);
}

TEST(AnyVolume, ToFloat_AppliesSlopeAndPicksComponent) {
  AnyVolume a;
  a.grid.dims = {2, 1, 1};
  a.dtype = DType::i16;
  a.components = 2;
  a.bytes.resize(8);
  auto* p = a.as<std::int16_t>();
  p[0] = -3; p[1] = 7; p[2] = 100; p[3] = 5;
  a.slope = 0.5;
  a.intercept = 1;
  auto v = a.to_float(1);
  EXPECT_FLOAT_EQ(v[0], 4.5f);
  EXPECT_FLOAT_EQ(v[1], 3.5f);
  EXPECT_THROW(a.to_float(2), ArgumentError);
}

TEST(MultiVolume, Add_RangeAndGridChecked) {
  Grid g;
  g.dims = {3, 1, 1};
  MultiVolume mv;
  mv.add("a", Volume<float>(g, std::vector<float>{1, -2, 5}));
  EXPECT_FLOAT_EQ(mv["a"].range.min, -2);
  EXPECT_FLOAT_EQ(mv["a"].range.max, 5);
  Grid other = g;
  other.dims = {4, 1, 1};
  EXPECT_THROW(mv.add("b", Volume<float>(other)), ArgumentError);
  EXPECT_THROW(mv.add("a", Volume<float>(g)), ArgumentError);
  try {
    (void)mv["zz"];
    FAIL();
  } catch (const ArgumentError& e) {
    EXPECT_STREQ(e.what(), "attribute: no attribute 'zz' (have: a)");
  }
}

TEST(DType, ParseAndSize) {
  EXPECT_EQ(parse_dtype("short"), DType::i16);
  EXPECT_EQ(parse_dtype("Float"), DType::f32);
  EXPECT_EQ(dtype_size(DType::f64), 8u);
  for (DType t : kAllDTypes) EXPECT_EQ(parse_dtype(dtype_name(t)), t);
  EXPECT_THROW(parse_dtype("complex"), ArgumentError);
}

// NaN and ±Inf voxels are left out of the range and counted (`info` and the studio say how
// many), so a map with holes does not pass for a clean one.
TEST(MultiVolume, NonFiniteVoxels_CountedAndLeftOutOfTheRange) {
  Grid g;
  g.dims = {2, 2, 2};
  Volume<float> v(g);
  for (std::int64_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>(i);
  v[1] = std::numeric_limits<float>::quiet_NaN();
  v[6] = std::numeric_limits<float>::infinity();
  v[7] = -std::numeric_limits<float>::infinity();
  MultiVolume mv(g);
  const Attribute& a = mv.add("a", std::move(v));
  EXPECT_EQ(a.nonfinite, 3);
  EXPECT_EQ(a.range.min, 0.0f);
  EXPECT_EQ(a.range.max, 5.0f);
}
