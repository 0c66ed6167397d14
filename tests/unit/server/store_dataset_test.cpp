// A bricked store opens in the studio like any dataset: at the finest level whose
// attributes fit the studio's store memory budget.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "mvtf/store/build.hpp"
#include "mvtf/store/source.hpp"
#include "mvtf/store/store.hpp"
#include "server/errors.hpp"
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

// The store's chunks are files the studio reads like any other: one symlinked to a file
// outside the roots is refused, though the store itself lies inside them.
TEST(StudioStore, ChunkSymlinkedOutOfTheRoots_Refused) {
  const fs::path dir = fs::temp_directory_path() / ("mvtf_studio_store_link_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "root");
  fs::create_directories(dir / "elsewhere");
  Grid g;
  g.dims = {16, 16, 16};
  MultiVolume mv(g);
  mv.add("amplitude", Volume<float>(g, 1.0f));
  store::BuildOptions o;
  o.chunk = {16, 16, 16};
  o.gmm_components = 0;
  const fs::path path = dir / "root" / "survey.zarr";
  store::build_store(*store::memory_source(mv), path.string(), o);
  const fs::path chunk = path / store::Store(path.string()).info().paths.at(0) / "0" / "0.0.0";
  ASSERT_TRUE(fs::is_regular_file(chunk));
  fs::rename(chunk, dir / "elsewhere" / "0.0.0");
  fs::create_symlink(dir / "elsewhere" / "0.0.0", chunk);
  // Outside the studio the link is followed: the voxels are the store's.
  EXPECT_EQ(store::Store(path.string()).read_volume(0, 0)(3, 4, 5), 1.0f);

  server::Studio studio(server::Roots({(dir / "root").string()}), (dir / "sessions").string());
  try {
    studio.open_dataset(path.string());
    FAIL() << "opened a store whose chunk lies outside the roots";
  } catch (const server::HttpError& e) {
    EXPECT_EQ(e.status(), 403);
    EXPECT_NE(std::string(e.what()).find("outside the server's roots"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0.0.0"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
