// Zarr v2 float32 arrays and their chunk codecs (Zarr storage specification v2,
// https://zarr-specs.readthedocs.io/en/latest/v2/v2.0.html; codec parameters as numcodecs
// names them, so zarr-python reads the chunks). Compression goes through the
// context-based blosc and zstd calls: they are thread-safe, so chunks compress in parallel.
#include "mvtf/store/zarr.hpp"
#include "mvtf/core/json_limit.hpp"

#include <blosc.h>
#include <unistd.h>
#include <zstd.h>

#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <fstream>

#include "mvtf/core/error.hpp"
#include "mvtf/io/read_guard.hpp"

namespace mvtf::store {

namespace fs = std::filesystem;

Codec parse_codec(std::string_view text) {
  Codec c;
  std::string_view name = text;
  int level = -1;
  if (const auto colon = text.find(':'); colon != std::string_view::npos) {
    name = text.substr(0, colon);
    const auto digits = text.substr(colon + 1);
    const auto [p, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), level);
    if (ec != std::errc() || p != digits.data() + digits.size())
      throw ArgumentError("codec level must be an integer: " + std::string(text), {}, "codec");
  }
  if (name == "blosc" || name == "blosc-lz4") c = {Codec::Kind::blosc_lz4, 5};
  else if (name == "blosc-zstd") c = {Codec::Kind::blosc_zstd, 3};
  else if (name == "zstd") c = {Codec::Kind::zstd, 1};
  else if (name == "none") c = {Codec::Kind::none, 0};
  else throw ArgumentError("unknown codec '" + std::string(name) + "' (blosc, blosc-zstd, zstd, none)", {}, "codec");
  if (level >= 0) {
    const bool blosc = c.kind == Codec::Kind::blosc_lz4 || c.kind == Codec::Kind::blosc_zstd;
    if ((blosc && level > 9) || (c.kind == Codec::Kind::zstd && (level < 1 || level > 22)))
      throw ArgumentError("codec level " + std::to_string(level) + " out of range", {}, "codec");
    c.level = level;
  }
  return c;
}

std::string codec_name(const Codec& c) {
  switch (c.kind) {
    case Codec::Kind::blosc_lz4: return "blosc-lz4:" + std::to_string(c.level);
    case Codec::Kind::blosc_zstd: return "blosc-zstd:" + std::to_string(c.level);
    case Codec::Kind::zstd: return "zstd:" + std::to_string(c.level);
    case Codec::Kind::none: return "none";
  }
  return "none";
}

nlohmann::json codec_to_json(const Codec& c) {
  switch (c.kind) {
    case Codec::Kind::blosc_lz4:
    case Codec::Kind::blosc_zstd:
      return {{"id", "blosc"},
              {"cname", c.kind == Codec::Kind::blosc_lz4 ? "lz4" : "zstd"},
              {"clevel", c.level},
              {"shuffle", 1},
              {"blocksize", 0}};
    case Codec::Kind::zstd: return {{"id", "zstd"}, {"level", c.level}};
    case Codec::Kind::none: return nullptr;
  }
  return nullptr;
}

Codec codec_from_json(const nlohmann::json& j, const std::string& file) {
  if (j.is_null()) return {Codec::Kind::none, 0};
  if (!j.is_object() || !j.contains("id") || !j["id"].is_string())
    throw FormatError("compressor must be null or an object with an \"id\"", file, "compressor");
  const std::string id = j["id"];
  if (id == "zstd") return {Codec::Kind::zstd, j.value("level", 1)};
  if (id == "blosc") {
    const std::string cname = j.value("cname", "lz4");
    if (j.value("shuffle", 1) != 1)
      throw FormatError("only blosc byte shuffle (1) is supported", file, "compressor.shuffle");
    if (cname == "lz4") return {Codec::Kind::blosc_lz4, j.value("clevel", 5)};
    if (cname == "zstd") return {Codec::Kind::blosc_zstd, j.value("clevel", 5)};
    throw FormatError("blosc cname '" + cname + "' is not supported (lz4, zstd)", file, "compressor.cname");
  }
  throw FormatError("compressor '" + id + "' is not supported (blosc, zstd)", file, "compressor.id");
}

std::vector<std::byte> encode_floats(const Codec& c, const float* data, std::size_t count) {
  const std::size_t bytes = count * sizeof(float);
  std::vector<std::byte> out;
  switch (c.kind) {
    case Codec::Kind::none:
      out.resize(bytes);
      std::memcpy(out.data(), data, bytes);
      return out;
    case Codec::Kind::zstd: {
      out.resize(ZSTD_compressBound(bytes));
      const std::size_t n = ZSTD_compress(out.data(), out.size(), data, bytes, c.level);
      if (ZSTD_isError(n)) throw IoError(std::string("zstd: ") + ZSTD_getErrorName(n));
      out.resize(n);
      return out;
    }
    case Codec::Kind::blosc_lz4:
    case Codec::Kind::blosc_zstd: {
      out.resize(bytes + BLOSC_MAX_OVERHEAD);
      const int n = blosc_compress_ctx(c.level, BLOSC_SHUFFLE, sizeof(float), bytes, data, out.data(), out.size(),
                                       c.kind == Codec::Kind::blosc_lz4 ? "lz4" : "zstd", 0, 1);
      if (n <= 0) throw IoError("blosc compression failed (" + std::to_string(n) + ")");
      out.resize(static_cast<std::size_t>(n));
      return out;
    }
  }
  return out;
}

void decode_floats(const Codec& c, const std::byte* data, std::size_t size, float* out, std::size_t count,
                   const std::string& file) {
  const std::size_t bytes = count * sizeof(float);
  switch (c.kind) {
    case Codec::Kind::none:
      if (size != bytes)
        throw FormatError("chunk has " + std::to_string(size) + " bytes, expected " + std::to_string(bytes), file,
                          "chunk");
      std::memcpy(out, data, bytes);
      return;
    case Codec::Kind::zstd: {
      const std::size_t n = ZSTD_decompress(out, bytes, data, size);
      if (ZSTD_isError(n) || n != bytes)
        throw FormatError(std::string("zstd chunk does not decode to ") + std::to_string(bytes) + " bytes" +
                              (ZSTD_isError(n) ? std::string(": ") + ZSTD_getErrorName(n) : std::string()),
                          file, "chunk");
      return;
    }
    case Codec::Kind::blosc_lz4:
    case Codec::Kind::blosc_zstd: {
      std::size_t nbytes = 0, cbytes = 0, block = 0;
      if (size < BLOSC_MIN_HEADER_LENGTH) throw FormatError("blosc chunk shorter than its header", file, "chunk");
      blosc_cbuffer_sizes(data, &nbytes, &cbytes, &block);
      if (nbytes != bytes || cbytes != size)
        throw FormatError("blosc chunk holds " + std::to_string(nbytes) + " bytes in " + std::to_string(cbytes) +
                              ", expected " + std::to_string(bytes) + " in " + std::to_string(size),
                          file, "chunk");
      const int n = blosc_decompress_ctx(data, out, bytes, 1);
      if (n != static_cast<int>(bytes)) throw FormatError("blosc chunk does not decode", file, "chunk");
      return;
    }
  }
}

Index3 ZarrArray::chunk_grid() const {
  return {(dims[0] + chunk[0] - 1) / chunk[0], (dims[1] + chunk[1] - 1) / chunk[1],
          (dims[2] + chunk[2] - 1) / chunk[2]};
}

std::string ZarrArray::chunk_key(const Index3& c) {
  return std::to_string(c[2]) + "." + std::to_string(c[1]) + "." + std::to_string(c[0]);
}

void write_zarray(const fs::path& dir, const ZarrArray& a) {
  fs::create_directories(dir);
  const nlohmann::json j = {{"zarr_format", 2},
                            {"shape", {a.dims[2], a.dims[1], a.dims[0]}},
                            {"chunks", {a.chunk[2], a.chunk[1], a.chunk[0]}},
                            {"dtype", "<f4"},
                            {"compressor", codec_to_json(a.codec)},
                            {"fill_value", a.fill_value},
                            {"order", "C"},
                            {"filters", nullptr},
                            {"dimension_separator", "."}};
  write_json_atomic(dir / ".zarray", j);
}

namespace {
ZarrArray zarray_of(const nlohmann::json& j, const std::string& name) {
  auto need = [&](const char* key) -> const nlohmann::json& {
    if (!j.contains(key)) throw FormatError("missing", name, key);
    return j[key];
  };
  if (need("zarr_format") != 2) throw FormatError("only zarr_format 2 is read", name, "zarr_format");
  if (need("dtype") != "<f4") throw FormatError("only dtype <f4 is read", name, "dtype");
  if (j.value("order", "C") != "C") throw FormatError("only order C is read", name, "order");
  if (j.contains("filters") && !j["filters"].is_null() && !j["filters"].empty())
    throw FormatError("filters are not supported", name, "filters");
  if (j.value("dimension_separator", ".") != ".")
    throw FormatError("only dimension_separator \".\" is read", name, "dimension_separator");
  const auto& shape = need("shape");
  const auto& chunks = need("chunks");
  if (!shape.is_array() || shape.size() != 3) throw FormatError("must list 3 dimensions", name, "shape");
  if (!chunks.is_array() || chunks.size() != 3) throw FormatError("must list 3 dimensions", name, "chunks");
  // An integer, not a float: nlohmann converts 8e72 to int64 with undefined behaviour
  // (found by fuzz_zarr_array).
  const auto integer = [&](const nlohmann::json& v, const char* key) {
    if (!v.is_number_integer()) throw FormatError("dimensions must be integers", name, key);
    return v.get<std::int64_t>();
  };
  ZarrArray a;
  for (int d = 0; d < 3; ++d) {
    a.dims[d] = integer(shape[2 - d], "shape");
    a.chunk[d] = integer(chunks[2 - d], "chunks");
    if (a.dims[d] <= 0 || a.chunk[d] <= 0) throw FormatError("dimensions must be positive", name, "shape");
    if (a.dims[d] > (std::int64_t{1} << 31) || a.chunk[d] > (std::int64_t{1} << 31))
      throw FormatError("a dimension over 2^31 voxels", name, "shape");
  }
  // A chunk is one allocation when read: at most 2^28 floats (1 GiB), which also keeps
  // chunk_voxels() from overflowing.
  if (a.chunk[0] * a.chunk[1] > (std::int64_t{1} << 28) / a.chunk[2])
    throw FormatError("a chunk of over 2^28 values", name, "chunks");
  a.codec = codec_from_json(need("compressor"), name);
  if (j.contains("fill_value") && j["fill_value"].is_number()) {
    const double f = j["fill_value"].get<double>();
    if (!(std::abs(f) <= std::numeric_limits<float>::max())) throw FormatError("not a float32 value", name, "fill_value");
    a.fill_value = static_cast<float>(f);
  }
  return a;
}
}  // namespace

ZarrArray read_zarray(const fs::path& dir) {
  const fs::path file = dir / ".zarray";
  const std::string name = file.string();
  const nlohmann::json j = read_json_file(file);
  try {
    return zarray_of(j, name);
  } catch (const nlohmann::json::exception& e) {  // a value of the wrong type
    throw FormatError(std::string("malformed: ") + e.what(), name, ".zarray");
  }
}

void write_file_atomic(const fs::path& file, const void* data, std::size_t size) {
  static std::atomic<std::uint64_t> counter{0};
  const fs::path tmp = file.parent_path() / (".tmp." + std::to_string(::getpid()) + "." +
                                             std::to_string(counter.fetch_add(1)) + "." + file.filename().string());
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw IoError("cannot create", tmp.string());
  const bool ok = std::fwrite(data, 1, size, f) == size;
  if (std::fclose(f) != 0 || !ok) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw IoError("cannot write (disk full?)", tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) throw IoError("cannot rename into place: " + ec.message(), file.string());
}

void write_json_atomic(const fs::path& file, const nlohmann::json& j) {
  const std::string text = j.dump(2) + "\n";
  write_file_atomic(file, text.data(), text.size());
}

nlohmann::json read_json_file(const fs::path& file) {
  io::ReadGuard::check(file.string());
  std::ifstream in(file);
  if (!in) throw IoError("cannot open", file.string());
  try {
    return nlohmann::json::parse(in, json_depth_limit(file.string(), "json"));
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(std::string("not JSON: ") + e.what(), file.string());
  }
}

bool read_file(const fs::path& file, std::vector<std::byte>& out) {
  io::ReadGuard::check(file.string());  // a chunk symlinked out of the studio's roots is refused
  std::FILE* f = std::fopen(file.c_str(), "rb");
  if (!f) {
    if (errno == ENOENT) return false;
    throw IoError(std::string("cannot open: ") + std::strerror(errno), file.string());
  }
  std::fseek(f, 0, SEEK_END);
  const long size = std::ftell(f);
  std::fseek(f, 0, SEEK_SET);
  out.resize(static_cast<std::size_t>(size < 0 ? 0 : size));
  const bool ok = std::fread(out.data(), 1, out.size(), f) == out.size();
  std::fclose(f);
  if (!ok) throw IoError("short read", file.string());
  return true;
}

void remove_stale_temporaries(const fs::path& dir) {
  std::error_code ec;
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec))
    if (it->path().filename().string().rfind(".tmp.", 0) == 0) fs::remove(it->path(), ec);
}

}  // namespace mvtf::store
