// The helpers every route file shares: JSON/PNG responses, the one error mapping
// (guarded), and parsing of query parameters and body fields into HttpError 400s that
// name the field. Route files (routes_*.cpp) register their endpoints through
// RouteContext, so each capability keeps its routes beside its code.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "server/errors.hpp"
#include "server/scene3d.hpp"
#include "server/studio.hpp"

// After the library's headers: httplib.h pulls in system headers whose macros break
// Eigen's when they come first.
#include <httplib.h>

namespace mvtf::server {

using httplib::Request;
using httplib::Response;

inline constexpr const char* kJson = "application/json";

void send_error(Response& res, int status, const std::string& message, const std::string& field);
void send_json(Response& res, const json& j);
void send_bytes(Response& res, std::vector<std::uint8_t> bytes, const char* type);

// Runs a handler, turning every exception into a JSON error: HttpError keeps its status,
// Cancelled is 409, IoError 500, any other library Error 400.
template <class F>
void guarded(Response& res, F&& f) {
  try {
    f();
  } catch (const HttpError& e) {
    send_error(res, e.status(), e.message(), e.field());
  } catch (const Cancelled&) {
    send_error(res, 409, "superseded by a newer request", "request");
  } catch (const IoError& e) {
    send_error(res, 500, e.what(), e.field());
  } catch (const Error& e) {
    send_error(res, 400, e.what(), e.field());
  } catch (const json::exception& e) {
    send_error(res, 400, std::string("bad JSON: ") + e.what(), "body");
  } catch (const std::bad_alloc&) {
    send_error(res, 507, "out of memory", "");
  } catch (const std::exception& e) {
    send_error(res, 500, e.what(), "");
  }
}

json body_json(const Request& req);  // {} for an empty body; 400 unless a JSON object
std::string param(const Request& req, const char* name, const std::string& fallback = {});
std::string required(const Request& req, const char* name);
std::int64_t to_int(const std::string& s, const char* field, std::int64_t lo, std::int64_t hi);
double to_double(const std::string& s, const char* field);
Axis axis_param(const std::string& s);
std::vector<std::string> split_list(const std::string& s);  // "a,b" -> {a, b}, at most 64
std::vector<Label> label_list(const std::string& s, const char* field);
std::vector<std::string> string_list(const json& j, const char* field);

template <class T>
T field_of(const json& j, const char* name) {
  if (!j.contains(name)) throw HttpError(400, std::string("missing field '") + name + "'", name);
  try {
    return j.at(name).get<T>();
  } catch (const json::exception&) {
    throw HttpError(400, std::string("field '") + name + "' has the wrong type", name);
  }
}

Pixel pixel_of(const json& j, const char* name);
ViewParams view_of_query(const Request& req);
ViewParams view_of_json(const json& j);

// What a route file needs: the studio, the server to register on, and the dataset's 3D
// scene (shared with the render route, so a lasso projects through the frame's camera).
struct RouteContext {
  Studio& studio;
  httplib::Server& http;
  std::function<std::shared_ptr<Scene3D>(const DatasetState&)> scene;
  std::shared_ptr<DatasetState> dataset(const Request& req) const { return studio.dataset(req.matches[1]); }
};

}  // namespace mvtf::server
