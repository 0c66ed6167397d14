// NRRD, the "nearly raw raster data" format of teem (G. Kindlmann,
// http://teem.sourceforge.net/nrrd/format.html, versions NRRD0001-NRRD0005).
//
//   NRRD0004                      magic and version
//   # comment
//   type: float                   field: description
//   dimension: 4
//   sizes: 3 64 64 32             fastest axis first; here axis 0 holds the components
//   space directions: none (0.5,0,0) (0,0.5,0) (0,0,1.2)
//   ...
//   Segment0_Name:=tumour         key:=value (free metadata)
//                                 blank line, then the payload (or "data file: x.raw")
//
// The reader is strict where a lax reading would misplace voxels (unknown fields, types,
// encodings, inconsistent counts, missing endian) and checks every size against the bytes
// the file can hold before allocating. Fields that do not change voxel values or geometry
// (units, centers, thicknesses, axis mins/maxs, measurement frame, min/max) are accepted
// and ignored.
#include "mvtf/io/nrrd.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <vector>

#include "mvtf/io/bytes_io.hpp"

namespace mvtf::io {

namespace {

using detail::File;

constexpr std::size_t kMaxHeaderBytes = 16u << 20;

using detail::lower;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

using detail::printable;
using detail::split_ws;
using detail::trim;

std::optional<double> to_double(std::string_view t) {
  if (!t.empty() && t[0] == '+') t.remove_prefix(1);
  double v;
  auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size()) return std::nullopt;
  return v;
}

// ---------------------------------------------------------------------------------------
// Header text

struct RawHeader {
  int version = 0;
  std::map<std::string, std::string> fields;  // canonical field name -> description
  std::map<std::string, std::string> key_values;
  std::vector<std::string> list_files;  // lines after "data file: LIST"
  std::uint64_t data_offset = 0;        // first byte after the blank line
  bool blank_line = false;              // the header ended with a blank line, not at EOF
};

// Field names of the spec, with the older spellings teem still accepts.
std::string canonical_field(const std::string& name) {
  static const std::pair<const char*, const char*> table[] = {
      {"dimension", "dimension"},       {"type", "type"},
      {"encoding", "encoding"},         {"sizes", "sizes"},
      {"endian", "endian"},             {"content", "content"},
      {"min", "min"},                   {"max", "max"},
      {"old min", "old min"},           {"oldmin", "old min"},
      {"old max", "old max"},           {"oldmax", "old max"},
      {"spacings", "spacings"},         {"thicknesses", "thicknesses"},
      {"axis mins", "axis mins"},       {"axismins", "axis mins"},
      {"axis maxs", "axis maxs"},       {"axismaxs", "axis maxs"},
      {"centers", "centers"},           {"centerings", "centers"},
      {"labels", "labels"},             {"units", "units"},
      {"kinds", "kinds"},               {"space", "space"},
      {"space dimension", "space dimension"}, {"space units", "space units"},
      {"space origin", "space origin"}, {"space directions", "space directions"},
      {"measurement frame", "measurement frame"}, {"sample units", "sample units"},
      {"sampleunits", "sample units"},  {"line skip", "line skip"},
      {"lineskip", "line skip"},        {"byte skip", "byte skip"},
      {"byteskip", "byte skip"},        {"data file", "data file"},
      {"datafile", "data file"},        {"block size", "block size"},
      {"blocksize", "block size"},      {"number", "number"},
  };
  for (const auto& [alias, canon] : table)
    if (name == alias) return canon;
  return {};
}

// Key/value values escape newline and backslash as "\n" and "\\" (NRRD0004 spec).
std::string unescape_value(std::string_view v) {
  std::string r;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i] == '\\' && i + 1 < v.size() && (v[i + 1] == 'n' || v[i + 1] == '\\')) {
      r += v[i + 1] == 'n' ? '\n' : '\\';
      ++i;
    } else {
      r += v[i];
    }
  }
  return r;
}

std::string escape_value(std::string_view v) {
  std::string r;
  for (char c : v) {
    if (c == '\\') r += "\\\\";
    else if (c == '\n') r += "\\n";
    else r += c;
  }
  return r;
}

RawHeader read_header(File& f) {
  const std::string& path = f.path();
  RawHeader h;
  std::string buf;
  std::size_t pos = 0;
  bool eof = false;
  std::vector<char> chunk(1u << 16);
  auto next_line = [&](std::string& line) -> bool {
    for (;;) {
      const auto nl = buf.find('\n', pos);
      if (nl != std::string::npos || (eof && pos < buf.size())) {
        const std::size_t end = nl == std::string::npos ? buf.size() : nl;
        line.assign(buf, pos, end - pos);
        pos = nl == std::string::npos ? buf.size() : nl + 1;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        return true;
      }
      if (eof) return false;
      if (buf.size() >= kMaxHeaderBytes)
        throw FormatError("header runs past 16 MiB without a blank line", path, "header");
      const std::size_t n = std::fread(chunk.data(), 1, chunk.size(), f.get());
      if (n == 0) {
        if (std::ferror(f.get())) throw IoError("read failed", path, "header");
        eof = true;
      }
      buf.append(chunk.data(), n);
      // Reject other files after the first read, not after 16 MiB of them.
      if (buf.size() >= 4 && buf.compare(0, 4, "NRRD") != 0)
        throw FormatError("not a NRRD file (it does not start with \"NRRD\")", path, "magic");
    }
  };

  std::string line;
  if (!next_line(line)) throw FormatError("empty file", path, "magic");
  if (line.size() != 8 || line.compare(0, 7, "NRRD000") != 0)
    throw FormatError("not a NRRD file (first line \"" + printable(line) + "\")", path, "magic");
  if (line[7] < '1' || line[7] > '5')
    throw FormatError("NRRD version " + printable(line.substr(4)) + " is not supported (0001-0005 are)", path,
                      "magic");
  h.version = line[7] - '0';

  bool in_list = false;
  int line_no = 1;
  while (next_line(line)) {
    ++line_no;
    if (line.empty()) {
      h.blank_line = true;
      h.data_offset = pos;
      break;
    }
    if (line[0] == '#') continue;
    if (in_list) {
      h.list_files.push_back(trim(line));
      continue;
    }
    const auto kv = line.find(":=");
    const auto fd = line.find(": ");
    if (kv != std::string::npos && (fd == std::string::npos || kv < fd)) {
      h.key_values[line.substr(0, kv)] = unescape_value(std::string_view(line).substr(kv + 2));
      continue;
    }
    std::string name, desc;
    if (fd != std::string::npos) {
      name = line.substr(0, fd);
      desc = trim(std::string_view(line).substr(fd + 2));
    } else if (line.back() == ':') {
      name = line.substr(0, line.size() - 1);
    } else {
      throw FormatError("line " + std::to_string(line_no) + " (\"" + printable(line) +
                            "\") is not a field, a key:=value pair or a comment",
                        path, "header");
    }
    const std::string canon = canonical_field(lower(name));
    if (canon.empty()) throw FormatError("unknown field", path, printable(name));
    if (!h.fields.emplace(canon, desc).second) throw FormatError("given twice", path, canon);
    if (canon == "data file") {
      const auto tok = split_ws(desc);
      in_list = !tok.empty() && tok[0] == "LIST";
    }
  }
  return h;
}

// ---------------------------------------------------------------------------------------
// Field values

DType parse_type(const std::string& desc, const std::string& path) {
  const std::string t = lower(desc);
  std::string norm;  // inner whitespace collapsed: "unsigned   short" == "unsigned short"
  for (const auto& w : split_ws(t)) norm += (norm.empty() ? "" : " ") + w;
  static const std::pair<const char*, DType> table[] = {
      {"signed char", DType::i8},         {"int8", DType::i8},
      {"int8_t", DType::i8},              {"uchar", DType::u8},
      {"unsigned char", DType::u8},       {"uint8", DType::u8},
      {"uint8_t", DType::u8},             {"short", DType::i16},
      {"short int", DType::i16},          {"signed short", DType::i16},
      {"signed short int", DType::i16},   {"int16", DType::i16},
      {"int16_t", DType::i16},            {"ushort", DType::u16},
      {"unsigned short", DType::u16},     {"unsigned short int", DType::u16},
      {"uint16", DType::u16},             {"uint16_t", DType::u16},
      {"int", DType::i32},                {"signed int", DType::i32},
      {"int32", DType::i32},              {"int32_t", DType::i32},
      {"uint", DType::u32},               {"unsigned int", DType::u32},
      {"uint32", DType::u32},             {"uint32_t", DType::u32},
      {"longlong", DType::i64},           {"long long", DType::i64},
      {"long long int", DType::i64},      {"signed long long", DType::i64},
      {"signed long long int", DType::i64}, {"int64", DType::i64},
      {"int64_t", DType::i64},            {"ulonglong", DType::u64},
      {"unsigned long long", DType::u64}, {"unsigned long long int", DType::u64},
      {"uint64", DType::u64},             {"uint64_t", DType::u64},
      {"float", DType::f32},              {"double", DType::f64},
  };
  for (const auto& [name, t] : table)
    if (norm == name) return t;
  if (norm == "block") throw FormatError("type \"block\" is not supported", path, "type");
  throw FormatError("unknown type \"" + printable(desc) + "\"", path, "type");
}

const char* type_name(DType t) {
  switch (t) {
    case DType::i8: return "signed char";
    case DType::u8: return "unsigned char";
    case DType::i16: return "short";
    case DType::u16: return "unsigned short";
    case DType::i32: return "int";
    case DType::u32: return "unsigned int";
    case DType::i64: return "long long int";
    case DType::u64: return "unsigned long long int";
    case DType::f32: return "float";
    case DType::f64: return "double";
  }
  return "?";
}

enum class Encoding { raw, gzip, text, hex };

Encoding parse_encoding(const std::string& desc, const std::string& path) {
  const std::string e = lower(desc);
  if (e == "raw") return Encoding::raw;
  if (e == "gz" || e == "gzip") return Encoding::gzip;
  if (e == "txt" || e == "text" || e == "ascii") return Encoding::text;
  if (e == "hex") return Encoding::hex;
  if (e == "bz2" || e == "bzip2" || e == "zrl")
    throw FormatError("\"" + e + "\" is not supported (mvtf reads raw, gzip, ascii and hex)", path,
                      "encoding");
  throw FormatError("unknown encoding \"" + printable(desc) + "\"", path, "encoding");
}

struct SpaceInfo {
  std::string canonical;  // empty for "space dimension" only
  int dim = 0;
};

// The spaces of the spec, with their abbreviations. `field` names what is being parsed.
SpaceInfo parse_space(const std::string& desc, const std::string& path, const std::string& field,
                      bool as_argument) {
  const std::string s = lower(trim(desc));
  static const std::pair<const char*, const char*> spaces3[] = {
      {"right-anterior-superior", "right-anterior-superior"},
      {"ras", "right-anterior-superior"},
      {"left-anterior-superior", "left-anterior-superior"},
      {"las", "left-anterior-superior"},
      {"left-posterior-superior", "left-posterior-superior"},
      {"lps", "left-posterior-superior"},
      {"scanner-xyz", "scanner-xyz"},
      {"3d-right-handed", "3D-right-handed"},
      {"3d-left-handed", "3D-left-handed"},
  };
  for (const auto& [alias, canon] : spaces3)
    if (s == alias) return {canon, 3};
  static const char* spaces4[] = {"right-anterior-superior-time", "rast", "left-anterior-superior-time",
                                  "last", "left-posterior-superior-time", "lpst", "scanner-xyz-time",
                                  "3d-right-handed-time", "3d-left-handed-time"};
  const std::string msg = std::find(std::begin(spaces4), std::end(spaces4), s) != std::end(spaces4)
                              ? "space \"" + printable(desc) + "\" has a time axis; mvtf volumes are 3D"
                              : "unknown space \"" + printable(desc) + "\"";
  if (as_argument) throw ArgumentError(msg, path, field);
  throw FormatError(msg, path, field);
}

// "(1,0,0)" -> {1,0,0}
std::optional<std::vector<double>> parse_vector(std::string_view s) {
  const std::string t = trim(s);
  if (t.size() < 2 || t.front() != '(' || t.back() != ')') return std::nullopt;
  std::vector<double> v;
  std::string_view inner(t.data() + 1, t.size() - 2);
  std::size_t start = 0;
  for (;;) {
    const auto comma = inner.find(',', start);
    const auto piece = trim(inner.substr(start, comma == std::string_view::npos ? inner.size() - start
                                                                                  : comma - start));
    auto d = to_double(piece);
    if (!d) return std::nullopt;
    v.push_back(*d);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return v;
}

// Tokens of "space directions": "none" or a parenthesised vector (which may hold spaces).
std::vector<std::string> split_vectors(std::string_view s) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_space(s[i])) ++i;
    if (i >= s.size()) break;
    std::size_t j = i;
    if (s[i] == '(') {
      j = s.find(')', i);
      j = j == std::string_view::npos ? s.size() : j + 1;
    } else {
      while (j < s.size() && !is_space(s[j])) ++j;
    }
    out.emplace_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

// `labels: "a" "b c" ""` -> {a, "b c", ""}; \" is a quote inside a label.
std::vector<std::string> parse_quoted(const std::string& desc, const std::string& path, const std::string& field) {
  std::vector<std::string> out;
  std::size_t i = 0;
  for (;;) {
    while (i < desc.size() && is_space(desc[i])) ++i;
    if (i >= desc.size()) break;
    if (desc[i] != '"') throw FormatError("expected a quoted string", path, field);
    std::string cur;
    ++i;
    bool closed = false;
    for (; i < desc.size(); ++i) {
      if (desc[i] == '\\' && i + 1 < desc.size() && desc[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (desc[i] == '"') {
        closed = true;
        ++i;
        break;
      } else {
        cur += desc[i];
      }
    }
    if (!closed) throw FormatError("unterminated quoted string", path, field);
    out.push_back(std::move(cur));
  }
  return out;
}

enum class KindClass { domain, component, unknown };

KindClass classify_kind(const std::string& kind, const std::string& path) {
  const std::string k = lower(kind);
  if (k == "domain" || k == "space" || k == "time") return KindClass::domain;
  if (k == "???" || k == "none") return KindClass::unknown;
  static const char* component_kinds[] = {
      "list", "point", "vector", "covariant-vector", "normal", "stub", "scalar", "complex", "2-vector",
      "3-color", "rgb-color", "hsv-color", "xyz-color", "4-color", "rgba-color", "3-vector", "3-gradient",
      "3-normal", "4-vector", "quaternion", "2d-symmetric-matrix", "2d-masked-symmetric-matrix",
      "2d-matrix", "2d-masked-matrix", "3d-symmetric-matrix", "3d-masked-symmetric-matrix", "3d-matrix",
      "3d-masked-matrix"};
  for (const char* c : component_kinds)
    if (k == c) return KindClass::component;
  throw FormatError("unknown kind \"" + printable(kind) + "\"", path, "kinds");
}

// ---------------------------------------------------------------------------------------
// Data files

// "data file: slice%03d.raw 1 40 1 [subdim]": a printf-like pattern with one integer
// conversion. Formatted here, never by printf, since the pattern comes from the file.
struct NamePattern {
  std::string prefix, suffix;
  bool zero_pad = false, left = false, plus = false;
  int width = 0;

  static std::optional<NamePattern> parse(const std::string& s) {
    NamePattern p;
    bool seen = false;
    std::string* cur = &p.prefix;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (s[i] != '%') {
        *cur += s[i];
        continue;
      }
      if (i + 1 < s.size() && s[i + 1] == '%') {
        *cur += '%';
        ++i;
        continue;
      }
      if (seen) return std::nullopt;
      seen = true;
      ++i;
      for (; i < s.size() && std::strchr("0-+ ", s[i]); ++i) {
        p.zero_pad |= s[i] == '0';
        p.left |= s[i] == '-';
        p.plus |= s[i] == '+';
      }
      for (; i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])); ++i) {
        p.width = p.width * 10 + (s[i] - '0');
        if (p.width > 64) return std::nullopt;
      }
      if (i >= s.size() || !std::strchr("diu", s[i])) return std::nullopt;
      cur = &p.suffix;
    }
    if (!seen) return std::nullopt;
    return p;
  }

  std::string format(std::int64_t v) const {
    std::string digits = std::to_string(v < 0 ? -v : v);
    std::string sign = v < 0 ? "-" : (plus ? "+" : "");
    std::string body = sign + digits;
    if (static_cast<int>(body.size()) < width) {
      const std::size_t pad = static_cast<std::size_t>(width) - body.size();
      if (left) body += std::string(pad, ' ');
      else if (zero_pad) body = sign + std::string(pad, '0') + digits;
      else body = std::string(pad, ' ') + body;
    }
    return prefix + body + suffix;
  }
};

struct DataSpec {
  Encoding encoding = Encoding::raw;
  bool swap = false;
  std::int64_t line_skip = 0, byte_skip = 0;
  bool attached = true;
  detail::FileSequence files;  // detached data files, full paths, in order
};

// Upper bound of the decoded bytes a file of `encoded` bytes can hold.
std::uint64_t capacity(Encoding e, std::uint64_t encoded, std::size_t elem) {
  switch (e) {
    case Encoding::raw: return encoded;
    case Encoding::gzip: return detail::max_inflated_size(encoded);
    case Encoding::hex: return encoded / 2;
    case Encoding::text: return (encoded + 1) / 2 * elem;  // "1 2 3": a digit and a separator each
  }
  return encoded;
}

void skip_lines(File& f, std::int64_t n, const std::string& header_path) {
  for (std::int64_t i = 0; i < n; ++i) {
    int c;
    while ((c = std::getc(f.get())) != EOF && c != '\n') {
    }
    if (c == EOF)
      throw FormatError("skipping " + std::to_string(n) + " lines runs past the end of " +
                            detail::file_name(f.path()),
                        header_path, "line skip");
  }
}

template <class T>
T parse_text_value(std::string_view tok, const std::string& path) {
  auto bad = [&] { return FormatError("\"" + printable(tok) + "\" is not a " + std::string(dtype_name(dtype_of<T>())) + " value", path, "data"); };
  if constexpr (std::is_floating_point_v<T>) {
    if (!tok.empty() && tok[0] == '+') tok.remove_prefix(1);
    T v{};
    auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (tok.empty() || r.ptr != tok.data() + tok.size()) throw bad();
    if (r.ec == std::errc::result_out_of_range) {
      // Outside float's range (or subnormal): round from double, as a C reader would.
      double d;
      auto rd = std::from_chars(tok.data(), tok.data() + tok.size(), d);
      if (rd.ec != std::errc()) throw bad();
      return static_cast<T>(d);
    }
    if (r.ec != std::errc()) throw bad();
    return v;
  } else {
    std::string_view t = tok;
    if (!t.empty() && t[0] == '+') t.remove_prefix(1);
    T v;
    auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (!t.empty() && r.ec == std::errc() && r.ptr == t.data() + t.size()) return v;
    // "3.0" for an integer type: accept only when exact.
    auto d = to_double(tok);
    if (!d || *d != std::floor(*d) || *d < static_cast<double>(std::numeric_limits<T>::min()) ||
        *d > static_cast<double>(std::numeric_limits<T>::max()))
      throw bad();
    return static_cast<T>(*d);
  }
}

void decode_text(const std::string& text, std::span<std::byte> out, DType dtype, const std::string& path) {
  const std::size_t n = out.size() / dtype_size(dtype);
  dispatch(dtype, [&](auto tag) {
    using T = decltype(tag);
    std::size_t i = 0, k = 0;
    while (k < n) {
      while (i < text.size() && (is_space(text[i]) || text[i] == ',')) ++i;
      if (i >= text.size())
        throw FormatError("ascii data has " + std::to_string(k) + " values, sizes need " + std::to_string(n), path,
                          "data");
      std::size_t j = i;
      while (j < text.size() && !is_space(text[j]) && text[j] != ',') ++j;
      const T v = parse_text_value<T>(std::string_view(text).substr(i, j - i), path);
      std::memcpy(out.data() + k * sizeof(T), &v, sizeof(T));
      ++k;
      i = j;
    }
  });
}

void decode_hex(const std::string& text, std::span<std::byte> out, const std::string& path) {
  auto nibble = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  std::size_t k = 0;
  int hi = -1;
  for (std::size_t i = 0; i < text.size() && k < out.size(); ++i) {
    if (is_space(text[i])) continue;
    const int v = nibble(text[i]);
    if (v < 0) throw FormatError("'" + printable(text.substr(i, 1)) + "' is not a hex digit", path, "data");
    if (hi < 0) {
      hi = v;
    } else {
      out[k++] = static_cast<std::byte>(hi * 16 + v);
      hi = -1;
    }
  }
  if (k < out.size())
    throw FormatError("hex data has " + std::to_string(k) + " bytes, sizes need " + std::to_string(out.size()),
                      path, "data");
}

// Decodes one data file (or the attached payload starting at `start`) into `out`.
void decode_piece(File& f, std::uint64_t start, const DataSpec& spec, std::span<std::byte> out, DType dtype,
                  const std::string& header_path) {
  const std::string where = spec.attached ? std::string() : " in " + detail::file_name(f.path());
  f.seek(start);
  skip_lines(f, spec.line_skip, header_path);
  std::uint64_t pos = f.tell();
  if (spec.encoding == Encoding::raw) {
    std::uint64_t begin;
    if (spec.byte_skip == -1) {
      // "byte skip: -1": the payload is the last bytes of the file, whatever precedes it.
      if (f.size() < out.size())
        throw FormatError("data" + where + " has " + std::to_string(f.size()) + " bytes, sizes and type need " +
                              std::to_string(out.size()),
                          header_path, "data");
      begin = f.size() - out.size();
    } else {
      begin = pos + static_cast<std::uint64_t>(spec.byte_skip);
      const std::uint64_t have = f.size() > begin ? f.size() - begin : 0;
      if (have < out.size())
        throw FormatError("data" + where + " has " + std::to_string(have) + " bytes, sizes and type need " +
                              std::to_string(out.size()),
                          header_path, "data");
    }
    f.seek(begin);
    f.read_exact(out, "data");
    return;
  }
  if (spec.encoding == Encoding::gzip) {
    const std::size_t got = detail::inflate_into(f, static_cast<std::uint64_t>(spec.byte_skip), out, "data");
    if (got < out.size())
      throw FormatError("gzip data" + where + " ends after " + std::to_string(got) + " bytes, sizes and type need " +
                            std::to_string(out.size()),
                        header_path, "data");
    return;
  }
  pos += static_cast<std::uint64_t>(spec.byte_skip);
  const std::uint64_t have = f.size() > pos ? f.size() - pos : 0;
  if (capacity(spec.encoding, have, dtype_size(dtype)) < out.size())
    throw FormatError("data" + where + " has " + std::to_string(have) + " characters, too few for " +
                          std::to_string(out.size() / dtype_size(dtype)) + " values",
                      header_path, "data");
  std::string text(static_cast<std::size_t>(have), '\0');
  f.seek(pos);
  f.read_exact({reinterpret_cast<std::byte*>(text.data()), text.size()}, "data");
  if (spec.encoding == Encoding::text) decode_text(text, out, dtype, header_path);
  else decode_hex(text, out, header_path);
}

// ---------------------------------------------------------------------------------------
// Geometry

Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const Vec3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

// Fills the columns of a direction matrix that the file has no axis for (a 1D or 2D
// image) with unit vectors orthogonal to the given ones, right-handed.
void complete_directions(std::array<Vec3, 3>& cols, int given, const std::string& path) {
  if (given == 1) {
    int k = 0;
    for (int i = 1; i < 3; ++i)
      if (std::abs(cols[0][i]) < std::abs(cols[0][k])) k = i;
    Vec3 e{0, 0, 0};
    e[k] = 1;
    const double d = cols[0][k];
    Vec3 c1{e[0] - d * cols[0][0], e[1] - d * cols[0][1], e[2] - d * cols[0][2]};
    const double n = norm(c1);
    for (auto& x : c1) x /= n;
    cols[1] = c1;
    given = 2;
  }
  if (given == 2) {
    Vec3 c2 = cross(cols[0], cols[1]);
    const double n = norm(c2);
    if (n < 1e-12) throw FormatError("the two space directions are parallel", path, "space directions");
    for (auto& x : c2) x /= n;
    cols[2] = c2;
  }
}

// ---------------------------------------------------------------------------------------
// Interpreting the fields

// The header's fields with the accessors the interpretation needs; errors name `path`.
struct Fields {
  const std::map<std::string, std::string>& map;
  const std::string& path;

  const std::string* get(const char* name) const {
    auto it = map.find(name);
    return it == map.end() ? nullptr : &it->second;
  }
  const std::string& require(const char* name) const {
    if (const auto* d = get(name)) return *d;
    throw FormatError("required field is missing", path, name);
  }
  std::int64_t integer(const char* name, std::int64_t fallback) const {
    const auto* d = get(name);
    if (!d) return fallback;
    const auto v = detail::parse_int(*d);
    if (!v) throw FormatError("\"" + printable(*d) + "\" is not an integer", path, name);
    return *v;
  }
  // Whitespace-separated values, one per axis.
  std::vector<std::string> per_axis(const char* name, std::size_t dimension, const char* what) const {
    auto tok = split_ws(require(name));
    if (tok.size() != dimension)
      throw FormatError("has " + std::to_string(tok.size()) + " " + what + ", dimension is " + std::to_string(dimension),
                        path, name);
    return tok;
  }
};

// How the NRRD axes map onto a Grid: an optional component axis 0, then up to three space
// axes (padded with size 1).
struct Axes {
  std::size_t dimension = 0;
  std::vector<std::int64_t> sizes;
  bool has_component_axis = false;
  int components = 1;
  std::vector<std::size_t> space_axes;  // NRRD axis of grid axis 0, 1, 2
  Index3 dims{1, 1, 1};
  SpaceInfo space;
  std::vector<std::optional<std::vector<double>>> directions;  // empty: no "space directions"
};

Axes parse_axes(const Fields& fields) {
  const std::string& path = fields.path;
  Axes ax;
  if (!fields.get("dimension")) throw FormatError("required field is missing", path, "dimension");
  const std::int64_t dimension = fields.integer("dimension", 0);
  if (dimension < 1 || dimension > 4)
    throw FormatError("dimension " + std::to_string(dimension) +
                          " is not supported (mvtf reads 1 to 3 space axes plus an optional component axis)",
                      path, "dimension");
  const auto D = ax.dimension = static_cast<std::size_t>(dimension);
  for (const auto& t : fields.per_axis("sizes", D, "values")) {
    const auto v = detail::parse_int(t);
    if (!v) throw FormatError("\"" + printable(t) + "\" is not an integer", path, "sizes");
    if (*v < 1)
      throw FormatError("size of axis " + std::to_string(ax.sizes.size()) + " is " + std::to_string(*v) +
                            ", must be positive",
                        path, "sizes");
    ax.sizes.push_back(*v);
  }
  std::vector<std::string> kinds;
  if (fields.get("kinds")) kinds = fields.per_axis("kinds", D, "kinds");

  if (const auto* d = fields.get("space")) ax.space = parse_space(*d, path, "space", false);
  if (const auto* d = fields.get("space dimension")) {
    const auto v = detail::parse_int(*d);
    if (!v || *v < 1 || *v > 3)
      throw FormatError("\"" + printable(*d) + "\" is not a space dimension of 1 to 3", path, "space dimension");
    if (ax.space.dim && ax.space.dim != *v)
      throw FormatError("is " + std::to_string(*v) + " but space \"" + ax.space.canonical + "\" is 3D", path,
                        "space dimension");
    ax.space.dim = static_cast<int>(*v);
  }
  if (const auto* d = fields.get("space directions")) {
    const auto tok = split_vectors(*d);
    if (tok.size() != D)
      throw FormatError("has " + std::to_string(tok.size()) + " entries, dimension is " + std::to_string(D), path,
                        "space directions");
    for (const auto& t : tok) {
      if (lower(t) == "none") {
        ax.directions.emplace_back();
        continue;
      }
      auto v = parse_vector(t);
      if (!v) throw FormatError("\"" + printable(t) + "\" is not a vector like (1,0,0)", path, "space directions");
      if (!ax.space.dim) ax.space.dim = static_cast<int>(v->size());
      if (v->size() != static_cast<std::size_t>(ax.space.dim) || ax.space.dim > 3)
        throw FormatError("vector " + printable(t) + " does not have " + std::to_string(ax.space.dim) + " components",
                          path, "space directions");
      for (double x : *v)
        if (!std::isfinite(x)) throw FormatError("vector " + printable(t) + " is not finite", path, "space directions");
      ax.directions.push_back(std::move(v));
    }
  }

  // Which axis holds the components: axis 0 of a 4D file, or of a smaller one whose kind
  // or missing space direction says it is not a space axis (an RGB slice, say).
  const bool axis0_component_kind = !kinds.empty() && classify_kind(kinds[0], path) == KindClass::component;
  const bool axis0_no_direction = !ax.directions.empty() && !ax.directions[0];
  ax.has_component_axis = D == 4 || (D >= 2 && (axis0_component_kind || axis0_no_direction));
  if (ax.has_component_axis && !kinds.empty() && classify_kind(kinds[0], path) == KindClass::domain)
    throw FormatError("axis 0 of a 4D file must be the component axis, its kind is \"" + printable(kinds[0]) + "\"",
                      path, "kinds");
  for (std::size_t a = ax.has_component_axis ? 1 : 0; a < D; ++a) {
    if (!kinds.empty() && classify_kind(kinds[a], path) == KindClass::component)
      throw FormatError("axis " + std::to_string(a) + " has kind \"" + printable(kinds[a]) +
                            "\"; only axis 0 may hold components",
                        path, "kinds");
    if (!ax.directions.empty() && !ax.directions[a])
      throw FormatError("space axis " + std::to_string(a) + " has no direction", path, "space directions");
    ax.dims[ax.space_axes.size()] = ax.sizes[a];
    ax.space_axes.push_back(a);
  }
  if (ax.has_component_axis && !ax.directions.empty() && ax.directions[0])
    throw FormatError("the component axis 0 must have direction \"none\"", path, "space directions");
  if (ax.space.dim && ax.space.dim < static_cast<int>(ax.space_axes.size()))
    throw FormatError("space dimension " + std::to_string(ax.space.dim) + " is smaller than the " +
                          std::to_string(ax.space_axes.size()) + " space axes",
                      path, "space dimension");
  if (ax.has_component_axis) {
    if (ax.sizes[0] > std::numeric_limits<int>::max())
      throw FormatError("component axis of " + std::to_string(ax.sizes[0]) + " entries is too large", path, "sizes");
    ax.components = static_cast<int>(ax.sizes[0]);
  }
  return ax;
}

// Spacing, direction and origin from "space directions" (or "spacings") and "space origin".
void set_geometry(const Fields& fields, const Axes& ax, Grid& g) {
  const std::string& path = fields.path;
  if (!ax.directions.empty()) {
    if (fields.get("spacings")) throw FormatError("cannot be given together with space directions", path, "spacings");
    std::array<Vec3, 3> cols{};
    for (std::size_t j = 0; j < ax.space_axes.size(); ++j) {
      const auto& v = *ax.directions[ax.space_axes[j]];
      Vec3 c{0, 0, 0};
      for (std::size_t i = 0; i < v.size(); ++i) c[i] = v[i];
      const double n = norm(c);
      if (!(n > 0))
        throw FormatError("direction of axis " + std::to_string(ax.space_axes[j]) + " is zero", path,
                          "space directions");
      g.spacing[j] = n;
      for (auto& x : c) x /= n;
      cols[j] = c;
    }
    complete_directions(cols, static_cast<int>(ax.space_axes.size()), path);
    const double det = cols[0][0] * (cols[1][1] * cols[2][2] - cols[1][2] * cols[2][1]) -
                       cols[1][0] * (cols[0][1] * cols[2][2] - cols[0][2] * cols[2][1]) +
                       cols[2][0] * (cols[0][1] * cols[1][2] - cols[0][2] * cols[1][1]);
    if (std::abs(det) < 1e-9) throw FormatError("space directions are linearly dependent", path, "space directions");
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) g.direction[r][c] = cols[c][r];
  } else if (fields.get("spacings")) {
    const auto tok = fields.per_axis("spacings", ax.dimension, "values");
    for (std::size_t j = 0; j < ax.space_axes.size(); ++j) {
      const auto& t = tok[ax.space_axes[j]];
      const auto v = to_double(t);
      if (!v) throw FormatError("\"" + printable(t) + "\" is not a number", path, "spacings");
      if (std::isnan(*v)) continue;  // "nan": unknown, keep 1
      if (std::isinf(*v) || *v == 0)
        throw FormatError("spacing of axis " + std::to_string(ax.space_axes[j]) + " is " + printable(t), path,
                          "spacings");
      g.spacing[j] = std::abs(*v);
      if (*v < 0) g.direction[j][j] = -1;  // teem allows negative spacing: the axis runs backwards
    }
  }
  if (const auto* d = fields.get("space origin")) {
    const auto v = parse_vector(*d);
    if (!v) throw FormatError("\"" + printable(*d) + "\" is not a vector like (0,0,0)", path, "space origin");
    const auto dim = static_cast<std::size_t>(ax.space.dim ? ax.space.dim : static_cast<int>(v->size()));
    if (v->size() != dim || dim > 3)
      throw FormatError("does not have " + std::to_string(dim) + " components", path, "space origin");
    for (std::size_t i = 0; i < v->size(); ++i) {
      if (!std::isfinite((*v)[i])) throw FormatError("is not finite", path, "space origin");
      g.origin[i] = (*v)[i];
    }
  }
}

// The component axis' label split at commas (when it names every component), or the
// "content" of a single-component file.
std::vector<std::string> component_names(const Fields& fields, const Axes& ax) {
  std::vector<std::string> labels;
  if (const auto* d = fields.get("labels")) {
    labels = parse_quoted(*d, fields.path, "labels");
    if (labels.size() != ax.dimension)
      throw FormatError("has " + std::to_string(labels.size()) + " labels, dimension is " + std::to_string(ax.dimension),
                        fields.path, "labels");
  }
  if (!ax.has_component_axis) {
    const auto* d = fields.get("content");
    return d && !d->empty() ? std::vector<std::string>{*d} : std::vector<std::string>{};
  }
  if (labels.empty() || labels[0].empty()) return {};
  std::vector<std::string> names;
  for (std::size_t start = 0;;) {
    const auto comma = labels[0].find(',', start);
    names.push_back(labels[0].substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return names.size() == static_cast<std::size_t>(ax.components) ? names : std::vector<std::string>{};
}

// Encoding, byte order, skips and the data files ("data file: NAME", "LIST [subdim]" with
// names on the following lines, or "FORMAT MIN MAX STEP [subdim]").
DataSpec parse_data_spec(const Fields& fields, const RawHeader& h, const Axes& ax, std::size_t elem) {
  const std::string& path = fields.path;
  DataSpec spec;
  spec.encoding = parse_encoding(fields.require("encoding"), path);
  if (elem > 1 && spec.encoding != Encoding::text) {
    const std::string e = lower(fields.require("endian"));
    if (e != "little" && e != "big") throw FormatError("\"" + printable(e) + "\" is not little or big", path, "endian");
    spec.swap = (e == "big") != (std::endian::native == std::endian::big);
  }
  spec.line_skip = fields.integer("line skip", 0);
  if (spec.line_skip < 0) throw FormatError("must not be negative", path, "line skip");
  spec.byte_skip = fields.integer("byte skip", 0);
  if (spec.byte_skip < -1) throw FormatError("must be -1 or more", path, "byte skip");
  if (spec.byte_skip == -1 && spec.encoding != Encoding::raw)
    throw FormatError("-1 (data at the end of the file) needs raw encoding", path, "byte skip");

  const auto* d = fields.get("data file");
  if (!d) {
    if (!h.blank_line)
      throw FormatError("the header has neither a blank line with data after it nor a data file", path, "data file");
    return spec;
  }
  spec.attached = false;
  const auto tok = split_ws(*d);
  const bool list = !tok.empty() && tok[0] == "LIST";
  auto is_int = [&](std::size_t i) { return detail::parse_int(tok[i]).has_value(); };
  const bool pattern =
      !list && (tok.size() == 4 || tok.size() == 5) && is_int(1) && is_int(2) && is_int(3) && (tok.size() == 4 || is_int(4));
  if (!list && !pattern) {
    if (d->empty()) throw FormatError("is empty", path, "data file");
    spec.files = detail::FileSequence({detail::sibling_path(path, *d)});
    return spec;
  }
  // Several files, each a slab of the first `subdim` axes (default: one slice per file).
  const std::size_t D = ax.dimension, sub_tok = list ? 1 : 4;
  std::int64_t subdim = std::max<std::int64_t>(static_cast<std::int64_t>(D) - 1, 1);
  if (tok.size() > sub_tok) {
    const auto v = detail::parse_int(tok[sub_tok]);
    if (!v || *v < 1 || *v > static_cast<std::int64_t>(D) || (list && tok.size() > 2))
      throw FormatError("bad sub-dimension in \"" + printable(*d) + "\"", path, "data file");
    subdim = *v;
  }
  std::uint64_t count = 1;
  for (std::size_t a = static_cast<std::size_t>(subdim); a < D; ++a) count *= static_cast<std::uint64_t>(ax.sizes[a]);
  if (list) {
    if (h.list_files.size() != count)
      throw FormatError("LIST names " + std::to_string(h.list_files.size()) + " files, sizes need " +
                            std::to_string(count),
                        path, "data file");
    std::vector<std::string> names;
    for (const auto& name : h.list_files) names.push_back(detail::sibling_path(path, name));
    spec.files = detail::FileSequence(std::move(names));
    return spec;
  }
  const auto pat = NamePattern::parse(tok[0]);
  if (!pat) throw FormatError("\"" + printable(tok[0]) + "\" is not a file name pattern with one %d", path, "data file");
  const std::int64_t lo = *detail::parse_int(tok[1]), hi = *detail::parse_int(tok[2]), step = *detail::parse_int(tok[3]);
  constexpr std::int64_t lim = std::int64_t{1} << 40;
  if (step == 0 || std::abs(lo) > lim || std::abs(hi) > lim || std::abs(step) > lim || (step > 0 ? hi < lo : hi > lo))
    throw FormatError("bad range in \"" + printable(*d) + "\"", path, "data file");
  const auto n = static_cast<std::uint64_t>((hi - lo) / step + 1);
  if (n != count)
    throw FormatError("pattern names " + std::to_string(n) + " files, sizes need " + std::to_string(count), path,
                      "data file");
  spec.files = detail::FileSequence(n, [path, p = *pat, lo, step](std::uint64_t i) {
    return detail::sibling_path(path, p.format(lo + static_cast<std::int64_t>(i) * step));
  });
  return spec;
}

WorldFrame frame_of_space(const std::string& canonical) {
  if (canonical == "left-posterior-superior") return WorldFrame::lps;
  if (canonical == "right-anterior-superior") return WorldFrame::ras;
  return WorldFrame::unknown;
}

}  // namespace

// ---------------------------------------------------------------------------------------

NrrdFile read_nrrd_file(const std::string& path) {
  File f(path, File::Mode::read);
  RawHeader h = read_header(f);
  const Fields fields{h.fields, path};
  const Axes axes = parse_axes(fields);

  NrrdFile result;
  result.space = axes.space.canonical;
  result.key_values = std::move(h.key_values);
  AnyVolume& vol = result.volume;
  vol.dtype = parse_type(fields.require("type"), path);
  vol.components = axes.components;
  vol.grid.dims = axes.dims;
  set_geometry(fields, axes, vol.grid);
  vol.grid.frame = frame_of_space(result.space);
  vol.component_names = component_names(fields, axes);

  const std::size_t elem = dtype_size(vol.dtype);
  const std::uint64_t total =
      checked_byte_count(vol.grid.dims, static_cast<std::uint64_t>(vol.components), elem, path, "sizes", sizeof(float));
  if (const auto* d = fields.get("number")) {
    const auto v = detail::parse_int(*d);
    if (!v || *v < 0 || static_cast<std::uint64_t>(*v) * elem != total)
      throw FormatError("\"" + printable(*d) + "\" is not the product of the sizes", path, "number");
  }
  const DataSpec spec = parse_data_spec(fields, h, axes, elem);

  // Everything the files hold, checked against the sizes before allocating.
  std::uint64_t encoded = 0;
  if (spec.attached) {
    encoded = f.size() - std::min(f.size(), h.data_offset);
  } else {
    for (std::uint64_t k = 0; k < spec.files.size(); ++k)
      encoded += detail::data_file_size(spec.files[k], path, "data file");
  }
  if (capacity(spec.encoding, encoded, elem) < total)
    throw FormatError("data has " + std::to_string(encoded) +
                          (spec.encoding == Encoding::raw ? " bytes" : " encoded bytes") + ", too few for the " +
                          std::to_string(total) + " bytes that sizes and type need",
                      path, "data");

  vol.bytes.resize(static_cast<std::size_t>(total));
  const std::span<std::byte> all(vol.bytes);
  if (spec.attached) {
    decode_piece(f, h.data_offset, spec, all, vol.dtype, path);
  } else {
    const std::size_t per_file = all.size() / static_cast<std::size_t>(spec.files.size());
    for (std::size_t k = 0; k < spec.files.size(); ++k) {
      File df(spec.files[k], File::Mode::read, "data file");
      decode_piece(df, 0, spec, all.subspan(k * per_file, per_file), vol.dtype, path);
    }
  }
  if (spec.swap && spec.encoding != Encoding::text) detail::swap_bytes(all, elem);
  return result;
}

AnyVolume read_nrrd(const std::string& path) { return std::move(read_nrrd_file(path).volume); }

// ---------------------------------------------------------------------------------------

void write_nrrd(const std::string& path, const AnyVolume& volume, const NrrdWriteOptions& options) {
  detail::checked_volume_bytes(volume, path);
  for (const auto& name : volume.component_names)
    for (char c : name)
      if (c == ',' || c == '"' || c == '\\' || std::iscntrl(static_cast<unsigned char>(c)))
        throw ArgumentError("component name \"" + printable(name) +
                                "\" has a character NRRD labels cannot carry (comma, quote, backslash, control)",
                            path, "component_names");
  for (const auto& [key, value] : options.key_values)
    if (key.empty() || key.find(":=") != std::string::npos || key.find('\n') != std::string::npos || key[0] == '#')
      throw ArgumentError("key \"" + printable(key) + "\" cannot be written as a NRRD key:=value line", path,
                          "key_values");
  const bool multi = volume.components > 1;
  const std::string wanted =
      options.space.value_or(volume.grid.frame == WorldFrame::unknown ? "" : "left-posterior-superior");
  const std::string space = wanted.empty() ? std::string() : parse_space(wanted, path, "space", true).canonical;
  const Grid g = volume.grid.in_frame(frame_of_space(space));

  // Field order: "sizes" precedes "space" because vtkNrrdReader resets the axis count to
  // 3 when it sees "space" and would then truncate a 4D "sizes" line.
  std::string h = "NRRD0004\n# Complete NRRD file format specification at:\n"
                  "# http://teem.sourceforge.net/nrrd/format.html\n";
  h += std::string("type: ") + type_name(volume.dtype) + "\n";
  h += std::string("dimension: ") + (multi ? "4" : "3") + "\n";
  h += "sizes:";
  if (multi) h += " " + std::to_string(volume.components);
  for (auto d : g.dims) h += " " + std::to_string(d);
  h += "\n";
  h += space.empty() ? "space dimension: 3\n" : "space: " + space + "\n";
  h += "space directions:";
  if (multi) h += " none";
  for (int c = 0; c < 3; ++c) {
    h += " (";
    for (int r = 0; r < 3; ++r) {
      if (r) h += ',';
      h += detail::format_double(g.direction[r][c] * g.spacing[c]);
    }
    h += ")";
  }
  h += "\n";
  h += multi ? "kinds: vector domain domain domain\n" : "kinds: domain domain domain\n";
  h += std::string("endian: ") + (std::endian::native == std::endian::big ? "big" : "little") + "\n";
  h += std::string("encoding: ") + (options.gzip ? "gzip" : "raw") + "\n";
  h += "space origin: (" + detail::format_double(g.origin[0]) + "," + detail::format_double(g.origin[1]) + "," +
       detail::format_double(g.origin[2]) + ")\n";
  if (!volume.component_names.empty()) {
    if (multi) {
      std::string joined;
      for (std::size_t i = 0; i < volume.component_names.size(); ++i) {
        if (i) joined += ',';
        joined += volume.component_names[i];
      }
      h += "labels: \"" + joined + "\" \"\" \"\" \"\"\n";
    } else if (!volume.component_names[0].empty()) {
      h += "content: " + volume.component_names[0] + "\n";
    }
  }
  for (const auto& [key, value] : options.key_values) h += key + ":=" + escape_value(value) + "\n";

  std::string data_path;
  if (options.detached) {
    std::filesystem::path p(path);
    const std::string data_name = p.stem().string() + (options.gzip ? ".raw.gz" : ".raw");
    data_path = detail::sibling_path(path, data_name);
    if (std::filesystem::path(data_path) == p)
      throw ArgumentError("header and data file would be the same file", path, "path");
    h += "data file: " + data_name + "\n";
  } else {
    h += "\n";
  }

  File out(path, File::Mode::write);
  out.write(h);
  auto write_payload = [&](File& dst) {
    if (options.gzip) detail::deflate_to(dst, volume.bytes, options.gzip_level, volume.dtype);
    else dst.write(volume.bytes.data(), volume.bytes.size());
  };
  if (options.detached) {
    File data(data_path, File::Mode::write);
    write_payload(data);
    data.close();
  } else {
    write_payload(out);
  }
  out.close();
}

}  // namespace mvtf::io
