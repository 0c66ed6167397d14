// libFuzzer target: the studio's HTTP API with a dataset loaded. The first byte picks a
// route of the route table (with its method), the bytes up to the first newline are the
// query string and the rest is the body, sent as JSON to a server on loopback (the one
// `mvtf serve` runs, in this process). Every request must be answered (a crash, a hang,
// a sanitizer report or a dropped connection is a bug); what it answers is the route's
// business. State carries over between inputs (groups, undo, features), as in a session.
#include <cctype>
#include <cmath>
#include <cstring>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "fuzz_input.hpp"
#include "mvtf/core/dataset.hpp"
#include "server/http_server.hpp"
// After the server's headers (Eigen): <resolv.h>, which httplib.h includes, defines `_res`.
#include <httplib.h>

namespace {

struct Route {
  const char* method;
  const char* path;
};

// The route table (server/*.cpp), ids filled in: the dataset "ball", wire w1, feature f1,
// group 1, derive job d1, session s1.
constexpr Route kRoutes[] = {
    {"GET", "/api/health"}, {"GET", "/api/datasets"}, {"POST", "/api/datasets"}, {"GET", "/api/datasets/ball"},
    {"GET", "/api/datasets/ball/slice"}, {"GET", "/api/datasets/ball/labels/slice"},
    {"GET", "/api/datasets/ball/confidence"}, {"POST", "/api/datasets/ball/livewire"},
    {"POST", "/api/datasets/ball/livewire/segment"}, {"GET", "/api/livewire/w1/path"}, {"DELETE", "/api/livewire/w1"},
    {"POST", "/api/datasets/ball/extract"}, {"GET", "/api/datasets/ball/groups"},
    {"PATCH", "/api/datasets/ball/groups/1"}, {"DELETE", "/api/datasets/ball/groups/1"},
    {"POST", "/api/datasets/ball/groups/1/refine"}, {"POST", "/api/datasets/ball/refine"},
    {"POST", "/api/datasets/ball/undo"}, {"POST", "/api/datasets/ball/redo"}, {"GET", "/api/datasets/ball/render"},
    {"GET", "/api/datasets/ball/screen-point"}, {"GET", "/api/datasets/ball/samples"},
    {"POST", "/api/datasets/ball/samples"}, {"DELETE", "/api/datasets/ball/samples"},
    {"GET", "/api/datasets/ball/samples/slice"}, {"POST", "/api/datasets/ball/samples/gmm"},
    {"POST", "/api/datasets/ball/samples/kde"}, {"GET", "/api/datasets/ball/pcp"},
    {"GET", "/api/datasets/ball/histogram2d"}, {"GET", "/api/datasets/ball/combined/scores"},
    {"POST", "/api/datasets/ball/combined/tertiary-histogram"}, {"POST", "/api/datasets/ball/derive"},
    {"GET", "/api/datasets/ball/derive"}, {"GET", "/api/derive/d1"}, {"DELETE", "/api/derive/d1"},
    {"GET", "/api/datasets/ball/features"}, {"PUT", "/api/datasets/ball/features/f1"},
    {"DELETE", "/api/datasets/ball/features/f1"}, {"GET", "/api/datasets/ball/dice"},
    {"GET", "/api/datasets/ball/truth-anchors"}, {"POST", "/api/datasets/ball/export"},
    {"POST", "/api/datasets/ball/import"}, {"POST", "/api/datasets/ball/sessions"}, {"GET", "/api/sessions"},
    {"POST", "/api/sessions/s1/load"},
};

// 24x24x12: a ball (r 5) with a = 200, b = 50 in a = 60, b = 120; label 1 on the ball.
mvtf::Dataset ball() {
  mvtf::Grid g;
  g.dims = {24, 24, 12};
  mvtf::Volume<float> a(g), b(g);
  mvtf::LabelVolume truth(g);
  for (std::int64_t z = 0; z < 12; ++z)
    for (std::int64_t y = 0; y < 24; ++y)
      for (std::int64_t x = 0; x < 24; ++x) {
        const bool in = std::hypot(x - 12.0, y - 12.0, z - 6.0) <= 5;
        a(x, y, z) = in ? 200.0f : 60.0f + static_cast<float>((x * 7 + y * 3 + z) % 11);
        b(x, y, z) = in ? 50.0f : 120.0f;
        truth.voxels()(x, y, z) = in ? 1 : 0;
      }
  mvtf::Dataset d;
  d.name = "ball";
  d.attributes = mvtf::MultiVolume(g);
  d.attributes.add("a", std::move(a));
  d.attributes.add("b", std::move(b));
  d.labels = std::move(truth);
  return d;
}

// The query as a browser would send it: parameters and their separators kept, every other
// byte percent-encoded (httplib puts the target in the request line as it is).
std::string encoded_query(const std::string& q) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (const unsigned char c : q.substr(0, 2048)) {
    if (std::isalnum(c) || std::strchr("=&,._-", c)) {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

std::unique_ptr<mvtf::server::Studio> studio;
std::unique_ptr<mvtf::server::HttpServer> http;
std::unique_ptr<httplib::Client> client;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  mvtf::fuzz::limit_volume_bytes();
  const std::filesystem::path root = mvtf::fuzz::input_path(".studio");
  std::filesystem::create_directories(root / "sessions");
  studio = std::make_unique<mvtf::server::Studio>(mvtf::server::Roots({root.string()}), (root / "sessions").string());
  studio->add_dataset(ball(), "ball");
  mvtf::server::ServerOptions o;
  o.port = 0;
  http = std::make_unique<mvtf::server::HttpServer>(*studio, o);
  const int port = http->bind();
  std::thread([] { http->listen(); }).detach();
  client = std::make_unique<httplib::Client>("127.0.0.1", port);
  client->set_read_timeout(20);
  client->set_default_headers({{"X-Mvtf-Request", "1"}});
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const Route& r = kRoutes[data[0] % (sizeof kRoutes / sizeof kRoutes[0])];
  const std::string rest(reinterpret_cast<const char*>(data + 1), size - 1);
  const auto nl = rest.find('\n');
  std::string query = rest.substr(0, nl);
  const std::string body = nl == std::string::npos ? std::string() : rest.substr(nl + 1);
  std::string target = r.path;
  if (!query.empty()) target += "?" + encoded_query(query);
  const std::string m = r.method;
  const httplib::Result res = m == "GET"      ? client->Get(target.c_str())
                              : m == "DELETE" ? client->Delete(target.c_str(), body, "application/json")
                              : m == "PUT"    ? client->Put(target.c_str(), body, "application/json")
                              : m == "PATCH"  ? client->Patch(target.c_str(), body, "application/json")
                                              : client->Post(target.c_str(), body, "application/json");
  if (!res) std::abort();  // the server dropped the request or hung
  return 0;
}
