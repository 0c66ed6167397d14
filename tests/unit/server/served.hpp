// A studio served on a free loopback port (test processes run in parallel) by a background
// thread, for the API tests. Its folder is a fresh temporary one, removed afterwards:
// dir/root is the studio's one file root, dir/sessions its session folder. `add` puts the
// datasets in before the server starts.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "server/http_server.hpp"
// After Eigen (through the server's headers): <resolv.h>, which httplib.h includes,
// defines a macro `_res` that Eigen uses as a parameter name.
#include <httplib.h>

namespace mvtf::server::test_support {

struct ServedStudio {
  std::filesystem::path dir;
  Studio studio;
  std::unique_ptr<HttpServer> http;
  std::thread thread;
  int port = 0;

  ServedStudio(const std::string& tag, const std::function<void(Studio&)>& add, ServerOptions o = {})
      : dir(fresh(tag)), studio(Roots({(dir / "root").string()}), (dir / "sessions").string()) {
    add(studio);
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
    // As the studio's own client (web/src/api.ts): bodyless POSTs and DELETEs carry it.
    c.set_default_headers({{"X-Mvtf-Request", "1"}});
    return c;
  }

 private:
  static std::filesystem::path fresh(const std::string& tag) {
    const auto p = std::filesystem::temp_directory_path() / ("mvtf-" + tag + "-" + std::to_string(getpid()));
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p / "root");
    std::filesystem::create_directories(p / "sessions");
    return p;
  }
};

// `mvtf serve ARGS --port 0` as a child process, for tests that need a second process
// (memory of the server alone, signals). The port is read from what it prints.
struct ServeProcess {
  pid_t pid = -1;
  int port = 0;
  int out = -1;
  std::string printed;

  explicit ServeProcess(const std::vector<std::string>& args) {
    int fds[2];
    if (pipe(fds) != 0) return;
    pid = fork();
    if (pid == 0) {
      dup2(fds[1], STDOUT_FILENO);
      close(fds[0]);
      const std::string bin = std::string(MVTF_BIN_DIR) + "/mvtf";
      std::vector<std::string> all{bin, "serve"};
      all.insert(all.end(), args.begin(), args.end());
      all.insert(all.end(), {"--port", "0"});
      std::vector<char*> argv;
      for (auto& a : all) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(bin.c_str(), argv.data());
      _exit(127);
    }
    close(fds[1]);
    out = fds[0];
    char buf[256];
    while (port == 0) {
      const ssize_t n = read(out, buf, sizeof buf);
      if (n <= 0) break;
      printed.append(buf, static_cast<std::size_t>(n));
      if (const auto at = printed.find("http://127.0.0.1:");
          at != std::string::npos && printed.find('/', at + 17) != std::string::npos)
        port = std::stoi(printed.substr(at + 17));
    }
  }
  // SIGTERM, then the exit status (waitpid's).
  int stop() {
    int status = -1;
    if (pid > 0) {
      kill(pid, SIGTERM);
      waitpid(pid, &status, 0);
      pid = -1;
    }
    return status;
  }
  ~ServeProcess() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
    if (out >= 0) close(out);
  }
  ServeProcess(const ServeProcess&) = delete;
  ServeProcess& operator=(const ServeProcess&) = delete;
};

inline httplib::Result post(httplib::Client& c, const std::string& path, const nlohmann::json& j) {
  return c.Post(path.c_str(), j.dump(), "application/json");
}

// The error body every failure carries: the status, the field named, a message.
inline void expect_error(const httplib::Result& r, int status, const std::string& field) {
  ASSERT_TRUE(r) << "no response";
  EXPECT_EQ(r->status, status) << r->body;
  const nlohmann::json j = nlohmann::json::parse(r->body, nullptr, false);
  ASSERT_TRUE(j.is_object()) << r->body;
  EXPECT_EQ(j["error"]["status"], status);
  EXPECT_EQ(j["error"]["field"], field) << r->body;
  EXPECT_FALSE(j["error"]["message"].get<std::string>().empty());
}

}  // namespace mvtf::server::test_support
