// `mvtf render` on a bricked store (issue 10: a store opens like any dataset): the frame it
// writes once the finest level is resident equals the in-core render of the same dataset
// pixel for pixel; with a cache too small for level 0 it draws level 1, close to it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "mvtf/io/image.hpp"
#include "mvtf_cli.hpp"

using mvtf::testing::Cli;
using mvtf::testing::mvtf_cli;

namespace {

// Largest and mean absolute channel difference of two images of one size.
std::pair<int, double> difference(const mvtf::io::Raster& a, const mvtf::io::Raster& b) {
  int worst = 0;
  double sum = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    const int d = std::abs(int(a.pixels[i]) - int(b.pixels[i]));
    worst = std::max(worst, d);
    sum += d;
  }
  return {worst, sum / static_cast<double>(a.pixels.size())};
}

}  // namespace

TEST(RenderStoreCli, ResidentStoreFrame_EqualsInCoreFrame) {
  const auto dir = std::filesystem::temp_directory_path() / ("mvtf_render_store_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string data = (dir / "seis").string(), store = (dir / "s.zarr").string();
  ASSERT_EQ(mvtf_cli("synth seismic --size 96,96,64 --quiet --out " + data).status, 0);
  const Cli built = mvtf_cli("store build " + data + "/manifest.json --out " + store + " --chunk 32 --quiet");
  ASSERT_EQ(built.status, 0) << built.out;

  // A store is drawn in its physical geometry; the in-core render would follow the survey's
  // display hint (voxels, time down) unless told the same.
  const std::string view = " --size 128 --context semblance --shading none --geometry physical --up z --quiet --out ";
  const std::string in_core = (dir / "in_core.png").string(), resident = (dir / "store.png").string(),
                    coarse = (dir / "coarse.png").string();
  ASSERT_EQ(mvtf_cli("render " + data + "/manifest.json" + view + in_core).status, 0);
  const std::string timings = (dir / "timings.json").string();
  const Cli r = mvtf_cli("render " + store + " --cache 20M --timings " + timings + view + resident);
  ASSERT_EQ(r.status, 0) << r.out;
  // The phases the scale run reports: a coarse first frame, then refined to level 0.
  {
    std::ifstream in(timings);
    const auto t = nlohmann::json::parse(in);
    EXPECT_EQ(t.at("first_frame_level").get<int>(), 2);
    EXPECT_EQ(t.at("finest_level").get<int>(), 0);
    EXPECT_TRUE(t.at("refined").get<bool>());
    EXPECT_EQ(t.at("frame_level").get<int>(), 0);
    EXPECT_GE(t.at("refine_frames").get<int>(), 1);
    EXPECT_EQ(t.at("width").get<int>(), 128);
  }
  // 96x96x64 x 5 attributes x 4 bytes = 11.8 MB: level 0 does not fit 6 MB, level 1 does.
  ASSERT_EQ(mvtf_cli("render " + store + " --cache 6M" + view + coarse).status, 0);

  const auto a = mvtf::io::read_png(in_core), b = mvtf::io::read_png(resident), c = mvtf::io::read_png(coarse);
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  ASSERT_EQ(a.pixels.size(), c.pixels.size());
  EXPECT_EQ(difference(a, b).first, 0);
  const auto [worst, mean] = difference(a, c);
  EXPECT_GT(worst, 0);    // level 1, not level 0
  EXPECT_LT(mean, 2.0);   // but the same picture
  // And not an empty picture: the volume covers much of the frame, brighter than the
  // background (0.08, 0.08, 0.1).
  const auto ch = static_cast<std::size_t>(a.channels);
  std::size_t lit = 0;
  for (std::size_t i = 0; i < a.pixels.size(); i += ch) lit += a.pixels[i] > 40;
  EXPECT_GT(lit, a.pixels.size() / ch / 5);

  const Cli labels = mvtf_cli("render " + store + " --labels " + data + "/labels.nrrd --out " + resident);
  EXPECT_EQ(labels.status, 1);
  EXPECT_NE(labels.out.find("--labels: tag volumes are rendered from in-core datasets only"), std::string::npos)
      << labels.out;
  const Cli level = mvtf_cli("render " + store + " --level fine --out " + resident);
  EXPECT_EQ(level.status, 1);
  EXPECT_NE(level.out.find("--level: must be a level number or auto, got 'fine'"), std::string::npos) << level.out;
  const Cli unit = mvtf_cli("render " + store + " --cache 12Q --out " + resident);
  EXPECT_EQ(unit.status, 1);
  EXPECT_NE(unit.out.find("--cache: unknown unit 'Q'"), std::string::npos) << unit.out;
  const Cli small = mvtf_cli("render " + store + " --cache 200K --out " + resident);
  EXPECT_EQ(small.status, 1);
  EXPECT_NE(small.out.find("cache budget 200 KiB holds no brick: one brick location (5 attributes) takes 640 KiB"),
            std::string::npos)
      << small.out;
  std::filesystem::remove_all(dir);
}

// A missing or corrupt chunk drew a coarser level in its place and `render` exited 0; with
// a missing one it also spun 200 frames. Now the frame is written, the command fails
// naming the chunk, and refining stops once the loaders bring nothing more.
TEST(RenderStoreCli, MissingOrCorruptChunk_FrameWrittenAndTheCommandFails) {
  const auto dir = std::filesystem::temp_directory_path() / ("mvtf_render_chunk_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string data = (dir / "shells").string(), store = (dir / "s.zarr").string();
  ASSERT_EQ(mvtf_cli("synth shells --size 64 --quiet --out " + data).status, 0);
  ASSERT_EQ(mvtf_cli("store build " + data + "/manifest.json --out " + store + " --chunk 32 --quiet").status, 0);
  const std::string png = (dir / "f.png").string(), timings = (dir / "t.json").string();
  // 2 MB: 16 bricks, level 0's 8 not among the pinned ones (a 20 MB cache would pin them at
  // open, where a missing chunk is an error already).
  const std::string render = "render " + store + " --size 64 --cache 2M --quiet --out " + png + " --timings " + timings;
  ASSERT_EQ(mvtf_cli(render).status, 0);
  // Level 0 forced into a cache that cannot hold it beside the pinned level: it stalled for
  // 200 frames without a word; now it stops and says why.
  const Cli small = mvtf_cli("render " + store + " --size 256 --cache 512K --level 0 --quiet --out " + png +
                             " --timings " + timings);
  EXPECT_EQ(small.status, 0) << small.out;
  EXPECT_NE(small.out.find("warning: refining stopped at level 1"), std::string::npos) << small.out;
  EXPECT_NE(small.out.find("raise --cache"), std::string::npos) << small.out;
  {
    std::ifstream in(timings);
    const auto t = nlohmann::json::parse(in);
    EXPECT_TRUE(t.at("stalled").get<bool>());
    EXPECT_LT(t.at("refine_frames").get<int>(), 10);
  }

  std::filesystem::remove(dir / "s.zarr" / "value" / "0" / "0.0.0");
  std::filesystem::remove(png);
  const Cli missing = mvtf_cli(render);
  EXPECT_EQ(missing.status, 1) << missing.out;
  EXPECT_NE(missing.out.find("chunk: 1 brick could not be read"), std::string::npos) << missing.out;
  EXPECT_NE(missing.out.find("chunk missing"), std::string::npos) << missing.out;
  EXPECT_TRUE(std::filesystem::exists(png));
  {
    std::ifstream in(timings);
    const auto t = nlohmann::json::parse(in);
    EXPECT_EQ(t.at("failed_bricks").get<int>(), 1);
    EXPECT_TRUE(t.at("stalled").get<bool>());
    EXPECT_LT(t.at("refine_frames").get<int>(), 10);  // not 200
  }

  std::ofstream(dir / "s.zarr" / "value" / "0" / "1.1.1", std::ios::trunc) << "xyz";
  const Cli corrupt = mvtf_cli(render);
  EXPECT_EQ(corrupt.status, 1) << corrupt.out;
  EXPECT_NE(corrupt.out.find("2 bricks could not be read"), std::string::npos) << corrupt.out;
  std::filesystem::remove_all(dir);
}
