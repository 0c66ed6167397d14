// netCDF volumes through libnetcdf (Unidata, "The NetCDF Users Guide", and the CF
// Metadata Conventions 1.10 §2.5.1 "Missing data, valid and actual range" and §8.1
// "Packed data"). Values are read slab by slab (one z slice at a time) as double, so
// every stored type converts exactly and the temporary buffer stays one slice.
//
// Order of the CF rules, per voxel:  packed (stored) value
//     -> missing if equal to _FillValue / missing_value, or outside valid_min..valid_max
//     -> _Unsigned reinterpretation for signed integer types
//     -> physical = packed * scale_factor + add_offset  -> float32
#include "mvtf/io/netcdf.hpp"

#include <netcdf.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <mutex>
#include <sstream>

#include "mvtf/io/bytes_io.hpp"

namespace mvtf::io {

namespace {

// libnetcdf keeps global state (open-file table, HDF5 underneath) and is not thread-safe;
// the server opens datasets from several threads. Recursive: public readers call each other.
std::recursive_mutex& netcdf_mutex() {
  static std::recursive_mutex m;
  return m;
}

class NcFile {
 public:
  explicit NcFile(const std::string& path) : path_(path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw IoError("no such file", path);
    if (int rc = nc_open(path.c_str(), NC_NOWRITE, &id_); rc != NC_NOERR)
      throw FormatError(std::string("not a readable netCDF file: ") + nc_strerror(rc), path);
    refuse_minc();
  }
  ~NcFile() { nc_close(id_); }
  NcFile(const NcFile&) = delete;
  NcFile& operator=(const NcFile&) = delete;

  int id() const { return id_; }
  const std::string& path() const { return path_; }
  void check(int rc, const std::string& field) const {
    if (rc != NC_NOERR) throw FormatError(nc_strerror(rc), path_, field);
  }

 private:
  // MINC 1 is netCDF, but its voxel values are scaled slice by slice (image-min, image-max
  // and valid_range): read as plain netCDF they would be wrong without a word.
  void refuse_minc() {
    int varid = 0;
    if (nc_inq_varid(id_, "image-max", &varid) == NC_NOERR || nc_inq_varid(id_, "image-min", &varid) == NC_NOERR) {
      nc_close(id_);
      throw FormatError("is a MINC file, whose values are scaled slice by slice, which mvtf does not read; "
                        "convert it to NIfTI first (mnc2nii)",
                        path_, "image");
    }
  }

  std::string path_;
  int id_ = -1;
};

bool numeric_type(nc_type t) { return t >= NC_BYTE && t <= NC_UINT64 && t != NC_CHAR && t != NC_STRING; }

std::string var_name(const NcFile& f, int varid) {
  char name[NC_MAX_NAME + 1] = {};
  f.check(nc_inq_varname(f.id(), varid, name), "variable " + std::to_string(varid));
  return name;
}

std::string dim_name(const NcFile& f, int dimid) {
  char name[NC_MAX_NAME + 1] = {};
  f.check(nc_inq_dimname(f.id(), dimid, name), "dimension " + std::to_string(dimid));
  return name;
}

std::size_t dim_len(const NcFile& f, int dimid) {
  std::size_t n = 0;
  f.check(nc_inq_dimlen(f.id(), dimid, &n), "dimension " + dim_name(f, dimid));
  return n;
}

// A text attribute without its trailing NULs and blanks; empty if absent or not text.
std::string text_attribute(const NcFile& f, int varid, const char* name) {
  nc_type type{};
  std::size_t len = 0;
  if (nc_inq_att(f.id(), varid, name, &type, &len) != NC_NOERR || type != NC_CHAR) return {};
  std::string s(len, '\0');
  f.check(nc_get_att_text(f.id(), varid, name, s.data()), std::string("attribute ") + name);
  while (!s.empty() && (s.back() == '\0' || s.back() == ' ')) s.pop_back();
  return s;
}

// A numeric attribute's values; empty if absent. A text value where CF wants numbers is an
// error rather than something to skip: it would change which voxels are missing.
std::vector<double> numeric_attribute(const NcFile& f, int varid, const std::string& var, const char* name) {
  nc_type type{};
  std::size_t len = 0;
  if (nc_inq_att(f.id(), varid, name, &type, &len) != NC_NOERR) return {};
  const std::string field = var + ":" + name;
  if (!numeric_type(type)) throw FormatError("attribute must be numeric", f.path(), field);
  std::vector<double> v(len);
  f.check(nc_get_att_double(f.id(), varid, name, v.data()), field);
  return v;
}

struct Shape {
  bool volume = false;
  std::array<int, 3> dimids{};  // x, y, z (netCDF's last three, reversed)
  Index3 dims{0, 0, 0};
  int rank = 0;
};

Shape volume_shape(const NcFile& f, int varid) {
  Shape s;
  nc_type type{};
  int rank = 0;
  f.check(nc_inq_var(f.id(), varid, nullptr, &type, &rank, nullptr, nullptr), "variable " + var_name(f, varid));
  s.rank = rank;
  if (!numeric_type(type) || rank < 3) return s;
  std::vector<int> ids(static_cast<std::size_t>(rank));
  f.check(nc_inq_vardimid(f.id(), varid, ids.data()), "variable " + var_name(f, varid));
  for (int i = 0; i + 3 < rank; ++i)
    if (dim_len(f, ids[static_cast<std::size_t>(i)]) != 1) return s;
  for (int c = 0; c < 3; ++c) {
    s.dimids[static_cast<std::size_t>(c)] = ids[static_cast<std::size_t>(rank - 1 - c)];
    s.dims[static_cast<std::size_t>(c)] = static_cast<std::int64_t>(dim_len(f, s.dimids[static_cast<std::size_t>(c)]));
  }
  s.volume = s.dims[0] > 0 && s.dims[1] > 0 && s.dims[2] > 0;
  return s;
}

NetcdfVolumeInfo make_info(const NcFile& f, int varid, const Shape& s) {
  NetcdfVolumeInfo info;
  info.name = var_name(f, varid);
  info.long_name = text_attribute(f, varid, "long_name");
  info.units = text_attribute(f, varid, "units");
  info.dims = s.dims;
  for (int c = 0; c < 3; ++c) info.dimensions[static_cast<std::size_t>(c)] = dim_name(f, s.dimids[static_cast<std::size_t>(c)]);
  return info;
}

int find_variable(const NcFile& f, const std::string& variable) {
  int varid = -1;
  if (nc_inq_varid(f.id(), variable.c_str(), &varid) == NC_NOERR) return varid;
  std::string have;
  for (const auto& v : list_netcdf_volumes(f.path())) have += (have.empty() ? "" : ", ") + v.name;
  throw ArgumentError("no variable '" + variable + "' (volume variables: " + (have.empty() ? "none" : have) + ")",
                      f.path(), "variable");
}

// The coordinate variable of a dimension: 1D, numeric, same name as the dimension.
NetcdfAxis read_axis(const NcFile& f, int dimid) {
  NetcdfAxis axis;
  axis.dimension = dim_name(f, dimid);
  int varid = -1;
  if (nc_inq_varid(f.id(), axis.dimension.c_str(), &varid) != NC_NOERR) return axis;
  nc_type type{};
  int rank = 0, vdim = -1;
  f.check(nc_inq_var(f.id(), varid, nullptr, &type, &rank, nullptr, nullptr), "variable " + axis.dimension);
  if (rank != 1 || !numeric_type(type)) return axis;
  f.check(nc_inq_vardimid(f.id(), varid, &vdim), "variable " + axis.dimension);
  if (vdim != dimid) return axis;
  axis.values.resize(dim_len(f, dimid));
  f.check(nc_get_var_double(f.id(), varid, axis.values.data()), "variable " + axis.dimension);
  axis.units = text_attribute(f, varid, "units");
  if (axis.values.size() >= 2) {
    const double step = (axis.values.back() - axis.values.front()) / static_cast<double>(axis.values.size() - 1);
    for (std::size_t i = 1; i < axis.values.size(); ++i)
      if (std::abs(axis.values[i] - axis.values[i - 1] - step) > 1e-6 * std::max(std::abs(step), 1e-300))
        axis.uniform = false;
  }
  return axis;
}

void place_axis(const NetcdfAxis& axis, int c, Grid& g, const std::string& path) {
  const auto& v = axis.values;
  if (v.empty()) return;
  for (double x : v)
    if (!std::isfinite(x))
      throw FormatError("coordinate values must be finite", path, "variable " + axis.dimension);
  g.origin[static_cast<std::size_t>(c)] = v.front();
  if (v.size() < 2) return;
  const double step = (v.back() - v.front()) / static_cast<double>(v.size() - 1);
  if (step == 0) throw FormatError("first and last coordinate are equal", path, "variable " + axis.dimension);
  g.spacing[static_cast<std::size_t>(c)] = std::abs(step);
  g.direction[static_cast<std::size_t>(c)][static_cast<std::size_t>(c)] = step < 0 ? -1.0 : 1.0;
}

using detail::lower;

bool in_degrees(const NetcdfAxis& a) { return lower(a.units).starts_with("degree"); }
// Depth (a length) or pressure: both grow downwards in the ocean and the atmosphere.
bool is_vertical(const NetcdfAxis& a) {
  static const char* const units[] = {"m", "meter", "meters", "metre", "metres", "km", "dbar", "decibar", "pa",
                                      "hpa", "mbar", "millibar", "bar"};
  const std::string u = lower(a.units);
  for (const char* k : units)
    if (u == k) return true;
  return false;
}
}  // namespace

DisplayHint NetcdfVolume::display_hint() const {
  if (!in_degrees(axes[0]) || !in_degrees(axes[1]) || !is_vertical(axes[2])) return {};
  DisplayHint h{true, true, {}};
  const Grid& g = volume.grid;
  const auto degrees = [&](int c, const char* name, const char* unit) {
    const double sign = g.direction[static_cast<std::size_t>(c)][static_cast<std::size_t>(c)] < 0 ? -1 : 1;
    return AxisLabel{name, g.origin[static_cast<std::size_t>(c)], sign * g.spacing[static_cast<std::size_t>(c)], unit};
  };
  h.axes[0] = degrees(0, "longitude", "°E");
  h.axes[1] = degrees(1, "latitude", "°N");
  if (axes[2].uniform && !axes[2].values.empty())
    h.axes[2] = AxisLabel{"depth", g.origin[2], g.spacing[2], lower(axes[2].units).starts_with("m") ? "m" : axes[2].units};
  return h;
}

std::string NetcdfVolume::describe_axes() const {
  static const char* names[] = {"x", "y", "z"};
  std::ostringstream s;
  for (int c = 0; c < 3; ++c) {
    const NetcdfAxis& a = axes[static_cast<std::size_t>(c)];
    if (a.uniform || a.values.empty()) continue;
    if (s.tellp() > 0) s << "\n";
    s << names[c] << " (" << a.dimension << (a.units.empty() ? "" : ", " + a.units) << ") is non-uniform:";
    const std::size_t n = a.values.size();
    for (std::size_t i = 0; i < n; ++i) {
      if (n > 24 && i == 12) {
        s << " ...";
        i = n - 6;
      }
      s << " " << a.values[i];
    }
    s << " (" << n << " values); spacing is the mean step " << volume.grid.spacing[static_cast<std::size_t>(c)];
  }
  return s.str();
}

std::vector<NetcdfVolumeInfo> list_netcdf_volumes(const std::string& path) {
  const std::lock_guard lock(netcdf_mutex());
  NcFile f(path);
  int nvars = 0;
  f.check(nc_inq_nvars(f.id(), &nvars), "variables");
  std::vector<NetcdfVolumeInfo> out;
  for (int v = 0; v < nvars; ++v) {
    Shape s = volume_shape(f, v);
    if (s.volume) out.push_back(make_info(f, v, s));
  }
  return out;
}

NetcdfVolume read_netcdf_volume(const std::string& path, const std::string& variable) {
  const std::lock_guard lock(netcdf_mutex());
  NcFile f(path);
  const int varid = find_variable(f, variable);
  const Shape shape = volume_shape(f, varid);
  if (!shape.volume) {
    std::ostringstream dims;
    std::vector<int> ids(static_cast<std::size_t>(shape.rank));
    if (shape.rank > 0) f.check(nc_inq_vardimid(f.id(), varid, ids.data()), "variable " + variable);
    for (int id : ids) dims << (dims.tellp() > 0 ? ", " : "") << dim_name(f, id) << "=" << dim_len(f, id);
    throw ArgumentError("variable has dimensions (" + dims.str() +
                            "); a volume needs three non-empty dimensions (extra leading ones of length 1) "
                            "and a numeric type",
                        path, "variable " + variable);
  }

  NetcdfVolume out;
  out.info = make_info(f, varid, shape);
  out.volume.grid.dims = shape.dims;
  const std::uint64_t bytes = checked_byte_count(shape.dims, 1, sizeof(float), path, "variable " + variable, sizeof(float));
  out.volume.dtype = DType::f32;
  out.volume.component_names = {variable};
  for (int c = 0; c < 3; ++c) {
    out.axes[static_cast<std::size_t>(c)] = read_axis(f, shape.dimids[static_cast<std::size_t>(c)]);
    place_axis(out.axes[static_cast<std::size_t>(c)], c, out.volume.grid, path);
  }

  nc_type type{};
  f.check(nc_inq_vartype(f.id(), varid, &type), "variable " + variable);
  std::vector<double> missing = numeric_attribute(f, varid, variable, "missing_value");
  if (auto fill = numeric_attribute(f, varid, variable, "_FillValue"); !fill.empty()) {
    missing.push_back(fill.front());
  } else if (type != NC_BYTE && type != NC_UBYTE) {
    // The library's default fill marks never-written data (NUG "Fill Values"); the guide
    // advises against treating it as missing for bytes, whose every value is legitimate.
    int no_fill = 0;
    if (nc_inq_var_fill(f.id(), varid, &no_fill, nullptr) == NC_NOERR && !no_fill) {
      switch (type) {
        case NC_SHORT: missing.push_back(NC_FILL_SHORT); break;
        case NC_USHORT: missing.push_back(NC_FILL_USHORT); break;
        case NC_INT: missing.push_back(NC_FILL_INT); break;
        case NC_UINT: missing.push_back(NC_FILL_UINT); break;
        case NC_INT64: missing.push_back(static_cast<double>(NC_FILL_INT64)); break;
        case NC_UINT64: missing.push_back(static_cast<double>(NC_FILL_UINT64)); break;
        case NC_FLOAT: missing.push_back(static_cast<double>(NC_FILL_FLOAT)); break;
        case NC_DOUBLE: missing.push_back(NC_FILL_DOUBLE); break;
        default: break;
      }
    }
  }
  double valid_min = -std::numeric_limits<double>::infinity(), valid_max = -valid_min;
  if (auto r = numeric_attribute(f, varid, variable, "valid_range"); !r.empty()) {
    if (r.size() != 2) throw FormatError("valid_range must have two values", path, variable + ":valid_range");
    valid_min = r[0];
    valid_max = r[1];
  }
  if (auto r = numeric_attribute(f, varid, variable, "valid_min"); !r.empty()) valid_min = r[0];
  if (auto r = numeric_attribute(f, varid, variable, "valid_max"); !r.empty()) valid_max = r[0];
  const auto scale_v = numeric_attribute(f, varid, variable, "scale_factor");
  const auto offset_v = numeric_attribute(f, varid, variable, "add_offset");
  const double scale = scale_v.empty() ? 1.0 : scale_v[0];
  const double offset = offset_v.empty() ? 0.0 : offset_v[0];
  const bool is_unsigned = text_attribute(f, varid, "_Unsigned") == "true" &&
                           (type == NC_BYTE || type == NC_SHORT || type == NC_INT || type == NC_INT64);
  const double wrap = type == NC_BYTE ? 256.0 : type == NC_SHORT ? 65536.0 : type == NC_INT ? 4294967296.0 : 18446744073709551616.0;

  out.volume.bytes.resize(bytes);
  float* dst = out.volume.as<float>();
  const int rank = shape.rank;
  std::vector<std::size_t> start(static_cast<std::size_t>(rank), 0), count(static_cast<std::size_t>(rank), 1);
  const auto nx = static_cast<std::size_t>(shape.dims[0]), ny = static_cast<std::size_t>(shape.dims[1]);
  count[static_cast<std::size_t>(rank - 1)] = nx;
  count[static_cast<std::size_t>(rank - 2)] = ny;
  std::vector<double> slab(nx * ny);
  for (std::int64_t z = 0; z < shape.dims[2]; ++z) {
    start[static_cast<std::size_t>(rank - 3)] = static_cast<std::size_t>(z);
    f.check(nc_get_vara_double(f.id(), varid, start.data(), count.data(), slab.data()),
            "variable " + variable + " slice " + std::to_string(z));
    float* out_slice = dst + static_cast<std::size_t>(z) * nx * ny;
    for (std::size_t i = 0; i < slab.size(); ++i) {
      double v = slab[i];
      bool is_missing = std::isnan(v) || v < valid_min || v > valid_max;
      for (double m : missing) is_missing = is_missing || v == m;
      if (is_missing) {
        out_slice[i] = std::numeric_limits<float>::quiet_NaN();
        ++out.missing_count;
        continue;
      }
      if (is_unsigned && v < 0) v += wrap;
      out_slice[i] = static_cast<float>(v * scale + offset);
    }
  }
  return out;
}

AnyVolume read_netcdf(const std::string& path, const std::string& variable) {
  return read_netcdf_volume(path, variable).volume;
}

AnyVolume read_netcdf_all(const std::string& path) {
  const auto infos = list_netcdf_volumes(path);
  if (infos.empty()) throw FormatError("no 3D numeric variable in the file", path, "variables");
  std::vector<NetcdfVolume> parts;
  for (const auto& info : infos)
    if (info.dimensions == infos.front().dimensions) parts.push_back(read_netcdf_volume(path, info.name));
  if (parts.size() == 1) return std::move(parts.front().volume);
  std::vector<Volume<float>> floats;
  floats.reserve(parts.size());
  for (const auto& p : parts) floats.push_back(p.volume.to_float());
  std::vector<const Volume<float>*> ptrs;
  for (const auto& v : floats) ptrs.push_back(&v);
  AnyVolume all = interleave(ptrs);
  all.component_names.clear();
  for (const auto& p : parts) all.component_names.push_back(p.info.name);
  return all;
}

}  // namespace mvtf::io
