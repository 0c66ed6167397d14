// Raw voxels plus a JSON sidecar: mvtf's own minimal format (layout in raw.hpp), for data
// that arrives as a bare binary dump (simulation output, the Open SciVis datasets, which
// publish .raw files with their dimensions and type beside them). The sidecar is parsed
// with nlohmann::json; every key is type-checked, so a wrong sidecar is a FormatError
// naming the key, never a misread.
#include "mvtf/io/raw.hpp"
#include "mvtf/core/json_limit.hpp"

#include <algorithm>
#include <bit>
#include <climits>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "mvtf/io/bytes_io.hpp"

namespace mvtf::io {

namespace {

using detail::File;
using nlohmann::json;

constexpr std::uint64_t kMaxSidecarBytes = 1u << 20;

json read_sidecar(const std::string& path) {
  File f(path, File::Mode::read);
  if (f.size() > kMaxSidecarBytes) throw FormatError("sidecar is larger than 1 MiB", path, "json");
  std::string text(static_cast<std::size_t>(f.size()), '\0');
  f.read_exact({reinterpret_cast<std::byte*>(text.data()), text.size()}, "json");
  json j = json::parse(text, json_depth_limit(path, "json"), false);
  if (j.is_discarded()) throw FormatError("not valid JSON", path, "json");
  if (!j.is_object()) throw FormatError("must be a JSON object", path, "json");
  return j;
}

const json* key(const json& j, const char* name) {
  auto it = j.find(name);
  return it == j.end() ? nullptr : &*it;
}

std::int64_t whole(const json& v, const std::string& path, const std::string& field, std::int64_t min) {
  std::int64_t x;
  if (v.is_number_unsigned()) {
    if (v.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX)) throw FormatError("is too large", path, field);
    x = static_cast<std::int64_t>(v.get<std::uint64_t>());
  } else if (v.is_number_integer()) {
    x = v.get<std::int64_t>();
  } else {
    throw FormatError("must be an integer", path, field);
  }
  if (x < min) throw FormatError("is " + std::to_string(x) + ", must be at least " + std::to_string(min), path, field);
  return x;
}

double number(const json& v, const std::string& path, const std::string& field) {
  if (!v.is_number()) throw FormatError("must be a number", path, field);
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw FormatError("must be finite", path, field);
  return x;
}

Vec3 vec3(const json& v, const std::string& path, const std::string& field) {
  if (!v.is_array() || v.size() != 3) throw FormatError("must be an array of 3 numbers", path, field);
  return {number(v[0], path, field), number(v[1], path, field), number(v[2], path, field)};
}

struct NamedLayout {
  Index3 dims;
  DType dtype;
};

// NAME_XxYxZ_TYPE.raw -> dims and type, or nothing.
std::optional<NamedLayout> layout_from_name(const std::string& path) {
  std::string name = detail::file_name(path);
  if (!detail::ends_with_icase(name, ".raw")) return std::nullopt;
  name.resize(name.size() - 4);
  const auto type_at = name.rfind('_');
  if (type_at == std::string::npos || type_at == 0) return std::nullopt;
  const auto dims_at = name.rfind('_', type_at - 1);
  if (dims_at == std::string::npos) return std::nullopt;
  NamedLayout l{};
  try {
    l.dtype = parse_dtype(name.substr(type_at + 1));
  } catch (const ArgumentError&) {
    return std::nullopt;
  }
  const std::string dims = name.substr(dims_at + 1, type_at - dims_at - 1);
  std::size_t start = 0;
  for (int a = 0; a < 3; ++a) {
    const std::size_t x = a < 2 ? dims.find('x', start) : dims.size();
    if (x == std::string::npos) return std::nullopt;
    const auto v = detail::parse_int(std::string_view(dims).substr(start, x - start));
    if (!v || *v < 1 || dims[start] == '+' || dims[start] == '-') return std::nullopt;
    l.dims[a] = *v;
    start = x + 1;
  }
  return l;
}

AnyVolume read_named_raw(const std::string& path, const NamedLayout& l) {
  AnyVolume vol;
  vol.grid.dims = l.dims;
  vol.dtype = l.dtype;
  const std::uint64_t total = checked_byte_count(l.dims, 1, dtype_size(l.dtype), path, "name", sizeof(float));
  File f(path, File::Mode::read);
  if (f.size() != total)
    throw FormatError("has " + std::to_string(f.size()) + " bytes; its name (NAME_XxYxZ_TYPE.raw) says " +
                          std::to_string(total) + " (give a .raw.json sidecar if the name is not its layout)",
                      path, "name");
  vol.bytes.resize(static_cast<std::size_t>(total));
  f.read_exact(vol.bytes, "data");
  if (std::endian::native == std::endian::big) detail::swap_bytes(vol.bytes, dtype_size(l.dtype));
  return vol;
}

}  // namespace

bool raw_read_by_name(const std::string& path) {
  std::error_code ec;
  return layout_from_name(path) && !std::filesystem::exists(path + ".json", ec);
}

AnyVolume read_raw(const std::string& path) {
  if (raw_read_by_name(path)) return read_named_raw(path, *layout_from_name(path));
  const bool given_sidecar = detail::ends_with_icase(path, ".json");
  const std::string sidecar = given_sidecar ? path : path + ".json";
  const json j = read_sidecar(sidecar);

  std::string data_path = given_sidecar ? path.substr(0, path.size() - 5) : path;
  if (const json* v = key(j, "file")) {
    if (!v->is_string() || v->get<std::string>().empty())
      throw FormatError("must be a non-empty string", sidecar, "file");
    if (given_sidecar) data_path = detail::sibling_path(sidecar, v->get<std::string>());
  }

  AnyVolume vol;
  const json* dims = key(j, "dims");
  if (!dims) throw FormatError("required key is missing", sidecar, "dims");
  if (!dims->is_array() || dims->empty() || dims->size() > 3)
    throw FormatError("must be an array of 1 to 3 integers", sidecar, "dims");
  vol.grid.dims = {1, 1, 1};
  for (std::size_t i = 0; i < dims->size(); ++i) vol.grid.dims[i] = whole((*dims)[i], sidecar, "dims", 1);

  const json* dtype = key(j, "dtype");
  if (!dtype) throw FormatError("required key is missing", sidecar, "dtype");
  if (!dtype->is_string()) throw FormatError("must be a string", sidecar, "dtype");
  try {
    vol.dtype = parse_dtype(dtype->get<std::string>());
  } catch (const ArgumentError& e) {
    throw FormatError(e.message(), sidecar, "dtype");
  }

  bool big = false;
  if (const json* v = key(j, "endian")) {
    const std::string e = v->is_string() ? v->get<std::string>() : std::string();
    if (e != "little" && e != "big") throw FormatError("must be \"little\" or \"big\"", sidecar, "endian");
    big = e == "big";
  }
  if (const json* v = key(j, "components")) {
    const auto c = whole(*v, sidecar, "components", 1);
    if (c > INT_MAX) throw FormatError("is too large", sidecar, "components");
    vol.components = static_cast<int>(c);
  }
  if (const json* v = key(j, "spacing")) {
    vol.grid.spacing = vec3(*v, sidecar, "spacing");
    for (double s : vol.grid.spacing)
      if (s <= 0) throw FormatError("must be positive", sidecar, "spacing");
  }
  if (const json* v = key(j, "origin")) vol.grid.origin = vec3(*v, sidecar, "origin");
  if (const json* v = key(j, "direction")) {
    if (!v->is_array() || v->size() != 3) throw FormatError("must be 3 rows of 3 numbers", sidecar, "direction");
    for (std::size_t r = 0; r < 3; ++r) vol.grid.direction[r] = vec3((*v)[r], sidecar, "direction");
  }
  if (const json* v = key(j, "component_names")) {
    if (!v->is_array() || v->size() != static_cast<std::size_t>(vol.components))
      throw FormatError("must be an array of one string per component", sidecar, "component_names");
    for (const auto& n : *v) {
      if (!n.is_string()) throw FormatError("must hold strings", sidecar, "component_names");
      vol.component_names.push_back(n.get<std::string>());
    }
  }
  if (const json* v = key(j, "slope")) vol.slope = number(*v, sidecar, "slope");
  if (const json* v = key(j, "intercept")) vol.intercept = number(*v, sidecar, "intercept");
  const std::int64_t header_bytes = key(j, "header_bytes") ? whole(*key(j, "header_bytes"), sidecar, "header_bytes", 0) : 0;

  const std::size_t elem = dtype_size(vol.dtype);
  const std::uint64_t total =
      checked_byte_count(vol.grid.dims, static_cast<std::uint64_t>(vol.components), elem, sidecar, "dims", sizeof(float));
  File f(data_path, File::Mode::read, "file");
  const auto skip = static_cast<std::uint64_t>(header_bytes);
  const std::uint64_t have = f.size() > skip ? f.size() - skip : 0;
  if (have < total)
    throw FormatError("has " + std::to_string(have) + " bytes after header_bytes, dims, components and dtype need " +
                          std::to_string(total),
                      data_path, "data");
  vol.bytes.resize(static_cast<std::size_t>(total));
  f.seek(skip);
  f.read_exact(vol.bytes, "data");
  if (big != (std::endian::native == std::endian::big)) detail::swap_bytes(vol.bytes, elem);
  return vol;
}

void write_raw(const std::string& path, const AnyVolume& volume, bool big_endian) {
  detail::checked_volume_bytes(volume, path);
  const std::size_t elem = dtype_size(volume.dtype);
  const bool swap = big_endian != (std::endian::native == std::endian::big);
  {
    File out(path, File::Mode::write);
    if (swap && elem > 1) {
      // Swap a slab at a time: no second copy of the whole volume.
      std::vector<std::byte> buf;
      const std::size_t slab = (std::size_t{4} << 20) / elem * elem;
      for (std::size_t pos = 0; pos < volume.bytes.size(); pos += slab) {
        const std::size_t n = std::min(slab, volume.bytes.size() - pos);
        buf.assign(volume.bytes.begin() + static_cast<std::ptrdiff_t>(pos),
                   volume.bytes.begin() + static_cast<std::ptrdiff_t>(pos + n));
        detail::swap_bytes(buf, elem);
        out.write(buf.data(), n);
      }
    } else {
      out.write(volume.bytes.data(), volume.bytes.size());
    }
    out.close();
  }
  const Grid& g = volume.grid;
  json j;
  j["file"] = detail::file_name(path);
  j["dims"] = {g.dims[0], g.dims[1], g.dims[2]};
  j["dtype"] = std::string(dtype_name(volume.dtype));
  j["endian"] = big_endian ? "big" : "little";
  j["components"] = volume.components;
  j["spacing"] = {g.spacing[0], g.spacing[1], g.spacing[2]};
  j["origin"] = {g.origin[0], g.origin[1], g.origin[2]};
  j["direction"] = {{g.direction[0][0], g.direction[0][1], g.direction[0][2]},
                    {g.direction[1][0], g.direction[1][1], g.direction[1][2]},
                    {g.direction[2][0], g.direction[2][1], g.direction[2][2]}};
  j["header_bytes"] = 0;
  if (!volume.component_names.empty()) j["component_names"] = volume.component_names;
  if (volume.slope != 1.0) j["slope"] = volume.slope;
  if (volume.intercept != 0.0) j["intercept"] = volume.intercept;
  const std::string text = j.dump(2) + "\n";
  File side(path + ".json", File::Mode::write);
  side.write(text);
  side.close();
}

}  // namespace mvtf::io
