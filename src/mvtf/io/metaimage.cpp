// MetaImage reading and writing (layout in metaimage.hpp). The header is parsed by hand:
// MetaIO is only in Debian inside ITK, which is a test and benchmark peer here, not a
// runtime dependency. Every size the header claims is checked against the bytes the
// files hold before anything is allocated, and every error names the file and the key.
#include "mvtf/io/metaimage.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <vector>

#include "mvtf/io/bytes_io.hpp"

namespace mvtf::io {

namespace {

using detail::File;

// A LIST of a few thousand slice files is the longest header there is.
constexpr std::size_t kMaxHeaderBytes = 16u << 20;

struct Header {
  std::map<std::string, std::string> fields;
  std::vector<std::string> list;  // the file names after "ElementDataFile = LIST"
  std::uint64_t data_offset = 0;  // first byte after the ElementDataFile line
};

using detail::printable;
using detail::split_ws;
using detail::trim;

bool is_key(const std::string& k) {
  if (k.empty() || !(std::isalpha(static_cast<unsigned char>(k[0])) || k[0] == '_')) return false;
  return std::all_of(k.begin(), k.end(), [](unsigned char c) { return std::isalnum(c) || c == '_'; });
}

Header read_header(File& f) {
  const std::string& path = f.path();
  Header h;
  std::string buf;
  std::vector<char> chunk(1u << 16);
  std::size_t pos = 0;
  bool eof = false, have_data_line = false;
  int line_no = 0;
  for (;;) {
    const auto nl = buf.find('\n', pos);
    if (nl == std::string::npos && !eof) {
      if (buf.size() >= kMaxHeaderBytes) throw FormatError("header runs past 16 MiB", path, "header");
      const std::size_t n = std::fread(chunk.data(), 1, chunk.size(), f.get());
      if (n == 0) {
        if (std::ferror(f.get())) throw IoError("read failed", path, "header");
        eof = true;
      }
      buf.append(chunk.data(), n);
      continue;
    }
    if (nl == std::string::npos && pos >= buf.size()) break;
    const std::size_t end = nl == std::string::npos ? buf.size() : nl;
    const std::string line = trim(buf.substr(pos, end - pos));
    pos = nl == std::string::npos ? buf.size() : nl + 1;
    ++line_no;
    if (have_data_line) {  // the LIST of data files
      if (!line.empty()) h.list.push_back(line);
      continue;
    }
    if (line.empty()) continue;
    const auto eq = line.find('=');
    const std::string key = eq == std::string::npos ? std::string() : trim(line.substr(0, eq));
    if (!is_key(key)) {
      if (h.fields.empty())
        throw FormatError("not a MetaImage header (first line \"" + printable(line) + "\")", path, "header");
      throw FormatError("line " + std::to_string(line_no) + " is not \"Key = Value\": \"" + printable(line) + "\"",
                        path, "header");
    }
    if (h.fields.count(key)) throw FormatError("is given twice", path, key);
    h.fields[key] = trim(line.substr(eq + 1));
    if (key == "ElementDataFile") {
      h.data_offset = pos;
      const auto w = split_ws(h.fields[key]);
      if (w.empty() || w[0] != "LIST") break;  // LOCAL data or a file name: the header ends here
      have_data_line = true;
    }
  }
  if (!h.fields.count("ElementDataFile"))
    throw FormatError("missing: the header's last line must say where the data is", path, "ElementDataFile");
  return h;
}

class Fields {
 public:
  Fields(const Header& h, std::string path) : h_(h), path_(std::move(path)) {}

  const std::string* find(std::initializer_list<const char*> names, std::string* which = nullptr) const {
    for (const char* n : names)
      if (auto it = h_.fields.find(n); it != h_.fields.end()) {
        if (which) *which = n;
        return &it->second;
      }
    return nullptr;
  }
  const std::string& required(const char* key) const {
    const std::string* v = find({key});
    if (!v) throw FormatError("required key is missing", path_, key);
    return *v;
  }
  bool boolean(std::initializer_list<const char*> names, bool fallback) const {
    std::string key;
    const std::string* v = find(names, &key);
    if (!v) return fallback;
    std::string s = *v;
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    if (s == "true" || s == "1") return true;
    if (s == "false" || s == "0") return false;
    throw FormatError("\"" + printable(*v) + "\" is not True or False", path_, key);
  }
  std::int64_t integer(const char* key, std::int64_t fallback, std::int64_t min) const {
    const std::string* v = find({key});
    if (!v) return fallback;
    const auto x = detail::parse_int(*v);
    if (!x) throw FormatError("\"" + printable(*v) + "\" is not an integer", path_, key);
    if (*x < min) throw FormatError("is " + std::to_string(*x) + ", must be at least " + std::to_string(min), path_, key);
    return *x;
  }
  // Exactly n finite numbers, or nothing when none of the names is present (`which`: the
  // name that was).
  std::optional<std::vector<double>> numbers(std::initializer_list<const char*> names, std::size_t n,
                                             std::string* which = nullptr) const {
    std::string key;
    const std::string* v = find(names, &key);
    if (which) *which = key;
    if (!v) return std::nullopt;
    const auto w = split_ws(*v);
    if (w.size() != n)
      throw FormatError("has " + std::to_string(w.size()) + " values, NDims needs " + std::to_string(n), path_, key);
    std::vector<double> out;
    for (const auto& s : w) {
      double x = 0;
      const auto r = std::from_chars(s.data(), s.data() + s.size(), x);
      if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(x))
        throw FormatError("\"" + printable(s) + "\" is not a finite number", path_, key);
      out.push_back(x);
    }
    return out;
  }

 private:
  const Header& h_;
  std::string path_;
};

DType element_type(const std::string& name, const std::string& path) {
  static const std::map<std::string, DType> types = {
      {"MET_CHAR", DType::i8},          {"MET_UCHAR", DType::u8},       {"MET_SHORT", DType::i16},
      {"MET_USHORT", DType::u16},       {"MET_INT", DType::i32},        {"MET_UINT", DType::u32},
      {"MET_LONG", DType::i32},         {"MET_ULONG", DType::u32},      {"MET_LONG_LONG", DType::i64},
      {"MET_ULONG_LONG", DType::u64},   {"MET_FLOAT", DType::f32},      {"MET_DOUBLE", DType::f64}};
  std::string base = name;
  if (base.size() > 6 && base.compare(base.size() - 6, 6, "_ARRAY") == 0) base.resize(base.size() - 6);
  const auto it = types.find(base);
  if (it == types.end())
    throw FormatError("\"" + printable(name) + "\" is not a voxel type (MET_CHAR, MET_UCHAR, ..., MET_FLOAT, MET_DOUBLE)",
                      path, "ElementType");
  return it->second;
}

const char* element_type_name(DType t) {
  switch (t) {
    case DType::i8: return "MET_CHAR";
    case DType::u8: return "MET_UCHAR";
    case DType::i16: return "MET_SHORT";
    case DType::u16: return "MET_USHORT";
    case DType::i32: return "MET_INT";
    case DType::u32: return "MET_UINT";
    case DType::i64: return "MET_LONG_LONG";
    case DType::u64: return "MET_ULONG_LONG";
    case DType::f32: return "MET_FLOAT";
    case DType::f64: return "MET_DOUBLE";
  }
  return "MET_NONE";
}

// How many files of `per_file_dims` dimensions DimSize splits into.
std::int64_t file_count(int per_file_dims, int ndims, const Index3& dims) {
  std::int64_t n = 1;
  for (int a = per_file_dims; a < ndims; ++a) n *= dims[static_cast<std::size_t>(a)];
  return n;
}

void check_file_count(std::int64_t named, int per_file_dims, int ndims, const Index3& dims, const std::string& path) {
  const std::int64_t expected = file_count(per_file_dims, ndims, dims);
  if (named != expected)
    throw FormatError("names " + std::to_string(named) + " files; DimSize needs " + std::to_string(expected) + " of " +
                          std::to_string(per_file_dims) + "D each",
                      path, "ElementDataFile");
}

// The data files in order, each holding an equal share of the voxels. Counts are checked
// against DimSize before any name is made, so a pattern cannot ask for a billion names.
detail::FileSequence data_files(const Header& h, const std::string& path, int ndims, const Index3& dims) {
  const std::string& value = h.fields.at("ElementDataFile");
  const auto w = split_ws(value);
  if (w.empty()) throw FormatError("is empty", path, "ElementDataFile");
  if (w[0] == "LOCAL" && w.size() == 1) return detail::FileSequence({path});
  if (w[0] == "LIST") {
    int per_file_dims = ndims - 1;
    if (w.size() > 1) {
      const auto d = detail::parse_int(w[1].substr(0, w[1].find('D')));
      if (w.size() > 2 || !d || *d < 1 || *d > ndims)
        throw FormatError("\"" + printable(value) + "\": LIST takes the dimension of each file, 1 to NDims", path,
                          "ElementDataFile");
      per_file_dims = static_cast<int>(*d);
    }
    check_file_count(static_cast<std::int64_t>(h.list.size()), per_file_dims, ndims, dims, path);
    std::vector<std::string> files;
    for (const auto& name : h.list) files.push_back(detail::sibling_path(path, name));
    return detail::FileSequence(std::move(files));
  }
  if (w.size() == 4 && w[0].find('%') != std::string::npos) {
    const auto lo = detail::parse_int(w[1]), hi = detail::parse_int(w[2]), step = detail::parse_int(w[3]);
    constexpr std::int64_t kBound = 1000000000;  // keeps hi - lo from overflowing
    if (!lo || !hi || !step || std::abs(*lo) > kBound || std::abs(*hi) > kBound || *step == 0 ||
        std::abs(*step) > kBound || (*hi > *lo && *step < 0) || (*hi < *lo && *step > 0))
      throw FormatError("\"" + printable(value) + "\": a pattern needs whole min, max and a step towards max", path,
                        "ElementDataFile");
    // The pattern may hold one integer conversion and nothing else that printf reads.
    const std::string& pattern = w[0];
    const auto pc = pattern.find('%');
    std::size_t conv = pc + 1;
    while (conv < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[conv]))) ++conv;
    if (conv >= pattern.size() || pattern[conv] != 'd' || pattern.find('%', conv) != std::string::npos ||
        conv - pc > 3)
      throw FormatError("\"" + printable(pattern) + "\": the pattern must hold one %d (e.g. slice%03d.raw)", path,
                        "ElementDataFile");
    const std::int64_t count = (*hi - *lo) / *step + 1;
    check_file_count(count, ndims - 1, ndims, dims, path);
    return detail::FileSequence(static_cast<std::uint64_t>(count), [path, pattern, lo = *lo, step = *step](std::uint64_t k) {
      std::vector<char> name(pattern.size() + 128);
      std::snprintf(name.data(), name.size(), pattern.c_str(), static_cast<int>(lo + static_cast<std::int64_t>(k) * step));
      return detail::sibling_path(path, name.data());
    });
  }
  if (value.find('%') != std::string::npos)
    throw FormatError("\"" + printable(value) + "\" is neither LOCAL, a file, LIST nor a pattern (NAME%d MIN MAX STEP)",
                      path, "ElementDataFile");
  return detail::FileSequence({detail::sibling_path(path, value)});
}

// Fills `out` from one data file (the header itself for LOCAL, starting at `start`).
void read_piece(const std::string& file, std::uint64_t start, std::int64_t header_size, bool compressed,
                std::span<std::byte> out, const std::string& header_path) {
  File f(file, File::Mode::read, "ElementDataFile");
  const std::string where = file == header_path ? std::string() : " in " + detail::file_name(file);
  std::uint64_t begin = start;
  if (header_size == -1) {
    if (compressed) throw FormatError("-1 (data at the end) applies to raw data only", header_path, "HeaderSize");
    if (f.size() < out.size())
      throw FormatError("data" + where + " has " + std::to_string(f.size()) + " bytes, DimSize and ElementType need " +
                            std::to_string(out.size()),
                        header_path, "data");
    begin = f.size() - out.size();
  } else {
    begin += static_cast<std::uint64_t>(header_size);
  }
  if (compressed) {
    f.seek(std::min(begin, f.size()));
    const std::size_t got = detail::inflate_into(f, 0, out, "data");
    if (got < out.size())
      throw FormatError("compressed data" + where + " ends after " + std::to_string(got) +
                            " bytes, DimSize and ElementType need " + std::to_string(out.size()),
                        header_path, "data");
    return;
  }
  const std::uint64_t have = f.size() > begin ? f.size() - begin : 0;
  if (have < out.size())
    throw FormatError("data" + where + " has " + std::to_string(have) + " bytes, DimSize and ElementType need " +
                          std::to_string(out.size()),
                      header_path, "data");
  f.seek(begin);
  f.read_exact(out, "data");
}

std::string joined(const double* v, int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += (i ? " " : "") + detail::format_double(v[i]);
  return s;
}

}  // namespace

AnyVolume read_metaimage(const std::string& path) {
  Header h;
  {
    File f(path, File::Mode::read);
    h = read_header(f);
  }
  const Fields fields(h, path);
  if (const std::string* t = fields.find({"ObjectType"}); t && *t != "Image")
    throw FormatError("is \"" + printable(*t) + "\"; only Image objects hold volumes", path, "ObjectType");
  if (!fields.boolean({"BinaryData"}, true))
    throw FormatError("False (ASCII voxels) is not supported; write the image with BinaryData = True", path,
                      "BinaryData");
  const std::int64_t nd = fields.integer("NDims", 0, 1);
  if (nd == 0) throw FormatError("required key is missing", path, "NDims");
  if (nd > 3)
    throw FormatError("is " + std::to_string(nd) + "; mvtf reads 1 to 3 dimensions (components go in ElementNumberOfChannels)",
                      path, "NDims");
  const int ndims = static_cast<int>(nd);

  AnyVolume vol;
  fields.required("DimSize");
  const auto dims = *fields.numbers({"DimSize"}, static_cast<std::size_t>(ndims));
  vol.grid.dims = {1, 1, 1};
  for (int a = 0; a < ndims; ++a) {
    const double d = dims[static_cast<std::size_t>(a)];
    if (d < 1 || d != std::floor(d) || d > 1e12)
      throw FormatError("\"" + detail::format_double(d) + "\" is not a positive whole size", path, "DimSize");
    vol.grid.dims[static_cast<std::size_t>(a)] = static_cast<std::int64_t>(d);
  }
  vol.dtype = element_type(fields.required("ElementType"), path);
  const std::int64_t channels = fields.integer("ElementNumberOfChannels", 1, 1);
  if (channels > 65536) throw FormatError("is larger than 65536", path, "ElementNumberOfChannels");
  vol.components = static_cast<int>(channels);

  std::string spacing_key, matrix_key;
  const auto spacing =
      fields.numbers({"ElementSpacing", "ElementSize"}, static_cast<std::size_t>(ndims), &spacing_key);
  const auto origin = fields.numbers({"Offset", "Origin", "Position"}, static_cast<std::size_t>(ndims));
  const auto matrix = fields.numbers({"TransformMatrix", "Rotation", "Orientation"},
                                     static_cast<std::size_t>(ndims * ndims), &matrix_key);
  for (int a = 0; a < ndims; ++a) {
    const auto ai = static_cast<std::size_t>(a);
    if (spacing) {
      if ((*spacing)[ai] <= 0) throw FormatError("must be positive", path, spacing_key);
      vol.grid.spacing[ai] = (*spacing)[ai];
    }
    if (origin) vol.grid.origin[ai] = (*origin)[ai];
    if (matrix) {
      // Axis a's direction is the a-th group of NDims values (ITK's MetaImageIO order).
      Vec3 d{0, 0, 0};
      for (int c = 0; c < ndims; ++c) d[static_cast<std::size_t>(c)] = (*matrix)[ai * static_cast<std::size_t>(ndims) + static_cast<std::size_t>(c)];
      const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (len < 1e-6) throw FormatError("axis " + std::to_string(a) + " has no direction", path, matrix_key);
      for (std::size_t r = 0; r < 3; ++r) vol.grid.direction[r][ai] = d[r] / len;
    }
  }

  vol.grid.frame = WorldFrame::lps;
  const bool msb = fields.boolean({"BinaryDataByteOrderMSB", "ElementByteOrderMSB"}, false);
  const bool compressed = fields.boolean({"CompressedData"}, false);
  const std::int64_t header_size = fields.integer("HeaderSize", 0, -1);
  const std::size_t elem = dtype_size(vol.dtype);
  const std::uint64_t total = checked_byte_count(vol.grid.dims, static_cast<std::uint64_t>(vol.components), elem,
                                                 path, "DimSize", sizeof(float));
  const detail::FileSequence files = data_files(h, path, ndims, vol.grid.dims);
  const bool local = files.size() == 1 && files[0] == path;
  // Each file's share; the division is exact because data_files matched the count to DimSize.
  const std::uint64_t piece = total / files.size();
  // What each file can hold, before anything is allocated: a 141-byte header claiming a
  // gigabyte of CompressedData reached 1.7 GB before its inflate failed.
  for (std::uint64_t k = 0; k < files.size(); ++k) {
    const std::string file = files[k];
    const std::uint64_t size = detail::data_file_size(file, path, "ElementDataFile");
    const std::uint64_t skip = local ? h.data_offset : header_size > 0 ? static_cast<std::uint64_t>(header_size) : 0;
    const std::uint64_t held = size - std::min(size, skip);
    const std::string where = local ? std::string() : " in " + detail::file_name(file);
    if (compressed && detail::max_inflated_size(held) < piece)
      throw FormatError("compressed data" + where + " has " + std::to_string(held) + " bytes, which cannot inflate to the " +
                            std::to_string(piece) + " bytes DimSize and ElementType need",
                        path, "CompressedData");
    if (!compressed && held < piece)
      throw FormatError("data" + where + " has " + std::to_string(held) + " bytes, DimSize and ElementType need " +
                            std::to_string(piece),
                        path, "data");
  }
  vol.bytes.resize(static_cast<std::size_t>(total));
  for (std::size_t i = 0; i < files.size(); ++i)
    read_piece(files[i], local ? h.data_offset : 0, local ? 0 : header_size, compressed,
               std::span<std::byte>(vol.bytes).subspan(i * piece, piece), path);
  if (msb != (std::endian::native == std::endian::big)) detail::swap_bytes(vol.bytes, elem);
  return vol;
}

void write_metaimage(const std::string& path, const AnyVolume& volume, const MetaImageWriteOptions& options) {
  detail::checked_volume_bytes(volume, path);
  if (volume.slope != 1.0 || volume.intercept != 0.0)
    throw ArgumentError("MetaImage has no value scaling (slope " + detail::format_double(volume.slope) +
                            ", intercept " + detail::format_double(volume.intercept) +
                            "); convert the values to float first",
                        path, "slope");
  const bool local = detail::ends_with_icase(path, ".mha");
  if (!local && !detail::ends_with_icase(path, ".mhd"))
    throw ArgumentError("a MetaImage file name ends in .mha (one file) or .mhd (header + data file)", path, "path");
  std::vector<std::byte> packed;
  if (options.compress) packed = detail::deflated(volume.bytes, options.level, volume.dtype, detail::Wrapper::zlib, path);
  const std::span<const std::byte> payload = options.compress ? std::span<const std::byte>(packed) : volume.bytes;

  const Grid g = volume.grid.in_frame(WorldFrame::lps);  // a NIfTI (RAS) grid turns to LPS
  double matrix[9];
  for (int a = 0; a < 3; ++a)
    for (int c = 0; c < 3; ++c) matrix[a * 3 + c] = g.direction[static_cast<std::size_t>(c)][static_cast<std::size_t>(a)];
  const double dims[3] = {static_cast<double>(g.dims[0]), static_cast<double>(g.dims[1]), static_cast<double>(g.dims[2])};
  std::string data_name = "LOCAL";
  if (!local) {
    data_name = detail::file_name(path);
    data_name.resize(data_name.size() - 4);
    data_name += options.compress ? ".zraw" : ".raw";
  }
  std::string header = "ObjectType = Image\nNDims = 3\nBinaryData = True\n";
  header += std::string("BinaryDataByteOrderMSB = ") + (std::endian::native == std::endian::big ? "True" : "False") + "\n";
  header += std::string("CompressedData = ") + (options.compress ? "True" : "False") + "\n";
  if (options.compress) header += "CompressedDataSize = " + std::to_string(payload.size()) + "\n";
  header += "TransformMatrix = " + joined(matrix, 9) + "\n";
  header += "Offset = " + joined(g.origin.data(), 3) + "\n";
  header += "ElementSpacing = " + joined(g.spacing.data(), 3) + "\n";
  header += "DimSize = " + joined(dims, 3) + "\n";
  if (volume.components > 1) header += "ElementNumberOfChannels = " + std::to_string(volume.components) + "\n";
  header += std::string("ElementType = ") + element_type_name(volume.dtype) + "\n";
  header += "ElementDataFile = " + data_name + "\n";

  File out(path, File::Mode::write);
  out.write(header);
  if (local) {
    out.write(payload.data(), payload.size());
  } else {
    File data(detail::sibling_path(path, data_name), File::Mode::write);
    data.write(payload.data(), payload.size());
    data.close();
  }
  out.close();
}

}  // namespace mvtf::io
