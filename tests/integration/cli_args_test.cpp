// Numbers on the command line (apps/mvtf/load.hpp: parse_extent, parse_numbers): grid
// sizes, chunk shapes and colours are read whole, and anything else is one clear error
// that names the option and says what was expected.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <string>

#include "mvtf/io/dataset_io.hpp"
#include "mvtf/io/image.hpp"
#include "../unit/io/io_test_util.hpp"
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

// A survey is drawn as its reader says it is seen (voxels, time down) unless the user says
// otherwise: the defaults give the picture of --geometry index --up -z, not the physical one.
TEST(CliArgs, RenderDefaults_FollowTheDatasetsDisplayHint) {
  const mvtf::io::testing::TempDir dir;
  const std::string data = dir.file("seismic");
  ASSERT_EQ(mvtf_cli("synth seismic --size 24,20,16 --quiet --out " + data).status, 0);
  const std::string render = "render " + data + "/manifest.json --size 48 --quiet --out ";
  ASSERT_EQ(mvtf_cli(render + dir.file("default.png")).status, 0);
  ASSERT_EQ(mvtf_cli(render + dir.file("index.png") + " --geometry index --up -z").status, 0);
  ASSERT_EQ(mvtf_cli(render + dir.file("physical.png") + " --geometry physical --up z").status, 0);
  using mvtf::io::testing::read_bytes;
  EXPECT_EQ(read_bytes(dir.file("default.png")), read_bytes(dir.file("index.png")));
  EXPECT_NE(read_bytes(dir.file("default.png")), read_bytes(dir.file("physical.png")));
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

// --max-memory, before or after the command: a volume whose stored bytes and float32 copy
// exceed it is refused before anything is allocated; the option's own value is checked.
TEST(CliArgs, MaxMemory_BeforeOrAfterTheCommand_RefusesWhatDoesNotFit) {
  const fs::path dir = fs::temp_directory_path() / ("mvtf_cli_mem_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string data = (dir / "shells").string();
  ASSERT_EQ(mvtf_cli("synth shells --size 64 --quiet --out " + data).status, 0);  // 64³ float: 1 MiB + 1 MiB
  const std::string file = data + "/value.nrrd";
  EXPECT_EQ(mvtf_cli("info " + file).status, 0);
  expect_refused("--max-memory 1M info " + file, "value.nrrd", "more than the memory budget of 1048576");
  expect_refused("info " + file + " --max-memory 1M", "value.nrrd", "more than the memory budget of 1048576");
  EXPECT_EQ(mvtf_cli("--max-memory 3M info " + file).status, 0);
  expect_refused("--max-memory lots info " + file, "--max-memory", "lots");
  fs::remove_all(dir);
}

// NaN/Inf voxels were accepted silently (the range skipped them): info counts them.
TEST(CliArgs, Info_CountsNonFiniteVoxels) {
  const fs::path dir = fs::temp_directory_path() / ("mvtf_cli_nan_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  mvtf::AnyVolume v;
  v.grid.dims = {4, 4, 4};
  v.dtype = mvtf::DType::f32;
  v.bytes.resize(64 * sizeof(float));
  float* p = v.as<float>();
  for (int i = 0; i < 64; ++i) p[i] = static_cast<float>(i);
  p[3] = std::numeric_limits<float>::quiet_NaN();
  p[9] = std::numeric_limits<float>::infinity();
  const std::string file = (dir / "holes.nrrd").string();
  mvtf::io::write_volume(file, v);
  const Cli table = mvtf_cli("info " + file);
  EXPECT_EQ(table.status, 0) << table.out;
  EXPECT_NE(table.out.find("[0, 63]  (context)  2 NaN/Inf voxels, left out of the range"), std::string::npos)
      << table.out;
  const Cli json = mvtf_cli("info --json " + file);
  EXPECT_NE(json.out.find("\"nonfinite\": 2"), std::string::npos) << json.out;
  fs::remove_all(dir);
}

// GDCM allocates any value length a file claims before reading it (its CVE-2026-3650):
// pydicom's 4.4 KB SC_rgb_jpeg.dcm (implicit VR under an explicit transfer syntax) made
// `mvtf info` take 1.3 GB and seconds. The CLI bounds GDCM's allocations by the file's
// size; GDCM then falls back to implicit VR and reads the file as pydicom does: an RGB
// image, which mvtf refuses with its one error, in little memory.
TEST(CliArgs, DicomClaimingAHugeValue_RefusedInLittleMemory) {
  const fs::path corpus = "/usr/lib/python3/dist-packages/pydicom/data/test_files/SC_rgb_jpeg.dcm";
  ASSERT_TRUE(fs::exists(corpus)) << "python3-pydicom is not installed";
  const fs::path dir = fs::temp_directory_path() / ("mvtf_cli_gdcm_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy_file(corpus, dir / "c.dcm");
  const std::string bin = std::string(MVTF_BIN_DIR) + "/mvtf", file = (dir / "c.dcm").string();
  int out[2];
  ASSERT_EQ(pipe(out), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    dup2(out[1], STDOUT_FILENO);
    dup2(out[1], STDERR_FILENO);
    close(out[0]);
    execl(bin.c_str(), bin.c_str(), "info", file.c_str(), nullptr);
    _exit(127);
  }
  close(out[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = read(out[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<std::size_t>(n));
  close(out[0]);
  int status = 0;
  struct rusage usage {};
  wait4(pid, &status, 0, &usage);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << text;
  EXPECT_NE(text.find("SamplesPerPixel: has 3 samples per pixel"), std::string::npos) << text;
  EXPECT_LT(usage.ru_maxrss, 300 * 1024) << "peak RSS " << usage.ru_maxrss << " KiB";
  fs::remove_all(dir);
}
