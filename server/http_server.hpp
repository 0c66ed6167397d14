// `mvtf serve`: the studio's JSON HTTP API (docs/http-api.md) and the web UI's files, over
// cpp-httplib. Security model: binds 127.0.0.1 unless told otherwise; any other bind needs
// a token, and then every /api request must carry it (Authorization: Bearer T, the
// X-Mvtf-Token header, or ?token=T). Without a token, requests must name a loopback Host
// (no DNS rebinding) and state-changing requests must be JSON (no cross-site form posts).
// Files are read and written only under the roots (paths.hpp).
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "server/studio.hpp"

namespace mvtf::server {

struct ServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;  // 0: any free port (bound_port() tells which)
  std::string token;
  std::string web_dir;                           // the built UI (web/dist); empty: API only
  std::size_t max_request_bytes = 8u << 20;      // bodies above are refused with 413
  int threads = 8;
};

// True for 127.0.0.0/8, ::1 and "localhost".
bool is_loopback_host(const std::string& host);

class HttpServer {
 public:
  // Throws ArgumentError when the host is not loopback and no token is given.
  HttpServer(Studio& studio, ServerOptions options);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Binds (IoError when the address is taken); returns the port.
  int bind();
  int bound_port() const { return port_; }
  std::string url() const;  // with ?token= when a token is set
  // Serves until stop(); call after bind().
  void listen();
  void stop();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  int port_ = 0;
};

}  // namespace mvtf::server
