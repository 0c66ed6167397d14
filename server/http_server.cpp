// The studio's HTTP API over cpp-httplib (https://github.com/yhirose/cpp-httplib, 0.11):
// one route per operation of Studio/Scene3D, JSON in and out, images as PNG/JPEG and raw
// float32. Every failure becomes a JSON body {"error": {"status", "message", "field"}}:
// HttpError keeps its status, the library's ArgumentError/FormatError are 400, Cancelled
// is 409 (a newer frame replaced this one), IoError 500; the server keeps serving.
#include "server/http_server.hpp"

#include <chrono>
#include <cstring>
#include <regex>

#include "server/http_util.hpp"
#include "server/routes.hpp"

namespace mvtf::server {

namespace {
// Each slice of tuning depth labels two more slices per candidate TF (docs/guideme.md):
// 64 keeps one extraction within seconds on the volumes the studio holds in memory.
constexpr int kMaxTuningDepth = 64;
}  // namespace

bool is_loopback_host(const std::string& host) {
  if (host == "localhost" || host == "::1" || host == "[::1]") return true;
  static const std::regex v4(R"(127\.\d{1,3}\.\d{1,3}\.\d{1,3})");
  return std::regex_match(host, v4);
}

struct HttpServer::Impl {
  Studio& studio;
  ServerOptions options;
  httplib::Server http;

  std::mutex scenes_mutex;
  std::map<std::string, std::shared_ptr<Scene3D>> scenes;
  std::mutex frames_mutex;
  std::map<std::string, std::shared_ptr<render::LatestFrame>> frames;  // per client stream

  Impl(Studio& s, ServerOptions o) : studio(s), options(std::move(o)) {}

  std::shared_ptr<Scene3D> scene(const DatasetState& d) {
    std::lock_guard lock(scenes_mutex);
    auto& s = scenes[d.id];
    if (!s) s = std::make_shared<Scene3D>(d);
    return s;
  }

  std::shared_ptr<render::LatestFrame> stream(const std::string& client) {
    if (client.size() > 64) throw HttpError(400, "client id too long", "client");
    std::lock_guard lock(frames_mutex);
    if (frames.size() > 256 && !frames.count(client)) frames.clear();  // bounded: stale tabs forgotten
    auto& f = frames[client];
    if (!f) f = std::make_shared<render::LatestFrame>();
    return f;
  }

  bool authorised(const Request& req) const {
    if (options.token.empty()) return true;
    const std::string bearer = "Bearer " + options.token;
    const auto constant_time_equal = [](const std::string& a, const std::string& b) {
      if (a.size() != b.size()) return false;
      unsigned char diff = 0;
      for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
      return diff == 0;
    };
    return constant_time_equal(req.get_header_value("Authorization"), bearer) ||
           constant_time_equal(req.get_header_value("X-Mvtf-Token"), options.token) ||
           (req.has_param("token") && constant_time_equal(req.get_param_value("token"), options.token));
  }

  httplib::Server::HandlerResponse gate(const Request& req, Response& res) {
    const bool api = req.path.rfind("/api/", 0) == 0;
    if (!options.token.empty()) {
      if (api && !authorised(req)) {
        send_error(res, 401, "missing or wrong token", "token");
        return httplib::Server::HandlerResponse::Handled;
      }
    } else {
      std::string host = req.get_header_value("Host");
      if (const auto colon = host.rfind(':'); colon != std::string::npos && host.find(']') == std::string::npos)
        host = host.substr(0, colon);
      else if (host.size() > 2 && host[0] == '[')
        host = host.substr(0, host.find(']') + 1);
      if (!host.empty() && !is_loopback_host(host)) {
        send_error(res, 403, "this server answers only to a loopback Host (start it with --token to share it)", "Host");
        return httplib::Server::HandlerResponse::Handled;
      }
    }
    const bool changes = req.method == "POST" || req.method == "PATCH" || req.method == "PUT" || req.method == "DELETE";
    if (!api || !changes) return httplib::Server::HandlerResponse::Unhandled;
    // Cross-site request forgery: a page elsewhere can make the browser POST here, with
    // the user's loopback access, but only as a "simple" request (no JSON type, no custom
    // header) unless this server allows it by CORS, which it never does; and the browser
    // names the page's origin. So a changing request must come with the JSON type or
    // X-Mvtf-Request, and a present Origin must be this server's own.
    if (req.has_header("Origin") && req.get_header_value("Origin") != "http://" + req.get_header_value("Host")) {
      send_error(res, 403, "refusing a request from another origin (" + req.get_header_value("Origin") + ")", "Origin");
      return httplib::Server::HandlerResponse::Handled;
    }
    const bool json_type = req.get_header_value("Content-Type").rfind(kJson, 0) == 0;
    // The body is not read yet: judge by its announced length.
    const bool has_body = req.has_header("Transfer-Encoding") ||
                          (req.has_header("Content-Length") && req.get_header_value("Content-Length") != "0");
    if (has_body && !json_type) {
      send_error(res, 415, "send the body as application/json", "Content-Type");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (!json_type && !req.has_header("X-Mvtf-Request")) {
      send_error(res, 403,
                 "a request that changes state needs Content-Type: application/json or an X-Mvtf-Request header",
                 "Content-Type");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  }

  void routes();
};

void HttpServer::Impl::routes() {
  auto& s = studio;
  const auto ds = [&s](const Request& req) { return s.dataset(req.matches[1]); };
  const StudioLimits lim = s.limits();

  http.Get("/api/health", [](const Request&, Response& res) { send_json(res, {{"ok", true}}); });

  http.Get("/api/datasets", [&s](const Request&, Response& res) {
    guarded(res, [&] { send_json(res, {{"datasets", s.datasets_json()}}); });
  });
  http.Post("/api/datasets", [&s](const Request& req, Response& res) {
    guarded(res, [&] {
      const json b = body_json(req);
      std::string id;
      try {
        id = s.open_dataset(field_of<std::string>(b, "path"));
      } catch (const IoError& e) {
        // A file the user named could not be read whole (a data file it names is missing,
        // a folder cannot be listed): the request's fault, not the server's.
        throw HttpError(400, e.what(), e.field());
      }
      send_json(res, s.dataset_json(*s.dataset(id)));
    });
  });
  http.Get(R"(/api/datasets/([^/]+))", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] { send_json(res, s.dataset_json(*ds(req))); });
  });

  http.Get(R"(/api/datasets/([^/]+)/slice)", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      const std::string attribute = required(req, "attribute");
      const Axis axis = axis_param(param(req, "axis", "z"));
      const std::int64_t index = to_int(required(req, "index"), "index", 0, 1LL << 40);
      const std::string format = param(req, "format", "png");
      if (format == "f32") {
        const Image<float> img = s.slice(*d, attribute, axis, index);
        res.set_header("X-Mvtf-Width", std::to_string(img.width));
        res.set_header("X-Mvtf-Height", std::to_string(img.height));
        res.set_content(reinterpret_cast<const char*>(img.pixels.data()), img.pixels.size() * sizeof(float),
                        "application/octet-stream");
        return;
      }
      if (format != "png") throw HttpError(400, "format is png or f32", "format");
      std::optional<Range> window;
      if (req.has_param("lo") || req.has_param("hi")) {
        window = Range{static_cast<float>(to_double(required(req, "lo"), "lo")),
                       static_cast<float>(to_double(required(req, "hi"), "hi"))};
        if (!(window->max > window->min)) throw HttpError(400, "the window needs lo < hi", "lo");
      }
      send_bytes(res, s.slice_png(*d, attribute, axis, index, param(req, "colormap", "gray"), window), "image/png");
    });
  });

  http.Get(R"(/api/datasets/([^/]+)/labels/slice)", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      const Axis axis = axis_param(param(req, "axis", "z"));
      const std::int64_t index = to_int(required(req, "index"), "index", 0, 1LL << 40);
      send_bytes(res, s.labels_png(*d, axis, index, param(req, "truth") == "1"), "image/png");
    });
  });

  http.Get(R"(/api/datasets/([^/]+)/confidence)", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      const Axis axis = axis_param(param(req, "axis", "z"));
      const std::int64_t index = to_int(required(req, "index"), "index", 0, 1LL << 40);
      const auto attrs = split_list(required(req, "attributes"));
      const auto c = s.confidence(*d, axis, index, attrs);
      if (param(req, "format", "png") == "f32") {
        res.set_header("X-Mvtf-Width", std::to_string(c->width));
        res.set_header("X-Mvtf-Height", std::to_string(c->height));
        res.set_content(reinterpret_cast<const char*>(c->pixels.data()), c->pixels.size() * sizeof(float),
                        "application/octet-stream");
        return;
      }
      const float lo = static_cast<float>(to_double(param(req, "lo", "0"), "lo"));
      const float hi = static_cast<float>(to_double(param(req, "hi", "1"), "hi"));
      send_bytes(res, s.confidence_png(*c, lo, hi, param(req, "colormap", "magma")), "image/png");
    });
  });

  http.Post(R"(/api/datasets/([^/]+)/livewire)", [&s, ds, lim](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      const json b = body_json(req);
      const Axis axis = axis_param(b.value("axis", "z"));
      const auto index = field_of<std::int64_t>(b, "index");
      const auto boundary = string_list(b.value("boundary", json::array()), "boundary");
      const Pixel anchor = pixel_of(b, "anchor");
      const auto avoid = pixels_from_json(b.value("avoid", json::array()), "avoid", lim.max_points);
      send_json(res, {{"wire", s.start_wire(*d, axis, index, boundary, anchor, avoid)}});
    });
  });
  http.Get(R"(/api/livewire/([^/]+)/path)", [&s](const Request& req, Response& res) {
    guarded(res, [&] {
      const Pixel target{static_cast<int>(to_int(required(req, "x"), "x", -(1 << 20), 1 << 20)),
                         static_cast<int>(to_int(required(req, "y"), "y", -(1 << 20), 1 << 20))};
      double cost = 0;
      const auto path = s.wire_path(req.matches[1], target, &cost);
      send_json(res, {{"path", pixels_to_json(path)}, {"cost", cost}});
    });
  });
  http.Delete(R"(/api/livewire/([^/]+))", [&s](const Request& req, Response& res) {
    guarded(res, [&] {
      s.drop_wire(req.matches[1]);
      send_json(res, {{"ok", true}});
    });
  });
  http.Post(R"(/api/datasets/([^/]+)/livewire/segment)", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      const json b = body_json(req);
      const auto path = s.segment(*d, axis_param(b.value("axis", "z")), field_of<std::int64_t>(b, "index"),
                                  string_list(b.value("boundary", json::array()), "boundary"), pixel_of(b, "from"),
                                  pixel_of(b, "to"));
      send_json(res, {{"path", pixels_to_json(path)}});
    });
  });

  http.Post(R"(/api/datasets/([^/]+)/extract)", [&s, ds, lim](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      const json b = body_json(req);
      guideme::GuideMeInput in;
      in.axis = axis_param(b.value("axis", "z"));
      in.index = field_of<std::int64_t>(b, "index");
      in.boundary = string_list(b.value("boundary", json::array()), "boundary");
      in.attributes = string_list(b.value("attributes", json::array()), "attributes");
      in.anchors = pixels_from_json(b.value("anchors", json::array()), "anchors", lim.max_points);
      // The default method, or the reference (with the two tuning options beyond it, which
      // only the reference has, so either of them asks for it).
      guideme::GuideMeParams params;
      if (b.contains("reference")) params.reference = field_of<bool>(b, "reference");
      if (b.contains("full_scan")) params.tuning.full_scan = field_of<bool>(b, "full_scan");
      if (b.contains("tuning_depth")) {
        params.tuning.depth = field_of<int>(b, "tuning_depth");
        if (params.tuning.depth < 0 || params.tuning.depth > kMaxTuningDepth)
          throw HttpError(400, "tuning_depth must be in [0, " + std::to_string(kMaxTuningDepth) + "]", "tuning_depth");
      }
      if (params.tuning.full_scan || params.tuning.depth > 0) params.reference = true;
      if (b.contains("parent"))
        params.parent = s.group_mask(*d, static_cast<Label>(field_of<int>(b, "parent")), "parent");
      const auto t0 = std::chrono::steady_clock::now();
      json r = s.extract(*d, in, b.value("name", std::string()), params, overwrite_of(b));
      r["elapsed_ms"] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      send_json(res, r);
    });
  });

  http.Get(R"(/api/datasets/([^/]+)/groups)", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] { send_json(res, s.groups_json(*ds(req))); });
  });
  http.Patch(R"(/api/datasets/([^/]+)/groups/(\d+))", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      const auto id = static_cast<Label>(to_int(req.matches[2], "label", 1, 65535));
      send_json(res, s.update_group(*d, id, body_json(req)));
    });
  });
  http.Delete(R"(/api/datasets/([^/]+)/groups/(\d+))", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      s.delete_group(*d, static_cast<Label>(to_int(req.matches[2], "label", 1, 65535)));
      send_json(res, s.groups_json(*d));
    });
  });
  http.Post(R"(/api/datasets/([^/]+)/groups/(\d+)/refine)", [this, &s, ds, lim](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      const auto id = static_cast<Label>(to_int(req.matches[2], "label", 1, 65535));
      const json b = body_json(req);
      const std::string mode = field_of<std::string>(b, "mode");
      if (mode != "keep" && mode != "remove") throw HttpError(400, "mode is keep or remove", "mode");
      const ViewParams v = view_of_json(b.value("view", json::object()));
      check_view(v, lim.max_image_side);
      const auto polygon = points_from_json(b.value("polygon", json::array()), "polygon", lim.max_points);
      const auto proj = scene(*d)->projection(v);
      const std::int64_t removed = s.refine(*d, id, proj, polygon,
                                            mode == "keep" ? guideme::RefineMode::keep : guideme::RefineMode::remove);
      json g = s.groups_json(*d);
      g["removed"] = removed;
      send_json(res, g);
    });
  });
  // Corrective prompts (guideme/prompts.hpp) on a group GuideME extracted: the body is one
  // prompt, {"kind", "shape", "axis", "index", "points", "radius"}.
  http.Post(R"(/api/datasets/([^/]+)/groups/(\d+)/prompts)", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      const auto id = static_cast<Label>(to_int(req.matches[2], "label", 1, 65535));
      const auto t0 = std::chrono::steady_clock::now();
      json r = s.prompt(*d, id, body_json(req));
      r["total_ms"] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      send_json(res, r);
    });
  });
  http.Post(R"(/api/datasets/([^/]+)/undo)", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] { send_json(res, s.undo(*ds(req))); });
  });
  http.Post(R"(/api/datasets/([^/]+)/redo)", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] { send_json(res, s.redo(*ds(req))); });
  });

  http.Get(R"(/api/datasets/([^/]+)/probe)", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      const auto at = [&](const char* k) { return to_int(required(req, k), k, -(1LL << 40), 1LL << 40); };
      send_json(res, s.probe(*d, {at("x"), at("y"), at("z")}));
    });
  });
  // The auto window of an attribute: its [lo, hi] percentiles (default 1 and 99) over the volume.
  http.Get(R"(/api/datasets/([^/]+)/window)", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      send_json(res, s.auto_window(*d, required(req, "attribute"), to_double(param(req, "lo", "1"), "lo"),
                                   to_double(param(req, "hi", "99"), "hi")));
    });
  });
  http.Get(R"(/api/datasets/([^/]+)/groups/(\d+)/stats)", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      send_json(res, s.group_stats(*d, static_cast<Label>(to_int(req.matches[2], "label", 1, 65535))));
    });
  });
  http.Get(R"(/api/datasets/([^/]+)/dice)", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      send_json(res, s.dice(*d, static_cast<Label>(to_int(required(req, "label"), "label", 1, 65535)),
                            label_list(required(req, "truth"), "truth")));
    });
  });
  http.Get(R"(/api/datasets/([^/]+)/truth-anchors)", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      guideme::AnchorPlacement p;
      p.count = static_cast<int>(to_int(param(req, "count", "12"), "count", 3, 1000));
      p.seed = static_cast<std::uint64_t>(to_int(param(req, "seed", "1"), "seed", 0, 1LL << 62));
      p.snap_radius = static_cast<int>(to_int(param(req, "snap", "2"), "snap", 0, 100));
      std::optional<std::int64_t> index;
      if (req.has_param("index")) index = to_int(req.get_param_value("index"), "index", 0, 1LL << 40);
      send_json(res, s.truth_anchors(*d, axis_param(param(req, "axis", "z")), index,
                                     label_list(required(req, "ids"), "ids"),
                                     split_list(required(req, "boundary")), p));
    });
  });

  http.Get(R"(/api/datasets/([^/]+)/render)", [this, ds, lim](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      const ViewParams v = view_of_query(req);
      check_view(v, lim.max_image_side);
      const int quality = static_cast<int>(to_int(param(req, "quality", v.coarse_level > 0 ? "70" : "88"), "quality", 1, 100));
      const auto seq = static_cast<std::uint64_t>(to_int(param(req, "seq", "0"), "seq", 0, 1LL << 62));
      auto token = stream(d->id + "/" + param(req, "client", "default"))->next(seq);
      const auto sc = scene(*d);
      const auto t0 = std::chrono::steady_clock::now();
      const render::Frame f = sc->render(*d, v, Progress({}, token.get()));
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      res.set_header("X-Mvtf-Render-Ms", std::to_string(ms));
      res.set_header("X-Mvtf-Level", std::to_string(f.level_used));
      std::string axes;
      for (const auto& a : sc->axes_on_screen(v))
        axes += (axes.empty() ? "" : ",") + std::to_string(a[0]) + "," + std::to_string(a[1]);
      res.set_header("X-Mvtf-Axes", axes);  // the orientation marker (Scene3D::axes_on_screen)
      res.set_header("Cache-Control", "no-store");
      send_bytes(res, io::encode_jpeg(f.image, quality), "image/jpeg");
    });
  });

  http.Get("/api/sessions", [&s](const Request&, Response& res) {
    guarded(res, [&] { send_json(res, {{"sessions", s.list_sessions()}}); });
  });
  http.Post(R"(/api/datasets/([^/]+)/sessions)", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      const json b = body_json(req);
      send_json(res, s.save_session(*d, field_of<std::string>(b, "name"), b.value("view", json::object())));
    });
  });
  http.Post(R"(/api/sessions/([^/]+)/load)", [&s](const Request& req, Response& res) {
    guarded(res, [&] { send_json(res, s.load_session(req.matches[1])); });
  });
  http.Post(R"(/api/datasets/([^/]+)/import)", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      send_json(res, s.import_labels(*d, field_of<std::string>(body_json(req), "path")));
    });
  });
  http.Post(R"(/api/datasets/([^/]+)/export)", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      send_json(res, s.export_labels(*d, field_of<std::string>(body_json(req), "path")));
    });
  });

  // The capabilities whose routes live in their own files (routes.hpp).
  const RouteContext context{s, http, [this](const DatasetState& d) { return scene(d); }};
  for (const auto& add : route_files()) add(context);

  // Unknown /api paths: a JSON 404 rather than the file handler's.
  http.set_error_handler([](const Request& req, Response& res) {
    if (!res.body.empty()) return;
    if (req.path.rfind("/api/", 0) == 0 || res.status != 404)
      send_error(res, res.status, res.status == 404 ? "no such endpoint: " + req.method + " " + req.path
                                  : res.status == 413 ? "request too large"
                                                      : "bad request",
                 "path");
  });
  http.set_exception_handler([](const Request&, Response& res, std::exception_ptr) {
    send_error(res, 500, "internal error", "");
  });
}

HttpServer::HttpServer(Studio& studio, ServerOptions options)
    : impl_(std::make_unique<Impl>(studio, std::move(options))) {
  auto& o = impl_->options;
  if (!is_loopback_host(o.host) && o.token.empty())
    throw ArgumentError("binding to a non-loopback address needs --token (anyone on the network could reach it)",
                        {}, "--host");
  if (o.threads < 1 || o.threads > 256) throw ArgumentError("threads must be 1..256", {}, "threads");
  auto& http = impl_->http;
  const int threads = o.threads;
  http.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
  http.set_payload_max_length(o.max_request_bytes);
  http.set_read_timeout(10);
  http.set_write_timeout(10);
  http.set_keep_alive_max_count(1000);
  // Headers and body go out in separate writes; with Nagle on, the body waits for the
  // client's delayed ACK (~40 ms on Linux) — longer than any of our answers take.
  http.set_tcp_nodelay(true);
  http.set_pre_routing_handler([this](const Request& req, Response& res) { return impl_->gate(req, res); });
  impl_->routes();
  if (!o.web_dir.empty() && !http.set_mount_point("/", o.web_dir))
    throw ArgumentError("the web UI folder does not exist", o.web_dir, "web_dir");
  http.set_file_extension_and_mimetype_mapping("mjs", "text/javascript");
}

HttpServer::~HttpServer() { stop(); }

int HttpServer::bind() {
  auto& o = impl_->options;
  if (o.port == 0) {
    port_ = impl_->http.bind_to_any_port(o.host);
    if (port_ < 0) throw IoError("cannot bind " + o.host);
  } else {
    if (!impl_->http.bind_to_port(o.host, o.port))
      throw IoError("cannot bind " + o.host + ":" + std::to_string(o.port) + " (in use?)");
    port_ = o.port;
  }
  return port_;
}

std::string HttpServer::url() const {
  const auto& o = impl_->options;
  const std::string host = o.host.find(':') != std::string::npos ? "[" + o.host + "]" : o.host;
  return "http://" + host + ":" + std::to_string(port_) + "/" + (o.token.empty() ? "" : "?token=" + o.token);
}

void HttpServer::listen() { impl_->http.listen_after_bind(); }
void HttpServer::stop() {
  if (impl_->http.is_running()) impl_->http.stop();
}

}  // namespace mvtf::server
