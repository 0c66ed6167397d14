// Legacy VTK files (VTK's "Simple Legacy Formats", as vtkDataReader reads them): a text
// header, then keyword sections whose values are text (ASCII) or big-endian binary that
// starts after the newline ending the keyword's line.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string_view>
#include <type_traits>

#include "mvtf/core/error.hpp"
#include "mvtf/io/bytes_io.hpp"
#include "mvtf/io/vtk_arrays.hpp"
#include "mvtf/io/vtk_image.hpp"

namespace mvtf::io {

namespace {

using detail::File;
using detail::printable;

// Type names vtkDataWriter writes. "long" is 8 bytes as on the LP64 systems VTK runs on.
const std::pair<const char*, DType> kLegacyTypes[] = {
    {"unsigned_char", DType::u8}, {"char", DType::i8},           {"signed_char", DType::i8},
    {"unsigned_short", DType::u16}, {"short", DType::i16},       {"unsigned_int", DType::u32},
    {"int", DType::i32},          {"unsigned_long", DType::u64}, {"long", DType::i64},
    {"vtktypeuint64", DType::u64}, {"vtktypeint64", DType::i64}, {"vtkIdType", DType::i64},
    {"float", DType::f32},        {"double", DType::f64}};

struct Array {
  VtkArrayInfo info;
  std::size_t begin = 0;  // first byte (binary) or first character (ASCII) of the values
  std::int64_t tuples = 0;
  bool unit_floats = false;  // ASCII COLOR_SCALARS: 0..1 for bytes 0..255
};

class Reader {
 public:
  Reader(const std::string& path, const std::string& bytes) : path_(path), s_(bytes) {}

  [[noreturn]] void bad(const std::string& what, const std::string& field) const { throw FormatError(what, path_, field); }

  bool at_end() {
    skip_space();
    return eof();
  }
  bool eof() const { return pos_ >= s_.size(); }
  // The next whitespace-separated word of the header.
  std::string word(const char* what) {
    skip_space();
    if (pos_ >= s_.size()) bad(std::string("the file ends where ") + what + " should be", what);
    const std::size_t b = pos_;
    while (pos_ < s_.size() && !space(s_[pos_])) ++pos_;
    return s_.substr(b, pos_ - b);
  }
  std::int64_t integer(const char* what, std::int64_t lo, std::int64_t hi) {
    const std::string w = word(what);
    const auto v = detail::parse_int(w);
    if (!v || *v < lo || *v > hi)
      bad("\"" + printable(w) + "\" is not a whole number " + std::to_string(lo) + "-" + std::to_string(hi), what);
    return *v;
  }
  double number(const char* what) {
    const std::string w = word(what);
    double v = 0;
    const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
    if (ec != std::errc() || end != w.data() + w.size() || !std::isfinite(v))
      bad("\"" + printable(w) + "\" is not a number", what);
    return v;
  }
  std::string line() {  // the rest of the current line
    const std::size_t e = s_.find('\n', pos_);
    std::string l = s_.substr(pos_, e == std::string::npos ? std::string::npos : e - pos_);
    pos_ = e == std::string::npos ? s_.size() : e + 1;
    if (!l.empty() && l.back() == '\r') l.pop_back();
    return l;
  }
  DType type(const std::string& field) {
    const std::string w = word(field.c_str());
    for (const auto& [n, d] : kLegacyTypes)
      if (w == n) return d;
    bad("type \"" + printable(w) + "\" is not a number type mvtf reads (unsigned_char to double)", field);
  }
  // Skips `count` values: binary data starts after the keyword line's newline; ASCII values
  // are words.
  std::size_t skip_values(std::uint64_t count, DType t, const std::string& field) {
    if (binary_) {
      line();  // the rest of the keyword line
      const std::size_t b = pos_;
      const std::uint64_t bytes = count * dtype_size(t);
      if (bytes > s_.size() - b)
        bad("binary data ends after " + std::to_string(s_.size() - b) + " of " + std::to_string(bytes) + " bytes", field);
      pos_ = b + bytes;
      return b;
    }
    skip_space();
    const std::size_t b = pos_;
    for (std::uint64_t i = 0; i < count; ++i) word(field.c_str());
    return b;
  }
  void set_binary(bool b) { binary_ = b; }
  bool binary() const { return binary_; }
  void seek(std::size_t pos) { pos_ = pos; }

 private:
  static bool space(char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t'; }
  void skip_space() {
    while (pos_ < s_.size() && space(s_[pos_])) ++pos_;
  }
  const std::string& path_;
  const std::string& s_;
  std::size_t pos_ = 0;
  bool binary_ = false;
};

struct Parsed {
  std::string path, bytes;  // the whole file
  VtkImageInfo info;
  std::vector<Array> arrays;
  bool binary = false;
};

using detail::lower;

// The arrays of one POINT_DATA or CELL_DATA section, up to the next section (whose keyword
// it returns) or the end of the file (an empty string).
std::string read_section(Reader& r, std::int64_t n, std::vector<Array>& out) {
  while (!r.at_end()) {
    const std::string k = r.word("keyword");
    const std::string key = lower(k);
    if (key == "point_data" || key == "cell_data") return k;
    Array a;
    a.tuples = n;
    if (key == "scalars" || key == "vectors" || key == "normals" || key == "tensors" || key == "texture_coordinates") {
      a.info.name = r.word("name");
      int comps = key == "vectors" || key == "normals" ? 3 : key == "tensors" ? 9 : 1;
      if (key == "texture_coordinates") comps = static_cast<int>(r.integer("dimension", 1, 3));
      a.info.dtype = r.type(k + " " + a.info.name);
      if (key == "scalars") {
        // SCALARS name type [components], then LOOKUP_TABLE name on its own line.
        std::string rest = r.line();
        if (const auto w = detail::split_ws(rest); !w.empty()) {
          const auto c = detail::parse_int(w[0]);
          if (!c || *c < 1 || *c > 4) r.bad("SCALARS takes 1 to 4 components, not \"" + printable(w[0]) + "\"", "SCALARS " + a.info.name);
          comps = static_cast<int>(*c);
        }
        if (lower(r.word("LOOKUP_TABLE")) != "lookup_table") r.bad("SCALARS must be followed by LOOKUP_TABLE", "SCALARS " + a.info.name);
        r.word("LOOKUP_TABLE name");
      }
      a.info.components = comps;
      a.begin = r.skip_values(static_cast<std::uint64_t>(n) * comps, a.info.dtype, k + " " + a.info.name);
    } else if (key == "color_scalars") {
      a.info.name = r.word("name");
      a.info.components = static_cast<int>(r.integer("COLOR_SCALARS components", 1, 4));
      // Bytes in binary files, floats 0..1 in ASCII ones; bytes either way, as vtkDataReader
      // makes them.
      a.info.dtype = DType::u8;
      a.unit_floats = !r.binary();
      a.begin = r.skip_values(static_cast<std::uint64_t>(n) * a.info.components, DType::u8, "COLOR_SCALARS " + a.info.name);
    } else if (key == "lookup_table") {
      r.word("LOOKUP_TABLE name");
      const std::int64_t size = r.integer("LOOKUP_TABLE size", 0, 1 << 24);
      r.skip_values(static_cast<std::uint64_t>(size) * 4, r.binary() ? DType::u8 : DType::f32, "LOOKUP_TABLE");
      continue;
    } else if (key == "field") {
      r.word("FIELD name");
      const std::int64_t count = r.integer("FIELD array count", 0, 100000);
      for (std::int64_t i = 0; i < count; ++i) {
        Array f;
        f.info.name = r.word("field array name");
        f.info.components = static_cast<int>(r.integer("field array components", 1, 64));
        f.tuples = r.integer("field array tuples", 0, std::int64_t{1} << 40);
        f.info.dtype = r.type("FIELD " + f.info.name);
        f.begin = r.skip_values(static_cast<std::uint64_t>(f.tuples) * f.info.components, f.info.dtype, "FIELD " + f.info.name);
        if (f.tuples == n) out.push_back(std::move(f));  // else not one value per voxel: not an attribute
      }
      continue;
    } else if (key == "metadata") {
      // Version 5.1: component names and information keys, ended by an empty line.
      r.line();
      while (!r.eof() && !detail::trim(r.line()).empty()) {
      }
      continue;
    } else {
      r.bad("\"" + printable(k) + "\" is not a data attribute keyword (SCALARS, VECTORS, FIELD, ...)", "keyword");
    }
    out.push_back(std::move(a));
  }
  return {};
}

std::unique_ptr<Parsed> parse(const std::string& path) {
  auto parsed = std::make_unique<Parsed>();
  Parsed& p = *parsed;
  p.path = path;
  {
    File f(path, File::Mode::read);
    if (f.size() > memory_budget() * 2 + (1u << 20))
      throw FormatError("file is larger than the volume size limit allows", path, "size");
    p.bytes.resize(f.size());
    f.read_exact(std::as_writable_bytes(std::span<char>(p.bytes)), "data");
  }
  Reader r(p.path, p.bytes);
  if (r.line().rfind("# vtk DataFile Version", 0) != 0) r.bad("not a legacy VTK file (no \"# vtk DataFile Version\")", "header");
  r.line();  // the title
  const std::string kind = lower(detail::trim(r.line()));
  if (kind != "ascii" && kind != "binary") r.bad("the third line must say ASCII or BINARY", "format");
  r.set_binary(kind == "binary");
  p.binary = r.binary();
  if (lower(r.word("DATASET")) != "dataset") r.bad("expected DATASET", "DATASET");
  const std::string dataset = r.word("dataset type");
  if (lower(dataset) != "structured_points")
    r.bad("a " + printable(dataset) + " dataset, not STRUCTURED_POINTS: mvtf reads regular grids", "DATASET");
  Index3 dims{};
  std::vector<double> spacing, origin;
  bool have_dims = false;
  std::string section;
  while (!r.at_end()) {
    const std::string k = r.word("keyword"), key = lower(k);
    if (key == "dimensions") {
      for (int a = 0; a < 3; ++a) dims[a] = r.integer("DIMENSIONS", 1, std::int64_t{1} << 31);
      have_dims = true;
    } else if (key == "spacing" || key == "aspect_ratio") {
      spacing.clear();
      for (int a = 0; a < 3; ++a) spacing.push_back(r.number(k.c_str()));
    } else if (key == "origin") {
      origin.clear();
      for (int a = 0; a < 3; ++a) origin.push_back(r.number("ORIGIN"));
    } else if (key == "field") {  // dataset field data (time, cycle): skipped
      r.word("FIELD name");
      const std::int64_t count = r.integer("FIELD array count", 0, 100000);
      for (std::int64_t i = 0; i < count; ++i) {
        const std::string name = r.word("field array name");
        const std::int64_t comps = r.integer("field array components", 1, 64), tuples = r.integer("field array tuples", 0, 1 << 30);
        r.skip_values(static_cast<std::uint64_t>(comps * tuples), r.type("FIELD " + name), "FIELD " + name);
      }
    } else if (key == "point_data" || key == "cell_data") {
      section = k;
      break;
    } else {
      r.bad("\"" + printable(k) + "\" is not a STRUCTURED_POINTS keyword", "keyword");
    }
  }
  if (!have_dims) r.bad("no DIMENSIONS", "DIMENSIONS");
  checked_byte_count(dims, 1, 1, path, "DIMENSIONS");
  const detail::Extent extent{0, dims[0] - 1, 0, dims[1] - 1, 0, dims[2] - 1};
  std::vector<Array> points, cells;
  while (!section.empty()) {
    const bool is_points = lower(section) == "point_data";
    const std::int64_t n = r.integer(section.c_str(), 0, std::int64_t{1} << 40);
    const Index3 expect = detail::vtk_counts(extent, !is_points);
    if (n != expect[0] * expect[1] * expect[2])
      r.bad(std::to_string(n) + " values, DIMENSIONS make " + std::to_string(expect[0] * expect[1] * expect[2]) +
                (is_points ? " points" : " cells"),
            section);
    section = read_section(r, n, is_points ? points : cells);
  }
  p.info.cell_data = points.empty();
  p.arrays = p.info.cell_data ? std::move(cells) : std::move(points);
  if (p.arrays.empty()) r.bad("the file has no point or cell data arrays", "POINT_DATA");
  for (std::size_t i = 0; i < p.arrays.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (p.arrays[i].info.name == p.arrays[j].info.name)
        r.bad("two arrays are named \"" + printable(p.arrays[i].info.name) + "\"", "name");
  p.info.grid = detail::vtk_grid(origin, spacing, {}, extent, p.info.cell_data);
  for (const auto& a : p.arrays) p.info.arrays.push_back(a.info);
  return parsed;
}

template <class T>
void parse_words(const Parsed& p, const Array& a, T* out, std::size_t n) {
  Reader r(p.path, p.bytes);
  r.seek(a.begin);
  const std::string field = a.info.name;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string w = r.word(field.c_str());
    if constexpr (std::is_floating_point_v<T>) {
      double v = 0;
      const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
      if (ec != std::errc() || end != w.data() + w.size()) r.bad("\"" + printable(w) + "\" is not a number", field);
      out[i] = static_cast<T>(v);
    } else {
      std::int64_t v = 0;
      std::uint64_t u = 0;
      const bool is_unsigned = std::is_unsigned_v<T>;
      const auto [end, ec] = is_unsigned ? std::from_chars(w.data(), w.data() + w.size(), u)
                                         : std::from_chars(w.data(), w.data() + w.size(), v);
      if (ec != std::errc() || end != w.data() + w.size() ||
          (is_unsigned ? u > static_cast<std::uint64_t>(std::numeric_limits<T>::max())
                       : v < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
                             v > static_cast<std::int64_t>(std::numeric_limits<T>::max())))
        r.bad("\"" + printable(w) + "\" is not a " + std::string(dtype_name(dtype_of<T>())), field);
      out[i] = is_unsigned ? static_cast<T>(u) : static_cast<T>(v);
    }
  }
}

AnyVolume read_array(const Parsed& p, const Array& a) {
  AnyVolume v;
  v.grid = p.info.grid;
  v.dtype = a.info.dtype;
  v.components = a.info.components;
  const std::size_t n = static_cast<std::size_t>(a.tuples) * static_cast<std::size_t>(a.info.components);
  v.bytes.resize(
      checked_byte_count(v.grid.dims, a.info.components, dtype_size(v.dtype), p.path, a.info.name, sizeof(float)));
  if (p.binary) {
    std::memcpy(v.bytes.data(), p.bytes.data() + a.begin, v.bytes.size());
    detail::swap_bytes(v.bytes, dtype_size(v.dtype));  // legacy binary is big-endian
  } else if (a.unit_floats) {
    std::vector<float> unit(n);
    parse_words(p, a, unit.data(), n);
    for (std::size_t i = 0; i < n; ++i)
      v.as<std::uint8_t>()[i] = static_cast<std::uint8_t>(std::lround(std::clamp(unit[i], 0.0f, 1.0f) * 255.0f));
  } else {
    dispatch(v.dtype, [&](auto tag) { parse_words(p, a, v.as<decltype(tag)>(), n); });
  }
  v.component_names = detail::vtk_component_names(a.info.name, a.info.components, [](int) { return std::string(); });
  return v;
}

}  // namespace

VtkImageInfo read_vtk_legacy_info(const std::string& path) { return parse(path)->info; }

AnyVolume read_vtk_legacy(const std::string& path, const std::string& array, bool* cell_data) {
  const auto p = parse(path);
  if (cell_data) *cell_data = p->info.cell_data;
  return detail::vtk_select(p->info.arrays, array, path, [&](std::size_t i) { return read_array(*p, p->arrays[i]); });
}

}  // namespace mvtf::io
