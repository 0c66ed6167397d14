// A studio over given datasets, served on a free loopback port (test processes run in
// parallel) by a background thread, for the API tests; its session folder is a fresh
// temporary one, removed afterwards.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "server/http_server.hpp"
#include <httplib.h>

namespace mvtf::server::test_support {

struct ServedStudio {
  std::filesystem::path dir;
  Studio studio;
  std::unique_ptr<HttpServer> http;
  std::thread thread;
  int port = 0;

  ServedStudio(const std::string& tag, std::vector<Dataset> datasets)
      : dir(fresh(tag)), studio(Roots({dir.string()}), dir.string()) {
    for (auto& d : datasets) studio.add_dataset(std::move(d));
    ServerOptions o;
    o.port = 0;
    http = std::make_unique<HttpServer>(studio, o);
    port = http->bind();
    thread = std::thread([this] { http->listen(); });
  }
  ~ServedStudio() {
    http->stop();
    thread.join();
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(30);
    return c;
  }

 private:
  static std::filesystem::path fresh(const std::string& tag) {
    const auto p = std::filesystem::temp_directory_path() / ("mvtf-" + tag + "-" + std::to_string(getpid()));
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p);
    return p;
  }
};

}  // namespace mvtf::server::test_support
