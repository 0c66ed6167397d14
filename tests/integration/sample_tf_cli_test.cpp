// `mvtf sample-tf --lock auto`: the attributes the selection does not stand out in
// (sampling/lock.hpp) are the ones the written TF locks (KDE) or leaves out of the
// FastMap (GMM), and the printed table says which and why.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>

#include "mvtf_cli.hpp"

using mvtf::testing::Cli;
using mvtf::testing::mvtf_cli;

TEST(SampleTfCli, LockAuto_LocksWhatTheTableSays) {
  const auto dir = std::filesystem::temp_directory_path() / ("mvtf_sample_tf_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string data = (dir / "seis").string(), kde = (dir / "kde.json").string(),
                    gmm = (dir / "gmm.json").string();
  ASSERT_EQ(mvtf_cli("synth seismic --size 64,64,64 --quiet --out " + data).status, 0);
  const std::string lasso = " --axis z --index 20 --lasso \"10,10 40,10 40,40 10,40\" --lock auto";
  const Cli k = mvtf_cli("sample-tf " + data + "/manifest.json" + lasso + " --method kde --out " + kde);
  ASSERT_EQ(k.status, 0) << k.out;

  // One table row per attribute: "name  overlap 0.xx[  locked]".
  std::set<std::string> printed_locked, printed;
  const std::regex row(R"((\S+)\s+overlap (\d\.\d\d)(  locked)?)");
  for (auto it = std::sregex_iterator(k.out.begin(), k.out.end(), row); it != std::sregex_iterator(); ++it) {
    printed.insert((*it)[1]);
    if ((*it)[3].matched) printed_locked.insert((*it)[1]);
  }
  EXPECT_EQ(printed.size(), 5u) << k.out;
  EXPECT_LT(printed_locked.size(), printed.size());  // the most distinctive attribute stays
  // The summary says how much of the selection (31 x 31 lasso pixels) the TF keeps.
  std::smatch kept;
  ASSERT_TRUE(std::regex_search(k.out, kept, std::regex(R"((\d+) samples on slice 20 along z -> hdtf TF with 1 group\(s\), classifying (\d+)% of them)")))
      << k.out;
  EXPECT_GT(std::stoi(kept[1]), 800);
  EXPECT_GT(std::stoi(kept[2]), 0);
  EXPECT_LE(std::stoi(kept[2]), 100);

  // --keep picks the threshold that keeps that share; it is a KDE option only.
  const Cli kk = mvtf_cli("sample-tf " + data + "/manifest.json" + lasso + " --method kde --keep 0.9 --out " + kde);
  ASSERT_EQ(kk.status, 0) << kk.out;
  ASSERT_TRUE(std::regex_search(kk.out, kept, std::regex(R"(classifying (\d+)% of them)"))) << kk.out;
  EXPECT_GE(std::stoi(kept[1]), 90) << kk.out;
  const Cli kg = mvtf_cli("sample-tf " + data + "/manifest.json" + lasso + " --method gmm --keep 0.9 --out " + gmm);
  EXPECT_NE(kg.status, 0);
  EXPECT_NE(kg.out.find("--keep"), std::string::npos) << kg.out;

  std::ifstream in(kde);
  const auto tf = nlohmann::json::parse(in);
  std::set<std::string> locked;
  for (const auto& ax : tf.at("axes"))
    if (ax.value("locked", false)) locked.insert(ax.at("name").get<std::string>());
  EXPECT_EQ(locked, printed_locked);

  // GMM: the locked attributes are not projected.
  const Cli g = mvtf_cli("sample-tf " + data + "/manifest.json" + lasso + " --method gmm --quiet --out " + gmm);
  ASSERT_EQ(g.status, 0) << g.out;
  std::ifstream gin(gmm);
  const auto gtf = nlohmann::json::parse(gin);
  std::set<std::string> projected;
  for (const auto& a : gtf.at("attributes")) projected.insert(a.get<std::string>());
  for (const auto& l : printed_locked) EXPECT_EQ(projected.count(l), 0u) << l;
  EXPECT_EQ(projected.size() + printed_locked.size(), 5u);
  std::filesystem::remove_all(dir);
}
