// `mvtf serve DATA...`: the studio (docs/http-api.md) on the given datasets. Binds
// 127.0.0.1:8080 by default; another address needs --token. Files the browser asks for
// (datasets, exports) must lie under --root (default: the current folder); sessions go to
// --sessions (default ROOT/mvtf-sessions). SIGINT/SIGTERM stop it cleanly.
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <pthread.h>
#include <thread>

#include "cli.hpp"
#include "load.hpp"
#include "server/http_server.hpp"

namespace mvtf::cli {

namespace {
void add_serve(CLI::App& app) {
  auto* sub = app.add_subcommand("serve", "Start the studio: the browser UI and its HTTP API over the datasets");
  struct Args {
    std::vector<std::string> data, roots;
    server::ServerOptions options;
    std::string sessions, store_memory = "4G";
  };
  auto a = std::make_shared<Args>();
  a->options.web_dir = MVTF_WEB_DIST_DIR;
  sub->add_option("DATA", a->data, "datasets to open (manifests, volume files or bricked stores)");
  sub->add_option("--host", a->options.host, "address to bind; anything but loopback needs --token")
      ->capture_default_str();
  sub->add_option("--port", a->options.port, "port (0: any free port, printed)")->check(CLI::Range(0, 65535))
      ->capture_default_str();
  sub->add_option("--token", a->options.token, "require this token on every API request");
  sub->add_option("--root", a->roots, "folder the browser may open and export under (repeatable; default: .)");
  sub->add_option("--sessions", a->sessions, "session folder (default ROOT/mvtf-sessions)");
  sub->add_option("--web", a->options.web_dir, "the built web UI")->capture_default_str();
  sub->add_option("--threads", a->options.threads, "request threads")->check(CLI::Range(1, 256))
      ->capture_default_str();
  sub->add_option("--store-memory", a->store_memory,
                  "a bricked store opens at its finest level that fits this much memory")
      ->capture_default_str();
  sub->callback([a] {
    if (a->roots.empty()) a->roots.push_back(std::filesystem::current_path().string());
    server::Roots roots(a->roots);
    std::string sessions = a->sessions.empty() ? (roots.all().front() / "mvtf-sessions").string() : a->sessions;
    std::filesystem::create_directories(sessions);
    if (!std::filesystem::is_directory(a->options.web_dir)) {
      std::fprintf(stderr, "mvtf serve: no web UI at %s (build the web target); serving the API only\n",
                   a->options.web_dir.c_str());
      a->options.web_dir.clear();
    }
    server::StudioLimits limits;
    limits.store_memory = parse_bytes(a->store_memory, "--store-memory");
    server::Studio studio(std::move(roots), sessions, limits);
    for (const auto& d : a->data) studio.open_dataset(d, false);
    server::HttpServer http(studio, a->options);
    http.bind();

    // Signals go to one waiting thread, which stops the server (no work in a handler).
    // A shell starts background jobs with SIGINT ignored, and an ignored signal is
    // discarded even while blocked: restore the default so that sigwait sees it.
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    std::thread waiter([&] {
      int sig = 0;
      sigwait(&set, &sig);
      http.stop();
    });
    std::printf("mvtf studio: %zu dataset(s), sessions in %s\nopen %s\n", a->data.size(), sessions.c_str(),
                http.url().c_str());
    std::fflush(stdout);
    http.listen();
    pthread_kill(waiter.native_handle(), SIGTERM);
    waiter.join();
  });
}

const bool registered = register_command(90, add_serve);
}  // namespace

}  // namespace mvtf::cli
