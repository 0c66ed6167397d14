// The TF-feature contract (PUT/GET/DELETE features, Groups' "feature", undo, sessions),
// sample selection, KDE/GMM TFs from samples and refinement (server/features.hpp,
// server/samples.hpp) over HTTP, on a volume of two boxes whose voxel counts are exact.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "mvtf/tf/classify.hpp"
#include "mvtf/tf/tf_json.hpp"
#include "served.hpp"

using namespace mvtf;
using namespace mvtf::server;
using nlohmann::json;

namespace {

// 16x16x8: a = 200, b = 50 in box 1 = [2,5]x[2,5]x[2,5] and box 2 = [10,13]x[10,13]x[2,5]
// (64 voxels each), a = 60, b = 120 elsewhere; c = z. Truth: 1 = box 1, 2 = box 2.
Dataset boxes() {
  Grid g;
  g.dims = {16, 16, 8};
  Volume<float> a(g), b(g), c(g);
  LabelVolume truth(g);
  for (std::int64_t z = 0; z < 8; ++z)
    for (std::int64_t y = 0; y < 16; ++y)
      for (std::int64_t x = 0; x < 16; ++x) {
        const bool in_z = z >= 2 && z <= 5;
        const Label box = in_z && x >= 2 && x <= 5 && y >= 2 && y <= 5     ? 1
                          : in_z && x >= 10 && x <= 13 && y >= 10 && y <= 13 ? 2
                                                                             : 0;
        a(x, y, z) = box ? 200.0f : 60.0f;
        b(x, y, z) = box ? 50.0f : 120.0f;
        c(x, y, z) = static_cast<float>(z);
        truth.voxels()(x, y, z) = box;
      }
  Dataset d;
  d.name = "boxes";
  d.attributes = MultiVolume(g);
  d.attributes.add("a", std::move(a));
  d.attributes.add("b", std::move(b));
  d.attributes.add("c", std::move(c));
  d.labels = std::move(truth);
  return d;
}

struct Served : test_support::ServedStudio {
  Served() : ServedStudio("hdtf", [](Studio& s) { s.add_dataset(boxes()); }) {}
  // method, path under /api/datasets/boxes, body -> (status, JSON)
  std::pair<int, json> call(const std::string& method, const std::string& path, const json& body = nullptr) const {
    httplib::Client c = client();
    const std::string p = "/api/datasets/boxes" + path;
    const std::string b = body.is_null() ? "" : body.dump();
    httplib::Result r = method == "GET"      ? c.Get(p.c_str())
                        : method == "DELETE" ? c.Delete(p.c_str())
                        : method == "PUT"    ? c.Put(p.c_str(), b, "application/json")
                                             : c.Post(p.c_str(), b, "application/json");
    if (!r) return {0, nullptr};
    return {r->status, json::parse(r->body, nullptr, false)};
  }
};

// A 1D TF on `a` (box voxels: a = 200) or on c (the slab z in [lo, hi]) into group `id`.
json box_tf(const std::string& attribute, double lo, double hi, int id) {
  return {{"mvtf_tf", 1},
          {"kind", "1d"},
          {"group", {{"id", id}, {"name", "g" + std::to_string(id)}, {"color", {1, 0, 0}}}},
          {"tf",
           {{"attribute", {{"name", attribute}}},
            {"points", json::array()},
            {"widgets", {{{"shape", "box"}, {"lo", lo}, {"hi", hi}, {"opacity", 1}}}}}}};
}

const json* group_of(const json& groups, int id) {
  for (const auto& g : groups["groups"])
    if (g["id"] == id) return &g;
  return nullptr;
}

}  // namespace

TEST(Features, Put_ClassifiesIntoGroupsThatNameTheirFeature) {
  Served s;
  const auto [status, j] = s.call("PUT", "/features/boxes1", {{"tf", box_tf("a", 150, 250, 5)}});
  ASSERT_EQ(status, 200) << j;
  EXPECT_EQ(j["feature"], "boxes1");
  EXPECT_EQ(j["voxels"]["5"], 128);
  const json* g = group_of(j, 5);
  ASSERT_TRUE(g);
  EXPECT_EQ((*g)["feature"], "boxes1");
  EXPECT_EQ((*g)["name"], "g5");
  EXPECT_EQ((*g)["color"], "#ff0000");
  EXPECT_EQ((*g)["voxels"], 128);
  const auto [fs, features] = s.call("GET", "/features");
  ASSERT_EQ(features["features"].size(), 1u);
  EXPECT_EQ(features["features"][0]["id"], "boxes1");
  EXPECT_EQ(features["features"][0]["kind"], "1d");
  EXPECT_EQ(features["features"][0]["groups"], json::array({5}));
  EXPECT_EQ(features["features"][0]["tf"]["kind"], "1d");
  // Dice of the TF group against both boxes: exact.
  const auto [ds, dice] = s.call("GET", "/dice?label=5&truth=1,2");
  EXPECT_DOUBLE_EQ(dice["dice"].get<double>(), 1.0);
}

TEST(Features, PutAgain_RewritesOnlyItsOwnVoxels) {
  Served s;
  ASSERT_EQ(s.call("PUT", "/features/slab", {{"tf", box_tf("c", 1.5, 3.5, 5)}}).first, 200);  // z 2..3: 512
  // A second feature over z 3..4 keeps slab's z = 3 and takes z = 4 only.
  auto [st, j] = s.call("PUT", "/features/other", {{"tf", box_tf("c", 2.5, 4.5, 6)}});
  ASSERT_EQ(st, 200) << j;
  EXPECT_EQ(j["voxels"]["6"], 256);
  // Narrowing slab to z = 2 frees z = 3, which nobody claims until `other` is put again.
  j = s.call("PUT", "/features/slab", {{"tf", box_tf("c", 1.5, 2.5, 5)}}).second;
  EXPECT_EQ((*group_of(j, 5))["voxels"], 256);
  EXPECT_EQ((*group_of(j, 6))["voxels"], 256);
  j = s.call("PUT", "/features/other", {{"tf", box_tf("c", 2.5, 4.5, 6)}}).second;
  EXPECT_EQ((*group_of(j, 6))["voxels"], 512);
}

TEST(Features, Put_GroupOfAnotherFeature_409) {
  Served s;
  ASSERT_EQ(s.call("PUT", "/features/one", {{"tf", box_tf("a", 150, 250, 5)}}).first, 200);
  const auto [st, j] = s.call("PUT", "/features/two", {{"tf", box_tf("c", 0, 3, 5)}});
  EXPECT_EQ(st, 409);
  EXPECT_EQ(j["error"]["field"], "tf.groups");
}

TEST(Features, Put_BadInput_400NamingTheField) {
  Served s;
  EXPECT_EQ(s.call("PUT", "/features/bad%20id", {{"tf", box_tf("a", 0, 1, 5)}}).second["error"]["field"], "feature");
  EXPECT_EQ(s.call("PUT", "/features/f", json::object()).second["error"]["field"], "tf");
  json tf = box_tf("a", 0, 1, 5);
  tf["colour"] = 1;  // unknown key: strict reading
  const auto [st, j] = s.call("PUT", "/features/f", {{"tf", tf}});
  EXPECT_EQ(st, 400);
  EXPECT_NE(j["error"]["message"].get<std::string>().find("unknown key 'colour'"), std::string::npos) << j;
  const auto [st2, j2] = s.call("PUT", "/features/f", {{"tf", box_tf("nope", 0, 1, 5)}});
  EXPECT_EQ(st2, 400) << j2;
}

TEST(Features, UndoRedo_RestoreVoxelsAndTheFeatureTable) {
  Served s;
  ASSERT_EQ(s.call("PUT", "/features/slab", {{"tf", box_tf("c", 1.5, 2.5, 5)}}).first, 200);
  ASSERT_EQ(s.call("PUT", "/features/slab", {{"tf", box_tf("c", 1.5, 4.5, 5)}}).first, 200);
  json j = s.call("POST", "/undo", json::object()).second;
  EXPECT_EQ((*group_of(j, 5))["voxels"], 256);
  json f = s.call("GET", "/features").second;
  EXPECT_EQ(f["features"][0]["tf"]["tf"]["widgets"][0]["hi"], 2.5);
  j = s.call("POST", "/undo", json::object()).second;
  EXPECT_TRUE(j["groups"].empty());
  EXPECT_TRUE(s.call("GET", "/features").second["features"].empty());
  j = s.call("POST", "/redo", json::object()).second;
  EXPECT_EQ((*group_of(j, 5))["feature"], "slab");
  EXPECT_EQ(s.call("GET", "/features").second["features"].size(), 1u);
}

// 160x128x128 (2.6 M voxels; the merge's parallel chunks are 1 M): v is a hash of the
// voxel for x < 80 (scattered labels, a run per voxel) and z / 128 beyond (long runs of
// one label: the merge's whole-span path). The groups' counts must equal the library's
// classification of the same TFs, across chunk borders, and an undo must restore them.
TEST(Features, Merge_CountsExactOverSeveralChunks) {
  Grid g;
  g.dims = {160, 128, 128};
  Volume<float> v(g);
  for (std::int64_t z = 0; z < 128; ++z)
    for (std::int64_t y = 0; y < 128; ++y)
      for (std::int64_t x = 0; x < 160; ++x) {
        std::uint32_t h = static_cast<std::uint32_t>(x * 73856093 ^ y * 19349663 ^ z * 83492791);
        h ^= h >> 13;
        h *= 0x5bd1e995u;
        h ^= h >> 15;
        v(x, y, z) = x < 80 ? static_cast<float>(h % 1000) / 1000.0f : static_cast<float>(z) / 128.0f;
      }
  Dataset d;
  d.name = "big";
  d.attributes = MultiVolume(g);
  d.attributes.add("v", std::move(v));
  const MultiVolume mv = d.attributes;  // shares the volume
  const auto classified = [&](const json& tf) {
    std::vector<Label> l(static_cast<std::size_t>(g.voxel_count()));
    classify(compile_tf(tf_from_json(tf), &mv), mv, VolumeView<Label>(l.data(), g));
    return l;
  };
  const std::vector<Label> one = classified(box_tf("v", 0.25, 0.5, 5)), two = classified(box_tf("v", 0.4, 0.75, 6));
  std::int64_t n_one = 0, n_two_only = 0;
  for (std::size_t i = 0; i < one.size(); ++i) {
    n_one += one[i] == 5;
    n_two_only += one[i] != 5 && two[i] == 6;
  }
  ASSERT_GT(n_one, 0);
  ASSERT_GT(n_two_only, 0);

  test_support::ServedStudio s("merge", [&](Studio& st) { st.add_dataset(std::move(d)); });
  httplib::Client c = s.client();
  const auto put = [&](const std::string& fid, const json& tf) {
    const auto r = c.Put(("/api/datasets/big/features/" + fid).c_str(), json{{"tf", tf}}.dump(), "application/json");
    EXPECT_EQ(r->status, 200) << r->body;
    return json::parse(r->body);
  };
  json j = put("one", box_tf("v", 0.25, 0.5, 5));
  EXPECT_EQ((*group_of(j, 5))["voxels"], n_one);
  // The second feature takes only the voxels the first does not hold.
  j = put("two", box_tf("v", 0.4, 0.75, 6));
  EXPECT_EQ((*group_of(j, 5))["voxels"], n_one);
  EXPECT_EQ((*group_of(j, 6))["voxels"], n_two_only);
  const auto undo = c.Post("/api/datasets/big/undo", "{}", "application/json");
  j = json::parse(undo->body);
  EXPECT_EQ((*group_of(j, 5))["voxels"], n_one);
  EXPECT_EQ(group_of(j, 6), nullptr);
}

TEST(Features, Delete_RemovesItsVoxelsThen404) {
  Served s;
  ASSERT_EQ(s.call("PUT", "/features/slab", {{"tf", box_tf("c", 1.5, 2.5, 5)}}).first, 200);
  auto [st, j] = s.call("DELETE", "/features/slab");
  EXPECT_EQ(st, 200);
  EXPECT_TRUE(j["groups"].empty());
  EXPECT_EQ(s.call("DELETE", "/features/slab").first, 404);
}

TEST(Features, SessionSaveLoad_RestoresFeatures) {
  Served s;
  ASSERT_EQ(s.call("PUT", "/features/slab", {{"tf", box_tf("c", 1.5, 2.5, 5)}}).first, 200);
  ASSERT_EQ(s.call("POST", "/sessions", {{"name", "s1"}}).first, 200);
  ASSERT_EQ(s.call("DELETE", "/features/slab").first, 200);
  httplib::Client c = s.client();
  const auto r = c.Post("/api/sessions/s1/load", "", "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const json f = s.call("GET", "/features").second;
  ASSERT_EQ(f["features"].size(), 1u);
  EXPECT_EQ(f["features"][0]["groups"], json::array({5}));
  EXPECT_EQ((*group_of(s.call("GET", "/groups").second, 5))["feature"], "slab");
}

// The lasso [2,5]² on z = 3 selects box 1's 16 pixels there.
const json kBox1Lasso = {{"tool", "lasso"}, {"axis", "z"}, {"index", 3},
                         {"polygon", {{2, 2}, {5, 2}, {5, 5}, {2, 5}}}};

TEST(Samples, LassoModes_CountAndPcpLayer) {
  Served s;
  auto [st, j] = s.call("POST", "/samples", kBox1Lasso);
  ASSERT_EQ(st, 200) << j;
  EXPECT_EQ(j["count"], 16);
  ASSERT_EQ(j["pcp"]["layers"].size(), 1u);
  // All 16 samples share one bin per axis: one quad per adjacent pair, 16 each.
  EXPECT_EQ(j["pcp"]["layers"][0]["count"], json::array({16, 16}));
  json add = kBox1Lasso;
  add["index"] = 4;
  add["mode"] = "add";
  EXPECT_EQ(s.call("POST", "/samples", add).second["count"], 32);
  json remove = kBox1Lasso;
  remove["mode"] = "remove";
  remove["polygon"] = {{2, 2}, {3, 2}, {3, 5}, {2, 5}};  // columns 2..3: 8 pixels
  j = s.call("POST", "/samples", remove).second;
  EXPECT_EQ(j["count"], 24);
  EXPECT_EQ(j["slices"].size(), 2u);
  EXPECT_EQ(s.call("DELETE", "/samples").second["count"], 0);
  EXPECT_EQ(s.call("POST", "/samples/kde", json::object()).first, 422);
}

TEST(Samples, MagicWand_StopsAtTheBoxEdge) {
  Served s;
  const auto [st, j] = s.call("POST", "/samples", {{"tool", "wand"}, {"axis", "z"}, {"index", 3}, {"attribute", "a"},
                                                   {"stroke", {{3, 3}}}, {"radius", 0}, {"T", 50}});
  ASSERT_EQ(st, 200) << j;
  EXPECT_EQ(j["count"], 16);
}

TEST(Samples, Kde_LockedAxisPassesItsRange) {
  Served s;
  ASSERT_EQ(s.call("POST", "/samples", kBox1Lasso).first, 200);
  // Unlocked, c = 3 only: both boxes' z = 3 slices.
  auto [st, j] = s.call("POST", "/samples/kde", {{"feature", "kde"}, {"group", {{"id", 7}}}});
  ASSERT_EQ(st, 200) << j;
  EXPECT_EQ(j["samples"], 16);
  EXPECT_DOUBLE_EQ(j["covered"].get<double>(), 1.0);  // the TF classifies every sample it came from
  EXPECT_EQ(j["tf"]["kind"], "hdtf");
  EXPECT_EQ(j["put"]["voxels"]["7"], 32);
  // Locked c: every voxel of both boxes.
  j = s.call("POST", "/samples/kde", {{"feature", "kde"}, {"group", {{"id", 7}}}, {"locked", {"c"}}}).second;
  EXPECT_EQ(j["put"]["voxels"]["7"], 128);
  // keep instead of threshold: the answer says which threshold keeps that share.
  j = s.call("POST", "/samples/kde", {{"keep", 1.0}, {"locked", {"c"}}}).second;
  EXPECT_DOUBLE_EQ(j["covered"].get<double>(), 1.0);
  EXPECT_GE(j["threshold"].get<double>(), 0.0);
  EXPECT_LT(j["threshold"].get<double>(), 1.0);
  EXPECT_EQ(s.call("POST", "/samples/kde", {{"keep", 0}}).first, 400);
  EXPECT_EQ(s.call("POST", "/samples/kde", {{"keep", "all"}}).first, 400);
  EXPECT_DOUBLE_EQ(s.call("GET", "/dice?label=7&truth=1,2").second["dice"].get<double>(), 1.0);
}

TEST(Samples, Gmm_OneComponentPerMaterial) {
  Served s;
  ASSERT_EQ(s.call("POST", "/samples", {{"tool", "lasso"}, {"axis", "z"}, {"index", 3},
                                        {"polygon", {{0, 0}, {7, 0}, {7, 7}, {0, 7}}}})
                .first,
            200);
  const auto [st, j] = s.call("POST", "/samples/gmm", {{"k", 2}, {"first_id", 3}, {"attributes", {"a", "b"}}});
  ASSERT_EQ(st, 200) << j;
  EXPECT_EQ(j["samples"], 64);
  EXPECT_DOUBLE_EQ(j["covered"].get<double>(), 1.0);
  EXPECT_EQ(j["tf"]["kind"], "projected");
  ASSERT_EQ(j["components"].size(), 2u);
  std::vector<double> w{j["components"][0]["weight"], j["components"][1]["weight"]};
  std::sort(w.begin(), w.end());
  EXPECT_NEAR(w[0], 0.25, 1e-6);  // 16 box pixels of 64
  EXPECT_NEAR(w[1], 0.75, 1e-6);
  EXPECT_EQ(j["points"].size(), 64u);
  // Put as a feature: every voxel falls into one of the two materials' components.
  const auto [ps, put] = s.call("PUT", "/features/gmm", {{"tf", j["tf"]}});
  ASSERT_EQ(ps, 200) << put;
  EXPECT_EQ(put["voxels"]["3"].get<int>() + put["voxels"]["4"].get<int>(), 16 * 16 * 8);
}

TEST(Refine, Brush_GrowsOneBoxIntoASegmentGroup) {
  Served s;
  ASSERT_EQ(s.call("PUT", "/features/boxes", {{"tf", box_tf("a", 150, 250, 5)}}).first, 200);
  auto [st, j] = s.call("POST", "/refine", {{"tool", "brush"}, {"axis", "z"}, {"index", 3}, {"stroke", {{3, 3}}},
                                            {"radius", 0}, {"name", "first box"}});
  ASSERT_EQ(st, 200) << j;
  const int id = j["group"];
  EXPECT_EQ(id, 6);
  EXPECT_EQ(j["voxels"], 64);
  EXPECT_EQ(j["seeds"], 1);
  EXPECT_TRUE((*group_of(j, id))["feature"].is_null());
  EXPECT_EQ((*group_of(j, 5))["voxels"], 64);  // box 2 stays in the TF group
  EXPECT_DOUBLE_EQ(s.call("GET", "/dice?label=6&truth=1").second["dice"].get<double>(), 1.0);
  // Re-putting the feature leaves the segment alone.
  j = s.call("PUT", "/features/boxes", {{"tf", box_tf("a", 150, 250, 5)}}).second;
  EXPECT_EQ((*group_of(j, 6))["voxels"], 64);
  // Remove: a brush in the segment takes its voxels away; TF groups are not targets.
  j = s.call("POST", "/refine", {{"tool", "brush"}, {"mode", "remove"}, {"group", 6}, {"axis", "z"}, {"index", 3},
                                 {"stroke", {{3, 3}}}, {"radius", 0}, {"from", {6}}})
          .second;
  EXPECT_EQ(j["voxels"], 0);
  EXPECT_EQ(s.call("POST", "/refine", {{"tool", "brush"}, {"mode", "add"}, {"group", 5}, {"axis", "z"}, {"index", 3},
                                       {"stroke", {{3, 3}}}})
                .first,
            409);
}

TEST(Refine, Pick_SeedsFromTheRenderedFrame) {
  Served s;
  ASSERT_EQ(s.call("PUT", "/features/boxes", {{"tf", box_tf("a", 150, 250, 5)}}).first, 200);
  // Looking down z (elevation 90) the frame centre sees the background only; box 1 lies at
  // the upper left. Pick the centre: no seed, an empty group.
  const json view = {{"azimuth", 0}, {"elevation", 89}, {"width", 64}, {"height", 64}};
  auto [st, j] = s.call("POST", "/refine", {{"tool", "pick"}, {"points", {{32, 32}}}, {"view", view}});
  ASSERT_EQ(st, 200) << j;
  EXPECT_EQ(j["seeds"], 0);
  EXPECT_EQ(j["voxels"], 0);
}
