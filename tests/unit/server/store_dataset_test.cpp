// A bricked store opens in the studio like any dataset: at the finest level whose
// attributes fit the studio's store memory budget.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "mvtf/store/build.hpp"
#include "mvtf/store/source.hpp"
#include "server/studio.hpp"

using namespace mvtf;
namespace fs = std::filesystem;
using nlohmann::json;

TEST(StudioStore, OpenStore_FinestLevelWithinTheBudget) {
  const fs::path dir = fs::temp_directory_path() / ("mvtf_studio_store_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  Grid g;
  g.dims = {32, 16, 24};
  MultiVolume mv(g);
  for (int a = 0; a < 2; ++a) {
    Volume<float> v(g);
    for (std::size_t i = 0; i < v.values().size(); ++i) v.values()[i] = static_cast<float>((i * (a + 3)) % 17);
    mv.add(a == 0 ? "amplitude" : "semblance", std::move(v));
  }
  store::BuildOptions o;
  o.chunk = {16, 16, 16};
  o.gmm_components = 0;
  const fs::path path = dir / "survey.zarr";
  store::build_store(*store::memory_source(mv), path.string(), o);

  // Level 0 takes 32*16*24 * 2 attributes * 4 bytes = 98 304 bytes; level 1 a eighth.
  server::StudioLimits limits;
  limits.store_memory = 98303;
  server::Studio studio(server::Roots({dir.string()}), (dir / "sessions").string(), limits);
  const auto d = studio.dataset(studio.open_dataset((dir / "survey.zarr").string()));
  const json j = studio.dataset_json(*d);
  EXPECT_EQ(j["name"], "survey");
  EXPECT_EQ(j["dims"], json::array({16, 8, 12}));
  EXPECT_EQ(j["spacing"], json::array({2.0, 2.0, 2.0}));
  EXPECT_EQ(j["attributes"][1]["name"], "semblance");
  // The whole studio works on it: a slice of the level read.
  EXPECT_EQ(studio.slice(*d, "amplitude", Axis::Z, 11).width, 16);
  fs::remove_all(dir);
}
