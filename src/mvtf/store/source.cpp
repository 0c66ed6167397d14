// Streaming volume sources for `store build` (see source.hpp). The NRRD reader here
// parses only the header fields a box reader needs — type, dimension, sizes, endian,
// encoding, data file, line/byte skip — and the geometry (space directions or spacings,
// space origin, labels), after the NRRD0005 specification (teem, "NRRD format"); files
// this reader does not stream (multi-file data, ascii/hex/bzip2 encodings) are handed to
// io::read_nrrd whole. SEG-Y traces are read with segyio's segy_readsubtr: only the
// box's samples of each trace are decoded.
#include "mvtf/store/source.hpp"
#include "mvtf/core/json_limit.hpp"

#include <fcntl.h>
#include <segyio/segy.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "mvtf/core/error.hpp"
#include "mvtf/io/dataset_io.hpp"

namespace mvtf::store {

namespace fs = std::filesystem;

namespace {

std::string file_fingerprint(const std::string& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  struct stat st {};
  ::stat(path.c_str(), &st);
  return fs::absolute(path).string() + " size " + std::to_string(ec ? 0 : size) + " mtime " +
         std::to_string(static_cast<long long>(st.st_mtime));
}

bool ends_with(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (std::size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i]) return false;
  return true;
}

// A file of interleaved components at a byte offset: the layout raw sidecars and raw
// NRRD payloads share.
struct RawLayout {
  std::string file;
  std::uint64_t offset = 0;
  DType dtype = DType::f32;
  bool big_endian = false;
  int components = 1;
  double slope = 1, intercept = 0;
};

class RawSource final : public VolumeSource {
 public:
  RawSource(RawLayout layout, Grid grid, std::vector<std::string> names, std::string fingerprint)
      : layout_(std::move(layout)), grid_(grid), names_(std::move(names)), fingerprint_(std::move(fingerprint)) {
    fd_ = ::open(layout_.file.c_str(), O_RDONLY);
    if (fd_ < 0) throw IoError(std::string("cannot open: ") + std::strerror(errno), layout_.file);
    struct stat st {};
    ::fstat(fd_, &st);
    const std::uint64_t need = layout_.offset + static_cast<std::uint64_t>(grid_.voxel_count()) *
                                                    layout_.components * dtype_size(layout_.dtype);
    if (static_cast<std::uint64_t>(st.st_size) < need)
      throw FormatError("file has " + std::to_string(st.st_size) + " bytes, the header calls for " +
                            std::to_string(need),
                        layout_.file, "data");
  }
  ~RawSource() override {
    if (fd_ >= 0) ::close(fd_);
  }
  RawSource(const RawSource&) = delete;
  RawSource& operator=(const RawSource&) = delete;

  const Grid& grid() const override { return grid_; }
  const std::vector<std::string>& names() const override { return names_; }
  std::string fingerprint() const override { return fingerprint_; }

  void read_box(std::size_t attribute, const Index3& lo, const Index3& hi, float* out) const override {
    const std::size_t es = dtype_size(layout_.dtype);
    const std::int64_t nx = hi[0] - lo[0];
    const std::size_t row_bytes = static_cast<std::size_t>(nx) * layout_.components * es;
    std::vector<std::byte> row(row_bytes);
    for (std::int64_t z = lo[2]; z < hi[2]; ++z)
      for (std::int64_t y = lo[1]; y < hi[1]; ++y) {
        const std::uint64_t pos =
            layout_.offset + static_cast<std::uint64_t>(grid_.offset(lo[0], y, z)) * layout_.components * es;
        std::size_t done = 0;
        while (done < row_bytes) {
          const ssize_t n = ::pread(fd_, row.data() + done, row_bytes - done, static_cast<off_t>(pos + done));
          if (n <= 0) throw IoError("short read at byte " + std::to_string(pos + done), layout_.file);
          done += static_cast<std::size_t>(n);
        }
        float* dst = out + ((z - lo[2]) * (hi[1] - lo[1]) + (y - lo[1])) * nx;
        dispatch(layout_.dtype, [&](auto tag) {
          using T = decltype(tag);
          for (std::int64_t i = 0; i < nx; ++i) {
            T v;
            std::memcpy(&v, row.data() + (static_cast<std::size_t>(i) * layout_.components + attribute) * es, es);
            if constexpr (sizeof(T) > 1)
              if (layout_.big_endian) {
                std::byte b[sizeof(T)];
                std::memcpy(b, &v, sizeof(T));
                std::reverse(b, b + sizeof(T));
                std::memcpy(&v, b, sizeof(T));
              }
            dst[i] = static_cast<float>(static_cast<double>(v) * layout_.slope + layout_.intercept);
          }
        });
      }
  }

 private:
  RawLayout layout_;
  Grid grid_;
  std::vector<std::string> names_;
  std::string fingerprint_;
  int fd_ = -1;
};

class MemorySource final : public VolumeSource {
 public:
  MemorySource(const MultiVolume& mv, std::string fp) : mv_(mv), names_(mv.names()), fp_(std::move(fp)) {}
  const Grid& grid() const override { return mv_.grid(); }
  const std::vector<std::string>& names() const override { return names_; }
  std::string fingerprint() const override { return fp_; }
  void read_box(std::size_t attribute, const Index3& lo, const Index3& hi, float* out) const override {
    const Volume<float>& v = *mv_.at(attribute).volume;
    const std::int64_t nx = hi[0] - lo[0];
    for (std::int64_t z = lo[2]; z < hi[2]; ++z)
      for (std::int64_t y = lo[1]; y < hi[1]; ++y)
        std::memcpy(out + ((z - lo[2]) * (hi[1] - lo[1]) + (y - lo[1])) * nx, &v(lo[0], y, z),
                    static_cast<std::size_t>(nx) * sizeof(float));
  }

 private:
  const MultiVolume& mv_;
  std::vector<std::string> names_;
  std::string fp_;
};

// Owns a dataset read whole (formats without a streaming reader).
class WholeSource final : public VolumeSource {
 public:
  WholeSource(Dataset d, std::string fp) : d_(std::move(d)), inner_(d_.attributes, std::move(fp)) {}
  const Grid& grid() const override { return inner_.grid(); }
  const std::vector<std::string>& names() const override { return inner_.names(); }
  std::string fingerprint() const override { return inner_.fingerprint(); }
  void read_box(std::size_t a, const Index3& lo, const Index3& hi, float* out) const override {
    inner_.read_box(a, lo, hi, out);
  }

 private:
  Dataset d_;
  MemorySource inner_;
};

// Attributes gathered from several single-attribute sources of one grid (a manifest).
class ManifestSource final : public VolumeSource {
 public:
  struct Part {
    std::shared_ptr<VolumeSource> source;
    std::size_t component;
  };
  ManifestSource(std::vector<Part> parts, std::vector<std::string> names, std::string fp)
      : parts_(std::move(parts)), names_(std::move(names)), fp_(std::move(fp)) {}
  const Grid& grid() const override { return parts_.front().source->grid(); }
  const std::vector<std::string>& names() const override { return names_; }
  std::string fingerprint() const override { return fp_; }
  void read_box(std::size_t a, const Index3& lo, const Index3& hi, float* out) const override {
    parts_.at(a).source->read_box(parts_[a].component, lo, hi, out);
  }

 private:
  std::vector<Part> parts_;
  std::vector<std::string> names_;
  std::string fp_;
};

class SegySource final : public VolumeSource {
 public:
  explicit SegySource(const std::string& path) : path_(path), fp_(file_fingerprint(path)) {
    fp = segy_open(path.c_str(), "rb");
    if (!fp) throw IoError("cannot open", path);
    (void)segy_mmap(fp);  // faster when available; segyio falls back to stdio otherwise
    std::vector<char> bin(static_cast<std::size_t>(segy_binheader_size()));
    if (segy_binheader(fp, bin.data()) != SEGY_OK) throw FormatError("cannot read the binary header", path, "binary header");
    format_ = segy_format(bin.data());
    auto supported = [](int f) { return f == 1 || f == 2 || f == 3 || f == 5 || f == 8; };
    if (!supported(format_)) {
      const int swapped = ((format_ & 0xff) << 8) | ((format_ >> 8) & 0xff);
      if (!supported(swapped))
        throw FormatError("data sample format code " + std::to_string(format_) + " is not supported (1, 2, 3, 5, 8)",
                          path, "binary header format (bytes 3225-3226)");
      if (segy_set_format(fp, swapped | SEGY_LSB) != SEGY_OK || segy_binheader(fp, bin.data()) != SEGY_OK)
        throw FormatError("cannot re-read the little-endian binary header", path, "binary header");
      format_ = segy_format(bin.data());
    }
    samples_ = segy_samples(bin.data());
    trace0_ = segy_trace0(bin.data());
    if (samples_ <= 0) throw FormatError("sample count must be positive", path, "binary header samples");
    trace_bsize_ = segy_trsize(format_, samples_);
    int traces = 0, sorting = 0, offsets = 0, il = 0, xl = 0;
    if (segy_traces(fp, &traces, trace0_, trace_bsize_) != SEGY_OK || traces <= 0)
      throw FormatError("cannot count traces (truncated?)", path, "traces");
    if (segy_sorting(fp, 189, 193, SEGY_TR_OFFSET, &sorting, trace0_, trace_bsize_) != SEGY_OK)
      throw FormatError("traces do not form an inline/crossline grid", path, "sorting");
    if (segy_offsets(fp, 189, 193, traces, &offsets, trace0_, trace_bsize_) != SEGY_OK || offsets != 1)
      throw FormatError("pre-stack (several offsets) is not supported", path, "offsets");
    if (segy_lines_count(fp, 189, 193, sorting, offsets, &il, &xl, trace0_, trace_bsize_) != SEGY_OK ||
        static_cast<std::int64_t>(il) * xl != traces)
      throw FormatError("traces do not form one regular inline x crossline grid", path, "lines");
    inline_sorted_ = sorting == SEGY_INLINE_SORTING;
    std::vector<char> th(SEGY_TRACE_HEADER_SIZE);
    int dt = 0;
    if (segy_traceheader(fp, 0, th.data(), trace0_, trace_bsize_) == SEGY_OK)
      segy_get_field(th.data(), SEGY_TR_SAMPLE_INTER, &dt);
    grid_.dims = {il, xl, samples_};
    grid_.spacing = {1, 1, dt > 0 ? dt / 1000.0 : 1.0};
    names_ = {fs::path(path).stem().string()};
  }
  // Samples stored as 4-byte floats (IBM or IEEE): what segy_to_native turns into floats in place.
  bool float_samples() const { return format_ == 1 || format_ == 5; }
  ~SegySource() override {
    if (fp) segy_close(fp);
  }
  SegySource(const SegySource&) = delete;
  SegySource& operator=(const SegySource&) = delete;
  const Grid& grid() const override { return grid_; }
  const std::vector<std::string>& names() const override { return names_; }
  std::string fingerprint() const override { return fp_; }
  void read_box(std::size_t, const Index3& lo, const Index3& hi, float* out) const override {
    const std::int64_t nx = hi[0] - lo[0], ny = hi[1] - lo[1], nz = hi[2] - lo[2];
    std::vector<float> buf(static_cast<std::size_t>(nz)), range(static_cast<std::size_t>(nz));
    // segyio handles share a file position: one reader at a time.
    std::lock_guard lock(mutex_);
    for (std::int64_t x = lo[0]; x < hi[0]; ++x)
      for (std::int64_t y = lo[1]; y < hi[1]; ++y) {
        const int trace = static_cast<int>(inline_sorted_ ? x * grid_.dims[1] + y : y * grid_.dims[0] + x);
        if (segy_readsubtr(fp, trace, static_cast<int>(lo[2]), static_cast<int>(hi[2]), 1, buf.data(),
                           range.data(), trace0_, trace_bsize_) != SEGY_OK)
          throw FormatError("cannot read trace " + std::to_string(trace), path_, "trace");
        segy_to_native(format_, static_cast<long long>(nz), buf.data());
        for (std::int64_t z = 0; z < nz; ++z) out[(z * ny + (y - lo[1])) * nx + (x - lo[0])] = buf[z];
      }
  }

 private:
  segy_file* fp = nullptr;
  std::string path_, fp_;
  Grid grid_;
  std::vector<std::string> names_;
  int format_ = 1, samples_ = 0, trace_bsize_ = 0;
  long trace0_ = 0;
  bool inline_sorted_ = true;
  mutable std::mutex mutex_;
};

// ---- NRRD header -------------------------------------------------------------------

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t\r");
  const auto e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

std::vector<double> parse_vector(const std::string& tok, const std::string& path, const std::string& field) {
  std::vector<double> v;
  std::string inner = tok;
  if (inner.size() < 2 || inner.front() != '(' || inner.back() != ')')
    throw FormatError("expected a (x,y,z) vector, got '" + tok + "'", path, field);
  std::stringstream ss(inner.substr(1, inner.size() - 2));
  std::string part;
  while (std::getline(ss, part, ',')) v.push_back(std::stod(trim(part)));
  return v;
}

// Tokens of a "space directions" value: "none" or parenthesised vectors with spaces inside.
std::vector<std::string> vector_tokens(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  int depth = 0;
  for (char c : s) {
    if (c == '(') ++depth;
    if (c == ')') --depth;
    if ((c == ' ' || c == '\t') && depth == 0) {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else if (!(depth > 0 && c == ' ')) {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

std::unique_ptr<VolumeSource> open_nrrd(const std::string& path, const std::string& scratch_dir) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open", path);
  std::string line;
  std::getline(in, line);
  if (line.rfind("NRRD000", 0) != 0) throw FormatError("not a NRRD file (magic)", path, "magic");
  std::map<std::string, std::string> f;
  while (std::getline(in, line)) {
    line = trim(line);
    if (line.empty()) break;
    if (line[0] == '#' || line.find(":=") != std::string::npos) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) throw FormatError("header line without ':': " + line, path, "header");
    std::string key = line.substr(0, colon);
    for (auto& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (key == "datafile") key = "data file";
    if (key == "lineskip") key = "line skip";
    if (key == "byteskip") key = "byte skip";
    f[key] = trim(line.substr(colon + 1));
  }
  const std::uint64_t header_end = static_cast<std::uint64_t>(in.tellg());
  auto need = [&](const char* k) -> const std::string& {
    auto it = f.find(k);
    if (it == f.end()) throw FormatError("missing", path, k);
    return it->second;
  };
  const int dimension = std::stoi(need("dimension"));
  if (dimension != 3 && dimension != 4)
    throw FormatError("dimension " + std::to_string(dimension) + " (3, or 4 with components first)", path,
                      "dimension");
  std::vector<std::int64_t> sizes;
  {
    std::stringstream ss(need("sizes"));
    std::int64_t v;
    while (ss >> v) sizes.push_back(v);
  }
  if (static_cast<int>(sizes.size()) != dimension) throw FormatError("must list `dimension` sizes", path, "sizes");
  const int comp = dimension == 4 ? static_cast<int>(sizes[0]) : 1;
  const int off = dimension == 4 ? 1 : 0;
  std::string type = need("type");
  static const std::map<std::string, DType> types = {
      {"uchar", DType::u8},  {"unsigned char", DType::u8}, {"uint8", DType::u8},   {"uint8_t", DType::u8},
      {"signed char", DType::i8}, {"int8", DType::i8},     {"int8_t", DType::i8},  {"short", DType::i16},
      {"int16", DType::i16}, {"int16_t", DType::i16},      {"ushort", DType::u16}, {"unsigned short", DType::u16},
      {"uint16", DType::u16}, {"uint16_t", DType::u16},    {"int", DType::i32},    {"int32", DType::i32},
      {"int32_t", DType::i32}, {"uint", DType::u32},       {"unsigned int", DType::u32}, {"uint32", DType::u32},
      {"uint32_t", DType::u32}, {"longlong", DType::i64},  {"int64", DType::i64},  {"int64_t", DType::i64},
      {"ulonglong", DType::u64}, {"uint64", DType::u64},   {"uint64_t", DType::u64}, {"float", DType::f32},
      {"double", DType::f64}};
  const auto t = types.find(type);
  const std::string encoding = f.count("encoding") ? f["encoding"] : "raw";
  const bool gz = encoding == "gzip" || encoding == "gz";
  const bool streamable = t != types.end() && (encoding == "raw" || gz) && !f.count("line skip") &&
                          (!f.count("data file") || f["data file"].find(' ') == std::string::npos);
  if (!streamable) {
    Dataset d = io::open_dataset(path);
    return std::make_unique<WholeSource>(std::move(d), file_fingerprint(path));
  }

  Grid grid;
  for (int d = 0; d < 3; ++d) grid.dims[d] = sizes[off + d];
  if (f.count("space directions")) {
    const auto toks = vector_tokens(f["space directions"]);
    if (static_cast<int>(toks.size()) != dimension)
      throw FormatError("must list `dimension` entries", path, "space directions");
    for (int d = 0; d < 3; ++d) {
      const auto v = parse_vector(toks[off + d], path, "space directions");
      if (v.size() != 3) throw FormatError("vectors must have 3 entries", path, "space directions");
      const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      grid.spacing[d] = n;
      for (int r = 0; r < 3; ++r) grid.direction[r][d] = n > 0 ? v[r] / n : (r == d ? 1 : 0);
    }
  } else if (f.count("spacings")) {
    std::stringstream ss(f["spacings"]);
    std::vector<std::string> toks;
    std::string tk;
    while (ss >> tk) toks.push_back(tk);
    for (int d = 0; d < 3 && off + d < static_cast<int>(toks.size()); ++d)
      if (toks[off + d] != "nan" && toks[off + d] != "NaN") grid.spacing[d] = std::stod(toks[off + d]);
  }
  if (f.count("space origin")) {
    const auto v = parse_vector(f["space origin"], path, "space origin");
    if (v.size() == 3) grid.origin = {v[0], v[1], v[2]};
  }
  std::vector<std::string> names;
  if (comp > 1 && f.count("labels")) {
    // labels: "a,b,c" "" "" ""
    const std::string& l = f["labels"];
    const auto q0 = l.find('"'), q1 = l.find('"', q0 + 1);
    if (q0 != std::string::npos && q1 != std::string::npos) {
      std::stringstream ss(l.substr(q0 + 1, q1 - q0 - 1));
      std::string n;
      while (std::getline(ss, n, ',')) names.push_back(n);
    }
  }
  const std::string stem = fs::path(path).stem().string();
  if (static_cast<int>(names.size()) != comp) {
    names.clear();
    for (int c = 0; c < comp; ++c) names.push_back(comp == 1 ? stem : stem + "_" + std::to_string(c));
  }

  RawLayout layout;
  layout.dtype = t->second;
  layout.components = comp;
  layout.big_endian = f.count("endian") && f["endian"] == "big" && dtype_size(layout.dtype) > 1;
  layout.file = path;
  layout.offset = header_end;
  if (f.count("data file")) {
    const fs::path df = f["data file"];
    layout.file = df.is_absolute() ? df.string() : (fs::path(path).parent_path() / df).string();
    layout.offset = 0;
  }
  const std::uint64_t payload = static_cast<std::uint64_t>(grid.voxel_count()) * comp * dtype_size(layout.dtype);
  if (f.count("byte skip")) {
    const long long skip = std::stoll(f["byte skip"]);
    if (skip == -1 && !gz) {
      layout.offset = fs::file_size(layout.file) - payload;
    } else if (skip < 0) {
      throw FormatError("byte skip -1 with gzip is not defined", path, "byte skip");
    } else if (!gz) {
      layout.offset += static_cast<std::uint64_t>(skip);
    }
  }
  const std::string fp = file_fingerprint(path);
  if (gz) {
    // A gzip stream cannot be read at an offset; inflate it once, in bounded pieces, into a
    // scratch file the raw reader then serves boxes from.
    fs::create_directories(scratch_dir);
    const fs::path scratch = fs::path(scratch_dir) / (stem + ".inflated.raw");
    const int fd = ::open(layout.file.c_str(), O_RDONLY);
    if (fd < 0) throw IoError("cannot open", layout.file);
    ::lseek(fd, static_cast<off_t>(layout.offset), SEEK_SET);
    gzFile g = gzdopen(fd, "rb");
    if (!g) {
      ::close(fd);
      throw IoError("cannot open the gzip stream", layout.file);
    }
    std::FILE* outf = std::fopen(scratch.c_str(), "wb");
    if (!outf) {
      gzclose(g);
      throw IoError("cannot create", scratch.string());
    }
    std::vector<char> buf(std::size_t{8} << 20);
    std::uint64_t total = 0;
    while (total < payload) {
      const int n = gzread(g, buf.data(), static_cast<unsigned>(std::min<std::uint64_t>(buf.size(), payload - total)));
      if (n <= 0) break;
      if (std::fwrite(buf.data(), 1, static_cast<std::size_t>(n), outf) != static_cast<std::size_t>(n)) {
        std::fclose(outf);
        gzclose(g);
        throw IoError("cannot write (disk full?)", scratch.string());
      }
      total += static_cast<std::uint64_t>(n);
    }
    gzclose(g);
    std::fclose(outf);
    if (total != payload)
      throw FormatError("gzip payload has " + std::to_string(total) + " bytes, expected " + std::to_string(payload),
                        path, "data");
    layout.file = scratch.string();
    layout.offset = 0;
  }
  return std::make_unique<RawSource>(layout, grid, names, fp);
}

std::unique_ptr<VolumeSource> open_raw(const std::string& path) {
  const std::string sidecar = ends_with(path, ".json") ? path : path + ".json";
  const nlohmann::json j = [&] {
    std::ifstream in(sidecar);
    if (!in) throw IoError("cannot open the sidecar", sidecar);
    try {
      return nlohmann::json::parse(in, json_depth_limit(sidecar, "json"));
    } catch (const nlohmann::json::exception& e) {
      throw FormatError(std::string("not JSON: ") + e.what(), sidecar);
    }
  }();
  RawLayout layout;
  if (!j.contains("dims") || !j["dims"].is_array() || j["dims"].size() != 3)
    throw FormatError("must be [x, y, z]", sidecar, "dims");
  if (!j.contains("dtype") || !j["dtype"].is_string()) throw FormatError("missing", sidecar, "dtype");
  layout.dtype = parse_dtype(j["dtype"].get<std::string>());
  layout.big_endian = j.value("endian", "little") == "big";
  layout.components = j.value("components", 1);
  layout.offset = j.value("header_bytes", std::uint64_t{0});
  layout.slope = j.value("slope", 1.0);
  layout.intercept = j.value("intercept", 0.0);
  const std::string stem = ends_with(path, ".json") ? path.substr(0, path.size() - 5) : path;
  layout.file = ends_with(path, ".json")
                    ? (j.contains("file") ? (fs::path(sidecar).parent_path() / j["file"].get<std::string>()).string()
                                          : stem)
                    : path;
  Grid grid;
  for (int d = 0; d < 3; ++d) {
    grid.dims[d] = j["dims"][d].get<std::int64_t>();
    if (grid.dims[d] <= 0) throw FormatError("dimensions must be positive", sidecar, "dims");
  }
  if (j.contains("spacing")) for (int d = 0; d < 3; ++d) grid.spacing[d] = j["spacing"][d].get<double>();
  if (j.contains("origin")) for (int d = 0; d < 3; ++d) grid.origin[d] = j["origin"][d].get<double>();
  if (j.contains("direction"))
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) grid.direction[r][c] = j["direction"][r][c].get<double>();
  std::vector<std::string> names;
  if (j.contains("component_names")) names = j["component_names"].get<std::vector<std::string>>();
  if (static_cast<int>(names.size()) != layout.components) {
    names.clear();
    const std::string base = fs::path(stem).stem().string();
    for (int c = 0; c < layout.components; ++c)
      names.push_back(layout.components == 1 ? base : base + "_" + std::to_string(c));
  }
  return std::make_unique<RawSource>(layout, grid, names, file_fingerprint(layout.file));
}

std::unique_ptr<VolumeSource> open_manifest(const std::string& path, const nlohmann::json& j,
                                            const std::string& scratch) {
  if (!j.contains("attributes") || !j["attributes"].is_array() || j["attributes"].empty())
    throw FormatError("must be a non-empty array", path, "attributes");
  std::map<std::string, std::shared_ptr<VolumeSource>> opened;
  std::vector<ManifestSource::Part> parts;
  std::vector<std::string> names;
  std::string fp = file_fingerprint(path);
  for (std::size_t i = 0; i < j["attributes"].size(); ++i) {
    const auto& a = j["attributes"][i];
    const std::string field = "attributes[" + std::to_string(i) + "]";
    if (!a.contains("file") || !a["file"].is_string()) throw FormatError("missing", path, field + ".file");
    const fs::path file = a["file"].get<std::string>();
    const std::string full = file.is_absolute() ? file.string() : (fs::path(path).parent_path() / file).string();
    auto& src = opened[full];
    if (!src) src = open_source(full, scratch);
    const std::size_t c = a.value("component", std::size_t{0});
    if (c >= src->names().size())
      throw FormatError("component " + std::to_string(c) + " out of range", path, field + ".component");
    if (!parts.empty() && !src->grid().same_as(parts.front().source->grid()))
      throw FormatError("grid " + src->grid().describe() + " differs from the first attribute's", path, field);
    parts.push_back({src, c});
    names.push_back(a.value("name", src->names()[c]));
    fp += "; " + src->fingerprint();
  }
  return std::make_unique<ManifestSource>(std::move(parts), std::move(names), fp);
}

}  // namespace

std::unique_ptr<VolumeSource> open_source(const std::string& path, const std::string& scratch_dir) {
  if (!fs::is_regular_file(path)) throw IoError("no such file", path);
  if (ends_with(path, ".nrrd") || ends_with(path, ".nhdr")) return open_nrrd(path, scratch_dir);
  if (ends_with(path, ".sgy") || ends_with(path, ".segy")) {
    auto s = std::make_unique<SegySource>(path);
    if (s->float_samples()) return s;
    s.reset();
    Dataset d = io::open_dataset(path);
    return std::make_unique<WholeSource>(std::move(d), file_fingerprint(path));
  }
  if (ends_with(path, ".json")) {
    std::ifstream in(path);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in, json_depth_limit(path, "json"));
    } catch (const nlohmann::json::exception& e) {
      throw FormatError(std::string("not JSON: ") + e.what(), path);
    }
    if (j.contains("mvtf_dataset")) return open_manifest(path, j, scratch_dir);
    return open_raw(path);
  }
  if (fs::is_regular_file(path + ".json")) return open_raw(path);
  Dataset d = io::open_dataset(path);
  return std::make_unique<WholeSource>(std::move(d), file_fingerprint(path));
}

std::unique_ptr<VolumeSource> memory_source(const MultiVolume& mv, std::string fingerprint) {
  return std::make_unique<MemorySource>(mv, std::move(fingerprint));
}

}  // namespace mvtf::store
