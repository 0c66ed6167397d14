// Shared HTTP helpers of the studio's routes (http_util.hpp).
#include "server/http_util.hpp"
#include "mvtf/core/json_limit.hpp"

#include <cmath>

namespace mvtf::server {

void send_error(Response& res, int status, const std::string& message, const std::string& field) {
  res.status = status;
  res.set_content(json{{"error", {{"status", status}, {"message", message}, {"field", field}}}}.dump(), kJson);
}

void send_json(Response& res, const json& j) { res.set_content(j.dump(), kJson); }

void send_bytes(Response& res, std::vector<std::uint8_t> bytes, const char* type) {
  res.set_content(reinterpret_cast<const char*>(bytes.data()), bytes.size(), type);
}

json body_json(const Request& req) {
  if (req.body.empty()) return json::object();
  json j = json::parse(req.body, json_depth_limit("", "body"), false);
  if (j.is_discarded()) throw HttpError(400, "the body is not valid JSON", "body");
  if (!j.is_object()) throw HttpError(400, "the body must be a JSON object", "body");
  return j;
}

std::string param(const Request& req, const char* name, const std::string& fallback) {
  return req.has_param(name) ? req.get_param_value(name) : fallback;
}

std::string required(const Request& req, const char* name) {
  if (!req.has_param(name)) throw HttpError(400, std::string("missing parameter '") + name + "'", name);
  return req.get_param_value(name);
}

std::int64_t to_int(const std::string& s, const char* field, std::int64_t lo, std::int64_t hi) {
  std::size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (s.empty() || used != s.size()) throw HttpError(400, "'" + s + "' is not an integer", field);
  if (v < lo || v > hi)
    throw HttpError(400, std::to_string(v) + " is outside " + std::to_string(lo) + ".." + std::to_string(hi), field);
  return v;
}

double to_double(const std::string& s, const char* field) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (s.empty() || used != s.size() || !std::isfinite(v)) throw HttpError(400, "'" + s + "' is not a number", field);
  return v;
}

Axis axis_param(const std::string& s) {
  try {
    return parse_axis(s);
  } catch (const Error&) {
    throw HttpError(400, "axis is x, y or z", "axis");
  }
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t comma = s.find(',', start);
    const std::string part = s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!part.empty()) out.push_back(part);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (out.size() > 64) throw HttpError(400, "too many list items", "list");
  return out;
}

std::vector<Label> label_list(const std::string& s, const char* field) {
  std::vector<Label> ids;
  for (const auto& p : split_list(s)) ids.push_back(static_cast<Label>(to_int(p, field, 1, 65535)));
  return ids;
}

std::vector<std::string> string_list(const json& j, const char* field) {
  if (!j.is_array() || j.size() > 64) throw HttpError(400, "expected an array of at most 64 names", field);
  std::vector<std::string> out;
  for (const auto& s : j) {
    if (!s.is_string()) throw HttpError(400, "expected an array of names", field);
    out.push_back(s.get<std::string>());
  }
  return out;
}

Pixel pixel_of(const json& j, const char* name) {
  if (!j.contains(name)) throw HttpError(400, std::string("missing field '") + name + "'", name);
  const auto p = pixels_from_json(json::array({j[name]}), name, 1);
  return p.front();
}

namespace {
render::Geometry geometry_of(const std::string& name) {
  try {
    return render::geometry_from_string(name);
  } catch (const ArgumentError& e) {
    throw HttpError(400, e.what(), "geometry");
  }
}
}  // namespace

ViewParams view_of_query(const Request& req) {
  ViewParams v;
  v.azimuth = to_double(param(req, "azimuth", "30"), "azimuth");
  v.elevation = to_double(param(req, "elevation", "20"), "elevation");
  v.zoom = to_double(param(req, "zoom", "1"), "zoom");
  v.width = static_cast<int>(to_int(param(req, "width", "512"), "width", 1, 1 << 16));
  v.height = static_cast<int>(to_int(param(req, "height", "512"), "height", 1, 1 << 16));
  v.coarse_level = static_cast<int>(to_int(param(req, "level", "0"), "level", 0, 16));
  v.geometry = geometry_of(param(req, "geometry", "physical"));
  v.exaggerate_z = to_double(param(req, "exaggerate_z", "1"), "exaggerate_z");
  const std::string down = param(req, "z_down", "false");
  if (down != "true" && down != "false") throw HttpError(400, "z_down is true or false", "z_down");
  v.z_down = down == "true";
  v.context = to_double(param(req, "context", "1"), "context");
  v.clip = param(req, "clip", "");
  return v;
}

ViewParams view_of_json(const json& j) {
  if (!j.is_object()) throw HttpError(400, "view is an object {azimuth, elevation, zoom, width, height, geometry, exaggerate_z, z_down}", "view");
  ViewParams v;
  v.azimuth = j.value("azimuth", v.azimuth);
  v.elevation = j.value("elevation", v.elevation);
  v.zoom = j.value("zoom", v.zoom);
  v.width = j.value("width", v.width);
  v.height = j.value("height", v.height);
  if (j.contains("geometry") && !j["geometry"].is_string())
    throw HttpError(400, "geometry is \"physical\" or \"index\"", "geometry");
  v.geometry = geometry_of(j.value("geometry", std::string("physical")));
  v.exaggerate_z = j.value("exaggerate_z", v.exaggerate_z);
  if (j.contains("z_down") && !j["z_down"].is_boolean()) throw HttpError(400, "z_down is true or false", "z_down");
  v.z_down = j.value("z_down", false);
  if (j.contains("context") && !j["context"].is_number()) throw HttpError(400, "context is a number", "context");
  v.context = j.value("context", v.context);
  if (j.contains("clip") && !j["clip"].is_string()) throw HttpError(400, "clip is \"AXIS>FRACTION\"", "clip");
  v.clip = j.value("clip", std::string());
  return v;
}

}  // namespace mvtf::server
