// `mvtf convert` between formats, MetaImage and VTK image data among them: every attribute
// as the components of one file (one named array each in a .vti, for ParaView), the label map as a segmentation, and one error for an unknown extension.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "mvtf/io/dataset_io.hpp"
#include "mvtf_cli.hpp"

using mvtf::testing::Cli;
using mvtf::testing::mvtf_cli;
namespace fs = std::filesystem;

TEST(ConvertCli, DatasetToMetaImageAndBack_SameVoxelsGridAndLabels) {
  const fs::path dir = fs::temp_directory_path() / ("mvtf_convert_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string data = (dir / "tumor").string();
  ASSERT_EQ(mvtf_cli("synth tumor --size 24,20,16 --quiet --out " + data).status, 0);
  const mvtf::Dataset d = mvtf::io::open_dataset(data);

  for (const std::string out : {"t.mha", "t.mhd", "t.vti", "raw.vti"}) {
    const bool raw = out == "t.mhd" || out == "raw.vti";
    const Cli r = mvtf_cli("convert " + data + " " + (dir / out).string() + (raw ? " --raw-encoding" : ""));
    ASSERT_EQ(r.status, 0) << r.out;
    const mvtf::Dataset back = mvtf::io::open_dataset((dir / out).string());
    ASSERT_EQ(back.attributes.size(), d.attributes.size()) << out;
    EXPECT_EQ(back.attributes.grid().dims, d.attributes.grid().dims) << out;
    EXPECT_EQ(back.attributes.grid().spacing, d.attributes.grid().spacing) << out;
    for (std::size_t a = 0; a < d.attributes.size(); ++a)
      EXPECT_EQ(back.attributes.at(a).volume->values(), d.attributes.at(a).volume->values()) << out << " " << a;
    if (out.ends_with(".vti")) {
      EXPECT_EQ(back.attributes.names(), d.attributes.names()) << out;
    }
  }
  EXPECT_TRUE(fs::exists(dir / "t.raw"));  // --raw-encoding: no .zraw

  const Cli labels = mvtf_cli("convert " + data + " --labels " + (dir / "truth.mha").string());
  ASSERT_EQ(labels.status, 0) << labels.out;
  const mvtf::LabelVolume l = mvtf::io::read_labels((dir / "truth.mha").string());
  EXPECT_EQ(l.voxels().values(), d.labels->voxels().values());
  ASSERT_NE(l.info(7), nullptr);
  EXPECT_EQ(l.info(7)->name, d.labels->info(7)->name);
  EXPECT_TRUE(fs::exists(dir / "truth.label.txt"));

  // The frame each file names, shown by `mvtf info`: MetaImage is LPS; NIfTI, RAS, with
  // world x and y turned (the synthetic grid is axis-aligned with its origin at 0).
  ASSERT_EQ(mvtf_cli("convert " + (dir / "t.mha").string() + " " + (dir / "t.nii").string()).status, 0);
  const Cli mha = mvtf_cli("info " + (dir / "t.mha").string());
  EXPECT_NE(mha.out.find("\nframe       LPS (x to the left, y posterior, z superior)\n"), std::string::npos) << mha.out;
  const Cli nii = mvtf_cli("info " + (dir / "t.nii").string() + " --json");
  EXPECT_NE(nii.out.find("\"frame\": \"RAS\""), std::string::npos) << nii.out;
  const Cli nii_table = mvtf_cli("info " + (dir / "t.nii").string());
  EXPECT_NE(nii_table.out.find("\ndirections  (-1, 0, 0) (0, -1, 0) (0, 0, 1)\n"), std::string::npos) << nii_table.out;

  const Cli bad = mvtf_cli("convert " + data + " " + (dir / "t.tif").string());
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("t.tif: path: unknown output format (use .nrrd, .nhdr, .nii, .nii.gz, .mha, .mhd, .vti or .raw)"),
            std::string::npos)
      << bad.out;
  fs::remove_all(dir);
}
