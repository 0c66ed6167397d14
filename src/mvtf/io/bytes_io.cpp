// Byte-level plumbing for the volume formats: stdio files with path-naming errors, byte
// swapping, and zlib (RFC 1950/1952) inflate/deflate streaming between files and the
// caller's voxel buffer, so a payload is decoded once, in place, without a second copy.
#include "mvtf/io/bytes_io.hpp"
#include "mvtf/io/read_guard.hpp"

#include <sys/stat.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <vector>

namespace mvtf::io::detail {

File::File(const std::string& path, Mode mode, const std::string& field) : path_(path) {
  if (mode == Mode::read) ReadGuard::check(path);
  else WriteGuard::check(path);
  f_ = std::fopen(path.c_str(), mode == Mode::read ? "rb" : "wb");
  if (!f_)
    throw IoError(std::string(mode == Mode::read ? "cannot open: " : "cannot create: ") + std::strerror(errno),
                  path, field);
  if (mode == Mode::read) {
    struct stat st {};
    if (fstat(fileno(f_), &st) != 0 || !S_ISREG(st.st_mode)) {
      std::fclose(f_);
      f_ = nullptr;
      throw IoError("not a regular file", path, field);
    }
    size_ = static_cast<std::uint64_t>(st.st_size);
  }
}

File::~File() {
  if (f_) std::fclose(f_);
}

std::uint64_t File::tell() const {
  const off_t p = ftello(f_);
  if (p < 0) throw IoError(std::string("cannot tell position: ") + std::strerror(errno), path_);
  return static_cast<std::uint64_t>(p);
}

void File::seek(std::uint64_t offset) {
  if (offset > static_cast<std::uint64_t>(std::numeric_limits<off_t>::max()) ||
      fseeko(f_, static_cast<off_t>(offset), SEEK_SET) != 0)
    throw IoError("cannot seek to byte " + std::to_string(offset), path_);
}

void File::read_exact(std::span<std::byte> out, const std::string& field) {
  const std::size_t got = std::fread(out.data(), 1, out.size(), f_);
  if (got != out.size()) {
    if (std::ferror(f_)) throw IoError(std::string("read failed: ") + std::strerror(errno), path_, field);
    throw FormatError("truncated: needs " + std::to_string(out.size()) + " bytes, only " +
                          std::to_string(got) + " left in the file",
                      path_, field);
  }
}

void File::write(const void* data, std::size_t n) {
  if (n && std::fwrite(data, 1, n, f_) != n)
    throw IoError(std::string("write failed: ") + std::strerror(errno), path_);
}

void File::close() {
  std::FILE* f = f_;
  f_ = nullptr;
  if (f && std::fclose(f) != 0) throw IoError(std::string("close failed: ") + std::strerror(errno), path_);
}

void swap_bytes(std::span<std::byte> data, std::size_t elem_size) {
  const std::size_t n = data.size() / std::max<std::size_t>(elem_size, 1);
  auto run = [&](auto tag) {
    using U = decltype(tag);
    auto* p = data.data();
    for (std::size_t i = 0; i < n; ++i, p += sizeof(U)) {
      U v;
      std::memcpy(&v, p, sizeof v);
      v = byteswapped(v);
      std::memcpy(p, &v, sizeof v);
    }
  };
  switch (elem_size) {
    case 2: run(std::uint16_t{}); break;
    case 4: run(std::uint32_t{}); break;
    case 8: run(std::uint64_t{}); break;
    default: break;
  }
}

namespace {
bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }
}  // namespace

std::string trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && is_space(s[b])) ++b;
  while (e > b && is_space(s[e - 1])) --e;
  return std::string(s.substr(b, e - b));
}

std::vector<std::string> split_ws(std::string_view s) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_space(s[i])) ++i;
    std::size_t j = i;
    while (j < s.size() && !is_space(s[j])) ++j;
    if (j > i) out.emplace_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

std::string printable(std::string_view s) {
  std::string r;
  for (char c : s.substr(0, 64)) r += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  if (s.size() > 64) r += "...";
  return r;
}

std::optional<std::int64_t> parse_int(std::string_view t) {
  if (!t.empty() && t[0] == '+') t.remove_prefix(1);
  std::int64_t v;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size()) return std::nullopt;
  return v;
}

namespace {

// zlib takes lengths as uInt; feed it in pieces well below that.
constexpr std::size_t kZChunk = 1u << 30;

struct Inflater {
  z_stream zs{};
  Inflater(const std::string& path, const std::string& field) {
    // 15 + 32: accept a gzip or a zlib header (some NRRD writers emit bare zlib streams).
    if (inflateInit2(&zs, 15 + 32) != Z_OK) throw FormatError("cannot initialise zlib", path, field);
  }
  ~Inflater() { inflateEnd(&zs); }
};

}  // namespace

std::size_t inflate_into(File& in, std::uint64_t skip, std::span<std::byte> out,
                         const std::string& field) {
  Inflater inf(in.path(), field);
  z_stream& zs = inf.zs;
  std::vector<unsigned char> inbuf(1u << 18);
  std::vector<unsigned char> scratch(skip ? (1u << 16) : 0);
  std::uint64_t skipped = 0;
  std::size_t produced = 0;
  bool eof = false;
  auto refill = [&] {
    const std::size_t n = std::fread(inbuf.data(), 1, inbuf.size(), in.get());
    if (n == 0) {
      if (std::ferror(in.get()))
        throw IoError(std::string("read failed: ") + std::strerror(errno), in.path(), field);
      eof = true;
    }
    zs.next_in = inbuf.data();
    zs.avail_in = static_cast<uInt>(n);
  };
  while (produced < out.size() || skipped < skip) {
    if (zs.avail_in == 0 && !eof) refill();
    if (zs.avail_in == 0 && eof) break;  // input ended inside the stream: caller reports truncation
    unsigned char* dst;
    std::size_t room;
    if (skipped < skip) {
      dst = scratch.data();
      room = static_cast<std::size_t>(std::min<std::uint64_t>(scratch.size(), skip - skipped));
    } else {
      dst = reinterpret_cast<unsigned char*>(out.data()) + produced;
      room = std::min(out.size() - produced, kZChunk);
    }
    zs.next_out = dst;
    zs.avail_out = static_cast<uInt>(room);
    const int ret = inflate(&zs, Z_NO_FLUSH);
    const std::size_t got = room - zs.avail_out;
    if (skipped < skip) skipped += got;
    else produced += got;
    if (ret == Z_STREAM_END) {
      if (produced == out.size() && skipped == skip) break;
      // Another gzip member may follow (pigz and `cat a.gz b.gz` produce these).
      if (zs.avail_in == 0 && !eof) refill();
      if (zs.avail_in == 0 || zs.next_in[0] != 0x1f) break;
      if (inflateReset(&zs) != Z_OK) throw FormatError("cannot reset zlib", in.path(), field);
      continue;
    }
    if (ret == Z_BUF_ERROR && got == 0) continue;  // needs more input
    if (ret != Z_OK)
      throw FormatError(std::string("corrupt gzip stream (") + (zs.msg ? zs.msg : zError(ret)) + ")",
                        in.path(), field);
  }
  return produced;
}

bool deflate_runs_only(DType dtype) { return dtype == DType::f32 || dtype == DType::f64; }

namespace {

void deflate_stream(std::span<const std::byte> data, int level, DType dtype, Wrapper wrapper,
                    const std::function<void(const void*, std::size_t)>& sink, const std::string& path) {
  z_stream zs{};
  // 15 + 16: the gzip wrapper, what NRRD's "encoding: gzip" and .nii.gz expect; 15: the
  // zlib wrapper, what MetaImage's CompressedData is.
  const int window_bits = wrapper == Wrapper::gzip ? 15 + 16 : 15;
  if (deflateInit2(&zs, std::clamp(level, 0, 9), Z_DEFLATED, window_bits, 8,
                   deflate_runs_only(dtype) ? Z_RLE : Z_DEFAULT_STRATEGY) != Z_OK)
    throw IoError("cannot initialise zlib", path);
  struct Guard {
    z_stream* z;
    ~Guard() { deflateEnd(z); }
  } guard{&zs};
  std::vector<unsigned char> buf(1u << 20);
  std::size_t pos = 0;
  int flush = Z_NO_FLUSH;
  do {
    if (zs.avail_in == 0 && flush != Z_FINISH) {
      const std::size_t n = std::min(data.size() - pos, kZChunk);
      zs.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(data.data() + pos));
      zs.avail_in = static_cast<uInt>(n);
      pos += n;
      if (pos == data.size()) flush = Z_FINISH;
    }
    zs.next_out = buf.data();
    zs.avail_out = static_cast<uInt>(buf.size());
    const int ret = deflate(&zs, flush);
    if (ret == Z_STREAM_ERROR) throw IoError("zlib deflate failed", path);
    sink(buf.data(), buf.size() - zs.avail_out);
    if (ret == Z_STREAM_END) break;
  } while (true);
}

}  // namespace

void deflate_to(File& out, std::span<const std::byte> data, int level, DType dtype, Wrapper wrapper) {
  deflate_stream(data, level, dtype, wrapper, [&](const void* p, std::size_t n) { out.write(p, n); }, out.path());
}

std::vector<std::byte> deflated(std::span<const std::byte> data, int level, DType dtype, Wrapper wrapper,
                                const std::string& path) {
  std::vector<std::byte> out;
  deflate_stream(data, level, dtype, wrapper, [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const std::byte*>(p);
    out.insert(out.end(), b, b + n);
  }, path);
  return out;
}

std::uint64_t checked_volume_bytes(const AnyVolume& v, const std::string& path) {
  if (v.components < 1)
    throw ArgumentError("component count " + std::to_string(v.components) + " is not positive", path,
                        "components");
  std::uint64_t n;
  try {
    n = checked_byte_count(v.grid.dims, static_cast<std::uint64_t>(v.components), dtype_size(v.dtype),
                           path, "dims");
  } catch (const FormatError& e) {
    throw ArgumentError(e.message(), path, "dims");
  }
  if (v.bytes.size() != n)
    throw ArgumentError("volume holds " + std::to_string(v.bytes.size()) + " bytes, its dims, components and " +
                            std::string(dtype_name(v.dtype)) + " need " + std::to_string(n),
                        path, "bytes");
  if (!v.component_names.empty() && v.component_names.size() != static_cast<std::size_t>(v.components))
    throw ArgumentError(std::to_string(v.component_names.size()) + " component names for " +
                            std::to_string(v.components) + " components",
                        path, "component_names");
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(v.grid.spacing[i]) || v.grid.spacing[i] <= 0)
      throw ArgumentError("spacing must be positive and finite", path, "spacing");
    if (!std::isfinite(v.grid.origin[i])) throw ArgumentError("origin must be finite", path, "origin");
    for (int j = 0; j < 3; ++j)
      if (!std::isfinite(v.grid.direction[i][j]))
        throw ArgumentError("direction must be finite", path, "direction");
  }
  return n;
}

std::uint64_t data_file_size(const std::string& file, const std::string& header, const std::string& field) {
  ReadGuard::check(file);  // even its size is not to be learnt from outside the roots
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0)
    throw IoError("cannot open data file \"" + file + "\": " + std::strerror(errno), header, field);
  if (!S_ISREG(st.st_mode)) throw IoError("data file \"" + file + "\" is not a regular file", header, field);
  return static_cast<std::uint64_t>(st.st_size);
}

std::string sibling_path(const std::string& file, const std::string& name) {
  // A NUL would cut the name at the file system and open another file.
  if (name.find('\0') != std::string::npos)
    throw FormatError("names a file with a NUL character in its name", file, "file name");
  const std::filesystem::path p(name);
  if (p.is_absolute()) return name;
  const auto dir = std::filesystem::path(file).parent_path();
  return dir.empty() ? name : (dir / p).string();
}

std::string file_name(const std::string& path) {
  std::filesystem::path p(path);
  if (p.filename().empty()) p = p.parent_path();  // a folder named with a trailing slash
  return p.filename().string();
}

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

bool ends_with_icase(std::string_view s, std::string_view suffix) {
  if (s.size() < suffix.size()) return false;
  return std::equal(suffix.begin(), suffix.end(), s.end() - static_cast<std::ptrdiff_t>(suffix.size()),
                    [](char a, char b) {
                      return std::tolower(static_cast<unsigned char>(a)) ==
                             std::tolower(static_cast<unsigned char>(b));
                    });
}

std::string format_double(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace mvtf::io::detail
