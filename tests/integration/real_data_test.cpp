// The real datasets scripts/fetch-data converts (data/real/<name>/manifest.json), opened
// through the library. Every number below was computed independently from the original
// files with /usr/bin/python3: numpy on InVesalius' matrix.dat and masks, nibabel on the
// ITK and MRIcron NIfTI files, scipy.io.netcdf on Levitus, segyio on F3.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "mvtf/io/dataset_io.hpp"

namespace mvtf {
namespace {

namespace fs = std::filesystem;

const fs::path kReal = fs::path(MVTF_DATA_DIR) / "real";

Dataset open_real(const std::string& name) {
  return io::open_dataset((kReal / name / "manifest.json").string());
}

#define SKIP_WITHOUT_REAL_DATA()                                                                 \
  if (!fs::is_directory(kReal))                                                                  \
  GTEST_SKIP() << kReal.string() << " is absent: run scripts/fetch-data (make test does) to "   \
                                    "convert the real datasets"

std::int64_t count(const LabelVolume& l, Label id) {
  std::int64_t n = 0;
  for (Label v : l.voxels().values()) n += v == id;
  return n;
}

std::int64_t nan_count(const Volume<float>& v) {
  std::int64_t n = 0;
  for (float x : v.values()) n += std::isnan(x);
  return n;
}

TEST(RealData, InvesaliusCranium_CtHeadWithBoneAndSkinLabels) {
  SKIP_WITHOUT_REAL_DATA();
  const Dataset d = open_real("invesalius-cranium");
  EXPECT_EQ(d.attributes.names(), (std::vector<std::string>{"CT"}));
  const Grid& g = d.attributes.grid();
  EXPECT_EQ(g.dims, (Index3{256, 256, 108}));
  EXPECT_NEAR(g.spacing[0], 0.9570312, 1e-6);
  EXPECT_NEAR(g.spacing[1], 0.9570312, 1e-6);
  EXPECT_DOUBLE_EQ(g.spacing[2], 1.5);
  const Attribute& ct = d.attributes["CT"];
  EXPECT_EQ(ct.range.min, -1024.0f);
  EXPECT_EQ(ct.range.max, 2986.0f);  // the project's scalar_range says 3033; the voxels reach 2986
  EXPECT_EQ((*ct.volume)(128, 128, 50), -6.0f);
  EXPECT_EQ((*ct.volume)(30, 100, 54), -976.0f);
  EXPECT_EQ((*ct.volume)(77, 200, 10), -120.0f);
  double sum = 0;
  for (float v : ct.volume->values()) sum += v;
  EXPECT_EQ(sum, -4147325847.0);

  ASSERT_TRUE(d.labels);
  ASSERT_NE(d.labels->info(1), nullptr);
  ASSERT_NE(d.labels->info(2), nullptr);
  EXPECT_EQ(d.labels->info(1)->name, "skin");
  EXPECT_EQ(d.labels->info(2)->name, "bone");
  EXPECT_EQ(d.labels->present_ids(), (std::vector<Label>{1, 2}));
  EXPECT_EQ(count(*d.labels, 1), 1843347);  // mask 1 (-142..2986 HU) minus bone
  EXPECT_EQ(count(*d.labels, 2), 475759);   // mask 0 (226..3071 HU)
  EXPECT_EQ(d.labels->voxels()(130, 116, 0), 2);
  EXPECT_EQ((*ct.volume)(130, 116, 0), 1128.0f);
  // The masks are exactly InVesalius' thresholds of the CT.
  for (std::int64_t i = 0; i < ct.volume->size(); i += 997) {
    const float hu = (*ct.volume)[i];
    const Label expected = hu >= 226 ? 2 : hu >= -142 ? 1 : 0;
    ASSERT_EQ(d.labels->voxels()[i], expected) << "voxel " << i << " HU " << hu;
  }
}

TEST(RealData, ItkKmeansT1_MriWithSixClasses) {
  SKIP_WITHOUT_REAL_DATA();
  const Dataset d = open_real("itk-kmeans-t1");
  EXPECT_EQ(d.attributes.names(), (std::vector<std::string>{"T1"}));
  const Grid& g = d.attributes.grid();
  EXPECT_EQ(g.dims, (Index3{128, 128, 62}));
  EXPECT_NEAR(g.spacing[0], 2.0, 1e-5);
  EXPECT_NEAR(g.spacing[1], 2.0, 1e-5);
  EXPECT_NEAR(g.spacing[2], 3.0, 1e-5);
  const Attribute& t1 = d.attributes["T1"];
  EXPECT_EQ(t1.range.min, 0.0f);
  EXPECT_EQ(t1.range.max, 255.0f);
  EXPECT_EQ((*t1.volume)(50, 60, 20), 32.0f);
  EXPECT_EQ((*t1.volume)(64, 64, 31), 97.0f);
  double sum = 0;
  for (float v : t1.volume->values()) sum += v;
  EXPECT_EQ(sum, 19533798.0);

  ASSERT_TRUE(d.labels);
  EXPECT_EQ(d.labels->present_ids(), (std::vector<Label>{1, 2, 3, 4, 5, 6}));
  const std::int64_t expected[] = {126, 729202, 114711, 43423, 24061, 57084, 47201};
  for (Label id = 0; id <= 6; ++id) EXPECT_EQ(count(*d.labels, id), expected[id]) << "class " << id;
  EXPECT_EQ(d.labels->voxels()(64, 64, 31), 6);
  EXPECT_EQ(d.labels->voxels()(50, 60, 20), 4);
  ASSERT_NE(d.labels->info(3), nullptr);
  EXPECT_EQ(d.labels->info(3)->name, "k-means class 3");
}

// MRIcron's Colin27 T1 with the AAL atlas as MRIcron ships it: the names come from
// aal.nii.txt and the colours from aal.nii.lut beside the map.
TEST(RealData, Colin27_T1WithNamedAalAtlas) {
  SKIP_WITHOUT_REAL_DATA();
  const Dataset d = open_real("colin27");
  const Grid& g = d.attributes.grid();
  EXPECT_EQ(g.dims, (Index3{181, 217, 181}));
  EXPECT_EQ(g.spacing, (Vec3{1, 1, 1}));
  EXPECT_EQ(g.origin, (Vec3{-90, -125, -71}));
  EXPECT_EQ(g.frame, WorldFrame::ras);
  const Attribute& t1 = d.attributes["T1"];
  EXPECT_EQ(t1.range.max, 254.0f);
  EXPECT_EQ((*t1.volume)(90, 108, 90), 33.0f);
  EXPECT_EQ((*t1.volume)(60, 120, 80), 102.0f);
  double sum = 0;
  for (float v : t1.volume->values()) sum += v;
  EXPECT_EQ(sum, 317151210.0);

  ASSERT_TRUE(d.labels);
  EXPECT_EQ(d.labels->present_ids().size(), 116u);
  EXPECT_EQ(d.labels->infos().size(), 116u);
  ASSERT_NE(d.labels->info(71), nullptr);
  EXPECT_EQ(d.labels->info(1)->name, "Precentral_L");
  EXPECT_EQ(d.labels->info(71)->name, "Caudate_L");
  EXPECT_EQ(d.labels->info(116)->name, "Vermis_10");
  EXPECT_EQ(d.labels->info(71)->color, (std::array<std::uint8_t, 3>{122, 203, 67}));
  EXPECT_EQ(count(*d.labels, 71), 7682);
  EXPECT_EQ(count(*d.labels, 116), 874);
  EXPECT_EQ(d.labels->voxels()(60, 120, 80), 73);  // Putamen_L
}

TEST(RealData, Levitus_TemperatureAndSalinityOnOneDegreeGrid) {
  SKIP_WITHOUT_REAL_DATA();
  const Dataset d = open_real("levitus");
  EXPECT_EQ(d.attributes.names(), (std::vector<std::string>{"TEMP", "SALT"}));
  const Grid& g = d.attributes.grid();
  EXPECT_EQ(g.dims, (Index3{360, 180, 20}));
  EXPECT_DOUBLE_EQ(g.spacing[0], 1.0);
  EXPECT_DOUBLE_EQ(g.spacing[1], 1.0);
  EXPECT_DOUBLE_EQ(g.spacing[2], 5000.0 / 19);  // mean of the uneven depth levels 0..5000 m
  EXPECT_EQ(g.origin, (Vec3{20.5, -89.5, 0}));
  EXPECT_THAT(d.description, ::testing::HasSubstr("z (ZAXLEVITR, METERS) is non-uniform: 0 10 20 30 50 75 100 150"));
  // degrees_east x degrees_north x METERS: seen in voxels, depth down, numbered in degrees;
  // the uneven depth levels are left unnumbered.
  EXPECT_EQ(d.display, (DisplayHint{true, true, {AxisLabel{"longitude", 20.5, 1, "°E"}, AxisLabel{"latitude", -89.5, 1, "°N"},
                                                 AxisLabel{}}}));

  const Attribute& temp = d.attributes["TEMP"];
  EXPECT_FLOAT_EQ(temp.range.min, -2.0199999809265137f);
  EXPECT_FLOAT_EQ(temp.range.max, 29.740001678466797f);
  EXPECT_FLOAT_EQ((*temp.volume)(200, 100, 0), 26.504002f);
  EXPECT_FLOAT_EQ((*temp.volume)(100, 50, 19), 0.934f);
  EXPECT_FLOAT_EQ((*temp.volume)(300, 120, 5), 20.131f);
  EXPECT_TRUE(std::isnan((*temp.volume)(0, 90, 0)));  // land (missing_value -1e10)
  EXPECT_EQ(nan_count(*temp.volume), 577275);

  const Attribute& salt = d.attributes["SALT"];
  EXPECT_FLOAT_EQ(salt.range.min, 4.640999794006348f);
  EXPECT_FLOAT_EQ(salt.range.max, 40.823001861572266f);
  EXPECT_EQ(nan_count(*salt.volume), 577275);
}

TEST(RealData, F3_SeismicCropFromSegyManifest) {
  SKIP_WITHOUT_REAL_DATA();
  const Dataset d = open_real("f3");
  EXPECT_EQ(d.attributes.names(), (std::vector<std::string>{"amplitude"}));
  const Grid& g = d.attributes.grid();
  EXPECT_EQ(g.dims, (Index3{23, 18, 75}));
  EXPECT_NEAR(g.spacing[0], 24.99604, 1e-5);
  EXPECT_NEAR(g.spacing[1], 25.00375, 1e-5);
  EXPECT_DOUBLE_EQ(g.spacing[2], 4.0);
  const Attribute& a = d.attributes["amplitude"];
  EXPECT_EQ(a.range.min, -10239.0f);
  EXPECT_EQ(a.range.max, 10827.0f);
  EXPECT_EQ((*a.volume)(0, 1, 32), 10827.0f);  // segyio: argmax at (inline 111, crossline 876, 132 ms)
  EXPECT_EQ((*a.volume)(7, 7, 39), -10239.0f);
  EXPECT_THAT(d.description, ::testing::HasSubstr("x = inlines 111..133, y = crosslines 875..892"));
}

TEST(RealData, F3_SharedFileMatchesTheDatasetCopy) {
  SKIP_WITHOUT_REAL_DATA();
  const AnyVolume shared = io::read_volume(std::string(MVTF_SHARED_DIR) + "/data/f3.sgy");
  const Dataset d = open_real("f3");
  EXPECT_EQ(shared.to_float().values(), d.attributes["amplitude"].volume->values());
}

}  // namespace
}  // namespace mvtf
