// VTK XML image data: the XML part is parsed with tinyxml2; the raw appended section, which
// is not XML, is cut off first and read by offset. Layouts follow VTK's vtkXMLDataParser /
// vtkXMLWriter (VTK file-format documentation, "XML File Formats"):
//   uncompressed:  [N = byte count][N bytes]
//   compressed:    [blocks][block size][size of the last block, 0 = full][compressed size
//                  of each block] then the zlib streams, one per block
// with every header number of header_type. Inline binary data is base64; VTK encodes a
// compressed array's header and its blocks as separate base64 runs (each padded), so the
// decoder below restarts after padding.
#include "mvtf/io/vtk_image.hpp"

#include <tinyxml2.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <optional>

#include "mvtf/core/error.hpp"
#include "mvtf/io/bytes_io.hpp"
#include "mvtf/io/vtk_arrays.hpp"

namespace mvtf::io {

namespace {

using detail::File;
using detail::printable;
using tinyxml2::XMLElement;

using detail::Extent;

const std::pair<const char*, DType> kVtkTypes[] = {
    {"Int8", DType::i8},   {"UInt8", DType::u8},   {"Int16", DType::i16},   {"UInt16", DType::u16},
    {"Int32", DType::i32}, {"UInt32", DType::u32}, {"Int64", DType::i64},   {"UInt64", DType::u64},
    {"Float32", DType::f32}, {"Float64", DType::f64}};

const char* vtk_type_name(DType t) {
  for (const auto& [name, d] : kVtkTypes)
    if (d == t) return name;
  return "Float32";
}

// Everything the XML says, and the file's bytes the appended offsets point into.
struct Parsed {
  std::string path;
  std::string bytes;  // the file, up to the raw appended data if it has any
  std::uint64_t file_size = 0;
  std::unique_ptr<tinyxml2::XMLDocument> doc;
  bool big_endian = false;
  int header_bytes = 4;  // UInt32 or UInt64
  bool zlib = false;
  Extent whole{};
  VtkImageInfo info;
  struct Piece {
    Extent extent;
    std::map<std::string, const XMLElement*> arrays;
  };
  std::vector<Piece> pieces;
  std::uint64_t appended_begin = std::string::npos;  // file offset of the first byte after the '_'
  std::uint64_t appended_end = 0;
  bool appended_raw = false;
  std::vector<std::uint64_t> appended_offsets;  // sorted: a base64 array ends where the next begins
};

[[noreturn]] void bad(const Parsed& p, const std::string& what, const std::string& field) {
  throw FormatError(what, p.path, field);
}

std::vector<double> numbers(const Parsed& p, const XMLElement* e, const char* attr, std::size_t n, bool required) {
  const char* s = e->Attribute(attr);
  if (!s) {
    if (required) bad(p, std::string("<") + e->Name() + "> has no " + attr, attr);
    return {};
  }
  const auto words = detail::split_ws(s);
  std::vector<double> v;
  for (const auto& w : words) {
    double x = 0;
    const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), x);
    if (ec != std::errc() || end != w.data() + w.size() || !std::isfinite(x)) v.clear(), v.resize(n + 1);
    else v.push_back(x);
  }
  if (v.size() != n)
    bad(p, "\"" + printable(s) + "\" is not " + std::to_string(n) + " numbers", attr);
  return v;
}

Extent extent_of(const Parsed& p, const XMLElement* e, const char* attr) {
  const auto v = numbers(p, e, attr, 6, true);
  Extent x{};
  for (int i = 0; i < 6; ++i) {
    if (v[i] != std::floor(v[i]) || std::abs(v[i]) > 1e12) bad(p, "extent values must be whole numbers", attr);
    x[i] = static_cast<std::int64_t>(v[i]);
  }
  for (int a = 0; a < 3; ++a)
    if (x[2 * a + 1] < x[2 * a]) bad(p, "extent " + std::to_string(x[2 * a]) + ".." + std::to_string(x[2 * a + 1]) + " is empty", attr);
  return x;
}

// A Piece's Extent, which must lie inside the whole one.
Extent piece_extent(const Parsed& p, const XMLElement* piece, const Extent& whole) {
  const Extent x = extent_of(p, piece, "Extent");
  for (int a = 0; a < 3; ++a)
    if (x[2 * a] < whole[2 * a] || x[2 * a + 1] > whole[2 * a + 1])
      bad(p, "a Piece's Extent reaches outside the WholeExtent", "Extent");
  return x;
}

// Where a piece starts in the whole volume `v` (voxel indices), checked to fit: inside the
// whole extent in points can still mean outside it in cells (a flat piece of a volume has
// one cell layer the whole extent does not have there).
Index3 piece_start(const AnyVolume& v, const Extent& whole, const Extent& piece, const Index3& n, const std::string& path) {
  const Index3 start{piece[0] - whole[0], piece[2] - whole[2], piece[4] - whole[4]};
  for (int a = 0; a < 3; ++a)
    if (start[a] + n[a] > v.grid.dims[a]) throw FormatError("a Piece's cells reach outside the WholeExtent", path, "Extent");
  return start;
}

// A piece's values (n voxels, x fastest) copied into `v` row by row from `start` on.
void copy_rows(AnyVolume& v, const Index3& start, const Index3& n, const std::byte* values) {
  const std::size_t elem = dtype_size(v.dtype) * static_cast<std::size_t>(v.components);
  for (std::int64_t z = 0; z < n[2]; ++z)
    for (std::int64_t y = 0; y < n[1]; ++y)
      std::memcpy(v.bytes.data() + static_cast<std::size_t>(v.grid.offset(start[0], start[1] + y, start[2] + z)) * elem,
                  values + static_cast<std::size_t>(n[0] * (y + n[1] * z)) * elem, static_cast<std::size_t>(n[0]) * elem);
}

// An array without a Name (VTK itself names even unnamed scalars "Scalars_") is called by
// its place in the piece, "array 1", "array 2", ...
VtkArrayInfo array_info(const Parsed& p, const XMLElement* e, std::size_t index) {
  VtkArrayInfo a;
  const char* name = e->Attribute("Name");
  a.name = name && *name ? std::string(name) : "array " + std::to_string(index + 1);
  const char* type = e->Attribute("type");
  if (!type) bad(p, "no type", "DataArray " + a.name);
  bool known = false;
  for (const auto& [n, d] : kVtkTypes)
    if (std::strcmp(n, type) == 0) a.dtype = d, known = true;
  if (!known) bad(p, std::string("type \"") + printable(type) + "\" is not a number type (Int8 to Float64)", "DataArray " + a.name);
  const int comps = e->IntAttribute("NumberOfComponents", 1);
  if (comps < 1 || comps > 64) bad(p, "NumberOfComponents must be 1 to 64", "DataArray " + a.name);
  a.components = comps;
  return a;
}

std::unique_ptr<Parsed> parse(const std::string& path) {
  auto p = std::make_unique<Parsed>();
  p->path = path;
  {
    // Read up to the raw appended section (binary, often nearly all of the file: its arrays
    // are read from the file later, straight into place), else the whole file.
    File f(path, File::Mode::read);
    if (f.size() > memory_budget() * 2 + (1u << 20))
      throw FormatError("file is larger than the volume size limit allows", path, "size");
    constexpr std::size_t kChunk = std::size_t{1} << 16;
    std::size_t searched = 0;
    while (p->bytes.size() < f.size()) {
      const std::size_t old_size = p->bytes.size();
      p->bytes.resize(std::min<std::uint64_t>(f.size(), old_size + kChunk));
      f.read_exact(std::as_writable_bytes(std::span<char>(p->bytes).subspan(old_size)), "data");
      const std::size_t at = p->bytes.find("<AppendedData", searched);
      if (at != std::string::npos) {
        const std::size_t close = p->bytes.find('>', at);
        if (close != std::string::npos && p->bytes.find('_', close) != std::string::npos) {
          if (p->bytes.substr(at, close - at).find("encoding=\"raw\"") != std::string::npos) break;
          searched = std::string::npos;  // base64: the data is text, read it all
          continue;
        }
        searched = at;  // the tag goes on in the next chunk
      } else if (searched != std::string::npos) {
        searched = p->bytes.size() > 16 ? p->bytes.size() - 16 : 0;  // "<AppendedData" may straddle two chunks
      }
    }
    p->file_size = f.size();
  }
  // The raw appended section is binary: cut it off before parsing, and close the document.
  std::string cut;
  if (const std::size_t at = p->bytes.find("<AppendedData"); at != std::string::npos) {
    const std::size_t close = p->bytes.find('>', at);
    const std::size_t mark = close == std::string::npos ? close : p->bytes.find('_', close);
    if (mark == std::string::npos) bad(*p, "<AppendedData> has no '_' before its data", "AppendedData");
    const std::string tag = p->bytes.substr(at, close + 1 - at);
    p->appended_raw = tag.find("encoding=\"raw\"") != std::string::npos;
    if (!p->appended_raw && tag.find("encoding=\"base64\"") == std::string::npos)
      bad(*p, "encoding must be raw or base64", "AppendedData");
    p->appended_begin = mark + 1;
    p->appended_end = p->appended_raw ? p->file_size
                                      : std::min(p->bytes.size(), p->bytes.find('<', p->appended_begin));
    cut = p->bytes.substr(0, at) + "</VTKFile>";
  }
  const std::string& xml = cut.empty() ? p->bytes : cut;
  p->doc = std::make_unique<tinyxml2::XMLDocument>();
  if (p->doc->Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS)
    bad(*p, std::string("not well-formed XML: ") + p->doc->ErrorStr(), "xml");
  const XMLElement* root = p->doc->FirstChildElement("VTKFile");
  if (!root) bad(*p, "not a VTK XML file (no <VTKFile>)", "VTKFile");
  const char* type = root->Attribute("type");
  if (!type || std::strcmp(type, "ImageData") != 0)
    bad(*p, std::string("a VTK file of type ") + (type ? printable(type) : "(none)") +
                ", not ImageData: mvtf reads regular grids (.vti)",
        "type");
  if (const char* order = root->Attribute("byte_order")) {
    if (std::strcmp(order, "BigEndian") == 0) p->big_endian = true;
    else if (std::strcmp(order, "LittleEndian") != 0) bad(*p, "byte_order must be LittleEndian or BigEndian", "byte_order");
  }
  if (const char* h = root->Attribute("header_type")) {
    if (std::strcmp(h, "UInt64") == 0) p->header_bytes = 8;
    else if (std::strcmp(h, "UInt32") != 0) bad(*p, "header_type must be UInt32 or UInt64", "header_type");
  }
  if (const char* c = root->Attribute("compressor")) {
    if (std::strcmp(c, "vtkZLibDataCompressor") == 0) p->zlib = true;
    else if (*c)
      bad(*p, std::string(printable(c)) + " is not supported: save with ZLib or no compression", "compressor");
  }
  const XMLElement* image = root->FirstChildElement("ImageData");
  if (!image) bad(*p, "no <ImageData>", "ImageData");
  p->whole = extent_of(*p, image, "WholeExtent");
  const auto origin = numbers(*p, image, "Origin", 3, false);
  const auto spacing = numbers(*p, image, "Spacing", 3, false);
  const auto direction = numbers(*p, image, "Direction", 9, false);
  for (const XMLElement* piece = image->FirstChildElement("Piece"); piece; piece = piece->NextSiblingElement("Piece")) {
    Parsed::Piece pc;
    pc.extent = piece_extent(*p, piece, p->whole);
    p->pieces.push_back(std::move(pc));
  }
  if (p->pieces.empty()) bad(*p, "<ImageData> has no <Piece>", "Piece");
  // Point data when the first piece has any, else cell data.
  const XMLElement* first = image->FirstChildElement("Piece");
  const XMLElement* pd = first->FirstChildElement("PointData");
  p->info.cell_data = !(pd && pd->FirstChildElement("DataArray"));
  const char* data_tag = p->info.cell_data ? "CellData" : "PointData";
  std::size_t k = 0;
  for (const XMLElement* piece = first; piece; piece = piece->NextSiblingElement("Piece"), ++k) {
    const XMLElement* data = piece->FirstChildElement(data_tag);
    std::size_t index = 0;
    for (const XMLElement* e = data ? data->FirstChildElement("DataArray") : nullptr; e;
         e = e->NextSiblingElement("DataArray"), ++index) {
      const VtkArrayInfo a = array_info(*p, e, index);
      if (k == 0) {
        for (const auto& b : p->info.arrays)
          if (b.name == a.name) bad(*p, "two arrays are named \"" + printable(a.name) + "\"", "Name");
        p->info.arrays.push_back(a);
      }
      p->pieces[k].arrays[a.name] = e;
      if (const char* f = e->Attribute("format"); f && std::strcmp(f, "appended") == 0) {
        const std::int64_t off = e->Int64Attribute("offset", -1);
        if (off < 0) bad(*p, "an appended array needs a non-negative offset", "DataArray " + a.name + ": offset");
        p->appended_offsets.push_back(static_cast<std::uint64_t>(off));
      }
    }
  }
  if (p->info.arrays.empty()) bad(*p, "the file has no point or cell data arrays", "DataArray");
  std::sort(p->appended_offsets.begin(), p->appended_offsets.end());

  p->info.grid = detail::vtk_grid(origin, spacing, direction, p->whole, p->info.cell_data);
  return p;
}

// Base64 that restarts after padding (VTK pads the header and the data runs separately).
std::vector<std::byte> base64_decode(const Parsed& p, std::string_view s, const std::string& field) {
  static const auto table = [] {
    std::array<int, 256> t;
    t.fill(-1);
    const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(a[i])] = i;
    return t;
  }();
  std::vector<std::byte> out;
  out.reserve(s.size() / 4 * 3);
  int quad[4];
  int n = 0, pad = 0;
  auto flush = [&] {
    const std::uint32_t v = (quad[0] << 18) | (quad[1] << 12) | (quad[2] << 6) | quad[3];
    const int bytes = 3 - pad;
    for (int i = 0; i < bytes; ++i) out.push_back(static_cast<std::byte>((v >> (16 - 8 * i)) & 0xff));
    n = pad = 0;
  };
  for (char ch : s) {
    if (ch == ' ' || ch == '\n' || ch == '\r' || ch == '\t') continue;
    if (ch == '=') {
      if (n < 2) bad(p, "base64 padding in the wrong place", field);
      quad[n++] = 0;
      ++pad;
    } else {
      const int v = table[static_cast<unsigned char>(ch)];
      if (v < 0 || pad) bad(p, "not base64 data", field);
      quad[n++] = v;
    }
    if (n == 4) flush();
  }
  if (n != 0) bad(p, "base64 data ends in the middle of a group", field);
  return out;
}

// Where an array's binary form lies: decoded base64 in memory, or the file's raw appended
// section, which is read from the file in place (no copy of the whole file).
class Source {
 public:
  explicit Source(std::span<const std::byte> memory) : memory_(memory), size_(memory.size()) {}
  Source(const std::string& path, std::uint64_t begin, std::uint64_t size) : begin_(begin), size_(size) {
    file_.emplace(path, File::Mode::read);
  }
  std::uint64_t size() const { return size_; }
  // Fills `out` from byte `at` on; false if the source ends first.
  bool read(std::uint64_t at, std::span<std::byte> out) {
    if (at > size_ || size_ - at < out.size()) return false;
    if (!file_) {
      std::memcpy(out.data(), memory_.data() + at, out.size());
      return true;
    }
    file_->seek(begin_ + at);
    file_->read_exact(out, "data");
    return true;
  }

 private:
  std::span<const std::byte> memory_;
  std::optional<File> file_;
  std::uint64_t begin_ = 0, size_ = 0;
};

std::uint64_t header_number(const Parsed& p, Source& src, std::uint64_t index, const std::string& field) {
  std::array<std::byte, 8> b{};
  if (!src.read(index * static_cast<std::uint64_t>(p.header_bytes), std::span(b).first(p.header_bytes)))
    bad(p, "data ends inside its header", field);
  if (p.header_bytes == 4) {
    std::uint32_t v;
    std::memcpy(&v, b.data(), 4);
    return p.big_endian ? detail::byteswapped(v) : v;
  }
  std::uint64_t v;
  std::memcpy(&v, b.data(), 8);
  return p.big_endian ? detail::byteswapped(v) : v;
}

// The array's `expected` bytes from its binary form (header, then data or zlib blocks).
void unpack(const Parsed& p, Source& src, std::span<std::byte> out, const std::string& field) {
  const std::uint64_t expected = out.size();
  const auto h = static_cast<std::uint64_t>(p.header_bytes);
  if (!p.zlib) {
    const std::uint64_t n = header_number(p, src, 0, field);
    if (n != expected)
      bad(p, "holds " + std::to_string(n) + " bytes, its extent and type need " + std::to_string(expected), field);
    if (!src.read(h, out))
      bad(p, "data ends after " + std::to_string(src.size() - h) + " of " + std::to_string(n) + " bytes", field);
    return;
  }
  const std::uint64_t blocks = header_number(p, src, 0, field), block = header_number(p, src, 1, field),
                      last = header_number(p, src, 2, field);
  if (blocks == 0 || block == 0 || last > block || blocks > src.size() / h)
    bad(p, "compression header is not valid", field);
  const std::uint64_t total = (blocks - 1) * block + (last ? last : block);
  if (total != expected)
    bad(p, "holds " + std::to_string(total) + " bytes, its extent and type need " + std::to_string(expected), field);
  std::uint64_t at = (3 + blocks) * h, written = 0;
  std::vector<std::byte> packed;
  for (std::uint64_t i = 0; i < blocks; ++i) {
    const std::uint64_t csize = header_number(p, src, 3 + i, field);
    if (csize > src.size()) bad(p, "compressed block " + std::to_string(i) + " is cut short", field);
    packed.resize(csize);
    if (!src.read(at, packed)) bad(p, "compressed block " + std::to_string(i) + " is cut short", field);
    const std::uint64_t want = i + 1 == blocks ? expected - written : block;
    uLongf got = static_cast<uLongf>(want);
    if (::uncompress(reinterpret_cast<Bytef*>(out.data() + written), &got, reinterpret_cast<const Bytef*>(packed.data()),
                     static_cast<uLong>(csize)) != Z_OK ||
        got != want)
      bad(p, "compressed block " + std::to_string(i) + " is corrupt", field);
    at += csize;
    written += want;
  }
}

template <class T>
void parse_ascii(const Parsed& p, const char* text, std::span<std::byte> out, const std::string& field) {
  const std::size_t n = out.size() / sizeof(T);
  T* dst = reinterpret_cast<T*>(out.data());
  std::size_t i = 0;
  const char* s = text ? text : "";
  const char* end = s + std::strlen(s);
  while (true) {
    while (s < end && (*s == ' ' || *s == '\n' || *s == '\r' || *s == '\t')) ++s;
    if (s == end) break;
    if (i == n) bad(p, "has more than its " + std::to_string(n) + " values", field);
    const char* word_end = s;
    while (word_end < end && !(*word_end == ' ' || *word_end == '\n' || *word_end == '\r' || *word_end == '\t')) ++word_end;
    T v{};
    const auto r = std::from_chars(s, word_end, v);
    if (r.ec != std::errc() || r.ptr != word_end)
      bad(p, "\"" + printable(std::string_view(s, std::min<std::size_t>(word_end - s, 40))) + "\" is not a " +
                 std::string(vtk_type_name(dtype_of<T>())),
          field);
    dst[i++] = v;
    s = word_end;
  }
  if (i != n) bad(p, "has " + std::to_string(i) + " values, its extent needs " + std::to_string(n), field);
}

// One piece's values of one array into `out` (its size), native byte order.
void piece_values(const Parsed& p, const XMLElement* e, const VtkArrayInfo& a, std::span<std::byte> out) {
  const std::string field = "DataArray " + a.name;
  const VtkArrayInfo here = array_info(p, e, 0);
  if (here.dtype != a.dtype || here.components != a.components)
    bad(p, "the pieces disagree on this array's type or components", field);
  const std::size_t size = dtype_size(a.dtype);
  const char* format = e->Attribute("format");
  const std::string fmt = format ? format : "";
  if (fmt == "ascii") {
    if (a.dtype == DType::i8 || a.dtype == DType::u8) {
      // from_chars would read a char type as a character: go through int.
      std::vector<std::byte> wide(out.size() * 4);
      parse_ascii<std::int32_t>(p, e->GetText(), wide, field);
      const auto* w = reinterpret_cast<const std::int32_t*>(wide.data());
      for (std::size_t i = 0; i < out.size(); ++i) {
        const bool ok = a.dtype == DType::i8 ? (w[i] >= -128 && w[i] <= 127) : (w[i] >= 0 && w[i] <= 255);
        if (!ok) bad(p, std::to_string(w[i]) + " does not fit " + vtk_type_name(a.dtype), field);
        out[i] = static_cast<std::byte>(w[i] & 0xff);
      }
    } else {
      dispatch(a.dtype, [&](auto tag) { parse_ascii<decltype(tag)>(p, e->GetText(), out, field); });
    }
    return;  // text is in native order already
  }
  if (fmt == "binary") {
    const char* text = e->GetText();
    const auto raw = base64_decode(p, text ? text : "", field);
    Source src(raw);
    unpack(p, src, out, field);
  } else if (fmt == "appended") {
    if (p.appended_begin == std::string::npos) bad(p, "is appended but the file has no <AppendedData>", field);
    const auto off = static_cast<std::uint64_t>(e->Int64Attribute("offset", 0));
    const std::uint64_t span_size = p.appended_end - p.appended_begin;
    if (off >= span_size) bad(p, "offset " + std::to_string(off) + " lies past the appended data", field + ": offset");
    if (p.appended_raw) {
      Source src(p.path, p.appended_begin + off, span_size - off);
      unpack(p, src, out, field);
    } else {
      const auto next = std::upper_bound(p.appended_offsets.begin(), p.appended_offsets.end(), off);
      const std::uint64_t stop = next == p.appended_offsets.end() ? span_size : std::min(*next, span_size);
      const auto raw = base64_decode(p, {p.bytes.data() + p.appended_begin + off, stop - off}, field);
      Source src(raw);
      unpack(p, src, out, field);
    }
  } else {
    bad(p, "format must be ascii, binary or appended", field + ": format");
  }
  if (p.big_endian) detail::swap_bytes(out, size);
}

// The whole array: every piece copied into place by its extent.
AnyVolume read_array(const Parsed& p, const VtkArrayInfo& a) {
  AnyVolume v;
  v.grid = p.info.grid;
  v.dtype = a.dtype;
  v.components = a.components;
  v.bytes.resize(checked_byte_count(v.grid.dims, a.components, dtype_size(a.dtype), p.path, "DataArray " + a.name,
                                    sizeof(float)));
  std::int64_t covered = 0;
  for (const auto& piece : p.pieces) {
    const auto it = piece.arrays.find(a.name);
    if (it == piece.arrays.end()) bad(p, "a Piece lacks the array", "DataArray " + a.name);
    const Index3 n = detail::vtk_counts(piece.extent, p.info.cell_data);
    const Index3 start = piece_start(v, p.whole, piece.extent, n, p.path);
    covered += n[0] * n[1] * n[2];
    if (p.pieces.size() == 1 && n == v.grid.dims) {  // the usual file: straight into place
      piece_values(p, it->second, a, v.bytes);
      continue;
    }
    std::vector<std::byte> values(checked_byte_count(n, a.components, dtype_size(a.dtype), p.path, "DataArray " + a.name));
    piece_values(p, it->second, a, values);
    copy_rows(v, start, n, values.data());
  }
  if (covered < v.grid.voxel_count()) bad(p, "the Pieces do not cover the WholeExtent", "Extent");
  return v;
}

std::vector<std::string> component_names(const Parsed& p, const VtkArrayInfo& a) {
  const XMLElement* e = p.pieces.front().arrays.at(a.name);
  return detail::vtk_component_names(a.name, a.components, [e](int c) {
    const char* given = e->Attribute(("ComponentName" + std::to_string(c)).c_str());
    return std::string(given ? given : "");
  });
}

std::string xml_escaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\n': out += "&#10;"; break;
      default: out += c;
    }
  }
  return out;
}

// One array's appended bytes: [UInt64 header][data], or the zlib blocks with their header.
std::vector<std::byte> packed_array(std::span<const std::byte> data, DType dtype, const VtiWriteOptions& o,
                                    const std::string& path) {
  std::vector<std::byte> out;
  auto put = [&](std::uint64_t v) {
    const auto* b = reinterpret_cast<const std::byte*>(&v);
    out.insert(out.end(), b, b + 8);
  };
  if (!o.compress) {
    put(data.size());
    out.insert(out.end(), data.begin(), data.end());
    return out;
  }
  // Blocks as VTK's writer cuts them, bigger: a reader inflates one block at a time.
  constexpr std::size_t kBlock = std::size_t{1} << 20;
  const std::size_t blocks = (data.size() + kBlock - 1) / kBlock;
  std::vector<std::vector<std::byte>> packed;
  for (std::size_t i = 0; i < blocks; ++i)
    packed.push_back(detail::deflated(data.subspan(i * kBlock, std::min(kBlock, data.size() - i * kBlock)), o.level, dtype,
                                      detail::Wrapper::zlib, path));
  put(blocks);
  put(kBlock);
  put(data.size() % kBlock);
  for (const auto& b : packed) put(b.size());
  for (const auto& b : packed) out.insert(out.end(), b.begin(), b.end());
  return out;
}

}  // namespace

VtkImageInfo read_vti_info(const std::string& path) { return parse(path)->info; }

AnyVolume read_vti(const std::string& path, const std::string& array, bool* cell_data) {
  const auto p = parse(path);
  if (cell_data) *cell_data = p->info.cell_data;
  return detail::vtk_select(p->info.arrays, array, path, [&](std::size_t i) {
    const VtkArrayInfo& a = p->info.arrays[i];
    AnyVolume v = read_array(*p, a);
    v.component_names = component_names(*p, a);
    return v;
  });
}

namespace {

// A .pvti: the grid and array list of the whole, and one .vti per piece (Source, beside it),
// each holding its own extent as its WholeExtent, as vtkXMLPImageDataWriter writes them.
struct ParallelFile {
  VtkImageInfo info;
  Extent whole{};
  std::vector<std::pair<Extent, std::string>> pieces;  // extent, source path
};

ParallelFile parse_pvti(const std::string& path) {
  Parsed p;  // for the error helpers and the number parsing
  p.path = path;
  {
    File f(path, File::Mode::read);
    if (f.size() > (std::uint64_t{16} << 20)) bad(p, "a .pvti over 16 MB is not a parallel header", "size");
    p.bytes.resize(f.size());
    f.read_exact(std::as_writable_bytes(std::span<char>(p.bytes)), "data");
  }
  tinyxml2::XMLDocument doc;
  if (doc.Parse(p.bytes.data(), p.bytes.size()) != tinyxml2::XML_SUCCESS)
    bad(p, std::string("not well-formed XML: ") + doc.ErrorStr(), "xml");
  const XMLElement* root = doc.FirstChildElement("VTKFile");
  const char* type = root ? root->Attribute("type") : nullptr;
  if (!type || std::strcmp(type, "PImageData") != 0)
    bad(p, std::string("a VTK file of type ") + (type ? printable(type) : "(none)") + ", not PImageData", "type");
  const XMLElement* image = root->FirstChildElement("PImageData");
  if (!image) bad(p, "no <PImageData>", "PImageData");
  ParallelFile out;
  out.whole = extent_of(p, image, "WholeExtent");
  const XMLElement* data = image->FirstChildElement("PPointData");
  out.info.cell_data = !(data && data->FirstChildElement("PDataArray"));
  if (out.info.cell_data) data = image->FirstChildElement("PCellData");
  std::size_t index = 0;
  for (const XMLElement* e = data ? data->FirstChildElement("PDataArray") : nullptr; e;
       e = e->NextSiblingElement("PDataArray"), ++index)
    out.info.arrays.push_back(array_info(p, e, index));
  if (out.info.arrays.empty()) bad(p, "the file lists no point or cell data arrays", "PDataArray");
  for (const XMLElement* piece = image->FirstChildElement("Piece"); piece; piece = piece->NextSiblingElement("Piece")) {
    const Extent x = piece_extent(p, piece, out.whole);
    const char* source = piece->Attribute("Source");
    if (!source || !*source) bad(p, "a Piece has no Source", "Source");
    out.pieces.emplace_back(x, detail::sibling_path(path, source));
  }
  if (out.pieces.empty()) bad(p, "<PImageData> has no <Piece>", "Piece");
  const auto spacing = numbers(p, image, "Spacing", 3, false);
  const auto direction = numbers(p, image, "Direction", 9, false);
  const auto origin = numbers(p, image, "Origin", 3, false);
  out.info.grid = detail::vtk_grid(origin, spacing, direction, out.whole, out.info.cell_data);
  return out;
}

// Array `a` of the whole: each piece's file read and copied into place by its extent.
AnyVolume read_parallel_array(const ParallelFile& pf, const VtkArrayInfo& a, const std::string& path) {
  AnyVolume v;
  v.grid = pf.info.grid;
  v.dtype = a.dtype;
  v.components = a.components;
  v.bytes.resize(checked_byte_count(v.grid.dims, a.components, dtype_size(a.dtype), path, "PDataArray " + a.name,
                                    sizeof(float)));
  for (const auto& [extent, source] : pf.pieces) {
    bool cells = false;
    const AnyVolume part = read_vti(source, a.name, &cells);
    const Index3 n = detail::vtk_counts(extent, pf.info.cell_data);
    if (cells != pf.info.cell_data || part.grid.dims != n || part.dtype != a.dtype || part.components != a.components)
      throw FormatError("piece " + detail::file_name(source) + " does not hold " + a.name + " as the .pvti describes it",
                        path, "Piece");
    copy_rows(v, piece_start(v, pf.whole, extent, n, path), n, part.bytes.data());
  }
  v.component_names = detail::vtk_component_names(a.name, a.components, [](int) { return std::string(); });
  return v;
}

}  // namespace

VtkImageInfo read_pvti_info(const std::string& path) { return parse_pvti(path).info; }

AnyVolume read_pvti(const std::string& path, const std::string& array, bool* cell_data) {
  const ParallelFile pf = parse_pvti(path);
  if (cell_data) *cell_data = pf.info.cell_data;
  return detail::vtk_select(pf.info.arrays, array, path,
                            [&](std::size_t i) { return read_parallel_array(pf, pf.info.arrays[i], path); });
}

void write_vti(const std::string& path, const AnyVolume& volume, const VtiWriteOptions& options) {
  detail::checked_volume_bytes(volume, path);
  const Grid& g = volume.grid;
  const std::size_t size = dtype_size(volume.dtype);
  const auto n = static_cast<std::size_t>(volume.voxel_count());
  std::vector<std::vector<std::byte>> arrays;
  for (int c = 0; c < volume.components; ++c) {
    std::vector<std::byte> plane(n * size);
    for (std::size_t i = 0; i < n; ++i)
      std::memcpy(plane.data() + i * size, volume.bytes.data() + (i * volume.components + c) * size, size);
    arrays.push_back(packed_array(plane, volume.dtype, options, path));
  }
  auto name_of = [&](int c) {
    if (static_cast<std::size_t>(c) < volume.component_names.size() && !volume.component_names[c].empty())
      return volume.component_names[c];
    return volume.components == 1 ? std::string("values") : "component " + std::to_string(c);
  };
  std::string extent = "0 " + std::to_string(g.dims[0] - 1) + " 0 " + std::to_string(g.dims[1] - 1) + " 0 " +
                       std::to_string(g.dims[2] - 1);
  std::string direction;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) direction += (direction.empty() ? "" : " ") + detail::format_double(g.direction[r][c]);
  std::string xml = "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" "
                    "header_type=\"UInt64\"";
  if (options.compress) xml += " compressor=\"vtkZLibDataCompressor\"";
  xml += ">\n  <ImageData WholeExtent=\"" + extent + "\" Origin=\"" + detail::format_double(g.origin[0]) + " " +
         detail::format_double(g.origin[1]) + " " + detail::format_double(g.origin[2]) + "\" Spacing=\"" +
         detail::format_double(g.spacing[0]) + " " + detail::format_double(g.spacing[1]) + " " +
         detail::format_double(g.spacing[2]) + "\" Direction=\"" + direction + "\">\n    <Piece Extent=\"" + extent +
         "\">\n      <PointData Scalars=\"" + xml_escaped(name_of(0)) + "\">\n";
  std::uint64_t offset = 0;
  for (int c = 0; c < volume.components; ++c) {
    xml += std::string("        <DataArray type=\"") + vtk_type_name(volume.dtype) + "\" Name=\"" + xml_escaped(name_of(c)) +
           "\" format=\"appended\" offset=\"" + std::to_string(offset) + "\"/>\n";
    offset += arrays[c].size();
  }
  xml += "      </PointData>\n    </Piece>\n  </ImageData>\n  <AppendedData encoding=\"raw\">\n   _";
  File f(path, File::Mode::write);
  f.write(xml);
  for (const auto& a : arrays) f.write(a.data(), a.size());
  f.write(std::string_view("\n  </AppendedData>\n</VTKFile>\n"));
  f.close();
}

namespace detail {

Index3 vtk_counts(const Extent& x, bool cells) {
  Index3 n;
  for (int a = 0; a < 3; ++a) {
    const std::int64_t points = x[2 * a + 1] - x[2 * a] + 1;
    n[a] = cells ? std::max<std::int64_t>(points - 1, 1) : points;
  }
  return n;
}

Grid vtk_grid(const std::vector<double>& origin, const std::vector<double>& spacing,
              const std::vector<double>& direction, const Extent& whole, bool cells) {
  Grid g;
  g.dims = vtk_counts(whole, cells);
  if (!spacing.empty()) g.spacing = {spacing[0], spacing[1], spacing[2]};
  if (!direction.empty())
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) g.direction[r][c] = direction[3 * r + c];
  Vec3 start;
  for (int a = 0; a < 3; ++a) {
    const bool flat = whole[2 * a + 1] == whole[2 * a];
    start[a] = (static_cast<double>(whole[2 * a]) + (cells && !flat ? 0.5 : 0.0)) * g.spacing[a];
  }
  g.origin = origin.empty() ? Vec3{0, 0, 0} : Vec3{origin[0], origin[1], origin[2]};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) g.origin[r] += g.direction[r][c] * start[c];
  return g;
}

std::vector<std::string> vtk_component_names(const std::string& name, int components,
                                             const std::function<std::string(int)>& given) {
  if (components == 1) return {name};
  std::vector<std::string> names;
  for (int c = 0; c < components; ++c) {
    const std::string g = given(c);
    if (!g.empty()) names.push_back(name + "_" + g);
    else if (components == 3) names.push_back(name + "_" + std::string(1, static_cast<char>('X' + c)));
    else names.push_back(name + "_" + std::to_string(c));
  }
  return names;
}

AnyVolume vtk_select(const std::vector<VtkArrayInfo>& arrays, const std::string& array, const std::string& path,
                     const std::function<AnyVolume(std::size_t)>& read) {
  if (!array.empty()) {
    for (std::size_t i = 0; i < arrays.size(); ++i)
      if (arrays[i].name == array) return read(i);
    std::string have;
    for (const auto& a : arrays) have += (have.empty() ? "" : ", ") + a.name;
    throw ArgumentError("no array \"" + array + "\" in the file (it has " + have + ")", path, "variable");
  }
  if (arrays.size() == 1) return read(0);
  std::vector<Volume<float>> parts;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < arrays.size(); ++i) {
    const AnyVolume v = read(i);
    for (int c = 0; c < v.components; ++c) parts.push_back(v.to_float(c));
    names.insert(names.end(), v.component_names.begin(), v.component_names.end());
  }
  std::vector<const Volume<float>*> ptrs;
  for (const auto& part : parts) ptrs.push_back(&part);
  AnyVolume out = interleave(ptrs);
  out.component_names = std::move(names);
  return out;
}

}  // namespace detail

}  // namespace mvtf::io
