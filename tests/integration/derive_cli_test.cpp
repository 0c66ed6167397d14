// `mvtf derive` on a real seismic cube (../shared/data/f3.sgy, a crop of the F3 survey):
// the seismic kinds give the reference's attributes (§4.7.2) of a user's own amplitude.
// The means below were computed independently with /usr/bin/python3 from the same samples:
// scipy.signal.hilbert(u, 160) (the trace's 75 samples zero-padded, seismic.hpp) for the
// envelope, and numpy loops over the clipped windows for the
// Marfurt semblance (3 × 3 traces × 9 samples) and the phase entropy (16 bins, 5 × 5 × 3);
// per voxel both loops agree with mvtf to 3e-8.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "mvtf/io/dataset_io.hpp"
#include "mvtf_cli.hpp"

using mvtf::testing::Cli;
using mvtf::testing::mvtf_cli;
namespace fs = std::filesystem;

namespace {

double mean(const mvtf::Volume<float>& v) {
  double s = 0;
  for (float x : v.values()) s += x;
  return s / static_cast<double>(v.size());
}

}  // namespace

TEST(DeriveCli, SeismicKindsOnF3_MatchScipyAndNumpy) {
  const std::string f3 = std::string(MVTF_SHARED_DIR) + "/data/f3.sgy";
  const fs::path dir = fs::temp_directory_path() / ("mvtf_derive_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const Cli r = mvtf_cli("derive " + f3 + " --attr instantaneous --attr semblance --attr phase_entropy --quiet --out " +
                         dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("semblance"), std::string::npos) << r.out;

  const mvtf::Dataset d = mvtf::io::open_dataset((dir / "manifest.json").string());
  EXPECT_EQ(d.attributes.names(),
            (std::vector<std::string>{"amplitude", "inst_amplitude", "inst_phase", "semblance", "phase_entropy"}));
  const auto& amp = *d.attributes["amplitude"].volume;
  const auto& env = *d.attributes["inst_amplitude"].volume;
  const auto& phase = *d.attributes["inst_phase"].volume;
  for (std::int64_t i = 0; i < amp.size(); ++i) {
    ASSERT_GE(env[i], std::abs(amp[i])) << i;
    ASSERT_NEAR(env[i] * std::cos(phase[i]), amp[i], 1e-3 * 10832) << i;  // Re a = u
  }
  EXPECT_NEAR(mean(env), 2467.901302, 1e-3);
  EXPECT_NEAR(mean(*d.attributes["semblance"].volume), 0.5428465, 1e-6);
  EXPECT_NEAR(mean(*d.attributes["phase_entropy"].volume), 0.727274, 1e-6);
  fs::remove_all(dir);
}

TEST(DeriveCli, BadSeismicWindow_OneErrorNamingAttr) {
  const std::string f3 = std::string(MVTF_SHARED_DIR) + "/data/f3.sgy";
  const fs::path dir = fs::temp_directory_path() / ("mvtf_derive_bad_" + std::to_string(::getpid()));
  for (const char* bad : {"semblance:traces=-1", "phase_entropy:bins=1", "semblance:width=3"}) {
    const Cli r = mvtf_cli("derive " + f3 + " --attr " + bad + " --quiet --out " + dir.string());
    EXPECT_NE(r.status, 0) << bad;
    EXPECT_NE(r.out.find("--attr"), std::string::npos) << bad << "\n" << r.out;
    EXPECT_NE(r.out.find(bad), std::string::npos) << bad << "\n" << r.out;
  }
  EXPECT_FALSE(fs::exists(dir));
}
