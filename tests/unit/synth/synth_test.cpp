#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mvtf/synth/synth.hpp"

namespace mvtf::synth {
namespace {

TEST(Synth, Names_TheFiveDatasets) {
  EXPECT_EQ(dataset_names(), (std::vector<std::string>{"shells", "tumor", "brats", "seismic", "hurricane"}));
}

TEST(Synth, DefaultSizes) {
  EXPECT_EQ(default_size("shells"), (Index3{128, 128, 128}));
  EXPECT_EQ(default_size("tumor"), (Index3{160, 216, 176}));
  EXPECT_EQ(default_size("brats"), (Index3{240, 240, 155}));
  EXPECT_EQ(default_size("seismic"), (Index3{128, 128, 128}));
  EXPECT_EQ(default_size("hurricane"), (Index3{128, 128, 48}));
}

TEST(Synth, MakeDataset_DispatchesByName_SetsContext) {
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"shells", "value"}, {"tumor", "T1"}, {"brats", "T1"}, {"seismic", "amplitude"}, {"hurricane", "pressure"}};
  for (const auto& [name, context] : expected) {
    SynthOptions o;
    o.size = {24, 24, 24};
    const Dataset d = make_dataset(name, o);
    EXPECT_EQ(d.name, name);
    EXPECT_EQ(d.attributes.grid().dims, (Index3{24, 24, 24}));
    EXPECT_EQ(d.attributes.at(d.attributes.context_index()).name, context);
    ASSERT_TRUE(d.labels);
    EXPECT_EQ(d.labels->grid().dims, d.attributes.grid().dims);
    EXPECT_FALSE(d.description.empty());
  }
}

// The challenges' preparation: zero outside the brain (air, scalp, skull, CSF), each channel
// z-scored over the brain (mean 0, sd 1 there); the tumour touches the brain's edge; the
// necrosis has CSF's T1c; label 10 is periventricular hyperintensity, FLAIR-bright.
TEST(Synth, Brats_SkullStrippedZScoredTumourAtTheEdge) {
  SynthOptions o;
  o.size = {120, 120, 78};
  const Dataset d = make_dataset("brats", o);
  const auto& lab = d.labels->voxels();
  const auto brain = [&](std::int64_t i) { return lab[i] >= 4; };
  for (const char* name : {"FLAIR", "T1", "T1c", "T2"}) {
    const auto& v = *d.attributes[name].volume;
    double sum = 0, sum2 = 0, n = 0;
    for (std::int64_t i = 0; i < v.size(); ++i) {
      if (!brain(i)) {
        ASSERT_EQ(v[i], 0.0f) << name;
        continue;
      }
      sum += v[i];
      sum2 += double(v[i]) * v[i];
      n += 1;
    }
    EXPECT_NEAR(sum / n, 0, 1e-3) << name;
    EXPECT_NEAR(std::sqrt(sum2 / n - (sum / n) * (sum / n)), 1, 1e-3) << name;
  }
  // Some edema voxel neighbours the stripped background.
  const Grid& g = d.attributes.grid();
  bool touches = false;
  for (std::int64_t z = 1; z + 1 < g.dims[2] && !touches; ++z)
    for (std::int64_t y = 1; y + 1 < g.dims[1] && !touches; ++y)
      for (std::int64_t x = 1; x + 1 < g.dims[0] && !touches; ++x)
        if (lab(x, y, z) == 7 && (!brain(g.offset(x - 1, y, z)) || !brain(g.offset(x + 1, y, z)))) touches = true;
  EXPECT_TRUE(touches);
  ASSERT_EQ(d.labels->infos().size(), 10u);
  double necrosis = 0, periv = 0, white = 0, nn = 0, np = 0, nw = 0;
  const auto& t1c = *d.attributes["T1c"].volume;
  const auto& flair = *d.attributes["FLAIR"].volume;
  for (std::int64_t i = 0; i < t1c.size(); ++i) {
    if (lab[i] == 9) necrosis += t1c[i], nn += 1;
    if (lab[i] == 10) periv += flair[i], np += 1;
    if (lab[i] == 5) white += flair[i], nw += 1;
  }
  EXPECT_LT(necrosis / nn, -2.0);  // CSF-dark in T1c
  EXPECT_GT(periv / np - white / nw, 1.5);
}

TEST(Synth, UnknownName_ThrowsArgumentErrorNamingName) {
  try {
    make_dataset("torus");
    FAIL() << "no error";
  } catch (const ArgumentError& e) {
    EXPECT_EQ(e.field(), "name");
    EXPECT_NE(std::string(e.what()).find("shells"), std::string::npos);
  }
  EXPECT_THROW(default_size("torus"), ArgumentError);
}

TEST(Synth, HugeSize_ThrowsArgumentErrorNamingSize) {
  SynthOptions o;
  o.size = {1 << 20, 1 << 20, 1 << 20};
  try {
    make_dataset("hurricane", o);
    FAIL() << "no error";
  } catch (const ArgumentError& e) {
    EXPECT_EQ(e.field(), "size");
  }
}

}  // namespace
}  // namespace mvtf::synth
