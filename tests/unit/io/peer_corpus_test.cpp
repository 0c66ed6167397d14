// The peers' own test corpora as a conformance test: every file of pydicom's test_files
// and nibabel's tests/data (Debian's python3-pydicom and python3-nibabel) is either read
// with the values the peer reads (tests/interop/peer_corpus.py says what those are) or
// refused with one mvtf error. Nothing may abort, throw anything else, or hang; these
// corpora hold the malformed files their authors met in the field (GDCM aborted on four).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "io_fixtures.hpp"
#include "mvtf/core/error.hpp"
#include "mvtf/io/abort_guard.hpp"
#include "mvtf/io/dataset_io.hpp"

using namespace mvtf;
using namespace mvtf::io;
using namespace mvtf::test;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

json peer_readings() {
  const std::string cmd = "/usr/bin/python3 '" + std::string(MVTF_SOURCE_DIR) + "/tests/interop/peer_corpus.py'";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[65536];
  for (std::size_t n; p && (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  if (p) pclose(p);
  return json::parse(out, nullptr, false);
}

struct Stats {
  double sum = 0, sumsq = 0, moment = 0;
};

// The stored values in mvtf's order (components innermost, x fastest), as the script
// weighs them.
Stats stats_of(const AnyVolume& v) {
  Stats s;
  dispatch(v.dtype, [&](auto tag) {
    using T = decltype(tag);
    const T* p = v.as<T>();
    const std::size_t n = static_cast<std::size_t>(v.voxel_count()) * static_cast<std::size_t>(v.components);
    for (std::size_t i = 0; i < n; ++i) {
      const double x = std::isfinite(static_cast<double>(p[i])) ? static_cast<double>(p[i]) : 0.0;
      s.sum += x;
      s.sumsq += x * x;
      s.moment += x * (1.0 + static_cast<double>(i % 1009));
    }
  });
  return s;
}

bool close(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)}); }

// "" when mvtf's volume holds what the peer read, else what differs.
std::string compare(const AnyVolume& v, const json& peer) {
  const std::vector<std::int64_t> shape = peer["shape"].get<std::vector<std::int64_t>>();
  const std::vector<std::int64_t> dims{v.grid.dims[0], v.grid.dims[1], v.grid.dims[2]};
  const std::vector<std::int64_t> reversed{shape[2], shape[1], shape[0]};
  if (v.components != peer["components"].get<int>())
    return std::to_string(v.components) + " components, the peer " + peer["components"].dump();
  const Stats s = stats_of(v);
  if (!close(s.sum, peer["sum"].get<double>()) || !close(s.sumsq, peer["sumsq"].get<double>()))
    return "values differ (sum " + std::to_string(s.sum) + ", the peer " + peer["sum"].dump() + ")";
  if (dims == shape && close(s.moment, peer["moment_first"].get<double>())) return "";
  if (dims == reversed && close(s.moment, peer["moment_last"].get<double>())) return "";
  return "dims " + json(dims).dump() + " or the order of the values differ from the peer's " + json(shape).dump();
}

}  // namespace

TEST(PeerCorpus, EveryFileReadAsThePeerReadsItOrRefusedWithOneError) {
  const json peers = peer_readings();
  ASSERT_TRUE(peers.is_object() && peers["files"].size() > 200)
      << "tests/interop/peer_corpus.py printed no corpus (python3-pydicom, python3-nibabel)";
  int same = 0, refused = 0, only_mvtf = 0;
  for (const json& f : peers["files"]) {
    const std::string path = f["path"];
    // A DICOM file on its own: beside its corpus neighbours it would be stacked with those
    // of its series UID (several of pydicom's files share one).
    TempDir dir;
    std::string open = path;
    if (f["peer"] == "pydicom") {
      open = dir.file(fs::path(path).filename().string());
      fs::copy_file(path, open);
    }
    const auto t0 = std::chrono::steady_clock::now();
    try {
      const AnyVolume v = read_volume(open);
      if (!f["read"].get<bool>()) {
        ++only_mvtf;
      } else if (const std::string why = compare(v, f); !why.empty()) {
        ADD_FAILURE() << path << ": " << why;
      } else {
        ++same;
      }
    } catch (const Error& e) {
      ++refused;
      EXPECT_NE(std::string(e.what()).find(fs::path(open).filename().string()), std::string::npos)
          << path << ": the error does not name the file: " << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << path << ": not an mvtf error: " << e.what();
    }
    // A hang guard, not a speed claim: GDCM allocates (and zeroes) any element length it
    // reads before reading it, and SC_rgb_jpeg.dcm (4.4 KB, implicit VR under an explicit
    // transfer syntax) makes it allocate 1.3 GB, which took 10 s on a loaded machine.
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(s, 60.0) << path << " took " << s << " s";
  }
  std::printf("peer corpus: %d read as the peer reads them, %d refused, %d read by mvtf only\n", same, refused,
              only_mvtf);
  EXPECT_GE(same, 20);  // the plain CT, MR, RT Dose and NIfTI files among them
}

// GDCM's assert() on an RT Dose without Number of Frames ended the process.
TEST(PeerCorpus, RtDoseWithoutNumberOfFramesIsAFormatError) {
  const json peers = peer_readings();
  ASSERT_TRUE(peers.is_object());
  const std::string file = peers["roots"]["pydicom"].get<std::string>() + "/rtdose_1frame.dcm";
  TempDir dir;
  fs::copy_file(file, dir.file("rtdose_1frame.dcm"));
  try {
    (void)read_volume(dir.file("rtdose_1frame.dcm"));
    FAIL() << "read";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("Number of Frames (0028,0008)"), std::string::npos) << e.what();
  }
}

TEST(AbortGuard, AnAbortInsideIsAFormatErrorAndOutsideStillEndsTheProcess) {
  try {
    contain_abort([] { std::abort(); }, "reading", "x.dcm", "header");
    FAIL() << "returned";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("internal checks"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("x.dcm"), std::string::npos) << e.what();
  }
  // Nested: the inner call's abort comes back to the inner one; the outer goes on.
  bool outer_went_on = false;
  contain_abort(
      [&] {
        EXPECT_THROW(contain_abort([] { std::abort(); }, "inner", "a", "f"), FormatError);
        outer_went_on = true;
      },
      "outer", "b", "f");
  EXPECT_TRUE(outer_went_on);
  // A foreign exception becomes a FormatError with its message; mvtf's own pass through.
  try {
    contain_abort([] { throw std::runtime_error("bad tag"); }, "reading", "y.dcm", "header");
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("bad tag"), std::string::npos) << e.what();
  }
  EXPECT_THROW(contain_abort([] { throw IoError("gone", "z"); }, "reading", "z", "f"), IoError);
  EXPECT_DEATH(std::abort(), "");
}
