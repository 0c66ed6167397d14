// Regressions of the hostile probe (issue 24): each request here once crashed the server,
// wrote outside its roots or changed state from another site. Each now answers 4xx and the
// server keeps serving.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>
#include <nlohmann/json.hpp>

#include "mvtf/core/dataset.hpp"
#include "mvtf/core/grid.hpp"
#include "mvtf/io/dataset_io.hpp"
#include "served.hpp"

using namespace mvtf;
using namespace mvtf::server;
using nlohmann::json;
namespace fs = std::filesystem;
using test_support::expect_error;
using test_support::post;

namespace {

// 16^3, a cube of label 1 in the middle; enough for every route these tests reach.
Dataset cube_dataset() {
  Grid g;
  g.dims = {16, 16, 16};
  Volume<float> a(g);
  LabelVolume truth(g);
  for (std::int64_t z = 0; z < 16; ++z)
    for (std::int64_t y = 0; y < 16; ++y)
      for (std::int64_t x = 0; x < 16; ++x) {
        const bool in = x >= 4 && x < 12 && y >= 4 && y < 12 && z >= 4 && z < 12;
        a(x, y, z) = in ? 100.0f : 10.0f;
        truth.voxels()(x, y, z) = in ? 1 : 0;
      }
  Dataset d;
  d.name = "cube";
  d.attributes = MultiVolume(g);
  d.attributes.add("a", std::move(a));
  d.labels = std::move(truth);
  return d;
}

struct Served : test_support::ServedStudio {
  explicit Served(const std::string& tag)
      : ServedStudio("hardening-" + tag, [](Studio& s) { s.add_dataset(cube_dataset(), "cube"); }) {}
};

std::string deep(int depth) { return std::string(static_cast<std::size_t>(depth), '[') + std::string(static_cast<std::size_t>(depth), ']'); }

void expect_alive(httplib::Client& c) {
  const auto r = c.Get("/api/health");
  ASSERT_TRUE(r) << "the server is gone";
  EXPECT_EQ(r->status, 200);
}

}  // namespace

// 0. pydicom's rtdose_1frame.dcm failed an assert() in GDCM and SIGABRT ended the server;
// DICOMDIR-nooffset fails another one inside GDCM's parser, which only the containment catches.
TEST(Hardening, DicomThatAbortsGdcm_OpenIs400AndTheServerStays) {
  Served s("dicom");
  auto c = s.client();
  const fs::path corpus = "/usr/lib/python3/dist-packages/pydicom/data/test_files";
  ASSERT_TRUE(fs::exists(corpus / "rtdose_1frame.dcm")) << "python3-pydicom is not installed";
  fs::copy_file(corpus / "rtdose_1frame.dcm", s.dir / "root" / "dose.dcm");
  fs::copy_file(corpus / "dicomdirtests" / "DICOMDIR-nooffset", s.dir / "root" / "nooffset.dcm");
  expect_error(post(c, "/api/datasets", {{"path", "dose.dcm"}}), 400, "NumberOfFrames");
  expect_error(post(c, "/api/datasets", {{"path", "nooffset.dcm"}}), 400, "series");
  expect_alive(c);
  EXPECT_EQ(s.studio.datasets_json().size(), 1u);
}

// 1. 100 000 nested brackets overflowed the stack (copying the json recursed per level).
TEST(Hardening, DeeplyNestedJson_400OnEveryRouteAndTheServerStays) {
  Served s("deep");
  auto c = s.client();
  const std::string view = "{\"name\":\"d\",\"view\":" + deep(100000) + "}";
  const auto r = c.Post("/api/datasets/cube/sessions", view, "application/json");
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->status == 400 || r->status == 413) << r->status << " " << r->body;
  for (const char* path : {"/api/datasets/cube/combined/tertiary-histogram", "/api/datasets/cube/extract"}) {
    const auto p = c.Post(path, "{\"tf\":" + deep(30000) + "}", "application/json");
    ASSERT_TRUE(p) << path;
    EXPECT_EQ(p->status, 400) << path << " " << p->body;
  }
  const auto put = c.Put("/api/datasets/cube/features/f1", "{\"tf\":" + deep(30000) + "}", "application/json");
  ASSERT_TRUE(put);
  EXPECT_EQ(put->status, 400) << put->body;
  expect_error(c.Post("/api/datasets/cube/extract", "{\"tf\":" + deep(65) + "}", "application/json"), 400, "body");
  expect_alive(c);
}

// 2. Only the main file was checked: a symlink where a side file goes (c3.label.txt beside
// c3.nii.gz, c3.zraw beside c3.mhd) redirected the write out of the roots.
TEST(Hardening, ExportSideFileThroughASymlink_403AndNothingWrittenOutside) {
  Served s("side");
  auto c = s.client();
  ASSERT_EQ(post(c, "/api/datasets/cube/extract", {{"index", 8}, {"boundary", {"a"}},
                                                   {"anchors", {{4, 4}, {11, 4}, {11, 11}, {4, 11}}}})
                ->status,
            200);  // a group to export
  const fs::path outside = s.dir / "outside.txt";
  for (const auto& [main, side] : {std::pair{"c3.nii.gz", "c3.label.txt"}, std::pair{"c4.mha", "c4.label.txt"},
                                   std::pair{"c5.mhd", "c5.zraw"}, std::pair{"c6.vti", "c6.label.txt"}}) {
    std::ofstream(outside) << "precious";
    fs::create_symlink(outside, s.dir / "root" / side);
    const auto r = post(c, "/api/datasets/cube/export", {{"path", main}});
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 403) << main << ": " << r->body;
    std::ifstream in(outside);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(text, "precious") << main << " wrote through " << side;
  }
  // Without the planted link the same export writes both files.
  fs::remove(s.dir / "root" / "c3.label.txt");
  ASSERT_EQ(post(c, "/api/datasets/cube/export", {{"path", "c3.nii.gz"}})->status, 200);
  EXPECT_TRUE(fs::is_regular_file(s.dir / "root" / "c3.label.txt"));
  expect_alive(c);
}

// 3. A bodyless POST with a form type and a foreign Origin undid an import.
TEST(Hardening, CrossSiteAndBodylessSimpleRequests_403StateUnchanged) {
  Served s("csrf");
  httplib::Client bare("127.0.0.1", s.port);  // no X-Mvtf-Request: as a page elsewhere
  auto c = s.client();
  ASSERT_EQ(post(c, "/api/datasets/cube/extract", {{"index", 8}, {"boundary", {"a"}},
                                                   {"anchors", {{4, 4}, {11, 4}, {11, 11}, {4, 11}}}})
                ->status,
            200);
  const std::size_t groups = s.studio.dataset("cube")->labels.infos().size();
  ASSERT_GE(groups, 1u);
  httplib::Headers evil{{"Origin", "http://evil.example"}};
  expect_error(bare.Post("/api/datasets/cube/undo", evil, "", "application/x-www-form-urlencoded"), 403, "Origin");
  expect_error(bare.Post("/api/datasets/cube/undo", evil, "{}", "application/json"), 403, "Origin");
  expect_error(bare.Post("/api/datasets/cube/undo", "", "application/x-www-form-urlencoded"), 403, "Content-Type");
  expect_error(bare.Post("/api/datasets/cube/undo", "", "text/plain"), 403, "Content-Type");
  expect_error(bare.Post("/api/datasets/cube/redo"), 403, "Content-Type");
  expect_error(bare.Delete("/api/datasets/cube/groups/1"), 403, "Content-Type");
  expect_error(bare.Post("/api/sessions/s1/load"), 403, "Content-Type");
  EXPECT_EQ(s.studio.dataset("cube")->labels.infos().size(), groups);
  // The server's own origin, a JSON type or the custom header pass; reads need neither.
  httplib::Headers own{{"Origin", "http://127.0.0.1:" + std::to_string(s.port)}};
  EXPECT_EQ(bare.Post("/api/datasets/cube/undo", own, "{}", "application/json")->status, 200);
  EXPECT_EQ(c.Post("/api/datasets/cube/redo")->status, 200);
  EXPECT_EQ(bare.Get("/api/datasets/cube")->status, 200);
}

// 4. stats:rmax=2000 grew memory at 17 MB/s before its first progress step; neither DELETE
// nor SIGTERM stopped it. Its parameters are bounded now, and a running job stops within a
// row of voxels: SIGTERM ends the server in about a second even while the costliest
// allowed job runs.
TEST(Hardening, UnboundedDeriveRefused_SigtermStopsTheServerDuringAJob) {
  Served s("derive");
  auto c = s.client();
  expect_error(post(c, "/api/datasets/cube/derive", {{"spec", "stats:rmax=2000"}}), 400, "spec");
  expect_error(post(c, "/api/datasets/cube/derive", {{"spec", "semblance:traces=1000"}}), 400, "spec");
  // A job whose attributes would not fit the memory budget beside the dataset's is not
  // started: 16³ floats are 16 KiB an attribute; the cube and its gradient need 32.
  set_memory_budget(24u << 10);
  expect_error(post(c, "/api/datasets/cube/derive", {{"spec", "gradmag"}}), 413, "spec");
  set_memory_budget(40u << 10);
  EXPECT_EQ(post(c, "/api/datasets/cube/derive", {{"spec", "gradmag"}})->status, 200);
  set_memory_budget(0);

  const fs::path dir = s.dir / "big";
  Grid g;
  g.dims = {512, 512, 8};
  Volume<float> a(g);
  for (std::int64_t i = 0; i < a.size(); ++i) a[i] = static_cast<float>((i * 7919) % 101);
  Dataset d;
  d.name = "big";
  d.attributes = MultiVolume(g);
  d.attributes.add("a", std::move(a));
  io::save_dataset(d, dir.string());
  test_support::ServeProcess serve({(dir / "manifest.json").string(), "--root", dir.string()});
  ASSERT_GT(serve.port, 0) << serve.printed;
  httplib::Client other("127.0.0.1", serve.port);
  other.set_default_headers({{"X-Mvtf-Request", "1"}});
  // 512² voxels a slice × 137 000 offsets: seconds a slice, and the first block of slices
  // (4) is all there is; only the kernel's row-by-row check can stop it sooner.
  const auto start = [&] {
    const auto r = post(other, "/api/datasets/big/derive", {{"spec", "stats:rmax=32"}, {"names", {"m", "sd"}}});
    EXPECT_TRUE(r && r->status == 200) << (r ? r->body : "no answer");
    const std::string job = r ? json::parse(r->body).value("id", "") : "";
    for (int i = 0; i < 200; ++i) {
      if (json::parse(other.Get(("/api/derive/" + job).c_str())->body)["state"] == "running") break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // inside the kernel's first block
    return job;
  };
  const std::string first = start();
  ASSERT_EQ(other.Delete(("/api/derive/" + first).c_str())->status, 200);
  std::string state;
  const auto t_cancel = std::chrono::steady_clock::now();
  for (int i = 0; i < 300 && state != "cancelled"; ++i) {
    state = json::parse(other.Get(("/api/derive/" + first).c_str())->body)["state"];
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(state, "cancelled");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t_cancel).count(), 2.0);
  (void)start();
  const auto t0 = std::chrono::steady_clock::now();
  const int status = serve.stop();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(seconds, 2.0) << "SIGTERM took " << seconds << " s";
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
}

// 5. Through the studio's Open box the same tiny files took 47 s and 5.8 GB, and the server
// kept 3.8 GB after. Each is a 400 now, and the server's peak memory barely moves (VmHWM,
// reset before; the studio runs in this process).
TEST(Hardening, TinyFilesClaimingHugeVolumes_OpenIs400WithinTheBudget) {
  Served s("claims");
  auto c = s.client();
  const fs::path root = s.dir / "root";
  std::ofstream(root / "p.nhdr") << "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 1000000000\nencoding: raw\n"
                                    "data file: s%09d.raw 0 999999999 1 2\n";
  std::ofstream(root / "p.mhd") << "ObjectType = Image\nNDims = 3\nDimSize = 4 4 20000000\nElementType = MET_UCHAR\n"
                                   "ElementDataFile = s%d.raw 0 19999999 1\n";
  std::ofstream(root / "c.mha") << "ObjectType = Image\nNDims = 3\nDimSize = 1024 1024 1024\nElementType = MET_UCHAR\n"
                                   "CompressedData = True\nElementDataFile = LOCAL\nxxxxxxxxxxxxxxxxxxxx";
  AnyVolume zeros;
  zeros.grid.dims = {512, 512, 128};
  zeros.dtype = DType::u8;
  zeros.bytes.assign(512u * 512u * 128u, std::byte{0});
  io::write_volume((root / "bomb.nii.gz").string(), zeros);
  zeros.bytes = {};
  set_memory_budget(64u << 20);
  const auto status_kib = [](const char* key) {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
      if (line.rfind(key, 0) == 0) return std::stol(line.substr(std::string(key).size()));
    return -1L;
  };
  for (const char* name : {"p.nhdr", "p.mhd", "c.mha", "bomb.nii.gz"}) {
    std::ofstream("/proc/self/clear_refs") << "5";
    const long before = status_kib("VmRSS:");
    const auto r = post(c, "/api/datasets", {{"path", name}});
    ASSERT_TRUE(r) << name;
    EXPECT_EQ(r->status, 400) << name << ": " << r->body;
    EXPECT_LT(status_kib("VmHWM:") - before, 50 * 1024) << name;
  }
  set_memory_budget(0);
  expect_alive(c);
  EXPECT_EQ(s.studio.datasets_json().size(), 1u);
}
