// The combined editor's endpoints (joint histogram, tertiary histogram of one widget's
// voxels, combination scores) and background derive jobs (progress, cancel, conflicts),
// on small volumes whose counts are worked out by hand.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "mvtf/tf/tf_json.hpp"
#include "server/combined.hpp"
#include "server/derive_jobs.hpp"
#include "server/errors.hpp"
#include "served.hpp"

using namespace mvtf;
using namespace mvtf::server;
using nlohmann::json;

namespace {

// 4x4x2 voxels: p = x, q = y², r = x + 4y + 16z (the voxel index).
Dataset grid_dataset() {
  Grid g;
  g.dims = {4, 4, 2};
  Volume<float> p(g), q(g), r(g);
  for (std::int64_t z = 0; z < 2; ++z)
    for (std::int64_t y = 0; y < 4; ++y)
      for (std::int64_t x = 0; x < 4; ++x) {
        p(x, y, z) = static_cast<float>(x);
        q(x, y, z) = static_cast<float>(y * y);
        r(x, y, z) = static_cast<float>(x + 4 * y + 16 * z);
      }
  Dataset d;
  d.name = "grid";
  d.attributes = MultiVolume(g);
  d.attributes.add("p", std::move(p));
  d.attributes.add("q", std::move(q));
  d.attributes.add("r", std::move(r));
  return d;
}

// A smooth 96³ field, large enough that stats take seconds (cancel lands mid-run).
Dataset big_dataset() {
  Grid g;
  g.dims = {96, 96, 96};
  Volume<float> v(g);
  for (std::int64_t z = 0; z < 96; ++z)
    for (std::int64_t y = 0; y < 96; ++y)
      for (std::int64_t x = 0; x < 96; ++x) v(x, y, z) = std::sin(0.3f * x) + std::cos(0.2f * y) + 0.01f * z;
  Dataset d;
  d.name = "big";
  d.attributes = MultiVolume(g);
  d.attributes.add("value", std::move(v));
  return d;
}

json combined_tf(const json& widget, const std::string& tertiary = "r") {
  return {{"mvtf_tf", 1},
          {"kind", "combined"},
          {"primary", {{"name", "p"}}},
          {"secondary", {{"name", "q"}}},
          {"groups", {{{"id", 3}}}},
          {"entries", {{{"group", 3}, {"widget", widget}, {"tertiary", {{"attribute", {{"name", tertiary}}},
                                                                        {"points", {{{"value", 0}, {"opacity", 1}}}},
                                                                        {"widgets", json::array()}}}}}}};
}

const json kCorner = {{"shape", "rectangle"}, {"min", {-0.5, -0.5}}, {"max", {1.5, 1.5}}};

// Both datasets, served.
struct Served : test_support::ServedStudio {
  Served()
      : ServedStudio("combined-test", [](Studio& s) {
          s.add_dataset(grid_dataset());
          s.add_dataset(big_dataset());
        }) {}
};

json parsed(const httplib::Result& r) { return json::parse(r->body); }

using test_support::expect_error;
using test_support::post;

}  // namespace

TEST(CombinedEditor, JointHistogram_CountsEveryVoxelInItsBinPair) {
  const Dataset d = grid_dataset();
  // p over [0, 3] in 3 bins: x = 0 | 1 | 2, 3;  q over [0, 9]: y = 0, 1 | 2 | 3.
  const json h = joint_histogram_json(d.attributes, "p", "q", 3);
  EXPECT_EQ(h["counts"], json({4, 4, 8, 2, 2, 4, 2, 2, 4}));
  EXPECT_EQ(h["max"], 8);
  EXPECT_EQ(h["total"], 32);
  EXPECT_EQ(h["x_range"], json({0.0, 3.0}));
  EXPECT_EQ(h["y_range"], json({0.0, 9.0}));
  // A given range: x in [0, 2) in 2 bins (x = 3 clamps into the last).
  const json r = joint_histogram_json(d.attributes, "p", "q", 2, Range{0, 2}, Range{0, 10});
  EXPECT_EQ(r["counts"], json({6, 18, 2, 6}));
}

TEST(CombinedEditor, TertiaryHistogram_CountsOnlyTheWidgetsVoxels) {
  const Dataset d = grid_dataset();
  // The rectangle holds p <= 1.5, q <= 1.5: x, y in {0, 1}, both z: r in {0,1,4,5} and
  // {16,17,20,21}; r over [0, 31] in 4 bins of 7.75.
  const TransferFunction tf = tf_from_json(combined_tf(kCorner));
  const json h = tertiary_histogram_json(d.attributes, tf, 0, 4);
  EXPECT_EQ(h["counts"], json({4, 0, 4, 0}));
  EXPECT_EQ(h["selected"], 8);
  EXPECT_EQ(h["attribute"], "r");
  EXPECT_EQ(h["range"], json({0.0, 31.0}));
  // An ellipse around (3, 9) picks the single corner column x = 3, y = 3: r = 15 and 31.
  json ellipse = {{"shape", "ellipse"}, {"center", {3, 9}}, {"radii", {0.5, 2}}};
  const json e = tertiary_histogram_json(d.attributes, tf_from_json(combined_tf(ellipse)), 0, 4);
  EXPECT_EQ(e["counts"], json({0, 1, 0, 1}));
  EXPECT_EQ(e["selected"], 2);
}

TEST(CombinedEditor, Scores_MatchEquation33ByHand) {
  const Dataset d = grid_dataset();
  // R(p, r) = sqrt(var x / var r) = sqrt(1.25 / 85.25); E(r) = 5 bits (32 levels) = max E.
  StatisticsCache cache;
  const json s = tertiary_scores_json(std::make_shared<const MultiVolume>(d.attributes), cache, "p", "q", 0.4);
  ASSERT_EQ(s["scores"].size(), 1u);
  const json& r = s["scores"][0];
  EXPECT_EQ(r["name"], "r");
  EXPECT_NEAR(r["correlation"].get<double>(), std::sqrt(1.25 / 85.25), 1e-9);
  EXPECT_NEAR(r["entropy"].get<double>(), 5.0, 1e-9);
  EXPECT_NEAR(r["score"].get<double>(), -0.4 * std::sqrt(1.25 / 85.25) + 0.6, 1e-9);
  auto two = std::make_shared<MultiVolume>(d.attributes.grid());
  two->add("p", d.attributes["p"].volume);
  two->add("q", d.attributes["q"].volume);
  try {
    tertiary_scores_json(two, cache, "p", "q", 0.4);
    FAIL() << "two attributes have no tertiary";
  } catch (const ArgumentError& e) {
    EXPECT_EQ(e.field(), "attributes");
  }
}

TEST(CombinedEditor, Http_AnswersAndNamesTheBadField) {
  Served s;
  auto c = s.client();
  auto h = c.Get("/api/datasets/grid/histogram2d?x=p&y=q&bins=3");
  ASSERT_TRUE(h);
  ASSERT_EQ(h->status, 200) << h->body;
  EXPECT_EQ(parsed(h)["counts"], json({4, 4, 8, 2, 2, 4, 2, 2, 4}));
  expect_error(c.Get("/api/datasets/grid/histogram2d?x=nope&y=q"), 400, "x");
  expect_error(c.Get("/api/datasets/grid/histogram2d?x=p&y=q&bins=0"), 400, "bins");
  expect_error(c.Get("/api/datasets/grid/histogram2d?x=p&y=q&x_lo=2&x_hi=1"), 400, "x_lo");
  expect_error(c.Get("/api/datasets/grid/histogram2d?y=q"), 400, "x");
  expect_error(c.Get("/api/datasets/nope/histogram2d?x=p&y=q"), 404, "dataset");

  const auto t = post(c, "/api/datasets/grid/combined/tertiary-histogram",
                      {{"tf", combined_tf(kCorner)}, {"entry", 0}, {"bins", 4}});
  ASSERT_EQ(t->status, 200) << t->body;
  EXPECT_EQ(parsed(t)["counts"], json({4, 0, 4, 0}));
  expect_error(post(c, "/api/datasets/grid/combined/tertiary-histogram", {{"tf", combined_tf(kCorner)}, {"entry", 1}}),
               400, "entry");
  expect_error(post(c, "/api/datasets/grid/combined/tertiary-histogram", {{"entry", 0}}), 400, "tf");
  expect_error(post(c, "/api/datasets/grid/combined/tertiary-histogram",
                    {{"tf", combined_tf(kCorner, "nope")}, {"entry", 0}}),
               400, "tertiary");
  json typo = combined_tf(kCorner);
  typo["entries"][0]["widget"]["colour"] = {1, 0, 0};
  const auto bad = post(c, "/api/datasets/grid/combined/tertiary-histogram", {{"tf", typo}, {"entry", 0}});
  expect_error(bad, 400, "entries[0].widget");
  EXPECT_NE(parsed(bad)["error"]["message"].get<std::string>().find("unknown key 'colour'"), std::string::npos);
  const json two_d = {{"mvtf_tf", 1}, {"kind", "2d"}, {"x", {{"name", "p"}}}, {"y", {{"name", "q"}}},
                      {"groups", json::array()}, {"widgets", json::array()}};
  expect_error(post(c, "/api/datasets/grid/combined/tertiary-histogram", {{"tf", two_d}, {"entry", 0}}), 400, "kind");

  const auto sc = c.Get("/api/datasets/grid/combined/scores?primary=p&secondary=q&a=0.4");
  ASSERT_EQ(sc->status, 200) << sc->body;
  EXPECT_EQ(parsed(sc)["scores"][0]["name"], "r");
  expect_error(c.Get("/api/datasets/grid/combined/scores?primary=p&secondary=p"), 400, "secondary");
  expect_error(c.Get("/api/datasets/grid/combined/scores?primary=p&secondary=q&a=1"), 400, "a");
  expect_error(c.Get("/api/datasets/big/combined/scores?primary=value&secondary=value"), 400, "secondary");
}

TEST(CombinedEditor, StatisticsCache_OnePassPerSnapshotNewOnesForDerivedAttributes) {
  Studio studio{Roots({std::filesystem::temp_directory_path().string()})};
  const auto d = studio.dataset(studio.add_dataset(grid_dataset()));
  StatisticsCache cache;
  auto first = cache.get(d->attributes());
  EXPECT_EQ(cache.get(d->attributes()), first);  // the same snapshot: the same statistics
  EXPECT_EQ(first->names, (std::vector<std::string>{"p", "q", "r"}));
  const std::weak_ptr<const PropertyStatistics> gone = first;
  first.reset();
  d->add_attribute("s", Volume<float>(*(*d->attributes())["r"].volume));  // a copy of r
  // The new snapshot holds s; the old one is held by nobody, so its entry is dropped.
  const auto second = cache.get(d->attributes());
  EXPECT_EQ(second->names, (std::vector<std::string>{"p", "q", "r", "s"}));
  EXPECT_EQ(second->entropy[3], second->entropy[2]);
  EXPECT_TRUE(gone.expired());
}

TEST(DeriveJobs, Gradient_IsPublishedAsAnAttribute) {
  Studio studio{Roots({std::filesystem::temp_directory_path().string()})};
  const auto d = studio.dataset(studio.add_dataset(grid_dataset()));
  DeriveJobs jobs;
  const json j = jobs.start(d, "p", "gradmag");
  EXPECT_EQ(j["attributes"], json({"gradmag"}));
  const json done = jobs.wait(j["id"]);
  EXPECT_EQ(done["state"], "done") << done.dump();
  EXPECT_EQ(done["progress"], 1.0);
  const auto mv = d->attributes();
  ASSERT_TRUE(mv->find("gradmag"));
  // p = x: one-sided differences at the x borders, central inside, all 1.
  for (float v : (*mv)["gradmag"].volume->values()) EXPECT_EQ(v, 1.0f);
  EXPECT_EQ(studio.dataset_json(*d)["attributes"].size(), 4u);
  // Again: the name is taken.
  try {
    jobs.start(d, "p", "gradmag");
    FAIL() << "expected 409";
  } catch (const HttpError& e) {
    EXPECT_EQ(e.status(), 409);
  }
}

TEST(DeriveJobs, Cancel_StopsARunningJobAndDropsAQueuedOne) {
  Studio studio{Roots({std::filesystem::temp_directory_path().string()})};
  const auto d = studio.dataset(studio.add_dataset(big_dataset()));
  DeriveJobs jobs;
  const std::string running = jobs.start(d, "", "stats:rmax=8")["id"];
  const json queued = jobs.start(d, "", "occlusion");
  EXPECT_EQ(queued["state"], "queued");
  // A second job adding the same names is refused while the first is pending.
  EXPECT_THROW(jobs.start(d, "", "stats"), HttpError);

  EXPECT_EQ(jobs.cancel(queued["id"])["state"], "cancelled");
  // Progress is reported while it runs.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  json st;
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    st = jobs.status(running);
  } while (st["progress"].get<double>() == 0 && st["state"] != "done" && std::chrono::steady_clock::now() < deadline);
  ASSERT_EQ(st["state"], "running") << "the job finished before it could be cancelled: " << st.dump();
  EXPECT_GT(st["progress"].get<double>(), 0.0);
  EXPECT_FALSE(st["stage"].get<std::string>().empty());
  jobs.cancel(running);
  EXPECT_EQ(jobs.wait(running)["state"], "cancelled");
  EXPECT_EQ(d->attributes()->size(), 1u);  // nothing published
  EXPECT_EQ(jobs.list(d->id).size(), 2u);
  EXPECT_THROW(jobs.status("d999"), HttpError);
}

TEST(DeriveJobs, Http_StartPollAndErrors) {
  Served s;
  auto c = s.client();
  expect_error(post(c, "/api/datasets/grid/derive", {{"spec", "blur"}}), 400, "spec");
  expect_error(post(c, "/api/datasets/grid/derive", {{"spec", "gradmag"}, {"source", "nope"}}), 400, "source");
  expect_error(post(c, "/api/datasets/grid/derive", json::object()), 400, "spec");
  const auto r = post(c, "/api/datasets/grid/derive", {{"spec", "gradmag"}, {"source", "q"}});
  ASSERT_EQ(r->status, 200) << r->body;
  const std::string id = parsed(r)["id"];
  json st;
  for (int k = 0; k < 500; ++k) {
    st = parsed(c.Get(("/api/derive/" + id).c_str()));
    if (st["state"] == "done") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(st["state"], "done") << st.dump();
  EXPECT_EQ(parsed(c.Get("/api/datasets/grid"))["attributes"][3]["name"], "gradmag");
  EXPECT_EQ(parsed(c.Get("/api/datasets/grid/derive"))["jobs"].size(), 1u);
  expect_error(c.Get("/api/derive/d999"), 404, "job");
  expect_error(c.Delete("/api/derive/d999"), 404, "job");
}

TEST(DeriveJobs, Names_PublishUnderOtherNamesOrSayWhy) {
  Studio studio{Roots({std::filesystem::temp_directory_path().string()})};
  const auto d = studio.dataset(studio.add_dataset(grid_dataset()));
  DeriveJobs jobs;
  EXPECT_EQ(jobs.wait(jobs.start(d, "p", "gradmag")["id"])["state"], "done");
  // The same spec again under another name: the dataset's own "gradmag" does not clash.
  const json j = jobs.start(d, "q", "gradmag", {"grad_q"});
  EXPECT_EQ(jobs.wait(j["id"])["state"], "done");
  const auto mv = d->attributes();
  ASSERT_TRUE(mv->find("grad_q"));
  // q = y²: central differences |(y+1)² - (y-1)²| / 2 = 2y inside, one-sided at y = 0, 3.
  const Volume<float>& g = *(*mv)["grad_q"].volume;
  EXPECT_EQ(g(0, 0, 0), 1.0f);
  EXPECT_EQ(g(2, 1, 1), 2.0f);
  EXPECT_EQ(g(1, 3, 0), 5.0f);
  const auto code = [&](const std::string& spec, const std::vector<std::string>& names) {
    try {
      jobs.start(d, "p", spec, names);
    } catch (const HttpError& e) {
      return e.field() + " " + std::to_string(e.status());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(code("stats", {"only_one"}), "names 400");
  EXPECT_EQ(code("gradmag", {"bad name"}), "names 400");
  EXPECT_EQ(code("gradmag", {"grad_q"}), "spec 409");
}
