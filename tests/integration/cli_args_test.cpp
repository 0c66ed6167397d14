// Numbers on the command line (apps/mvtf/load.hpp: parse_extent, parse_numbers): grid
// sizes, chunk shapes and colours are read whole, and anything else is one clear error
// that names the option and says what was expected.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "mvtf/io/dataset_io.hpp"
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
