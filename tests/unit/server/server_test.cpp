// API tests of the studio server: every endpoint's answers and bad inputs, path
// confinement (traversal, symlinks), the token and Host rules, concurrent clients, and a
// bounded load test against `mvtf serve` running as a second process.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>
#include <mutex>
#include <random>
#include <thread>

#include "mvtf/io/dataset_io.hpp"
#include "mvtf/io/image.hpp"
#include "mvtf/render/camera.hpp"
#include "server/errors.hpp"
#include "server/http_server.hpp"
#include "server/scene3d.hpp"
#include "served.hpp"

using namespace mvtf;
using namespace mvtf::server;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// 48x48x24: a ball (r 8 at (16,24,12)) with a = 200, b = 50 in a background a = 60,
// b = 120, noise +-10; truth label 1 on the ball.
Dataset ball_dataset(const Vec3& spacing = {1, 1, 1}) {
  Grid g;
  g.dims = {48, 48, 24};
  g.spacing = spacing;
  Volume<float> a(g), b(g);
  LabelVolume truth(g);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> noise(-10, 10);
  for (std::int64_t z = 0; z < 24; ++z)
    for (std::int64_t y = 0; y < 48; ++y)
      for (std::int64_t x = 0; x < 48; ++x) {
        const bool ball = std::hypot(x - 16.0, y - 24.0, z - 12.0) <= 8;
        a(x, y, z) = (ball ? 200.0f : 60.0f) + noise(rng);
        b(x, y, z) = (ball ? 50.0f : 120.0f) + noise(rng);
        truth.voxels()(x, y, z) = ball ? 1 : 0;
      }
  truth.set_info({1, "ball", {255, 0, 0}});
  Dataset d;
  d.name = "ball";
  d.attributes = MultiVolume(g);
  d.attributes.add("a", std::move(a));
  d.attributes.add("b", std::move(b));
  d.labels = std::move(truth);
  return d;
}

fs::path temp_dir(const std::string& tag) {
  const fs::path p = fs::temp_directory_path() / ("mvtf-server-test-" + tag + "-" + std::to_string(getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// A studio over the ball dataset (source "ball").
struct Served : test_support::ServedStudio {
  explicit Served(const std::string& tag, ServerOptions o = {})
      : ServedStudio("server-test-" + tag, [](Studio& s) { s.add_dataset(ball_dataset(), "ball"); }, o) {}
};

json body(const httplib::Result& r) { return json::parse(r->body); }

using test_support::expect_error;
using test_support::post;

io::Raster png_of(const std::string& bytes, const fs::path& dir) {
  const fs::path f = dir / "tmp.png";
  std::ofstream(f, std::ios::binary) << bytes;
  return io::read_png(f.string());
}

}  // namespace

TEST(Paths, TraversalAndSymlinks_ResolvedAgainstRoots) {
  const fs::path d = temp_dir("paths");
  fs::create_directories(d / "root" / "sub");
  fs::create_directories(d / "outside");
  std::ofstream(d / "root" / "sub" / "f.txt") << "x";
  std::ofstream(d / "outside" / "secret.txt") << "x";
  fs::create_directory_symlink(d / "outside", d / "root" / "escape");
  const Roots roots({(d / "root").string()});
  EXPECT_EQ(roots.existing("sub/f.txt"), fs::canonical(d / "root" / "sub" / "f.txt"));
  EXPECT_EQ(roots.existing("sub/../sub/f.txt"), fs::canonical(d / "root" / "sub" / "f.txt"));
  const auto status_of = [](auto&& f) {
    try {
      f();
    } catch (const HttpError& e) {
      return e.status();
    }
    return 200;
  };
  EXPECT_EQ(status_of([&] { roots.existing("../outside/secret.txt"); }), 403);
  EXPECT_EQ(status_of([&] { roots.existing("escape/secret.txt"); }), 403);
  EXPECT_EQ(status_of([&] { roots.existing((d / "outside" / "secret.txt").string()); }), 403);
  EXPECT_EQ(status_of([&] { roots.existing("nope.txt"); }), 404);
  EXPECT_EQ(status_of([&] { roots.writable("escape/new.nrrd"); }), 403);
  EXPECT_EQ(status_of([&] { roots.writable("../new.nrrd"); }), 403);
  EXPECT_EQ(status_of([&] { roots.writable("missing/new.nrrd"); }), 404);
  fs::create_symlink(d / "outside" / "secret.txt", d / "root" / "link.nrrd");
  EXPECT_EQ(status_of([&] { roots.writable("link.nrrd"); }), 403);
  EXPECT_EQ(roots.writable("sub/new.nrrd"), fs::canonical(d / "root" / "sub") / "new.nrrd");
  // A root "/r" must not admit "/r2".
  fs::create_directories(d / "root2");
  std::ofstream(d / "root2" / "g.txt") << "x";
  EXPECT_EQ(status_of([&] { roots.existing((d / "root2" / "g.txt").string()); }), 403);
  fs::remove_all(d);
}

TEST(Server, NonLoopbackWithoutToken_RefusesToStart) {
  Studio studio{Roots{}};
  ServerOptions o;
  o.host = "0.0.0.0";
  EXPECT_THROW(HttpServer(studio, o), ArgumentError);
  o.token = "t0k3n";
  EXPECT_NO_THROW(HttpServer(studio, o));
  EXPECT_TRUE(is_loopback_host("127.0.0.1"));
  EXPECT_TRUE(is_loopback_host("127.1.2.3"));
  EXPECT_TRUE(is_loopback_host("localhost"));
  EXPECT_TRUE(is_loopback_host("::1"));
  EXPECT_FALSE(is_loopback_host("0.0.0.0"));
  EXPECT_FALSE(is_loopback_host("192.168.1.4"));
  EXPECT_FALSE(is_loopback_host("127.0.0.1.evil.com"));
}

TEST(Server, Token_RequiredOnEveryApiRequest) {
  ServerOptions o;
  o.token = "s3cret";
  Served s("token", o);
  auto c = s.client();
  expect_error(c.Get("/api/datasets"), 401, "token");
  expect_error(c.Get("/api/datasets?token=wrong"), 401, "token");
  EXPECT_EQ(c.Get("/api/datasets?token=s3cret")->status, 200);
  EXPECT_EQ(c.Get("/api/datasets", {{"X-Mvtf-Token", "s3cret"}})->status, 200);
  EXPECT_EQ(c.Get("/api/datasets", {{"Authorization", "Bearer s3cret"}})->status, 200);
  expect_error(c.Get("/api/datasets", {{"Authorization", "Bearer s3cre"}}), 401, "token");
  EXPECT_NE(s.http->url().find("?token=s3cret"), std::string::npos);
}

TEST(Server, NonLoopbackHostHeader_Refused) {
  Served s("host");
  auto c = s.client();
  expect_error(c.Get("/api/datasets", {{"Host", "evil.example:8080"}}), 403, "Host");
  EXPECT_EQ(c.Get("/api/datasets", {{"Host", "localhost:8080"}})->status, 200);
}

TEST(Server, Datasets_ListDimsAttributesTruth) {
  Served s("datasets");
  auto c = s.client();
  const auto r = c.Get("/api/datasets");
  ASSERT_EQ(r->status, 200);
  const json d = body(r)["datasets"][0];
  EXPECT_EQ(d["id"], "ball");
  EXPECT_EQ(d["dims"], json({48, 48, 24}));
  EXPECT_EQ(d["attributes"].size(), 2u);
  EXPECT_EQ(d["attributes"][1]["name"], "b");
  EXPECT_EQ(d["truth"][0]["id"], 1);
  EXPECT_EQ(d["truth"][0]["name"], "ball");
  expect_error(c.Get("/api/datasets/nope"), 404, "dataset");
  // Opening files: only under the root.
  expect_error(post(c, "/api/datasets", {{"path", "../../etc/passwd"}}), 403, "path");
  expect_error(post(c, "/api/datasets", {{"path", "/etc/passwd"}}), 403, "path");
  expect_error(post(c, "/api/datasets", {{"path", "missing.nrrd"}}), 404, "path");
  expect_error(post(c, "/api/datasets", json::object()), 400, "path");
  fs::create_directories(s.dir / "root" / "notes");  // a folder that is no dataset: bad input, not a fault
  std::ofstream(s.dir / "root" / "notes" / "a.txt") << "x";
  const auto folder = post(c, "/api/datasets", {{"path", "notes"}});
  EXPECT_EQ(folder->status, 400) << folder->body;
  EXPECT_NE(folder->body.find("neither a manifest.json nor DICOM images"), std::string::npos) << folder->body;
  io::save_dataset(ball_dataset(), (s.dir / "root" / "copy").string());
  const auto opened = post(c, "/api/datasets", {{"path", "copy/manifest.json"}});
  ASSERT_EQ(opened->status, 200) << opened->body;
  EXPECT_EQ(body(opened)["id"], "ball-2");
  // A file under the root may not pull one in from outside: a manifest's absolute path, a
  // detached header's data file, a symlink in a DICOM folder.
  const fs::path outside = s.dir / "outside";
  fs::create_directories(outside);
  io::save_dataset(ball_dataset(), outside.string());
  std::ofstream(s.dir / "root" / "escape.json")
      << R"({"mvtf_dataset": 1, "attributes": [{"file": ")" << (outside / "a.nrrd").string() << R"("}]})";
  const auto refused = [&](const std::string& path, const std::string& named) {
    const auto r = post(c, "/api/datasets", {{"path", path}});
    expect_error(r, 403, "path");
    EXPECT_EQ(body(r)["error"]["message"], "a file it names is outside the server's roots: " + named) << path;
  };
  refused("escape.json", (outside / "a.nrrd").string());
  std::ofstream(s.dir / "root" / "escape.nhdr") << "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n"
                                                   "data file: " << (outside / "a.nrrd").string() << "\n";
  refused("escape.nhdr", (outside / "a.nrrd").string());
  fs::create_directories(s.dir / "root" / "dicom");
  fs::create_symlink(outside / "a.nrrd", s.dir / "root" / "dicom" / "IM0001");
  refused("dicom", (fs::canonical(s.dir / "root") / "dicom" / "IM0001").string());
}

TEST(Server, Slice_PngAndFloat32_MatchTheVolume) {
  Served s("slice");
  auto c = s.client();
  const auto f = c.Get("/api/datasets/ball/slice?attribute=a&axis=z&index=12&format=f32");
  ASSERT_EQ(f->status, 200);
  EXPECT_EQ(f->get_header_value("X-Mvtf-Width"), "48");
  ASSERT_EQ(f->body.size(), 48u * 48u * 4u);
  const auto d = s.studio.dataset("ball");
  const auto& a = *(*d->attributes())["a"].volume;
  float v = 0;
  std::memcpy(&v, f->body.data() + 4 * (24 * 48 + 16), 4);
  EXPECT_EQ(v, a(16, 24, 12));
  // Axis x: columns y, rows z.
  const auto png = c.Get("/api/datasets/ball/slice?attribute=a&axis=x&index=16&colormap=gray&lo=60&hi=200");
  ASSERT_EQ(png->status, 200);
  EXPECT_EQ(png->get_header_value("Content-Type"), "image/png");
  const io::Raster r = png_of(png->body, s.dir);
  EXPECT_EQ(r.width, 48);
  EXPECT_EQ(r.height, 24);
  EXPECT_EQ(r.channels, 1);  // gray maps come back as gray PNGs
  const float centre = std::clamp((a(16, 24, 12) - 60.0f) / 140.0f, 0.0f, 1.0f);
  EXPECT_NEAR(r.pixels[12 * 48 + 24], centre * 255, 2.0);
  const auto rgb = c.Get("/api/datasets/ball/slice?attribute=a&axis=z&index=12&colormap=viridis");
  ASSERT_EQ(rgb->status, 200);
  EXPECT_EQ(png_of(rgb->body, s.dir).channels, 3);
}

TEST(Server, Slice_BadInputs_400JsonAndServerKeepsServing) {
  Served s("badslice");
  auto c = s.client();
  expect_error(c.Get("/api/datasets/ball/slice?axis=z&index=1"), 400, "attribute");
  expect_error(c.Get("/api/datasets/ball/slice?attribute=zz&axis=z&index=1"), 400, "attribute");
  expect_error(c.Get("/api/datasets/ball/slice?attribute=a&axis=w&index=1"), 400, "axis");
  expect_error(c.Get("/api/datasets/ball/slice?attribute=a&axis=z&index=24"), 400, "index");
  expect_error(c.Get("/api/datasets/ball/slice?attribute=a&axis=z&index=-1"), 400, "index");
  expect_error(c.Get("/api/datasets/ball/slice?attribute=a&axis=z&index=1x"), 400, "index");
  expect_error(c.Get("/api/datasets/ball/slice?attribute=a&axis=z&index=99999999999999999999"), 400, "index");
  expect_error(c.Get("/api/datasets/ball/slice?attribute=a&axis=z&index=1&lo=5&hi=5"), 400, "lo");
  expect_error(c.Get("/api/datasets/ball/slice?attribute=a&axis=z&index=1&lo=nan&hi=5"), 400, "lo");
  expect_error(c.Get("/api/datasets/ball/slice?attribute=a&axis=z&index=1&colormap=rainbow"), 400, "colormap");
  expect_error(c.Get("/api/datasets/ball/slice?attribute=a&axis=z&index=1&format=tiff"), 400, "format");
  expect_error(c.Get("/api/datasets/ball/labels/slice?axis=z&index=300"), 400, "index");
  expect_error(c.Get("/api/nothing"), 404, "path");
  EXPECT_EQ(c.Get("/api/health")->status, 200);
}

TEST(Server, JsonBodies_MalformedTooLargeWrongType_4xx) {
  ServerOptions o;
  o.max_request_bytes = 64 * 1024;
  Served s("bodies", o);
  auto c = s.client();
  expect_error(c.Post("/api/datasets/ball/extract", "{not json", "application/json"), 400, "body");
  expect_error(c.Post("/api/datasets/ball/extract", "[1,2]", "application/json"), 400, "body");
  expect_error(c.Post("/api/datasets/ball/extract", "{}", "text/plain"), 415, "Content-Type");
  expect_error(c.Post("/api/datasets/ball/extract", std::string(100 * 1024, ' '), "application/json"), 413, "path");
  expect_error(post(c, "/api/datasets/ball/extract", {{"index", "twelve"}}), 400, "index");
  expect_error(post(c, "/api/datasets/ball/extract", {{"index", 12}, {"boundary", {"a"}}, {"anchors", {{1, 2}}}}),
               400, "anchors");
  expect_error(post(c, "/api/datasets/ball/extract",
                    {{"index", 12}, {"boundary", {"a"}}, {"anchors", {{1, 2}, {3, "x"}, {4, 4}}}}),
               400, "anchors");
  expect_error(post(c, "/api/datasets/ball/extract", {{"index", 12}, {"boundary", "a"}, {"anchors", json::array()}}),
               400, "boundary");
  EXPECT_EQ(c.Get("/api/health")->status, 200);
}

TEST(Server, Confidence_PeaksOnTheBallEdge) {
  Served s("confidence");
  auto c = s.client();
  const auto f = c.Get("/api/datasets/ball/confidence?axis=z&index=12&attributes=a&format=f32");
  ASSERT_EQ(f->status, 200);
  ASSERT_EQ(f->body.size(), 48u * 48u * 4u);
  std::vector<float> ib(48 * 48);
  std::memcpy(ib.data(), f->body.data(), f->body.size());
  // Confidence concentrates on the ball's rim (r = 8), not inside it where only noise is.
  double ring = 0, inside = 0;
  int n_ring = 0, n_inside = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 48; ++x) {
      const double r = std::hypot(x - 16.0, y - 24.0);
      if (r >= 7 && r <= 9) ring += ib[y * 48 + x], ++n_ring;
      if (r < 5) inside += ib[y * 48 + x], ++n_inside;
    }
  EXPECT_GT(ring / n_ring, 2 * inside / n_inside);
  const auto png = c.Get("/api/datasets/ball/confidence?axis=z&index=12&attributes=a&lo=0.2&hi=1");
  ASSERT_EQ(png->status, 200);
  const io::Raster r = png_of(png->body, s.dir);
  EXPECT_EQ(r.channels, 4);
  for (std::size_t i = 0; i < ib.size(); ++i)  // transparent exactly below lo
    ASSERT_EQ(r.pixels[4 * i + 3], ib[i] >= 0.2f ? 255 : 0) << "pixel " << i << " I_b " << ib[i];
  expect_error(c.Get("/api/datasets/ball/confidence?axis=z&index=12&attributes=a&lo=0.9&hi=0.1"), 400, "lo");
  expect_error(c.Get("/api/datasets/ball/confidence?axis=z&index=12&attributes="), 400, "boundary");
  expect_error(c.Get("/api/datasets/ball/confidence?axis=z&index=12&attributes=q"), 400, "attribute");
}

TEST(Server, LiveWire_PathFromAnchorToCursor_AndErrors) {
  Served s("livewire");
  auto c = s.client();
  const auto w = post(c, "/api/datasets/ball/livewire", {{"index", 12}, {"boundary", {"a"}}, {"anchor", {8, 24}}});
  ASSERT_EQ(w->status, 200) << w->body;
  const std::string wire = body(w)["wire"];
  const auto p = c.Get(("/api/livewire/" + wire + "/path?x=16&y=16").c_str());
  ASSERT_EQ(p->status, 200);
  const json path = body(p)["path"];
  ASSERT_GE(path.size(), 9u);
  EXPECT_EQ(path.front(), json({8, 24}));
  EXPECT_EQ(path.back(), json({16, 16}));
  for (std::size_t i = 1; i < path.size(); ++i) {  // 8-connected
    EXPECT_LE(std::abs(path[i][0].get<int>() - path[i - 1][0].get<int>()), 1);
    EXPECT_LE(std::abs(path[i][1].get<int>() - path[i - 1][1].get<int>()), 1);
  }
  // Along the circle of radius 8 the path keeps near the edge (never through the centre).
  for (const auto& q : path) EXPECT_GT(std::hypot(q[0].get<int>() - 16.0, q[1].get<int>() - 24.0), 5.0);
  const auto seg = post(c, "/api/datasets/ball/livewire/segment",
                        {{"index", 12}, {"boundary", {"a"}}, {"from", {8, 24}}, {"to", {16, 16}}});
  ASSERT_EQ(seg->status, 200);
  EXPECT_EQ(body(seg)["path"].front(), json({8, 24}));
  expect_error(c.Get(("/api/livewire/" + wire + "/path?x=99&y=16").c_str()), 400, "target");
  expect_error(c.Get(("/api/livewire/" + wire + "/path?x=1").c_str()), 400, "y");
  expect_error(c.Get("/api/livewire/w999/path?x=1&y=1"), 404, "wire");
  expect_error(post(c, "/api/datasets/ball/livewire", {{"index", 12}, {"boundary", {"a"}}, {"anchor", {60, 1}}}), 400,
               "anchor");
  expect_error(post(c, "/api/datasets/ball/livewire", {{"index", 12}, {"boundary", {"a"}}}), 400, "anchor");
  expect_error(post(c, "/api/datasets/ball/livewire/segment",
                    {{"index", 12}, {"boundary", {"a"}}, {"from", {8, 24}}, {"to", {48, 16}}}),
               400, "anchors");  // the library names its own field
  expect_error(post(c, "/api/datasets/ball/livewire/segment", {{"index", 12}, {"boundary", {"a"}}, {"from", {8, 24}}}),
               400, "to");
  expect_error(post(c, "/api/datasets/ball/livewire/segment",
                    {{"index", 40}, {"boundary", {"a"}}, {"from", {8, 24}}, {"to", {9, 16}}}),
               400, "index");
  expect_error(c.Delete("/api/livewire/w999"), 404, "wire");
  EXPECT_EQ(c.Delete(("/api/livewire/" + wire).c_str())->status, 200);
  expect_error(c.Get(("/api/livewire/" + wire + "/path?x=16&y=16").c_str()), 404, "wire");
}

TEST(Server, Extract_TruthAnchors_DiceHighAndGroupAdded) {
  Served s("extract");
  auto c = s.client();
  const auto a = c.Get("/api/datasets/ball/truth-anchors?axis=z&ids=1&boundary=a&count=8");
  ASSERT_EQ(a->status, 200) << a->body;
  const json anchors = body(a);
  EXPECT_EQ(anchors["index"], 12);
  EXPECT_EQ(anchors["anchors"].size(), 8u);
  const auto e = post(c, "/api/datasets/ball/extract",
                      {{"index", 12}, {"boundary", {"a"}}, {"anchors", anchors["anchors"]}, {"name", "my ball"}});
  ASSERT_EQ(e->status, 200) << e->body;
  const json r = body(e);
  EXPECT_EQ(r["label"], 1);
  EXPECT_EQ(r["name"], "my ball");
  EXPECT_GT(r["voxels"].get<int>(), 1500);  // the ball of r 8 has 2109 voxels
  const auto d = c.Get("/api/datasets/ball/dice?label=1&truth=1");
  ASSERT_EQ(d->status, 200);
  EXPECT_GT(body(d)["dice"].get<double>(), 0.9);
  const json g = body(c.Get("/api/datasets/ball/groups"));
  ASSERT_EQ(g["groups"].size(), 1u);
  EXPECT_EQ(g["groups"][0]["voxels"], r["voxels"]);
  EXPECT_TRUE(g["can_undo"]);
  expect_error(c.Get("/api/datasets/ball/dice?label=7&truth=1"), 404, "label");
  expect_error(c.Get("/api/datasets/ball/dice?label=1"), 400, "truth");
  expect_error(c.Get("/api/datasets/ball/truth-anchors?axis=z&ids=5&boundary=a"), 400, "label");
  expect_error(post(c, "/api/datasets/ball/extract",
                    {{"index", 12}, {"boundary", {"a"}}, {"anchors", anchors["anchors"]}, {"name", "../x"}}),
               400, "name");
  EXPECT_EQ(r["method"], "evidence");
  EXPECT_TRUE(r["warnings"].empty()) << r["warnings"].dump();
  // The reference's tuning options (beyond the dissertation) ask for the reference, whose
  // full scan tries more candidates than the default's intervals.
  // The overwrite rule: a second feature on the same ball leaves group 1's voxels to it by
  // default; with "visible" it takes those of shown groups only; with "all" every one.
  const auto again = post(c, "/api/datasets/ball/extract",
                          {{"index", 12}, {"boundary", {"a"}}, {"anchors", anchors["anchors"]}});
  ASSERT_EQ(again->status, 200) << again->body;
  EXPECT_EQ(body(again)["voxels"], 0);
  EXPECT_EQ(body(again)["kept_by_others"], r["voxels"]);
  expect_error(post(c, "/api/datasets/ball/export", {{"path", "x.nrrd"}}), 409, "groups");  // group 2 is empty
  ASSERT_EQ(c.Post("/api/datasets/ball/undo")->status, 200);
  const json visible = {{"index", 12}, {"boundary", {"a"}}, {"anchors", anchors["anchors"]}, {"overwrite", "visible"}};
  EXPECT_EQ(body(post(c, "/api/datasets/ball/extract", visible))["voxels"], r["voxels"]);  // group 1 is shown
  ASSERT_EQ(c.Post("/api/datasets/ball/undo")->status, 200);
  ASSERT_EQ(c.Patch("/api/datasets/ball/groups/1", R"({"visible":false})", "application/json")->status, 200);
  EXPECT_EQ(body(post(c, "/api/datasets/ball/extract", visible))["voxels"], 0);  // hidden: it keeps them
  ASSERT_EQ(c.Post("/api/datasets/ball/undo")->status, 200);
  ASSERT_EQ(c.Post("/api/datasets/ball/undo")->status, 200);  // group 1 shown again
  expect_error(post(c, "/api/datasets/ball/extract",
                    {{"index", 12}, {"boundary", {"a"}}, {"anchors", anchors["anchors"]}, {"overwrite", "some"}}),
               400, "overwrite");
  const auto deep = post(c, "/api/datasets/ball/extract",
                         {{"index", 12}, {"boundary", {"a"}}, {"anchors", anchors["anchors"]}, {"full_scan", true},
                          {"tuning_depth", 3}, {"overwrite", "all"}});
  ASSERT_EQ(deep->status, 200) << deep->body;
  EXPECT_EQ(body(deep)["label"], 2);
  EXPECT_EQ(body(deep)["method"], "reference");
  EXPECT_GT(body(deep)["iterations"].get<int>(), r["iterations"].get<int>());
  EXPECT_GT(body(c.Get("/api/datasets/ball/dice?label=2&truth=1"))["dice"].get<double>(), 0.9);
  expect_error(post(c, "/api/datasets/ball/extract",
                    {{"index", 12}, {"boundary", {"a"}}, {"anchors", anchors["anchors"]}, {"tuning_depth", 65}}),
               400, "tuning_depth");
  expect_error(post(c, "/api/datasets/ball/extract",
                    {{"index", 12}, {"boundary", {"a"}}, {"anchors", anchors["anchors"]}, {"full_scan", "yes"}}),
               400, "full_scan");
}

// Corrective prompts on an extracted group: an exclude lasso takes the pixels it encloses
// out, undo gives them back, and the next prompt starts from the undone state (the session
// replays to it); a group without a session, no group and bad prompts are refused.
TEST(Server, Prompts_ExcludeUndoReplay_AndErrors) {
  Served s("prompts");
  auto c = s.client();
  const json anchors = body(c.Get("/api/datasets/ball/truth-anchors?axis=z&ids=1&boundary=a&count=8"))["anchors"];
  const json r = body(post(c, "/api/datasets/ball/extract", {{"index", 12}, {"boundary", {"a"}}, {"anchors", anchors}}));
  ASSERT_EQ(r["label"], 1);
  const int whole = r["voxels"];
  EXPECT_TRUE(body(c.Get("/api/datasets/ball/groups"))["groups"][0]["prompts"]);
  // Labelled pixels of slice 12 (the overlay is opaque where a group is).
  const auto labelled = [&] {
    const auto png = c.Get("/api/datasets/ball/labels/slice?axis=z&index=12");
    const io::Raster img = png_of(png->body, s.dir);
    std::vector<bool> on(48 * 48);
    for (std::size_t i = 0; i < on.size(); ++i) on[i] = img.pixels[4 * i + 3] > 0;
    return on;
  };
  const auto at = [](const std::vector<bool>& on, int x, int y) { return static_cast<bool>(on[y * 48 + x]); };
  const auto left_half = [&](const std::vector<bool>& on) {  // pixels deep in the ball's left half on slice 12
    int n = 0;
    for (int y = 21; y <= 27; ++y)
      for (int x = 10; x <= 14; ++x) n += at(on, x, y);
    return n;
  };
  ASSERT_EQ(left_half(labelled()), 35);
  const json lasso = {{"kind", "exclude"}, {"axis", "z"}, {"index", 12},
                      {"points", {{3, 10}, {16, 10}, {16, 38}, {3, 38}}}};
  const auto e = post(c, "/api/datasets/ball/groups/1/prompts", lasso);
  ASSERT_EQ(e->status, 200) << e->body;
  const json ex = body(e);
  EXPECT_EQ(ex["prompts"], 2);
  EXPECT_LT(ex["voxels"].get<int>(), whole - 80);  // the half disc of r 8 on slice 12: ~100 pixels
  EXPECT_EQ(ex["groups"][0]["voxels"], ex["voxels"]);
  EXPECT_EQ(body(c.Get("/api/datasets/ball/groups"))["undo"], "exclude");
  auto on = labelled();
  EXPECT_EQ(left_half(on), 0);
  EXPECT_TRUE(at(on, 20, 24));  // the right half stays
  // Undo gives the pixels back; an include stroke on the right half then starts from there.
  EXPECT_EQ(body(c.Post("/api/datasets/ball/undo"))["groups"][0]["voxels"], whole);
  EXPECT_EQ(left_half(labelled()), 35);
  const auto inc = post(c, "/api/datasets/ball/groups/1/prompts",
                        {{"shape", "stroke"}, {"index", 12}, {"points", {{20, 24}, {22, 24}}}, {"radius", 1}});
  ASSERT_EQ(inc->status, 200) << inc->body;
  EXPECT_EQ(body(inc)["prompts"], 2);  // the first lasso and this stroke: the exclude is gone
  EXPECT_EQ(left_half(labelled()), 35);
  EXPECT_GE(body(inc)["voxels"].get<int>(), whole);
  // Errors: each one clear.
  expect_error(post(c, "/api/datasets/ball/groups/9/prompts", lasso), 404, "label");
  expect_error(post(c, "/api/datasets/ball/groups/1/prompts", {{"kind", "maybe"}, {"index", 12}, {"points", {{1, 1}}}}),
               400, "prompt.kind");
  expect_error(post(c, "/api/datasets/ball/groups/1/prompts", {{"kind", "exclude"}, {"index", 12}, {"points", {{1, 1}, {5, 5}}}}),
               400, "prompt");
  expect_error(post(c, "/api/datasets/ball/groups/1/prompts",
                    {{"kind", "exclude"}, {"index", 12}, {"points", {{1, 1}, {60, 5}, {5, 9}}}}),
               400, "prompt");
  expect_error(post(c, "/api/datasets/ball/groups/1/prompts",
                    {{"kind", "exclude"}, {"index", 12}, {"points", {{1, 1}, {9, 9}, {9, 1}, {1, 9}}}}),
               400, "prompt");  // crosses itself
  expect_error(post(c, "/api/datasets/ball/groups/1/prompts", {{"index", 99}, {"points", {{1, 1}, {9, 9}, {9, 1}}}}),
               400, "prompt");
  // A group the reference extracted has no session.
  const json ref = body(post(c, "/api/datasets/ball/extract",
                             {{"index", 12}, {"boundary", {"a"}}, {"anchors", anchors}, {"reference", true}}));
  ASSERT_EQ(ref["label"], 2);
  EXPECT_FALSE(body(c.Get("/api/datasets/ball/groups"))["groups"][1]["prompts"]);
  expect_error(post(c, "/api/datasets/ball/groups/2/prompts", lasso), 409, "label");
}

// A group's statistics: its voxels, ml, and per attribute mean, sd, min, max over its
// voxels, as a plain two-pass computation over the same voxels gives them; and the probe of
// one voxel.
TEST(Server, GroupStatsAndProbe_ExactOverTheGroupsVoxels) {
  Served s("stats");
  auto c = s.client();
  const json anchors = body(c.Get("/api/datasets/ball/truth-anchors?axis=z&ids=1&boundary=a&count=8"))["anchors"];
  ASSERT_EQ(post(c, "/api/datasets/ball/extract", {{"index", 12}, {"boundary", {"a"}}, {"anchors", anchors}})->status, 200);
  const auto r = c.Get("/api/datasets/ball/groups/1/stats");
  ASSERT_EQ(r->status, 200) << r->body;
  const json j = body(r);
  const auto d = s.studio.dataset("ball");
  const auto& labels = d->labels.voxels();
  std::vector<std::int64_t> mine;
  for (std::int64_t i = 0; i < labels.size(); ++i)
    if (labels[i] == 1) mine.push_back(i);
  EXPECT_EQ(j["voxels"], mine.size());
  EXPECT_DOUBLE_EQ(j["ml"].get<double>(), static_cast<double>(mine.size()) / 1000);  // 1 mm voxels
  ASSERT_EQ(j["attributes"].size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& v = *d->attributes()->at(k).volume;
    double sum = 0, lo = 1e30, hi = -1e30;
    for (const auto i : mine) sum += v[i], lo = std::min<double>(lo, v[i]), hi = std::max<double>(hi, v[i]);
    const double mean = sum / static_cast<double>(mine.size());
    double ss = 0;
    for (const auto i : mine) ss += (v[i] - mean) * (v[i] - mean);
    const json& a = j["attributes"][k];
    EXPECT_EQ(a["name"], k == 0 ? "a" : "b");
    EXPECT_NEAR(a["mean"].get<double>(), mean, 1e-9 * std::abs(mean));
    EXPECT_NEAR(a["sd"].get<double>(), std::sqrt(ss / static_cast<double>(mine.size() - 1)), 1e-9);
    EXPECT_EQ(a["min"].get<double>(), lo);
    EXPECT_EQ(a["max"].get<double>(), hi);
  }
  EXPECT_NEAR(j["attributes"][0]["mean"].get<double>(), 200, 2);  // the ball's a: 200 +- 10
  expect_error(c.Get("/api/datasets/ball/groups/7/stats"), 404, "label");
  // One voxel's values, group and truth: the ball's centre, and a corner outside it.
  const json centre = body(c.Get("/api/datasets/ball/probe?x=16&y=24&z=12"));
  EXPECT_EQ(centre["voxel"], json({16, 24, 12}));
  EXPECT_EQ(centre["values"][0]["name"], "a");
  EXPECT_FLOAT_EQ(centre["values"][0]["value"].get<float>(), (*d->attributes()->at(0).volume)(16, 24, 12));
  EXPECT_FLOAT_EQ(centre["values"][1]["value"].get<float>(), (*d->attributes()->at(1).volume)(16, 24, 12));
  EXPECT_EQ(centre["group"], labels(16, 24, 12));
  EXPECT_EQ(centre["truth"], 1);
  EXPECT_EQ(centre["world"], json({16.0, 24.0, 12.0}));  // origin 0, spacing 1
  EXPECT_EQ(body(c.Get("/api/datasets/ball/probe?x=0&y=0&z=0"))["truth"], 0);
  expect_error(c.Get("/api/datasets/ball/probe?x=48&y=0&z=0"), 400, "voxel");
  expect_error(c.Get("/api/datasets/ball/probe?x=1&y=2"), 400, "z");
}

TEST(Server, Groups_EditDeleteUndoRedo_RestoreExactly) {
  Served s("groups");
  auto c = s.client();
  const json anchors = body(c.Get("/api/datasets/ball/truth-anchors?axis=z&ids=1&boundary=a&count=8"))["anchors"];
  const json r = body(post(c, "/api/datasets/ball/extract", {{"index", 12}, {"boundary", {"a"}}, {"anchors", anchors}}));
  const int voxels = r["voxels"];
  auto patch = [&](const json& j) { return c.Patch("/api/datasets/ball/groups/1", j.dump(), "application/json"); };
  ASSERT_EQ(patch({{"name", "tumour"}})->status, 200);
  ASSERT_EQ(patch({{"color", "#00ff80"}})->status, 200);
  const json hidden = body(patch({{"visible", false}}));
  EXPECT_EQ(hidden["groups"][0]["name"], "tumour");
  EXPECT_EQ(hidden["groups"][0]["color"], "#00ff80");
  EXPECT_EQ(hidden["groups"][0]["visible"], false);
  expect_error(patch({{"color", "green"}}), 400, "color");
  expect_error(patch({{"colour", "#000000"}}), 400, "colour");
  expect_error(patch({{"visible", "no"}}), 400, "visible");
  expect_error(c.Patch("/api/datasets/ball/groups/9", R"({"name":"x"})", "application/json"), 404, "label");
  const json deleted = body(c.Delete("/api/datasets/ball/groups/1"));
  EXPECT_TRUE(deleted["groups"].empty());
  const json undone = body(c.Post("/api/datasets/ball/undo"));
  ASSERT_EQ(undone["groups"].size(), 1u);
  EXPECT_EQ(undone["groups"][0]["voxels"], voxels);
  EXPECT_EQ(undone["groups"][0]["visible"], false);
  const json shown = body(c.Post("/api/datasets/ball/undo"));
  EXPECT_EQ(shown["groups"][0]["visible"], true);
  EXPECT_EQ(shown["groups"][0]["color"], "#00ff80");
  EXPECT_EQ(body(c.Post("/api/datasets/ball/undo"))["groups"][0]["color"], "#1f77b4");  // default_label_color(1)
  EXPECT_EQ(body(c.Post("/api/datasets/ball/undo"))["groups"][0]["name"], "feature 1");
  EXPECT_TRUE(body(c.Post("/api/datasets/ball/undo"))["groups"].empty());  // the extraction itself
  expect_error(c.Post("/api/datasets/ball/undo"), 409, "undo");
  expect_error(c.Post("/api/datasets/nope/undo"), 404, "dataset");
  const json redone = body(c.Post("/api/datasets/ball/redo"));
  EXPECT_EQ(redone["groups"][0]["voxels"], voxels);
  // A new edit clears the redo stack.
  ASSERT_EQ(patch({{"name", "again"}})->status, 200);
  expect_error(c.Post("/api/datasets/ball/redo"), 409, "redo");
}

TEST(Server, Refine_ScreenLassoKeepRemove_AndRender) {
  Served s("refine");
  auto c = s.client();
  const json anchors = body(c.Get("/api/datasets/ball/truth-anchors?axis=z&ids=1&boundary=a&count=8"))["anchors"];
  const int voxels =
      body(post(c, "/api/datasets/ball/extract", {{"index", 12}, {"boundary", {"a"}}, {"anchors", anchors}}))["voxels"];
  const json view = {{"azimuth", 0}, {"elevation", 0}, {"zoom", 1}, {"width", 64}, {"height", 64}};
  const json whole = {{0, 0}, {64, 0}, {64, 64}, {0, 64}};
  // Keeping what the whole viewport shows removes nothing; removing it removes everything.
  const json kept = body(post(c, "/api/datasets/ball/groups/1/refine", {{"mode", "keep"}, {"polygon", whole}, {"view", view}}));
  EXPECT_EQ(kept["removed"], 0);
  // Split the screen where the ball's centre (16, 24, 12) projects: about half goes.
  imgproc::Point2 centre;
  ASSERT_TRUE(Scene3D(*s.studio.dataset("ball")).projection({0, 0, 1, 64, 64, 0}).project({16, 24, 12}, centre));
  const json left = {{0, 0}, {centre.x, 0}, {centre.x, 64}, {0, 64}};
  const json half = body(post(c, "/api/datasets/ball/groups/1/refine", {{"mode", "remove"}, {"polygon", left}, {"view", view}}));
  EXPECT_GT(half["removed"].get<int>(), voxels / 4);
  EXPECT_LT(half["removed"].get<int>(), voxels * 3 / 4);
  EXPECT_EQ(half["groups"][0]["voxels"].get<int>(), voxels - half["removed"].get<int>());
  expect_error(post(c, "/api/datasets/ball/groups/1/refine", {{"mode", "cut"}, {"polygon", whole}, {"view", view}}), 400,
               "mode");
  expect_error(post(c, "/api/datasets/ball/groups/1/refine", {{"mode", "keep"}, {"polygon", {{0, 0}, {1, 1}}}, {"view", view}}),
               400, "polygon");
  expect_error(post(c, "/api/datasets/ball/groups/1/refine",
                    {{"mode", "keep"}, {"polygon", whole}, {"view", {{"width", 0}}}}),
               400, "width");
  expect_error(post(c, "/api/datasets/ball/groups/2/refine", {{"mode", "keep"}, {"polygon", whole}, {"view", view}}), 404,
               "label");
  const auto f = c.Get("/api/datasets/ball/render?azimuth=30&elevation=20&width=96&height=64&level=1");
  ASSERT_EQ(f->status, 200) << f->body;
  EXPECT_EQ(f->get_header_value("Content-Type"), "image/jpeg");
  const io::Raster img = io::decode_jpeg(std::vector<std::uint8_t>(f->body.begin(), f->body.end()));
  EXPECT_EQ(img.width, 96);
  EXPECT_EQ(img.height, 64);
  expect_error(c.Get("/api/datasets/ball/render?width=100000"), 400, "width");
  expect_error(c.Get("/api/datasets/ball/render?zoom=0"), 400, "zoom");
  expect_error(c.Get("/api/datasets/ball/render?level=9"), 400, "level");
  // A clip plane and the context's opacity change the frame; bad ones are a 400 naming them.
  const auto frame = [&](const std::string& q) {
    const auto r = c.Get("/api/datasets/ball/render?azimuth=30&elevation=20&width=48&height=48" + q);
    EXPECT_EQ(r->status, 200) << q << r->body;
    return r->body;
  };
  const std::string plain = frame("");
  EXPECT_NE(frame("&clip=x%3C0.5"), plain);
  EXPECT_NE(frame("&context=4"), plain);
  expect_error(c.Get("/api/datasets/ball/render?clip=w%3E0.5"), 400, "clip");
  expect_error(c.Get("/api/datasets/ball/render?context=-1"), 400, "context");
  // The orientation marker: a frame says where the world axes point; seen from azimuth 0 and
  // elevation 0 the z axis points up the screen.
  const auto up = c.Get("/api/datasets/ball/render?azimuth=0&elevation=0&width=48&height=48");
  std::vector<double> axes;
  std::stringstream list(up->get_header_value("X-Mvtf-Axes"));
  for (std::string v; std::getline(list, v, ',');) axes.push_back(std::stod(v));
  ASSERT_EQ(axes.size(), 6u);
  EXPECT_NEAR(axes[4], 0, 0.05);
  EXPECT_LT(axes[5], -0.9);
}

// A survey's spacing (25 m traces, 4 ms samples) makes the physical box a slab; in index
// geometry the 3D view draws unit voxels, z stretched as asked, and what the user does on
// that frame (a lasso, a screen point) acts where the frame drew the voxels.
TEST(Server, View_IndexGeometry_TheLassoAndScreenPointsFollowTheFrame) {
  Served s("geometry");
  Dataset survey = ball_dataset({25, 25, 4});
  survey.display = {true, true};
  const std::string id = s.studio.add_dataset(std::move(survey), "survey");
  const std::string base = "/api/datasets/" + id;
  auto c = s.client();
  const Grid g = s.studio.dataset(id)->attributes()->grid();
  for (const json& d : body(c.Get("/api/datasets"))["datasets"])
    EXPECT_EQ(d["display"], d["id"] == id ? json({{"geometry", "index"}, {"z_down", true}})
                                          : json({{"geometry", "physical"}, {"z_down", false}}))
        << d["id"];
  const Grid display = render::display_grid(g, render::Geometry::index, 3);
  const auto library = render::Camera::framing(display, 90, 0).screen_projection(64, 64, render::world_to_display(g, display));
  const Vec3 w = g.world({16, 24, 20});
  imgproc::Point2 want;
  ASSERT_TRUE(library.project({w[0], w[1], w[2]}, want));
  const std::string side = "azimuth=90&elevation=0&width=64&height=64";
  const json p = body(c.Get(base + "/screen-point?voxel=16,24,20&" + side + "&geometry=index&exaggerate_z=3"));
  EXPECT_NEAR(p["x"].get<double>(), want.x, 1e-9);
  EXPECT_NEAR(p["y"].get<double>(), want.y, 1e-9);
  // Time down: the camera's up is -z, and the voxel (deep in z) moves to the lower half.
  render::Camera flipped = render::Camera::framing(display, 90, 0);
  flipped.up = -Eigen::Vector3d::UnitZ();
  imgproc::Point2 want_down;
  ASSERT_TRUE(flipped.screen_projection(64, 64, render::world_to_display(g, display)).project({w[0], w[1], w[2]}, want_down));
  const json down = body(c.Get(base + "/screen-point?voxel=16,24,20&" + side + "&geometry=index&exaggerate_z=3&z_down=true"));
  EXPECT_NEAR(down["x"].get<double>(), want_down.x, 1e-9);
  EXPECT_NEAR(down["y"].get<double>(), want_down.y, 1e-9);
  EXPECT_LT(want.y, 32);
  EXPECT_GT(want_down.y, 32);
  expect_error(c.Get(base + "/screen-point?voxel=16,24,20&z_down=yes"), 400, "z_down");
  const json flat = body(c.Get(base + "/screen-point?voxel=16,24,20&" + side));
  EXPECT_GT(std::abs(flat["y"].get<double>() - want.y), 5);  // the slab: z 6.25 x 3 times shorter

  // Seen from the side at eye height, the screen's upper half holds exactly the voxels
  // above the middle (z >= 12), in any geometry, as data voxels.
  const json view = {{"azimuth", 90}, {"elevation", 0}, {"width", 64}, {"height", 64}, {"geometry", "index"},
                     {"exaggerate_z", 3}};
  server::ViewParams v{90, 0, 1, 64, 64, 0, render::Geometry::index, 3};
  Volume<std::uint8_t> all(g, 1);
  const Volume<std::uint8_t> upper = Scene3D(*s.studio.dataset(id)).lasso_region(all, {{0, 0}, {64, 0}, {64, 32}, {0, 32}}, v);
  EXPECT_EQ(upper.grid().spacing, g.spacing);
  std::int64_t wrong = 0;
  for (std::int64_t z = 0; z < 24; ++z)
    for (std::int64_t y = 0; y < 48; ++y)
      for (std::int64_t x = 0; x < 48; ++x) wrong += (upper(x, y, z) != 0) != (z >= 12);
  EXPECT_EQ(wrong, 0);

  // GuideME's keep lasso on that frame: the voxels the library's projection puts inside.
  const json anchors = body(c.Get(base + "/truth-anchors?axis=z&ids=1&boundary=a&count=8&index=12"))["anchors"];
  ASSERT_EQ(post(c, base + "/extract", {{"index", 12}, {"boundary", {"a"}}, {"anchors", anchors}})->status, 200);
  LabelVolume expect = s.studio.dataset(id)->labels;
  const json band = {{0, 20}, {64, 20}, {64, 40}, {0, 40}};
  std::vector<imgproc::Point2> poly;
  for (const auto& q : band) poly.push_back({q[0].get<double>(), q[1].get<double>()});
  const std::int64_t removed = guideme::refine_with_screen_lasso(expect, 1, library, poly, guideme::RefineMode::keep);
  EXPECT_GT(removed, 0);
  const json kept = body(post(c, base + "/groups/1/refine", {{"mode", "keep"}, {"polygon", band}, {"view", view}}));
  EXPECT_EQ(kept["removed"].get<std::int64_t>(), removed);
  EXPECT_EQ(s.studio.dataset(id)->labels.voxels().values(), expect.voxels().values());

  const auto frame = [&](const std::string& q) {
    const auto r = c.Get(base + "/render?" + side + q);
    EXPECT_EQ(r->status, 200) << r->body;
    return r->body;
  };
  EXPECT_NE(frame("&geometry=index&exaggerate_z=3"), frame(""));
  EXPECT_EQ(frame("&geometry=index&exaggerate_z=3"), frame("&geometry=index&exaggerate_z=3"));
  expect_error(c.Get(base + "/render?geometry=world"), 400, "geometry");
  expect_error(c.Get(base + "/render?exaggerate_z=0"), 400, "exaggerate_z");
  expect_error(post(c, base + "/groups/1/refine", {{"mode", "keep"}, {"polygon", band}, {"view", {{"geometry", 3}}}}),
               400, "geometry");
}

TEST(Server, Sessions_SaveLoadRoundTrip_NamesConfined) {
  Served s("sessions");
  auto c = s.client();
  const json anchors = body(c.Get("/api/datasets/ball/truth-anchors?axis=z&ids=1&boundary=a&count=8"))["anchors"];
  const int voxels =
      body(post(c, "/api/datasets/ball/extract", {{"index", 12}, {"boundary", {"a"}}, {"anchors", anchors}, {"name", "core"}}))["voxels"];
  const auto saved = post(c, "/api/datasets/ball/sessions", {{"name", "s1"}, {"view", {{"axis", "z"}, {"index", 12}}}});
  ASSERT_EQ(saved->status, 200) << saved->body;
  EXPECT_TRUE(fs::is_regular_file(s.dir / "sessions" / "s1" / "session.json"));
  EXPECT_TRUE(fs::is_regular_file(s.dir / "sessions" / "s1" / "labels.nrrd"));
  // Saving again replaces it atomically; no temporary folders stay behind.
  ASSERT_EQ(post(c, "/api/datasets/ball/sessions", {{"name", "s1"}})->status, 200);
  int entries = 0;
  for (const auto& e : fs::directory_iterator(s.dir / "sessions")) entries += e.path().filename() != "" ? 1 : 0;
  EXPECT_EQ(entries, 1);
  EXPECT_EQ(body(c.Get("/api/sessions"))["sessions"], json({"s1"}));
  ASSERT_EQ(c.Delete("/api/datasets/ball/groups/1")->status, 200);
  const auto loaded = c.Post("/api/sessions/s1/load");
  ASSERT_EQ(loaded->status, 200) << loaded->body;
  const json g = body(loaded)["groups"]["groups"];
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g[0]["name"], "core");
  EXPECT_EQ(g[0]["voxels"], voxels);
  expect_error(post(c, "/api/datasets/ball/sessions", {{"name", "../evil"}}), 400, "name");
  expect_error(post(c, "/api/datasets/ball/sessions", {{"name", ".hidden"}}), 400, "name");
  expect_error(c.Post("/api/sessions/missing/load"), 404, "name");
  expect_error(c.Post("/api/sessions/..%2f..%2fetc/load"), 404, "path");  // decoded: no route matches
  // A damaged session is a 400, not a crash.
  std::ofstream(s.dir / "sessions" / "s1" / "session.json") << "{broken";
  expect_error(c.Post("/api/sessions/s1/load"), 400, "json");
}

TEST(Server, Export_UnderRootOnly_WritesLabelMap) {
  Served s("export");
  auto c = s.client();
  const json anchors = body(c.Get("/api/datasets/ball/truth-anchors?axis=z&ids=1&boundary=a&count=8"))["anchors"];
  ASSERT_EQ(post(c, "/api/datasets/ball/extract", {{"index", 12}, {"boundary", {"a"}}, {"anchors", anchors}})->status, 200);
  const auto r = post(c, "/api/datasets/ball/export", {{"path", "out.seg.nrrd"}});
  ASSERT_EQ(r->status, 200) << r->body;
  const LabelVolume back = io::read_labels((s.dir / "root" / "out.seg.nrrd").string());
  const auto d = s.studio.dataset("ball");
  EXPECT_EQ(back.voxels().values(), d->labels.voxels().values());
  ASSERT_NE(back.info(1), nullptr);
  EXPECT_EQ(back.info(1)->name, "feature 1");
  fs::create_directories(s.dir / "elsewhere");
  fs::create_directory_symlink(s.dir / "elsewhere", s.dir / "root" / "link");
  expect_error(post(c, "/api/datasets/ball/export", {{"path", "../out.nrrd"}}), 403, "path");
  expect_error(post(c, "/api/datasets/ball/export", {{"path", "link/out.nrrd"}}), 403, "path");
  expect_error(post(c, "/api/datasets/ball/export", {{"path", (s.dir / "x.nrrd").string()}}), 403, "path");
  expect_error(post(c, "/api/datasets/ball/export", {{"path", "out.txt"}}), 400, "path");
  expect_error(post(c, "/api/datasets/ball/export", {{"path", ""}}), 400, "path");
  EXPECT_FALSE(fs::exists(s.dir / "elsewhere" / "out.nrrd"));
}

TEST(Server, Import_LabelMapFromElsewhereBecomesTheGroups_Undoable) {
  Served s("import");
  auto c = s.client();
  const auto d = s.studio.dataset("ball");
  // A segmentation from another tool: ITK-SNAP's NIfTI with its label description, two
  // labels (one with a name), on the dataset's grid.
  LabelVolume made(d->attributes()->grid());
  auto& v = made.voxels();
  for (std::int64_t z = 0; z < 4; ++z) v(10, 10, z) = 3;
  v(20, 20, 5) = 7;
  made.set_info({3, "vessel", {10, 200, 30}});
  io::write_labels((s.dir / "root" / "seg.nii.gz").string(), made);
  const auto r = post(c, "/api/datasets/ball/import", {{"path", "seg.nii.gz"}});
  ASSERT_EQ(r->status, 200) << r->body;
  const json groups = body(r)["groups"]["groups"];
  ASSERT_EQ(groups.size(), 2u) << groups;
  EXPECT_EQ(groups[0]["id"], 3);
  EXPECT_EQ(groups[0]["name"], "vessel");
  EXPECT_EQ(groups[0]["voxels"], 4);
  EXPECT_EQ(groups[1]["name"], "Label 7");
  EXPECT_EQ(d->labels.voxels().values(), made.voxels().values());
  ASSERT_EQ(c.Post("/api/datasets/ball/undo", "{}", "application/json")->status, 200);
  EXPECT_TRUE(std::all_of(d->labels.voxels().values().begin(), d->labels.voxels().values().end(),
                          [](Label l) { return l == 0; }));
  // Refused: another grid, outside the root, no such file.
  io::write_labels((s.dir / "root" / "small.nrrd").string(), LabelVolume(Grid{{4, 4, 4}}));
  expect_error(post(c, "/api/datasets/ball/import", {{"path", "small.nrrd"}}), 400, "path");
  expect_error(post(c, "/api/datasets/ball/import", {{"path", "../x.nrrd"}}), 403, "path");
  expect_error(post(c, "/api/datasets/ball/import", {{"path", "none.nrrd"}}), 404, "path");
}

TEST(Server, ConcurrentClients_AllAnswered) {
  Served s("concurrent");
  std::atomic<int> ok{0}, bad{0};
  std::vector<std::thread> tabs;
  for (int t = 0; t < 6; ++t)
    tabs.emplace_back([&, t] {
      auto c = s.client();
      for (int i = 0; i < 25; ++i) {
        const int index = (t * 7 + i) % 24;
        auto request = [&]() -> httplib::Result {
          switch (i % 4) {
            case 0: return c.Get(("/api/datasets/ball/slice?attribute=a&axis=z&index=" + std::to_string(index)).c_str());
            case 1: return c.Get(("/api/datasets/ball/confidence?axis=y&attributes=a,b&index=" + std::to_string(index)).c_str());
            case 2: return c.Get("/api/datasets/ball/groups");
            default: return c.Patch("/api/datasets/ball/groups/1", R"({"name":"x"})", "application/json");
          }
        };
        const auto r = request();
        const int expected = i % 4 == 3 ? 404 : 200;  // no group 1 exists
        (r && r->status == expected ? ok : bad)++;
      }
    });
  for (auto& t : tabs) t.join();
  EXPECT_EQ(ok.load(), 150);
  EXPECT_EQ(bad.load(), 0);
}

namespace {
long rss_kib(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}
}  // namespace

// A bounded load test from a second process: `mvtf serve` runs as a child; this process
// is the client, 8 threads mixing what the studio does (slices, confidence, live-wire,
// GuideME extractions, 3D frames, TF edits, undo, bad requests). No request may fail and
// the server's resident memory must settle.
TEST(Server, LoadFromSecondProcess_MixedRequestsFrom8Clients_NoErrorsBoundedMemory) {
  const fs::path dir = temp_dir("load");
  io::save_dataset(ball_dataset(), (dir / "ball").string());
  test_support::ServeProcess serve({(dir / "ball" / "manifest.json").string(), "--root", dir.string()});
  const int port = serve.port;
  ASSERT_GT(port, 0) << serve.printed;
  std::atomic<int> errors{0};
  std::mutex first_error_mutex;
  std::string first_error;
  const json anchors = {{10, 24}, {16, 17}, {22, 24}, {16, 31}};
  auto hammer = [&](int rounds) {
    std::vector<std::thread> ts;
    for (int t = 0; t < 8; ++t)
      ts.emplace_back([&, t] {
        httplib::Client c("127.0.0.1", port);
        c.set_default_headers({{"X-Mvtf-Request", "1"}});
        c.set_read_timeout(30);
        const auto fail = [&](const std::string& what, const httplib::Result& r) {
          ++errors;
          std::lock_guard lock(first_error_mutex);
          if (first_error.empty()) first_error = what + ": " + (r ? std::to_string(r->status) + " " + r->body : "no answer");
        };
        for (int i = 0; i < rounds; ++i) {
          const int z = (i + t) % 24;
          const std::string idx = std::to_string(z);
          switch ((i + t) % 8) {
            case 0: {
              const auto r = c.Get(("/api/datasets/ball/slice?attribute=b&axis=z&index=" + idx).c_str());
              if (!r || r->status != 200) fail("slice", r);
              break;
            }
            case 1: {
              const auto r = c.Get(("/api/datasets/ball/confidence?axis=z&attributes=a&index=" + idx).c_str());
              if (!r || r->status != 200) fail("confidence", r);
              break;
            }
            case 2: {
              const auto w = post(c, "/api/datasets/ball/livewire", {{"index", 12}, {"boundary", {"a"}}, {"anchor", {8, 24}}});
              if (!w || w->status != 200) {
                fail("livewire", w);
                break;
              }
              const std::string wire = json::parse(w->body)["wire"];
              const auto p = c.Get(("/api/livewire/" + wire + "/path?x=16&y=16").c_str());
              if (!p || p->status != 200) fail("livewire path", p);
              const auto d = c.Delete(("/api/livewire/" + wire).c_str());
              if (!d || d->status != 200) fail("livewire delete", d);
              break;
            }
            case 3: {
              const auto r = post(c, "/api/datasets/ball/extract", {{"index", 12}, {"boundary", {"a"}}, {"anchors", anchors}});
              if (!r || r->status != 200) fail("extract", r);
              break;
            }
            case 4: {
              const auto r = c.Get(("/api/datasets/ball/render?azimuth=" + std::to_string(15 * t) +
                                    "&elevation=20&width=96&height=64&client=load" + std::to_string(t))
                                       .c_str());
              if (!r || r->status != 200) fail("render", r);
              break;
            }
            case 5: {
              const json tf = {{"mvtf_tf", 1},
                               {"kind", "1d"},
                               {"group", {{"id", 60000 + t}, {"name", "load " + std::to_string(t)}, {"color", {1, 0, 0}}}},
                               {"tf",
                                {{"attribute", {{"name", "a"}}},
                                 {"points", json::array()},
                                 {"widgets", {{{"shape", "box"}, {"lo", 150 + i % 20}, {"hi", 250}, {"opacity", 1}}}}}}};
              const auto r = c.Put(("/api/datasets/ball/features/load" + std::to_string(t)).c_str(),
                                   json{{"tf", tf}}.dump(), "application/json");
              // 409: another client's undo removed this feature and its extraction then took
              // the freed group id, a conflict the server reports as such.
              if (!r || (r->status != 200 && r->status != 409)) fail("tf edit", r);
              break;
            }
            case 6: {
              const auto r = c.Post("/api/datasets/ball/undo");
              if (!r || (r->status != 200 && r->status != 409)) fail("undo", r);  // 409: nothing left to undo
              break;
            }
            default: {
              const auto r = c.Get("/api/datasets/ball/slice?attribute=a&axis=q&index=1");  // 400 by design
              if (!r || r->status != 400) fail("bad slice", r);
            }
          }
        }
      });
    for (auto& t : ts) t.join();
  };
  const auto t0 = std::chrono::steady_clock::now();
  hammer(40);  // warm-up: caches, thread pool, allocator arenas, undo history
  const long before = rss_kib(serve.pid);
  hammer(500);
  const long after = rss_kib(serve.pid);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const int status = serve.stop();
  fs::remove_all(dir);
  RecordProperty("rss_before_kib", static_cast<int>(before));
  RecordProperty("rss_after_kib", static_cast<int>(after));
  RecordProperty("seconds", static_cast<int>(seconds));
  EXPECT_EQ(errors.load(), 0) << first_error;
  EXPECT_GT(before, 0);
  EXPECT_LT(after - before, 50 * 1024) << "RSS grew from " << before << " to " << after << " KiB";
  EXPECT_LT(seconds, 60.0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "serve did not exit cleanly on SIGTERM";
}
