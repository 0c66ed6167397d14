// The bricked multiresolution Zarr store of §6.1.1 (layout and downsampling in
// store.hpp): metadata in the OME-Zarr 0.4 multiscales style (https://ngff.openmicroscopy.org/0.4/),
// one Zarr v2 array per attribute per level, bricks = chunks.
#include "mvtf/store/store.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <set>

#include "mvtf/core/error.hpp"

namespace mvtf::store {

namespace fs = std::filesystem;

namespace {

// One float32 array stored as a single chunk.
void write_table(const fs::path& dir, const Index3& dims, const std::vector<float>& flat) {
  ZarrArray arr;
  arr.dims = dims;
  arr.chunk = dims;
  arr.codec = {Codec::Kind::zstd, 3};
  if (static_cast<std::int64_t>(flat.size()) != arr.chunk_voxels())
    throw ArgumentError("table has " + std::to_string(flat.size()) + " values, its array " +
                        std::to_string(arr.chunk_voxels()), dir.string());
  write_zarray(dir, arr);
  const auto bytes = encode_floats(arr.codec, flat.data(), flat.size());
  write_file_atomic(dir / "0.0.0", bytes.data(), bytes.size());
}

std::vector<float> read_table(const fs::path& dir, const Index3& dims) {
  const ZarrArray z = read_zarray(dir);
  if (z.dims != dims || z.chunk != dims) throw FormatError("shape does not match the store", dir.string(), "shape");
  std::vector<std::byte> bytes;
  if (!read_file(dir / "0.0.0", bytes)) throw FormatError("missing", (dir / "0.0.0").string(), "chunk");
  std::vector<float> flat(static_cast<std::size_t>(z.chunk_voxels()));
  decode_floats(z.codec, bytes.data(), bytes.size(), flat.data(), flat.size(), (dir / "0.0.0").string());
  return flat;
}

}  // namespace


Index3 level_dims(const Index3& dims0, int level) {
  Index3 d = dims0;
  for (int l = 0; l < level; ++l)
    for (auto& v : d) v = (v + 1) / 2;
  return d;
}

int default_level_count(const Index3& dims0, const Index3& chunk) {
  int levels = 1;
  Index3 d = dims0;
  while (d[0] > chunk[0] || d[1] > chunk[1] || d[2] > chunk[2]) {
    for (auto& v : d) v = (v + 1) / 2;
    ++levels;
  }
  return levels;
}

void downsample_mean(const float* in, const Index3& n, float* out) {
  const Index3 m = {(n[0] + 1) / 2, (n[1] + 1) / 2, (n[2] + 1) / 2};
  for (std::int64_t z = 0; z < m[2]; ++z)
    for (std::int64_t y = 0; y < m[1]; ++y)
      for (std::int64_t x = 0; x < m[0]; ++x) {
        double sum = 0;
        int count = 0;
        for (std::int64_t dz = 0; dz < 2; ++dz) {
          const std::int64_t zz = 2 * z + dz;
          if (zz >= n[2]) break;
          for (std::int64_t dy = 0; dy < 2; ++dy) {
            const std::int64_t yy = 2 * y + dy;
            if (yy >= n[1]) break;
            for (std::int64_t dx = 0; dx < 2; ++dx) {
              const std::int64_t xx = 2 * x + dx;
              if (xx >= n[0]) break;
              sum += in[xx + n[0] * (yy + n[1] * zz)];
              ++count;
            }
          }
        }
        out[x + m[0] * (y + m[1] * z)] = static_cast<float>(sum / count);
      }
}

Index3 StoreInfo::bricks(int level) const {
  const Index3 d = dims(level);
  return {(d[0] + chunk[0] - 1) / chunk[0], (d[1] + chunk[1] - 1) / chunk[1], (d[2] + chunk[2] - 1) / chunk[2]};
}

Index3 range_block_for(const Index3& chunk) {
  return chunk[0] % 8 == 0 && chunk[1] % 8 == 0 && chunk[2] % 8 == 0 ? Index3{8, 8, 8} : chunk;
}

Index3 StoreInfo::range_blocks() const {
  return {(grid.dims[0] + range_block[0] - 1) / range_block[0], (grid.dims[1] + range_block[1] - 1) / range_block[1],
          (grid.dims[2] + range_block[2] - 1) / range_block[2]};
}

std::int64_t StoreInfo::range_block_count() const {
  const Index3 b = range_blocks();
  return b[0] * b[1] * b[2];
}

std::int64_t StoreInfo::brick_count(int level) const {
  const Index3 b = bricks(level);
  return b[0] * b[1] * b[2];
}

nlohmann::json StoreInfo::to_json() const {
  nlohmann::json attrs = nlohmann::json::array();
  for (std::size_t i = 0; i < attributes.size(); ++i) {
    // Until the build finishes the ranges are unknown (empty): written as [0, 0].
    const Range r = ranges.size() > i && ranges[i].min <= ranges[i].max ? ranges[i] : Range{};
    attrs.push_back({{"name", attributes[i]}, {"path", paths[i]}, {"range", {r.min, r.max}}});
  }
  nlohmann::json dims_per_level = nlohmann::json::array();
  for (int l = 0; l < levels; ++l) {
    const Index3 d = dims(l);
    dims_per_level.push_back({d[0], d[1], d[2]});
  }
  nlohmann::json dir = nlohmann::json::array();
  for (const auto& row : grid.direction) dir.push_back({row[0], row[1], row[2]});
  return {{"version", 1},
          {"attributes", attrs},
          {"dims", {grid.dims[0], grid.dims[1], grid.dims[2]}},
          {"spacing", {grid.spacing[0], grid.spacing[1], grid.spacing[2]}},
          {"origin", {grid.origin[0], grid.origin[1], grid.origin[2]}},
          {"direction", dir},
          {"axis_order", "dims, spacing, origin and chunks are x, y, z; Zarr shapes are z, y, x"},
          {"chunks", {chunk[0], chunk[1], chunk[2]}},
          {"range_block", {range_block[0], range_block[1], range_block[2]}},
          {"codec", codec_name(codec)},
          {"levels", levels},
          {"level_dims", dims_per_level},
          {"downsampling", "mean of the existing voxels of each 2x2x2 block (double accumulation)"},
          {"source", source},
          {"complete", complete},
          {"gmm", {{"components", gmm_components}, {"bins", gmm_bins}, {"array", gmm_components ? "gmm" : ""}}}};
}

StoreInfo StoreInfo::from_json(const nlohmann::json& root, const std::string& file) {
  if (!root.contains("mvtf_store")) throw FormatError("not an mvtf store (no \"mvtf_store\")", file, "mvtf_store");
  const auto& j = root["mvtf_store"];
  // .at() throughout: a const json's operator[] past an array's end is undefined behaviour
  // (found by fuzz_store_meta), .at() throws, and the catch below names the file.
  try {
    if (j.at("version") != 1) throw FormatError("only version 1 is read", file, "mvtf_store.version");
    // An integer, not a float: converting 8e72 to int64 is undefined behaviour.
    const auto integer = [&](const nlohmann::json& v, const char* key) {
      if (!v.is_number_integer()) throw FormatError("must be an integer", file, std::string("mvtf_store.") + key);
      return v.get<std::int64_t>();
    };
    StoreInfo s;
    for (int d = 0; d < 3; ++d) {
      s.grid.dims[d] = integer(j.at("dims").at(d), "dims");
      s.grid.spacing[d] = j.at("spacing").at(d).get<double>();
      s.grid.origin[d] = j.at("origin").at(d).get<double>();
      s.chunk[d] = integer(j.at("chunks").at(d), "chunks");
      s.range_block[d] = integer(j.at("range_block").at(d), "range_block");
      if (s.range_block[d] <= 0) throw FormatError("must be positive", file, "mvtf_store.range_block");
      for (int c = 0; c < 3; ++c) s.grid.direction[d][c] = j.at("direction").at(d).at(c).get<double>();
      if (s.grid.dims[d] <= 0 || s.chunk[d] <= 0) throw FormatError("must be positive", file, "mvtf_store.dims");
    }
    for (const auto& a : j.at("attributes")) {
      s.attributes.push_back(a.at("name").get<std::string>());
      s.paths.push_back(a.at("path").get<std::string>());
      s.ranges.push_back({a.at("range").at(0).get<float>(), a.at("range").at(1).get<float>()});
    }
    if (s.attributes.empty()) throw FormatError("no attributes", file, "mvtf_store.attributes");
    for (const auto& p : s.paths)
      if (p.empty() || p.find('/') != std::string::npos || p == "." || p == "..")
        throw FormatError("bad attribute path '" + p + "'", file, "mvtf_store.attributes.path");
    s.codec = parse_codec(j.at("codec").get<std::string>());
    const std::int64_t levels = integer(j.at("levels"), "levels");
    if (levels < 1 || levels > 40) throw FormatError("out of range", file, "mvtf_store.levels");
    s.levels = static_cast<int>(levels);
    s.source = j.value("source", "");
    s.complete = j.value("complete", false);
    if (j.contains("gmm")) {
      s.gmm_components = j["gmm"].value("components", 0);
      s.gmm_bins = j["gmm"].value("bins", 0);
    }
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(std::string("malformed: ") + e.what(), file, "mvtf_store");
  }
}

std::vector<std::string> attribute_paths(const std::vector<std::string>& names) {
  std::vector<std::string> out;
  std::set<std::string> used = {"gmm"};
  for (const auto& n : names) {
    std::string p = n;
    for (auto& c : p)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) c = '_';
    if (p.empty() || p[0] == '.') p = "_" + p;
    std::string u = p;
    for (int k = 2; used.count(u); ++k) u = p + "_" + std::to_string(k);
    used.insert(u);
    out.push_back(u);
  }
  return out;
}

void write_store_metadata(const fs::path& root, const StoreInfo& info) {
  fs::create_directories(root);
  write_json_atomic(root / ".zgroup", {{"zarr_format", 2}});
  write_json_atomic(root / ".zattrs", {{"mvtf_store", info.to_json()}});
  for (std::size_t a = 0; a < info.attributes.size(); ++a) {
    const fs::path g = root / info.paths[a];
    fs::create_directories(g);
    write_json_atomic(g / ".zgroup", {{"zarr_format", 2}});
    nlohmann::json datasets = nlohmann::json::array();
    for (int l = 0; l < info.levels; ++l) {
      const double f = std::ldexp(1.0, l);
      nlohmann::json scale = {info.grid.spacing[2] * f, info.grid.spacing[1] * f, info.grid.spacing[0] * f};
      nlohmann::json shift = nlohmann::json::array();
      for (int d = 2; d >= 0; --d) shift.push_back(info.grid.origin[d] + (f - 1) / 2 * info.grid.spacing[d]);
      datasets.push_back({{"path", std::to_string(l)},
                          {"coordinateTransformations",
                           {{{"type", "scale"}, {"scale", scale}}, {{"type", "translation"}, {"translation", shift}}}}});
      ZarrArray arr;
      arr.dims = info.dims(l);
      arr.chunk = info.chunk;
      arr.codec = info.codec;
      write_zarray(g / std::to_string(l), arr);
    }
    const nlohmann::json ms = {{"version", "0.4"},
                               {"name", info.attributes[a]},
                               {"axes",
                                {{{"name", "z"}, {"type", "space"}},
                                 {{"name", "y"}, {"type", "space"}},
                                 {{"name", "x"}, {"type", "space"}}}},
                               {"datasets", datasets},
                               {"type", "mean"},
                               {"metadata", {{"description", "2x2x2 mean of the existing voxels"}}}};
    write_json_atomic(g / ".zattrs", {{"multiscales", {ms}}});
  }
}

void write_gmm_array(const fs::path& root, const StoreInfo& info, const std::vector<BrickGaussian>& g) {
  const std::int64_t pairs = static_cast<std::int64_t>(info.attributes.size()) - 1;
  std::vector<float> flat;
  flat.reserve(g.size() * 6);
  for (const auto& e : g) flat.insert(flat.end(), {e.weight, e.mean[0], e.mean[1], e.sxx, e.sxy, e.syy});
  write_table(root / "gmm", {6, pairs * info.gmm_components, info.brick_count(0)}, flat);
}

void write_block_ranges(const fs::path& root, const StoreInfo& info, const std::vector<Range>& r) {
  std::vector<float> flat;
  flat.reserve(r.size() * 2);
  for (const auto& e : r) flat.insert(flat.end(), {e.min, e.max});
  write_table(root / "block_ranges", {2, info.range_block_count(), static_cast<std::int64_t>(info.attributes.size())},
              flat);
}

Range Store::range_over(std::size_t attribute, const Index3& lo, const Index3& hi) const {
  // Block c's entry covers [c·rb - 1, (c+1)·rb]. The blocks from (lo+1)/rb up to the first
  // whose footprint reaches hi cover lo .. hi; a macro cell's box is one block.
  const Index3 rb = info_.range_block, nb = info_.range_blocks();
  std::int64_t first[3], last[3];
  for (int d = 0; d < 3; ++d) {
    const std::int64_t l = std::max<std::int64_t>(0, lo[d]), h = std::min(hi[d], info_.grid.dims[d] - 1);
    first[d] = std::min(nb[d] - 1, (l + 1) / rb[d]);
    last[d] = std::clamp((h + rb[d] - 1) / rb[d] - 1, first[d], nb[d] - 1);
  }
  const Range* base = block_ranges_.data() + attribute * static_cast<std::size_t>(info_.range_block_count());
  float mn = std::numeric_limits<float>::infinity(), mx = -mn;
  for (std::int64_t z = first[2]; z <= last[2]; ++z)
    for (std::int64_t y = first[1]; y <= last[1]; ++y)
      for (std::int64_t x = first[0]; x <= last[0]; ++x) {
        const Range& r = base[brick_index(nb, {x, y, z})];
        mn = std::min(mn, r.min);
        mx = std::max(mx, r.max);
      }
  return {mn, mx};
}

std::span<const Range> Store::block_ranges(std::size_t attribute) const {
  if (block_ranges_.empty()) return {};
  const auto n = static_cast<std::size_t>(info_.range_block_count());
  return {block_ranges_.data() + attribute * n, n};
}

std::uint64_t store_checksum(const std::string& path) {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(path))
    if (e.is_regular_file() && e.path().filename().string().rfind(".tmp.", 0) != 0) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  };
  std::vector<std::byte> bytes;
  for (const auto& f : files) {
    const std::string rel = fs::relative(f, path).generic_string();
    mix(rel.data(), rel.size() + 1);
    read_file(f, bytes);
    mix(bytes.data(), bytes.size());
  }
  return h;
}

Store::Store(const std::string& path, bool allow_incomplete) : root_(path) {
  const fs::path attrs = root_ / ".zattrs";
  if (!fs::is_regular_file(attrs)) throw FormatError("not a Zarr store with .zattrs", path, ".zattrs");
  info_ = StoreInfo::from_json(read_json_file(attrs), attrs.string());
  if (!info_.complete && !allow_incomplete)
    throw FormatError("the store's build did not finish (run `mvtf store build` again to resume)", path,
                      "mvtf_store.complete");
  for (std::size_t a = 0; a < info_.attributes.size(); ++a)
    for (int l = 0; l < info_.levels; ++l) {
      const ZarrArray z = read_zarray(array_dir(l, a));
      if (z.dims != info_.dims(l) || z.chunk != info_.chunk)
        throw FormatError("shape or chunks differ from the store's metadata", array_dir(l, a).string(), "shape");
    }
  if (info_.complete) {
    const std::vector<float> r = read_table(
        root_ / "block_ranges", {2, info_.range_block_count(), static_cast<std::int64_t>(info_.attributes.size())});
    block_ranges_.resize(r.size() / 2);
    for (std::size_t i = 0; i < block_ranges_.size(); ++i) block_ranges_[i] = {r[2 * i], r[2 * i + 1]};
    // Brick ranges: the union of the blocks of each brick.
    const Index3 nb = info_.bricks(0), c = info_.chunk;
    const std::int64_t nbricks = info_.brick_count(0);
    brick_ranges_.resize(attribute_count() * static_cast<std::size_t>(nbricks));
    for (std::size_t a = 0; a < attribute_count(); ++a)
      for (std::int64_t b = 0; b < nbricks; ++b) {
        const Index3 bi = {b % nb[0], (b / nb[0]) % nb[1], b / (nb[0] * nb[1])};
        brick_ranges_[a * static_cast<std::size_t>(nbricks) + static_cast<std::size_t>(b)] =
            range_over(a, {bi[0] * c[0], bi[1] * c[1], bi[2] * c[2]},
                       {bi[0] * c[0] + c[0] - 1, bi[1] * c[1] + c[1] - 1, bi[2] * c[2] + c[2] - 1});
      }
  }
  if (info_.gmm_components > 0 && info_.complete) {
    const std::int64_t pairs = static_cast<std::int64_t>(info_.attributes.size()) - 1;
    const std::vector<float> flat = read_table(root_ / "gmm", {6, pairs * info_.gmm_components, info_.brick_count(0)});
    gmm_.resize(flat.size() / 6);
    for (std::size_t i = 0; i < gmm_.size(); ++i) {
      const float* f = &flat[i * 6];
      gmm_[i] = {f[0], {f[1], f[2]}, f[3], f[4], f[5]};
    }
  }
}

fs::path Store::array_dir(int level, std::size_t attribute) const {
  return root_ / info_.paths.at(attribute) / std::to_string(level);
}

fs::path Store::chunk_file(int level, std::size_t attribute, const Index3& brick) const {
  return array_dir(level, attribute) / ZarrArray::chunk_key(brick);
}

bool Store::has_brick(int level, std::size_t attribute, const Index3& brick) const {
  return fs::is_regular_file(chunk_file(level, attribute, brick));
}

void Store::read_brick(int level, std::size_t attribute, const Index3& brick, float* out) const {
  if (level < 0 || level >= info_.levels || attribute >= info_.attributes.size())
    throw ArgumentError("no level " + std::to_string(level) + " / attribute " + std::to_string(attribute), root_.string());
  const Index3 nb = info_.bricks(level);
  for (int d = 0; d < 3; ++d)
    if (brick[d] < 0 || brick[d] >= nb[d]) throw ArgumentError("brick index out of range", root_.string(), "brick");
  const fs::path file = chunk_file(level, attribute, brick);
  thread_local std::vector<std::byte> bytes;
  if (!read_file(file, bytes)) throw FormatError("chunk missing", file.string(), "chunk");
  decode_floats(info_.codec, bytes.data(), bytes.size(), out, static_cast<std::size_t>(info_.brick_voxels()),
                file.string());
}

void Store::read_box(int level, std::size_t attribute, const Index3& lo, const Index3& hi, float* out) const {
  const Index3 c = info_.chunk;
  const Index3 n = {hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
  std::vector<float> brick(static_cast<std::size_t>(info_.brick_voxels()));
  for (std::int64_t bz = lo[2] / c[2]; bz * c[2] < hi[2]; ++bz)
    for (std::int64_t by = lo[1] / c[1]; by * c[1] < hi[1]; ++by)
      for (std::int64_t bx = lo[0] / c[0]; bx * c[0] < hi[0]; ++bx) {
        read_brick(level, attribute, {bx, by, bz}, brick.data());
        const Index3 b0 = {bx * c[0], by * c[1], bz * c[2]};
        const Index3 s = {std::max(lo[0], b0[0]), std::max(lo[1], b0[1]), std::max(lo[2], b0[2])};
        const Index3 e = {std::min(hi[0], b0[0] + c[0]), std::min(hi[1], b0[1] + c[1]), std::min(hi[2], b0[2] + c[2])};
        for (std::int64_t z = s[2]; z < e[2]; ++z)
          for (std::int64_t y = s[1]; y < e[1]; ++y)
            std::memcpy(out + (s[0] - lo[0]) + n[0] * ((y - lo[1]) + n[1] * (z - lo[2])),
                        brick.data() + (s[0] - b0[0]) + c[0] * ((y - b0[1]) + c[1] * (z - b0[2])),
                        static_cast<std::size_t>(e[0] - s[0]) * sizeof(float));
      }
}

Volume<float> Store::read_volume(int level, std::size_t attribute) const {
  Grid g = info_.grid;
  g.dims = info_.dims(level);
  for (int d = 0; d < 3; ++d) {
    const double f = std::ldexp(1.0, level);
    g.origin[d] += (f - 1) / 2 * g.spacing[d];
    g.spacing[d] *= f;
  }
  checked_byte_count(g.dims, 1, sizeof(float), root_.string(), "level dims");
  Volume<float> v(g);
  read_box(level, attribute, {0, 0, 0}, g.dims, v.data());
  return v;
}

MultiVolume Store::read_level(int level) const {
  MultiVolume mv;
  for (std::size_t a = 0; a < attribute_count(); ++a) {
    Attribute& at = mv.add(info_.attributes[a], read_volume(level, a));
    if (level == 0 && a < info_.ranges.size()) at.range = info_.ranges[a];
  }
  return mv;
}

const BrickGaussian* Store::gaussians(std::int64_t brick, std::size_t pair) const {
  if (gmm_.empty()) return nullptr;
  const std::size_t pairs = info_.attributes.size() - 1;
  return &gmm_.at((static_cast<std::size_t>(brick) * pairs + pair) * static_cast<std::size_t>(info_.gmm_components));
}

bool is_store(const std::filesystem::path& path) {
  return std::filesystem::is_directory(path) && std::filesystem::exists(path / ".zattrs");
}

std::string human_bytes(std::uint64_t bytes) {
  char buf[32];
  if (bytes >= (std::uint64_t{1} << 30))
    std::snprintf(buf, sizeof buf, "%.1f GiB", static_cast<double>(bytes) / (1 << 30));
  else if (bytes >= (std::uint64_t{1} << 20))
    std::snprintf(buf, sizeof buf, "%.1f MiB", static_cast<double>(bytes) / (1 << 20));
  else if (bytes >= 1024)
    std::snprintf(buf, sizeof buf, "%.0f KiB", static_cast<double>(bytes) / (1 << 10));
  else
    std::snprintf(buf, sizeof buf, "%llu bytes", static_cast<unsigned long long>(bytes));
  return buf;
}

Dataset open_store_dataset(const std::string& path, std::uint64_t memory_budget, std::optional<int> level) {
  const Store st(path);
  const auto bytes = [&](int l) {
    const Index3 d = st.info().dims(l);
    return static_cast<std::uint64_t>(d[0] * d[1] * d[2]) * st.attribute_count() * sizeof(float);
  };
  if (level) {
    if (*level < 0 || *level >= st.levels())
      throw ArgumentError("level " + std::to_string(*level) + " is outside 0.." + std::to_string(st.levels() - 1),
                          path, "level");
  } else {
    int l = 0;
    while (l < st.levels() && bytes(l) > memory_budget) ++l;
    if (l == st.levels())
      throw ArgumentError("even the coarsest level (" + human_bytes(bytes(st.levels() - 1)) +
                              ") does not fit the memory budget of " + human_bytes(memory_budget),
                          path, "memory");
    level = l;
  }
  Dataset d;
  d.name = std::filesystem::path(path).filename().replace_extension().string();
  if (d.name.empty()) d.name = std::filesystem::path(path).parent_path().filename().replace_extension().string();
  d.attributes = st.read_level(*level);
  d.description = "store " + path + ": level " + std::to_string(*level) + " of " + std::to_string(st.levels()) +
                  " (" + d.attributes.grid().describe() + " of " + st.info().grid.describe() + "), read in core";
  return d;
}

}  // namespace mvtf::store
