// `mvtf store build` streams: on a raw volume 4x larger than its memory budget, the peak
// resident set of the process (getrusage of the child, measured by the kernel) stays
// under the budget, and the store holds the volume exactly.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "mvtf/store/store.hpp"

using namespace mvtf;
namespace fs = std::filesystem;

TEST(StoreBuildCli, VolumeFourTimesTheBudget_PeakRssUnderBudget) {
  const std::string mvtf_bin = std::string(MVTF_BIN_DIR) + "/mvtf";
  if (!fs::exists(mvtf_bin)) GTEST_SKIP() << "mvtf CLI not built";
  const fs::path dir = fs::temp_directory_path() / ("mvtf_store_rss_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // 256 x 256 x 1024 float32 = 256 MiB against a 64 MiB budget.
  const std::int64_t nx = 256, ny = 256, nz = 1024;
  const std::uint64_t budget = std::uint64_t{64} << 20;
  {
    std::ofstream f(dir / "big.raw", std::ios::binary);
    std::vector<float> slice(static_cast<std::size_t>(nx * ny));
    for (std::int64_t z = 0; z < nz; ++z) {
      for (std::int64_t i = 0; i < nx * ny; ++i) slice[static_cast<std::size_t>(i)] = static_cast<float>((i * 7 + z * 13) % 1001) * 0.5f;
      f.write(reinterpret_cast<const char*>(slice.data()), static_cast<std::streamsize>(slice.size() * 4));
    }
    std::ofstream(dir / "big.raw.json") << nlohmann::json{{"dims", {nx, ny, nz}}, {"dtype", "float32"}}.dump();
  }
  const std::string out = (dir / "big.zarr").string();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string in = (dir / "big.raw").string();
    execl(mvtf_bin.c_str(), "mvtf", "store", "build", in.c_str(), "--out", out.c_str(), "--memory", "64M", "--gmm", "0",
          "--quiet", static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  ASSERT_EQ(wait4(pid, &status, 0, &usage), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  const std::uint64_t peak = static_cast<std::uint64_t>(usage.ru_maxrss) * 1024;
  EXPECT_LT(peak, budget) << "peak RSS " << (peak >> 20) << " MiB";
  RecordProperty("peak_rss_mib", static_cast<int>(peak >> 20));

  const store::Store s(out);
  EXPECT_EQ(s.info().grid.dims, (Index3{nx, ny, nz}));
  std::vector<float> brick(static_cast<std::size_t>(s.info().brick_voxels()));
  s.read_brick(0, 0, {3, 2, 15}, brick.data());  // voxels x 192.., y 128.., z 960..
  const std::int64_t x = 192 + 5, y = 128 + 9, z = 960 + 33;
  EXPECT_EQ(brick[static_cast<std::size_t>(5 + 64 * (9 + 64 * 33))], static_cast<float>(((x + nx * y) * 7 + z * 13) % 1001) * 0.5f);
  fs::remove_all(dir);
}
