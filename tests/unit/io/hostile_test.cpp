// Tiny files that claimed huge memory (issue 24): each is refused before the claim is
// allocated. Memory is measured as the growth of this process' peak RSS (VmHWM, reset
// through /proc/self/clear_refs before each read).
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>

#include "io_fixtures.hpp"
#include "mvtf/core/error.hpp"
#include "mvtf/core/grid.hpp"
#include "mvtf/io/dataset_io.hpp"

using namespace mvtf;
using namespace mvtf::io;
using namespace mvtf::test;

namespace {

long status_kib(const char* key) {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind(key, 0) == 0) return std::stol(line.substr(std::string(key).size()));
  return -1;
}

struct Cost {
  double seconds = 0;
  long peak_growth_kib = 0;
  std::string error;
};

// Reads `path`, which must fail; what the failure cost.
Cost refused(const std::string& path) {
  std::ofstream("/proc/self/clear_refs") << "5";  // VmHWM := VmRSS
  const long before = status_kib("VmRSS:");
  const auto t0 = std::chrono::steady_clock::now();
  Cost c;
  try {
    (void)read_volume(path);
    c.error = "read";
  } catch (const Error& e) {
    c.error = e.what();
  }
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  c.peak_growth_kib = status_kib("VmHWM:") - before;
  return c;
}


}  // namespace

// 104 bytes: a billion one-slice files by pattern. Every name was made first (20 s, 2.1 GB).
TEST(HostileFiles, NrrdPatternOfABillionFiles_StopsAtTheFirstMissingOne) {
  TempDir dir;
  write_text(dir.file("p.nhdr"),
             "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 1000000000\nencoding: raw\n"
             "data file: s%09d.raw 0 999999999 1 2\n");
  // 16 GB stored: past the default budget of most machines, so the budget is lifted to show
  // that the names alone no longer cost anything.
  set_memory_budget(1ull << 40);
  const Cost c = refused(dir.file("p.nhdr"));
  set_memory_budget(0);
  EXPECT_NE(c.error.find("s000000000.raw"), std::string::npos) << c.error;
  EXPECT_LT(c.peak_growth_kib, 20 * 1024);
  EXPECT_LT(c.seconds, 1.0);
}

// 117 bytes: twenty million files by MetaImage pattern (1 GB of names).
TEST(HostileFiles, MetaImagePatternOfTwentyMillionFiles_StopsAtTheFirstMissingOne) {
  TempDir dir;
  write_text(dir.file("p.mhd"),
             "ObjectType = Image\nNDims = 3\nDimSize = 4 4 20000000\nElementType = MET_UCHAR\n"
             "ElementDataFile = s%d.raw 0 19999999 1\n");
  set_memory_budget(1ull << 40);
  const Cost c = refused(dir.file("p.mhd"));
  set_memory_budget(0);
  EXPECT_NE(c.error.find("s0.raw"), std::string::npos) << c.error;
  EXPECT_LT(c.peak_growth_kib, 20 * 1024);
  EXPECT_LT(c.seconds, 1.0);
}

// 141 bytes claiming 1 GiB of CompressedData: the claim was allocated (1.7 GB) before the
// inflate failed. deflate holds at most ~1032 times its size.
TEST(HostileFiles, MetaImageCompressedClaimBeyondDeflatesRatio_RefusedBeforeAllocating) {
  TempDir dir;
  write_text(dir.file("c.mha"),
             "ObjectType = Image\nNDims = 3\nDimSize = 1024 1024 1024\nElementType = MET_UCHAR\n"
             "CompressedData = True\nElementDataFile = LOCAL\nxxxxxxxxxxxxxxxxxxxx");
  const Cost c = refused(dir.file("c.mha"));
  EXPECT_NE(c.error.find("cannot inflate to the 1073741824 bytes"), std::string::npos) << c.error;
  EXPECT_NE(c.error.find("CompressedData"), std::string::npos) << c.error;
  EXPECT_LT(c.peak_growth_kib, 20 * 1024);
}

// The raw form of the same lie: too few bytes for DimSize, refused before allocating.
TEST(HostileFiles, MetaImageRawClaimBeyondTheFile_RefusedBeforeAllocating) {
  TempDir dir;
  write_text(dir.file("r.mhd"), "ObjectType = Image\nNDims = 3\nDimSize = 1024 1024 1024\nElementType = MET_FLOAT\n"
                                "ElementDataFile = r.raw\n");
  write_text(dir.file("r.raw"), std::string(4096, '\0'));
  const Cost c = refused(dir.file("r.mhd"));
  EXPECT_NE(c.error.find("data in r.raw has 4096 bytes, DimSize and ElementType need 4294967296"), std::string::npos)
      << c.error;
  EXPECT_LT(c.peak_growth_kib, 20 * 1024);
}

// A gzip stream of zeros inflates ~1000:1 (3 MB held 3 GB and timed out); the claim is
// judged against the memory budget, float32 copy included, before inflating.
TEST(HostileFiles, GzipBombBeyondTheMemoryBudget_RefusedBeforeInflating) {
  TempDir dir;
  AnyVolume zeros;
  zeros.grid.dims = {512, 512, 128};  // 32 MiB of uint8
  zeros.dtype = DType::u8;
  zeros.bytes.assign(512u * 512u * 128u, std::byte{0});
  write_volume(dir.file("bomb.nii.gz"), zeros);
  zeros.bytes = {};
  set_memory_budget(64u << 20);  // 32 MiB stored + 128 MiB as float32 > 64 MiB
  const Cost c = refused(dir.file("bomb.nii.gz"));
  set_memory_budget(0);
  EXPECT_NE(c.error.find("more than the memory budget of 67108864"), std::string::npos) << c.error;
  EXPECT_LT(c.peak_growth_kib, 20 * 1024);
  EXPECT_LT(c.seconds, 1.0);
}

// JSON's "\u0000" in a data file's name: the file system would cut it and open v.raw.
TEST(HostileFiles, NulInADataFileName_RefusedNotCut) {
  TempDir dir;
  write_text(dir.file("v.raw"), std::string(8, '\1'));
  write_text(dir.file("s.json"), R"({"file": "v.raw\u0000.evil", "dims": [2, 2, 2], "dtype": "uint8"})");
  const Cost c = refused(dir.file("s.json"));
  EXPECT_NE(c.error.find("file name: names a file with a NUL character in its name"), std::string::npos) << c.error;
}
