// Dataset manifests (mvtf's own JSON format, version 1; see dataset_io.hpp and
// docs/formats) and the dispatch from a file name to the reader of its format.
//
// Validation is strict: unknown keys, wrong JSON types, duplicate names, files that do not
// exist, components out of range and grids that differ are all errors naming the manifest
// and the offending field ("attributes[2].component"), because a manifest that half-loads
// would silently give a different dataset than its author meant.
#include "mvtf/io/dataset_io.hpp"
#include "mvtf/core/json_limit.hpp"

#include <algorithm>
#include <cmath>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "mvtf/io/bytes_io.hpp"
#include "mvtf/io/dicom.hpp"
#include "mvtf/io/metaimage.hpp"
#include "mvtf/io/netcdf.hpp"
#include "mvtf/io/vtk_image.hpp"
#include "mvtf/io/nifti.hpp"
#include "mvtf/io/nrrd.hpp"
#include "mvtf/io/raw.hpp"
#include "mvtf/io/read_guard.hpp"
#include "mvtf/io/segy.hpp"

namespace mvtf::io {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr int kManifestVersion = 1;

using detail::lower;

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

enum class Format { nrrd, nifti, nifti_gz, metaimage, dicom, raw, segy, netcdf, vti, pvti, vtk_legacy, manifest, unknown };

const char* format_name(Format f) {
  switch (f) {
    case Format::nrrd: return "NRRD";
    case Format::nifti: return "NIfTI";
    case Format::nifti_gz: return "gzip-compressed NIfTI";
    case Format::metaimage: return "MetaImage";
    case Format::dicom: return "DICOM";
    case Format::raw: return "raw + JSON sidecar";
    case Format::segy: return "SEG-Y";
    case Format::netcdf: return "netCDF";
    case Format::vti: return "VTK XML image data";
    case Format::pvti: return "parallel VTK XML image data";
    case Format::vtk_legacy: return "legacy VTK";
    case Format::manifest: return "dataset manifest";
    case Format::unknown: return "unknown";
  }
  return "unknown";
}

Format format_from_extension(const std::string& path) {
  const std::string p = lower(path);
  if (ends_with(p, ".nrrd") || ends_with(p, ".nhdr")) return Format::nrrd;
  if (ends_with(p, ".nii.gz")) return Format::nifti_gz;
  if (ends_with(p, ".nii")) return Format::nifti;
  if (ends_with(p, ".mha") || ends_with(p, ".mhd")) return Format::metaimage;
  if (ends_with(p, ".dcm") || ends_with(p, ".dicom")) return Format::dicom;
  if (ends_with(p, ".sgy") || ends_with(p, ".segy")) return Format::segy;
  if (ends_with(p, ".nc") || ends_with(p, ".cdf") || ends_with(p, ".nc4")) return Format::netcdf;
  if (ends_with(p, ".vti")) return Format::vti;
  if (ends_with(p, ".pvti")) return Format::pvti;
  if (ends_with(p, ".vtk")) return Format::vtk_legacy;
  if (ends_with(p, ".json")) return Format::raw;  // or a manifest; told apart by content
  if (ends_with(p, ".raw") && (fs::exists(path + ".json") || raw_read_by_name(path))) return Format::raw;
  return Format::unknown;
}

// The first bytes of a file, as many as there are up to n.
std::string head(const std::string& path, std::size_t n) {
  ReadGuard::check(path);
  std::ifstream in(path, std::ios::binary);
  std::string s(n, '\0');
  in.read(s.data(), static_cast<std::streamsize>(n));
  s.resize(static_cast<std::size_t>(in.gcount()));
  return s;
}

// What the content says the file is; unknown when there is no magic to go by (SEG-Y,
// raw data).
Format format_from_magic(const std::string& path) {
  const std::string h = head(path, 348);
  if (h.rfind("NRRD", 0) == 0) return Format::nrrd;
  if (h.size() >= 132 && h.compare(128, 4, "DICM") == 0) return Format::dicom;
  if (h.rfind("CDF\x01", 0) == 0 || h.rfind("CDF\x02", 0) == 0 || h.rfind("CDF\x05", 0) == 0 ||
      h.rfind("\x89HDF\r\n\x1a\n", 0) == 0)
    return Format::netcdf;
  if (h.rfind("# vtk DataFile", 0) == 0) return Format::vtk_legacy;
  if (h.size() >= 2 && static_cast<unsigned char>(h[0]) == 0x1f && static_cast<unsigned char>(h[1]) == 0x8b)
    return Format::nifti_gz;
  if (h.size() >= 348 && (h.compare(344, 4, std::string("n+1\0", 4)) == 0)) return Format::nifti;
  const auto first = h.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && h[first] == '{') return Format::raw;
  if (first != std::string::npos && (h.compare(first, 5, "<?xml") == 0 || h.compare(first, 8, "<VTKFile") == 0)) {
    if (h.find("\"PImageData\"") != std::string::npos) return Format::pvti;
    if (h.find("\"ImageData\"") != std::string::npos) return Format::vti;
  }
  return Format::unknown;
}

// Formats whose files hold several named volumes, one picked by a manifest's "variable".
bool takes_variable(Format f) {
  return f == Format::netcdf || f == Format::vti || f == Format::pvti || f == Format::vtk_legacy;
}

void require_file(const std::string& path, const std::string& manifest = {}, const std::string& field = {}) {
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) return;
  if (manifest.empty()) throw IoError(fs::exists(path, ec) ? "not a regular file" : "no such file", path);
  throw IoError("file '" + path + "' does not exist", manifest, field);
}

json parse_json_file(const std::string& path) {
  ReadGuard::check(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open file", path);
  try {
    return json::parse(in, json_depth_limit(path, "json"));
  } catch (const json::exception& e) {  // a syntax error, or a number out of range (406)
    throw FormatError(std::string("invalid JSON: ") + e.what(), path, "json");
  }
}

std::string stem_of(const std::string& path) {
  std::string name = detail::file_name(path);
  for (const char* ext : {".nii.gz", ".nrrd", ".nhdr", ".nii", ".mha", ".mhd", ".dcm", ".dicom", ".sgy", ".segy", ".nc", ".cdf", ".nc4", ".pvti", ".vti", ".vtk", ".json", ".raw"})
    if (ends_with(lower(name), ext)) {
      name.resize(name.size() - std::strlen(ext));
      if (std::string(ext) == ".json" && ends_with(lower(name), ".raw")) name.resize(name.size() - 4);
      break;
    }
  // bonsai_256x256x256_uint8.raw is "bonsai": the rest is its layout.
  if (raw_read_by_name(path)) name.resize(name.rfind('_', name.rfind('_') - 1));
  return name;
}

std::string describe_grid(const Grid& g) {
  std::ostringstream s;
  s << g.describe() << " origin " << g.origin[0] << "," << g.origin[1] << "," << g.origin[2];
  if (g.direction != kIdentity3) {
    s << " directions";
    for (int c = 0; c < 3; ++c)
      s << " (" << g.direction[0][c] << "," << g.direction[1][c] << "," << g.direction[2][c] << ")";
  }
  return s.str();
}

// A volume and what its reader knows beyond the voxels (for the dataset description).
struct Loaded {
  AnyVolume volume;
  std::string note;
  DisplayHint display;
};

std::string segy_note(const std::string& path, const SegyCube& c) {
  std::ostringstream s;
  s << fs::path(path).filename().string() << ": SEG-Y format " << c.format << (c.little_endian ? " little-endian" : "")
    << ", x = inlines " << c.inlines.front() << ".." << c.inlines.back() << ", y = crosslines "
    << c.crosslines.front() << ".." << c.crosslines.back() << ", z = time " << c.first_sample_ms << " ms + "
    << c.sample_interval_ms << " ms steps";
  if (c.has_coordinates)
    s << "; bins " << c.samples.grid().spacing[0] << " x " << c.samples.grid().spacing[1] << " (CDP units), trace ("
      << c.inlines.front() << ", " << c.crosslines.front() << ") at CDP (" << c.cdp_origin[0] << ", " << c.cdp_origin[1]
      << ")";
  return s.str();
}

// The survey's own numbering: line numbers (regular: read_segy refuses other grids) and time.
std::array<AxisLabel, 3> segy_axes(const SegyCube& c) {
  const auto step = [](const std::vector<int>& v) { return v.size() > 1 ? static_cast<double>(v[1] - v[0]) : 1.0; };
  return {AxisLabel{"inline", static_cast<double>(c.inlines.front()), step(c.inlines), ""},
          AxisLabel{"crossline", static_cast<double>(c.crosslines.front()), step(c.crosslines), ""},
          AxisLabel{"time", c.first_sample_ms, c.sample_interval_ms, "ms"}};
}

Loaded load_dicom(const std::string& path, const std::string& series) {
  DicomVolume d = read_dicom(path, series);
  Loaded out;
  out.note = detail::file_name(path) + ": DICOM series " + d.series.uid +
             (d.series.modality.empty() ? "" : ", " + d.series.modality) +
             (d.series.description.empty() ? "" : " \"" + d.series.description + "\"") + ", " +
             std::to_string(d.series.files.size()) + " file" + (d.series.files.size() == 1 ? "" : "s") +
             "; patient frame (LPS)";
  out.volume = std::move(d.volume);
  return out;
}

Loaded load_any(const std::string& path, const std::string& variable, const std::string& series) {
  ReadGuard::check(path);
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    if (!variable.empty()) throw ArgumentError("'variable' applies to netCDF and VTK files only", path, "variable");
    return load_dicom(path, series);
  }
  require_file(path);
  Format ext = format_from_extension(path);
  const Format magic = format_from_magic(path);
  if (ext == Format::unknown) ext = magic;
  if (ext == Format::unknown)
    throw ArgumentError("unknown volume format (use .nrrd .nhdr .nii .nii.gz .mha .mhd .dcm .sgy .segy .nc .cdf .vti .pvti .vtk, a DICOM "
                        "folder, a raw file with a .json sidecar or named NAME_XxYxZ_TYPE.raw)",
                        path, "format");
  // Formats with a magic number must show it; SEG-Y and raw data have none.
  const bool has_magic = ext == Format::nrrd || ext == Format::netcdf || ext == Format::nifti_gz || ext == Format::vti ||
                         ext == Format::pvti || ext == Format::vtk_legacy;
  if (has_magic && magic != ext)
    throw FormatError(std::string("file name says ") + format_name(ext) + " but the content does not start like one" +
                          (magic != Format::unknown ? std::string(" (it looks like ") + format_name(magic) + ")" : ""),
                      path, "magic");
  if (!variable.empty() && !takes_variable(ext))
    throw ArgumentError("'variable' applies to netCDF and VTK files only", path, "variable");
  if (!series.empty() && ext != Format::dicom)
    throw ArgumentError("'series' applies to DICOM folders and files only", path, "series");
  if (ext == Format::dicom) return load_dicom(path, series);
  Loaded out;
  switch (ext) {
    case Format::nrrd: out.volume = read_nrrd(path); break;
    case Format::nifti:
    case Format::nifti_gz: out.volume = read_nifti(path); break;
    case Format::metaimage: out.volume = read_metaimage(path); break;
    case Format::raw:
      out.volume = read_raw(path);
      if (raw_read_by_name(path))
        out.note = fs::path(path).filename().string() + ": dims and type from its name, spacing 1 (no .raw.json sidecar)";
      break;
    case Format::segy: {
      SegyCube c = read_segy(path);
      out.note = segy_note(path, c);
      out.volume = to_any(c.samples);
      out.volume.component_names = {"amplitude"};  // what a trace holds, as every seismic tool names it
      out.display = {true, true, segy_axes(c)};  // metres x milliseconds, time down
      break;
    }
    case Format::netcdf: {
      if (variable.empty()) {
        out.volume = read_netcdf_all(path);
        for (const auto& name : out.volume.component_names) {
          const NetcdfVolume v = read_netcdf_volume(path, name);
          out.display = v.display_hint();
          const std::string axes = v.describe_axes();
          if (!axes.empty()) {
            out.note = fs::path(path).filename().string() + ": " + axes;
            break;
          }
        }
      } else {
        NetcdfVolume v = read_netcdf_volume(path, variable);
        const std::string axes = v.describe_axes();
        if (!axes.empty()) out.note = fs::path(path).filename().string() + ": " + axes;
        out.display = v.display_hint();
        out.volume = std::move(v.volume);
      }
      break;
    }
    case Format::vti:
    case Format::pvti:
    case Format::vtk_legacy: {
      bool cells = false;
      out.volume = ext == Format::vti    ? read_vti(path, variable, &cells)
                   : ext == Format::pvti ? read_pvti(path, variable, &cells)
                                         : read_vtk_legacy(path, variable, &cells);
      if (cells) out.note = fs::path(path).filename().string() + ": cell data, one voxel per cell centre";
      break;
    }
    default: throw ArgumentError("unknown volume format", path, "format");
  }
  return out;
}

// ---- manifest validation ----

const char* json_type(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: return "an integer";
    case json::value_t::number_float: return "a number";
    default: return "something else";
  }
}

class Reader {
 public:
  explicit Reader(std::string manifest) : manifest_(std::move(manifest)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& message) const {
    throw FormatError(message, manifest_, field);
  }
  void keys(const json& obj, const std::string& where, std::initializer_list<const char*> allowed) const {
    for (const auto& [key, value] : obj.items()) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || key == a;
      if (!ok) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(where.empty() ? key : where + "." + key, "unknown key (allowed: " + list + ")");
      }
    }
  }
  const json* get(const json& obj, const char* key, const std::string& where, bool required) const {
    auto it = obj.find(key);
    if (it == obj.end()) {
      if (required) fail(where.empty() ? key : where + "." + key, "missing required key");
      return nullptr;
    }
    return &*it;
  }
  std::optional<std::string> string(const json& obj, const char* key, const std::string& where, bool required) const {
    const json* v = get(obj, key, where, required);
    if (!v) return std::nullopt;
    if (!v->is_string()) fail(field(where, key), std::string("must be a string, not ") + json_type(*v));
    std::string text = v->get<std::string>();
    // JSON allows "\u0000"; the file system would cut the name there and open another file.
    if (text.find('\0') != std::string::npos) fail(field(where, key), "must not hold a NUL character");
    return text;
  }
  std::optional<std::int64_t> integer(const json& obj, const char* key, const std::string& where, bool required) const {
    const json* v = get(obj, key, where, required);
    if (!v) return std::nullopt;
    if (!v->is_number_integer()) fail(field(where, key), std::string("must be an integer, not ") + json_type(*v));
    return v->get<std::int64_t>();
  }
  static std::string field(const std::string& where, const char* key) { return where.empty() ? key : where + "." + key; }
  const std::string& manifest() const { return manifest_; }

 private:
  std::string manifest_;
};

std::string resolve(const std::string& manifest, const std::string& file) {
  const fs::path p(file);
  if (p.is_absolute()) return p.string();
  return (fs::path(manifest).parent_path() / p).lexically_normal().string();
}

void apply_label_names(const Reader& r, const json& names, LabelVolume& labels) {
  if (!names.is_object()) r.fail("labels.names", std::string("must be an object, not ") + json_type(names));
  for (const auto& [key, entry] : names.items()) {
    const std::string where = "labels.names." + key;
    std::size_t used = 0;
    long id = -1;
    try {
      id = std::stol(key, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != key.size() || id < 1 || id > 65535) r.fail(where, "label id must be an integer 1..65535");
    if (!entry.is_object()) r.fail(where, std::string("must be an object, not ") + json_type(entry));
    r.keys(entry, where, {"name", "color"});
    LabelInfo info;
    info.id = static_cast<Label>(id);
    info.name = *r.string(entry, "name", where, true);
    info.color = default_label_color(info.id);
    if (const json* c = r.get(entry, "color", where, false)) {
      if (!c->is_array() || c->size() != 3) r.fail(where + ".color", "must be an array of three integers 0..255");
      for (std::size_t i = 0; i < 3; ++i) {
        if (!(*c)[i].is_number_integer() || (*c)[i].get<int>() < 0 || (*c)[i].get<int>() > 255)
          r.fail(where + ".color", "must be an array of three integers 0..255");
        info.color[i] = static_cast<std::uint8_t>((*c)[i].get<int>());
      }
    }
    labels.set_info(std::move(info));
  }
}

// "base" for a single component, "base_C" for component C of several.
std::string numbered(std::string base, int c, int components) {
  if (components > 1) base.append("_").append(std::to_string(c));
  return base;
}

void append_note(std::string& description, const std::string& note) {
  if (note.empty() || description.find(note) != std::string::npos) return;
  if (!description.empty()) description += "\n";
  description += note;
}

Dataset open_manifest(const std::string& manifest, const json& root) {
  const Reader r(manifest);
  if (!root.is_object()) r.fail("", std::string("manifest must be a JSON object, not ") + json_type(root));
  const json* version = r.get(root, "mvtf_dataset", "", true);
  if (!version->is_number_integer())
    r.fail("mvtf_dataset", std::string("must be the integer format version, not ") + json_type(*version));
  if (version->get<std::int64_t>() != kManifestVersion)
    r.fail("mvtf_dataset", "unsupported manifest version " + version->dump() + " (this build reads version " +
                               std::to_string(kManifestVersion) + ")");
  r.keys(root, "", {"mvtf_dataset", "name", "description", "attributes", "context", "labels", "display"});

  Dataset d;
  d.name = r.string(root, "name", "", false).value_or(fs::absolute(manifest).parent_path().filename().string());
  d.description = r.string(root, "description", "", false).value_or("");

  const json* attrs = r.get(root, "attributes", "", true);
  if (!attrs->is_array()) r.fail("attributes", std::string("must be an array, not ") + json_type(*attrs));
  if (attrs->empty()) r.fail("attributes", "must list at least one attribute");

  std::map<std::string, Loaded> cache;  // one read per (file, variable)
  std::map<std::string, std::size_t> names;
  std::string first_name;
  for (std::size_t i = 0; i < attrs->size(); ++i) {
    const std::string where = "attributes[" + std::to_string(i) + "]";
    const json& a = (*attrs)[i];
    if (!a.is_object()) r.fail(where, std::string("must be an object, not ") + json_type(a));
    r.keys(a, where, {"name", "file", "component", "variable", "series"});
    const std::string file = *r.string(a, "file", where, true);
    const std::string variable = r.string(a, "variable", where, false).value_or("");
    const std::string series = r.string(a, "series", where, false).value_or("");
    const auto component = r.integer(a, "component", where, false);
    const std::string path = resolve(manifest, file);
    std::error_code ec;
    const bool folder = fs::is_directory(path, ec);  // a DICOM series
    if (!folder) require_file(path, manifest, where + ".file");
    if (!variable.empty() && (folder || (!takes_variable(format_from_extension(path)) &&
                                         !takes_variable(format_from_magic(path)))))
      r.fail(where + ".variable", "'variable' applies to netCDF and VTK files only, and '" + file + "' is neither");
    if (!series.empty() && !folder && format_from_extension(path) != Format::dicom &&
        format_from_magic(path) != Format::dicom)
      r.fail(where + ".series", "'series' applies to DICOM folders and files only, and '" + file + "' is neither");
    const std::string key = path + '\n' + variable + '\n' + series;
    auto it = cache.find(key);
    if (it == cache.end()) it = cache.emplace(key, load_any(path, variable, series)).first;
    const Loaded& loaded = it->second;
    const AnyVolume& v = loaded.volume;
    const int c = static_cast<int>(component.value_or(0));
    if (component && (*component < 0 || *component >= v.components))
      r.fail(where + ".component", "component " + std::to_string(*component) + " is out of range: '" + file + "' has " +
                                       std::to_string(v.components) + " component" + (v.components == 1 ? "" : "s"));
    std::string name;
    if (auto n = r.string(a, "name", where, false)) {
      name = *n;
    } else if (static_cast<std::size_t>(c) < v.component_names.size() && !v.component_names[static_cast<std::size_t>(c)].empty()) {
      name = v.component_names[static_cast<std::size_t>(c)];
    } else {
      name = numbered(stem_of(file), c, v.components);
    }
    if (name.empty()) r.fail(where + ".name", "must not be empty");
    if (auto dup = names.find(name); dup != names.end())
      r.fail(where + ".name", "duplicate attribute name '" + name + "' (also attributes[" + std::to_string(dup->second) + "])");
    names.emplace(name, i);
    if (!d.attributes.empty() && !v.grid.same_as(d.attributes.grid()))
      r.fail(where, "grid of '" + file + "' (" + describe_grid(v.grid) + ") differs from the grid of attribute '" +
                        first_name + "' (" + describe_grid(d.attributes.grid()) + ")");
    if (d.attributes.empty()) {
      first_name = name;
      d.display = loaded.display;  // what the first file's reader knows, unless "display" says
    }
    d.attributes.add(name, v.to_float(c));
    append_note(d.description, loaded.note);
  }

  if (const json* display = r.get(root, "display", "", false)) {
    if (!display->is_object()) r.fail("display", std::string("must be an object, not ") + json_type(*display));
    r.keys(*display, "display", {"geometry", "z_down", "axes"});
    if (auto g = r.string(*display, "geometry", "display", false)) {
      if (*g != "physical" && *g != "index") r.fail("display.geometry", "must be \"physical\" or \"index\", not '" + *g + "'");
      d.display.index_geometry = *g == "index";
    }
    if (const json* down = r.get(*display, "z_down", "display", false)) {
      if (!down->is_boolean()) r.fail("display.z_down", std::string("must be true or false, not ") + json_type(*down));
      d.display.z_down = down->get<bool>();
    }
    if (const json* axes = r.get(*display, "axes", "display", false)) {
      if (!axes->is_array() || axes->size() != 3) r.fail("display.axes", "must be an array of 3 axis labels (x, y, z)");
      for (std::size_t i = 0; i < 3; ++i) {
        const json& a = (*axes)[i];
        const std::string where = "display.axes[" + std::to_string(i) + "]";
        if (!a.is_object()) r.fail(where, std::string("must be an object, not ") + json_type(a));
        r.keys(a, where, {"name", "first", "step", "unit"});
        AxisLabel& l = d.display.axes[i];
        l.name = r.string(a, "name", where, false).value_or("");
        l.unit = r.string(a, "unit", where, false).value_or("");
        for (const auto& [key, value] : {std::pair{"first", &l.first}, std::pair{"step", &l.step}})
          if (const json* n = r.get(a, key, where, false)) {
            if (!n->is_number() || !std::isfinite(n->get<double>())) r.fail(where + "." + key, "must be a finite number");
            *value = n->get<double>();
          }
      }
    }
  }

  if (auto context = r.string(root, "context", "", false)) {
    if (!d.attributes.find(*context)) {
      std::string have;
      for (const auto& n : d.attributes.names()) have += (have.empty() ? "" : ", ") + n;
      r.fail("context", "'" + *context + "' is not an attribute of the dataset (have: " + have + ")");
    }
    d.attributes.set_context(*context);
  }

  if (const json* labels = r.get(root, "labels", "", false)) {
    if (!labels->is_object()) r.fail("labels", std::string("must be an object, not ") + json_type(*labels));
    r.keys(*labels, "labels", {"file", "names"});
    const std::string file = *r.string(*labels, "file", "labels", true);
    const std::string path = resolve(manifest, file);
    require_file(path, manifest, "labels.file");
    LabelVolume lv = read_labels(path);
    if (!lv.grid().same_as(d.attributes.grid()))
      r.fail("labels.file", "grid of '" + file + "' (" + describe_grid(lv.grid()) + ") differs from the grid of attribute '" +
                                first_name + "' (" + describe_grid(d.attributes.grid()) + ")");
    if (const json* n = r.get(*labels, "names", "labels", false)) apply_label_names(r, *n, lv);
    d.labels = std::move(lv);
  }
  return d;
}

bool is_manifest(const json& j) { return j.is_object() && j.contains("mvtf_dataset"); }

Dataset open_single_volume(const std::string& path) {
  Loaded loaded = load_any(path, {}, {});
  Dataset d;
  d.name = stem_of(path);
  d.description = loaded.note;
  d.display = loaded.display;
  const AnyVolume& v = loaded.volume;
  for (int c = 0; c < v.components; ++c) {
    std::string name = static_cast<std::size_t>(c) < v.component_names.size() ? v.component_names[static_cast<std::size_t>(c)] : "";
    if (name.empty() || d.attributes.find(name)) name = numbered(d.name, c, v.components);
    d.attributes.add(name, v.to_float(c));
  }
  return d;
}

// A file name for an attribute: its name with anything unsafe for file systems replaced.
std::string file_name_for(const std::string& name, std::set<std::string>& used) {
  std::string s;
  for (unsigned char ch : name) s += (std::isalnum(ch) || ch == '-' || ch == '_' || ch == '.') ? static_cast<char>(ch) : '_';
  if (s.empty() || s.front() == '.') s = "attribute" + s;
  std::string candidate = s + ".nrrd";
  for (int k = 2; used.count(lower(candidate)) || lower(candidate) == "labels.nrrd"; ++k)
    candidate = s + "_" + std::to_string(k) + ".nrrd";
  used.insert(lower(candidate));
  return candidate;
}

}  // namespace

AnyVolume read_volume(const std::string& path) {
  const Format f = format_from_extension(path) == Format::unknown ? format_from_magic(path) : format_from_extension(path);
  if (f == Format::raw && ends_with(lower(path), ".json")) {
    require_file(path);
    if (is_manifest(parse_json_file(path)))
      throw ArgumentError("this is a dataset manifest, not a volume file; open it as a dataset", path, "format");
  }
  return load_any(path, {}, {}).volume;
}

void write_volume(const std::string& path, const AnyVolume& volume, const VolumeWriteOptions& options) {
  const std::string p = lower(path);
  if (ends_with(p, ".nrrd") || ends_with(p, ".nhdr")) {
    NrrdWriteOptions o;
    o.gzip = options.compress;
    o.detached = ends_with(p, ".nhdr");
    write_nrrd(path, volume, o);
  } else if (ends_with(p, ".nii") || ends_with(p, ".nii.gz")) {
    write_nifti(path, volume);
  } else if (ends_with(p, ".mha") || ends_with(p, ".mhd")) {
    MetaImageWriteOptions o;
    o.compress = options.compress;
    write_metaimage(path, volume, o);
  } else if (ends_with(p, ".vti")) {
    VtiWriteOptions o;
    o.compress = options.compress;
    write_vti(path, volume, o);
  } else if (ends_with(p, ".raw")) {
    write_raw(path, volume, options.big_endian);
  } else {
    throw ArgumentError("unknown output format (use .nrrd, .nhdr, .nii, .nii.gz, .mha, .mhd, .vti or .raw)", path, "path");
  }
}

Dataset open_dataset(const std::string& path) {
  ReadGuard::check(path);
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    const std::string manifest = (fs::path(path) / "manifest.json").string();
    if (fs::is_regular_file(manifest, ec)) return open_manifest(manifest, parse_json_file(manifest));
    // Otherwise a DICOM series: the reader scans the folder once (and says when it holds none).
    try {
      return open_single_volume(path);
    } catch (const FormatError& e) {
      // Not a dataset folder: what the user chose, not a failure to read (a server answers 400).
      if (e.field() == "series") throw FormatError("folder has neither a manifest.json nor DICOM images", path);
      throw;
    }
  }
  require_file(path);
  if (ends_with(lower(path), ".json")) {
    const json root = parse_json_file(path);
    if (is_manifest(root)) return open_manifest(path, root);
    if (!root.is_object() || !root.contains("dims"))
      throw FormatError("neither a dataset manifest (no \"mvtf_dataset\" key) nor a raw-volume sidecar (no \"dims\")",
                        path, "mvtf_dataset");
  }
  return open_single_volume(path);
}

json display_axes_json(const DisplayHint& hint) {
  json axes = json::array();
  for (const AxisLabel& a : hint.axes) axes.push_back({{"name", a.name}, {"first", a.first}, {"step", a.step}, {"unit", a.unit}});
  return axes;
}

void save_dataset(const Dataset& dataset, const std::string& dir) {
  if (dataset.attributes.empty()) throw ArgumentError("dataset has no attributes to save", dir, "attributes");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError("cannot create folder: " + ec.message(), dir);

  // Key order as a person would write it (version first), not alphabetical.
  using ordered = nlohmann::ordered_json;
  ordered manifest = {{"mvtf_dataset", kManifestVersion}, {"name", dataset.name}};
  if (!dataset.description.empty()) manifest["description"] = dataset.description;
  ordered attrs = ordered::array();
  std::set<std::string> used;
  for (const Attribute& a : dataset.attributes.attributes()) {
    const std::string file = file_name_for(a.name, used);
    AnyVolume v = to_any(*a.volume);
    v.component_names = {a.name};
    write_nrrd((fs::path(dir) / file).string(), v);
    attrs.push_back({{"name", a.name}, {"file", file}});
  }
  manifest["attributes"] = attrs;
  manifest["context"] = dataset.attributes.at(dataset.attributes.context_index()).name;
  if (dataset.display != DisplayHint{}) {
    manifest["display"] = {{"geometry", dataset.display.index_geometry ? "index" : "physical"},
                           {"z_down", dataset.display.z_down}};
    if (dataset.display.axes != std::array<AxisLabel, 3>{}) manifest["display"]["axes"] = display_axes_json(dataset.display);
  }
  if (dataset.labels) {
    if (!dataset.labels->grid().same_as(dataset.attributes.grid()))
      throw ArgumentError("label grid " + describe_grid(dataset.labels->grid()) + " differs from the attribute grid " +
                              describe_grid(dataset.attributes.grid()),
                          dir, "labels");
    write_labels((fs::path(dir) / "labels.nrrd").string(), *dataset.labels);
    ordered names = ordered::object();
    for (const LabelInfo& info : dataset.labels->infos())
      names[std::to_string(info.id)] = {{"name", info.name}, {"color", {info.color[0], info.color[1], info.color[2]}}};
    manifest["labels"] = {{"file", "labels.nrrd"}, {"names", names}};
  }
  // Written last and renamed into place, so a failed save never leaves a manifest that
  // points at files that are missing or half written.
  const fs::path final_path = fs::path(dir) / "manifest.json";
  const fs::path tmp_path = fs::path(dir) / "manifest.json.tmp";
  WriteGuard::check(tmp_path.string());
  WriteGuard::check(final_path.string());
  {
    std::ofstream out(tmp_path, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError("cannot create file", tmp_path.string());
    out << manifest.dump(2) << "\n";
    out.close();
    if (!out) throw IoError("write failed (disk full?)", tmp_path.string());
  }
  fs::rename(tmp_path, final_path, ec);
  if (ec) throw IoError("cannot rename into place: " + ec.message(), final_path.string());
}

}  // namespace mvtf::io
