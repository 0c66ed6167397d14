// Numbers on the command line (apps/mvtf/load.hpp: parse_extent, parse_numbers): grid
// sizes, chunk shapes and colours are read whole, and anything else is one clear error
// that names the option and says what was expected.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "mvtf/io/dataset_io.hpp"
#include "mvtf/io/image.hpp"
#include "mvtf_cli.hpp"

using mvtf::testing::Cli;
using mvtf::testing::mvtf_cli;
namespace fs = std::filesystem;

namespace {
void expect_refused(const std::string& args, const std::string& option, const std::string& expected) {
  const Cli r = mvtf_cli(args);
  EXPECT_NE(r.status, 0) << args;
  EXPECT_NE(r.out.find(option), std::string::npos) << args << "\n" << r.out;
  EXPECT_NE(r.out.find(expected), std::string::npos) << args << "\n" << r.out;
}
}  // namespace

TEST(CliArgs, ExtentsAndColours_ReadWholeElseOneErrorNamingTheOption) {
  const fs::path dir = fs::temp_directory_path() / ("mvtf_cli_args_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string data = (dir / "shells").string();

  ASSERT_EQ(mvtf_cli("synth shells --size 20,18,16 --quiet --out " + data).status, 0);
  EXPECT_EQ(mvtf::io::open_dataset(data).attributes.grid().dims, (mvtf::Index3{20, 18, 16}));
  for (const char* bad : {"0", "20,18", "20,x,16", "1.5", "20,18,16,", "20,18,16,4", "20;18;16"})
    expect_refused("synth shells --quiet --out " + (dir / "no").string() + " --size '" + bad + "'", "--size",
                   "N or X,Y,Z (positive integers)");
  EXPECT_FALSE(fs::exists(dir / "no"));

  for (const char* bad : {"16,a,16", "16,16", "0"})
    expect_refused("store build " + data + "/manifest.json --quiet --out " + (dir / "s.zarr").string() + " --chunk '" +
                       bad + "'",
                   "--chunk", "N or X,Y,Z (positive integers)");

  const std::string render = "render " + data + "/manifest.json --size 16 --quiet --out " + (dir / "f.png").string();
  for (const char* bad : {"1,0", "1,0,x", "1,0,0,1,1", "0.5,,0.5"})
    expect_refused(render + " --background '" + bad + "'", "--background", "r,g,b[,a] in [0,1] or 'transparent'");
  expect_refused(render + " --background 1,0,2", "--background", "colour components must be in [0, 1]");
  EXPECT_FALSE(fs::exists(dir / "f.png"));
  const Cli ok = mvtf_cli(render + " --background 0.2,0.4,0.6,1");
  EXPECT_EQ(ok.status, 0) << ok.out;
  EXPECT_TRUE(fs::exists(dir / "f.png"));
  fs::remove_all(dir);
}

TEST(CliArgs, SliceOriginLower_SamePixelsRowsBottomUp) {
  const fs::path dir = fs::temp_directory_path() / ("mvtf_cli_slice_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string data = (dir / "shells").string();
  ASSERT_EQ(mvtf_cli("synth shells --size 20,18,16 --quiet --out " + data).status, 0);
  const std::string base = "slice " + data + " --axis z --index 5 --labels --out ";
  ASSERT_EQ(mvtf_cli(base + (dir / "up.png").string()).status, 0);
  const Cli lower = mvtf_cli(base + (dir / "low.png").string() + " --origin lower");
  ASSERT_EQ(lower.status, 0) << lower.out;
  const mvtf::io::Raster up = mvtf::io::read_png((dir / "up.png").string());
  const mvtf::io::Raster low = mvtf::io::read_png((dir / "low.png").string());
  ASSERT_EQ(up.width, 20);
  ASSERT_EQ(up.height, 18);
  ASSERT_EQ(low.pixels.size(), up.pixels.size());
  const std::size_t row = static_cast<std::size_t>(up.width * up.channels);
  for (int y = 0; y < up.height; ++y)
    EXPECT_TRUE(std::equal(up.pixels.begin() + static_cast<std::ptrdiff_t>(row * y),
                           up.pixels.begin() + static_cast<std::ptrdiff_t>(row * (y + 1)),
                           low.pixels.begin() + static_cast<std::ptrdiff_t>(row * (up.height - 1 - y))))
        << "row " << y;
  EXPECT_NE(up.pixels, low.pixels);  // the slice is not symmetric: the flip shows
  expect_refused(base + (dir / "x.png").string() + " --origin left", "--origin", "left");
  fs::remove_all(dir);
}
