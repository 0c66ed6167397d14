// The Zarr store: chunks equal the source at level 0 and the defined 2x2x2 mean above
// (checked against a direct reference), zarr-python reads every array identically,
// codecs round-trip, a killed build resumes and a different input is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "../python_reference.hpp"
#include "mvtf/attributes/gradient.hpp"
#include "mvtf/io/raw.hpp"
#include "mvtf/store/build.hpp"

using namespace mvtf;
using namespace mvtf::store;
namespace fs = std::filesystem;

namespace {

MultiVolume test_volume(Index3 dims, int attributes, std::uint32_t seed) {
  Grid g;
  g.dims = dims;
  g.spacing = {0.5, 1.0, 2.0};
  g.origin = {10, 20, 30};
  MultiVolume mv(g);
  std::mt19937 rng(seed);
  std::normal_distribution<float> nd(0, 1);
  for (int a = 0; a < attributes; ++a) {
    Volume<float> v(g);
    for (std::int64_t z = 0; z < dims[2]; ++z)
      for (std::int64_t y = 0; y < dims[1]; ++y)
        for (std::int64_t x = 0; x < dims[0]; ++x)
          v(x, y, z) = std::sin(0.1f * x + 0.3f * a) * std::cos(0.07f * y) + 0.01f * z + 0.2f * nd(rng);
    mv.add("attr " + std::to_string(a), std::move(v));
  }
  return mv;
}

// Level l by its definition, straight from level 0: voxel i of level l is the mean of the
// level-(l-1) voxels 2i, 2i+1 that exist, applied l times.
Volume<float> reference_level(const Volume<float>& v0, int level) {
  Volume<float> cur = v0;
  for (int l = 0; l < level; ++l) {
    Grid g = cur.grid();
    const Index3 n = g.dims;
    g.dims = {(n[0] + 1) / 2, (n[1] + 1) / 2, (n[2] + 1) / 2};
    Volume<float> next(g);
    for (std::int64_t z = 0; z < g.dims[2]; ++z)
      for (std::int64_t y = 0; y < g.dims[1]; ++y)
        for (std::int64_t x = 0; x < g.dims[0]; ++x) {
          double s = 0;
          int c = 0;
          for (std::int64_t zz = 2 * z; zz < std::min(n[2], 2 * z + 2); ++zz)
            for (std::int64_t yy = 2 * y; yy < std::min(n[1], 2 * y + 2); ++yy)
              for (std::int64_t xx = 2 * x; xx < std::min(n[0], 2 * x + 2); ++xx) {
                s += cur(xx, yy, zz);
                ++c;
              }
          next(x, y, z) = static_cast<float>(s / c);
        }
    cur = std::move(next);
  }
  return cur;
}

fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("mvtf_store_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

BuildOptions small_options() {
  BuildOptions o;
  o.chunk = {16, 8, 12};
  o.memory_budget = std::uint64_t{512} << 20;
  o.gmm_components = 0;
  return o;
}

}  // namespace

TEST(ZarrCodec, EveryCodec_RoundTripsExactly) {
  std::vector<float> v(5000);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = std::sin(0.01f * i) * 100.f;
  for (const char* name : {"blosc", "blosc-zstd", "zstd", "none", "zstd:9", "blosc:1"}) {
    const Codec c = parse_codec(name);
    const auto bytes = encode_floats(c, v.data(), v.size());
    std::vector<float> back(v.size());
    decode_floats(c, bytes.data(), bytes.size(), back.data(), back.size(), "x");
    EXPECT_EQ(back, v) << name;
    EXPECT_EQ(codec_from_json(codec_to_json(c), "x"), c) << name;
  }
  EXPECT_THROW(parse_codec("lzma"), ArgumentError);
  EXPECT_THROW(parse_codec("zstd:99"), ArgumentError);
}

TEST(ZarrCodec, CorruptChunk_FormatError) {
  std::vector<float> v(4096, 1.5f);
  const Codec c = parse_codec("blosc");
  auto bytes = encode_floats(c, v.data(), v.size());
  bytes.resize(bytes.size() / 2);
  EXPECT_THROW(decode_floats(c, bytes.data(), bytes.size(), v.data(), v.size(), "x"), FormatError);
  const Codec z = parse_codec("zstd");
  auto zb = encode_floats(z, v.data(), v.size());
  EXPECT_THROW(decode_floats(z, zb.data(), zb.size(), v.data(), v.size() - 1, "x"), FormatError);
}

TEST(StoreLevels, Dims_HalveRoundingUp) {
  EXPECT_EQ(level_dims({70, 45, 33}, 1), (Index3{35, 23, 17}));
  EXPECT_EQ(level_dims({70, 45, 33}, 3), (Index3{9, 6, 5}));
  EXPECT_EQ(default_level_count({70, 45, 33}, {16, 8, 12}), 4);  // 70 -> 35 -> 18 -> 9 (and 45 -> 6)
  EXPECT_EQ(default_level_count({64, 64, 64}, {64, 64, 64}), 1);
}

TEST(StoreBuild, OddDims_Level0EqualsSourceAndLevelsEqualDefinedMean) {
  const MultiVolume mv = test_volume({70, 45, 33}, 3, 7);
  const fs::path out = temp_dir("levels");
  auto src = memory_source(mv);
  const BuildReport r = build_store(*src, out.string(), small_options());
  const Store s(out.string());
  ASSERT_EQ(s.levels(), 4);
  EXPECT_EQ(r.chunks_kept, 0u);
  std::uint64_t chunks = 0;
  for (int l = 0; l < 4; ++l) chunks += static_cast<std::uint64_t>(s.info().brick_count(l)) * 3;
  EXPECT_EQ(r.chunks_written, chunks);
  for (std::size_t a = 0; a < 3; ++a) {
    const Volume<float>& v0 = *mv.at(a).volume;
    EXPECT_EQ(s.read_volume(0, a).values(), v0.values());
    for (int l = 1; l < 4; ++l) {
      const Volume<float> ref = reference_level(v0, l);
      const Volume<float> got = s.read_volume(l, a);
      ASSERT_EQ(got.dims(), ref.dims());
      EXPECT_EQ(got.values(), ref.values()) << "attribute " << a << " level " << l;
    }
    const Range r0 = value_range(v0.view());
    EXPECT_EQ(s.info().ranges[a].min, r0.min);
    EXPECT_EQ(s.info().ranges[a].max, r0.max);
  }
  EXPECT_EQ(s.info().attributes[1], "attr 1");
  EXPECT_EQ(s.info().paths[1], "attr_1");
  // Edge chunk padding is the fill value.
  std::vector<float> brick(static_cast<std::size_t>(s.info().brick_voxels()));
  s.read_brick(0, 0, {4, 5, 2}, brick.data());  // x 64..79 of 70, y 40..47 of 45, z 24..35 of 33
  EXPECT_EQ(brick[6], 0.f);
  EXPECT_EQ(brick[5], (*mv.at(0).volume)(69, 40, 24));
  EXPECT_EQ(brick[static_cast<std::size_t>(16 * 5)], 0.f);  // y = 45 is outside
  fs::remove_all(out);
}

TEST(StoreBuild, ZarrPython_ReadsEveryArrayIdentically) {
  if (std::system("/usr/bin/python3 -c 'import zarr, numcodecs' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "python3-zarr missing";
  const MultiVolume mv = test_volume({37, 29, 21}, 2, 3);
  for (const char* codec : {"blosc", "zstd"}) {
    const fs::path out = temp_dir(std::string("py_") + codec);
    BuildOptions o = small_options();
    o.codec = parse_codec(codec);
    auto src = memory_source(mv);
    build_store(*src, out.string(), o);
    const Store s(out.string());
    nlohmann::json input = {{"store", out.string()}, {"arrays", nlohmann::json::array()}};
    for (std::size_t a = 0; a < 2; ++a)
      for (int l = 0; l < s.levels(); ++l) {
        const Volume<float> v = s.read_volume(l, a);
        const fs::path f = out / ("expect_" + std::to_string(a) + "_" + std::to_string(l) + ".f32");
        std::ofstream(f, std::ios::binary).write(reinterpret_cast<const char*>(v.data()), v.size() * 4);
        input["arrays"].push_back({{"path", s.info().paths[a] + "/" + std::to_string(l)},
                                   {"file", f.string()},
                                   {"shape", {v.dims()[2], v.dims()[1], v.dims()[0]}}});
      }
    const nlohmann::json got = pyref::run_python(input, R"(
import zarr
root = zarr.open_group(data['store'], mode='r')
out = []
for a in data['arrays']:
    arr = root[a['path']]
    mine = np.fromfile(a['file'], dtype='<f4').reshape(a['shape'])
    z = arr[...]
    out.append({'shape': list(z.shape), 'equal': bool(np.array_equal(z, mine)), 'dtype': str(z.dtype)})
ms = root[data['arrays'][0]['path'].split('/')[0]].attrs['multiscales'][0]
print(json.dumps({'arrays': out, 'levels': len(ms['datasets']), 'name': ms['name'],
                  'scale1': ms['datasets'][1]['coordinateTransformations'][0]['scale']}))
)");
    ASSERT_TRUE(got.contains("arrays")) << codec;
    ASSERT_EQ(got["arrays"].size(), input["arrays"].size());
    for (std::size_t i = 0; i < got["arrays"].size(); ++i) {
      EXPECT_TRUE(got["arrays"][i]["equal"].get<bool>()) << codec << " " << input["arrays"][i]["path"];
      EXPECT_EQ(got["arrays"][i]["shape"], input["arrays"][i]["shape"]);
      EXPECT_EQ(got["arrays"][i]["dtype"], "float32");
    }
    EXPECT_EQ(got["levels"], s.levels());
    EXPECT_EQ(got["name"], "attr 0");
    EXPECT_EQ(got["scale1"], nlohmann::json({4.0, 2.0, 1.0}));  // (z, y, x) spacing x 2
    fs::remove_all(out);
  }
}

TEST(StoreBuild, KilledBuild_ResumesKeepingFinishedChunksOnly) {
  const MultiVolume mv = test_volume({40, 30, 20}, 2, 11);
  const fs::path out = temp_dir("resume");
  auto src = memory_source(mv, "volume A");
  build_store(*src, out.string(), small_options());
  // What a kill leaves: some chunks never written, a temp file half written, the
  // metadata still saying incomplete.
  const Store s(out.string());
  fs::remove(s.chunk_file(0, 1, {1, 2, 0}));
  fs::remove(s.chunk_file(1, 0, {0, 1, 0}));
  fs::remove(s.chunk_file(2, 1, {0, 0, 0}));
  std::ofstream(s.array_dir(0, 1) / ".tmp.99.0.0.2.1", std::ios::binary) << "partial";
  auto j = read_json_file(out / ".zattrs");
  j["mvtf_store"]["complete"] = false;
  write_json_atomic(out / ".zattrs", j);
  EXPECT_THROW(Store(out.string()), FormatError);

  const BuildReport r = build_store(*src, out.string(), small_options());
  EXPECT_EQ(r.chunks_written, 3u);
  EXPECT_FALSE(fs::exists(s.array_dir(0, 1) / ".tmp.99.0.0.2.1"));
  const Store again(out.string());
  EXPECT_EQ(again.read_volume(0, 1).values(), mv.at(1).volume->values());
  EXPECT_EQ(again.read_volume(2, 1).values(), reference_level(*mv.at(1).volume, 2).values());
  EXPECT_EQ(again.info().ranges[1].max, value_range(mv.at(1).volume->view()).max);

  auto other = memory_source(mv, "volume B");
  EXPECT_THROW(build_store(*other, out.string(), small_options()), ArgumentError);
  fs::remove_all(out);
}

TEST(StoreBuild, RawSourceBigEndianInt16_EqualsReadRaw) {
  const fs::path dir = temp_dir("raw");
  fs::create_directories(dir);
  Grid g;
  g.dims = {23, 17, 9};
  g.spacing = {1, 2, 3};
  Volume<std::int16_t> v(g);
  for (std::int64_t i = 0; i < v.size(); ++i) v[i] = static_cast<std::int16_t>((i * 37) % 2000 - 1000);
  AnyVolume any = to_any(v);
  any.slope = 0.5;
  io::write_raw((dir / "v.raw").string(), any, true);
  auto src = open_source((dir / "v.raw.json").string(), (dir / "scratch").string());
  EXPECT_EQ(src->grid().dims, g.dims);
  BuildOptions o = small_options();
  build_store(*src, (dir / "s.zarr").string(), o);
  const Store s((dir / "s.zarr").string());
  const Volume<float> expect = io::read_raw((dir / "v.raw").string()).to_float();
  EXPECT_EQ(s.read_volume(0, 0).values(), expect.values());
  EXPECT_EQ(s.info().grid.spacing, g.spacing);
  fs::remove_all(dir);
}

TEST(StoreBuild, DerivedGradientWithHalos_EqualsInCoreGradient) {
  const MultiVolume mv = test_volume({37, 29, 21}, 2, 13);
  const fs::path out = temp_dir("derive");
  std::shared_ptr<const VolumeSource> src = memory_source(mv);
  const Derivation d = parse_derivation("grad=attr 1", *src);
  EXPECT_EQ(d.from, 1u);
  auto derived = derived_source(src, {d});
  ASSERT_EQ(derived->names().size(), 3u);
  BuildOptions o = small_options();  // 16 x 8 x 12 chunks: boxes cut the volume in every axis
  build_store(*derived, out.string(), o);
  const Store s(out.string());
  EXPECT_EQ(s.info().attributes[2], "grad");
  EXPECT_EQ(s.read_volume(0, 2).values(), attributes::gradient_magnitude(mv.at(1).volume->view()).values());
  EXPECT_THROW(parse_derivation("nope", *src), ArgumentError);
  fs::remove_all(out);
}

TEST(StoreDataset, MemoryBudget_OpensTheFinestLevelThatFits) {
  const MultiVolume mv = test_volume({40, 24, 36}, 2, 11);
  const fs::path out = temp_dir("dataset");
  build_store(*memory_source(mv), out.string(), small_options());
  // Level 0: 40*24*36 voxels * 2 attributes * 4 bytes = 276 480 bytes; level 1 (20x12x18)
  // 34 560; the coarsest, level 2 (10x6x9, one chunk), 4 320.
  const Dataset full = open_store_dataset(out.string(), 276480);
  EXPECT_EQ(full.attributes.grid().dims, (Index3{40, 24, 36}));
  EXPECT_EQ(full.attributes.names(), mv.names());
  EXPECT_EQ(full.attributes.at(1).volume->values(), mv.at(1).volume->values());
  EXPECT_EQ(full.name, out.filename().string());
  const Dataset half = open_store_dataset(out.string(), 276479);
  EXPECT_EQ(half.attributes.grid().dims, (Index3{20, 12, 18}));
  EXPECT_EQ(half.attributes.grid().spacing, (std::array<double, 3>{1.0, 2.0, 4.0}));
  EXPECT_NE(half.description.find("level 1 of"), std::string::npos) << half.description;
  EXPECT_EQ(open_store_dataset(out.string(), 1, 0).attributes.grid().dims, (Index3{40, 24, 36}));
  try {
    open_store_dataset(out.string(), 16);
    FAIL() << "a budget below the coarsest level must be refused";
  } catch (const ArgumentError& e) {
    EXPECT_NE(std::string(e.what()).find("memory: even the coarsest level (4 KiB) does not fit the memory budget of 16 bytes"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(open_store_dataset(out.string(), 1u << 30, 9), ArgumentError);
  fs::remove_all(out);
}

// Metadata that a hand or a fuzzer changed: a short array was read past its end (undefined
// behaviour, found by fuzz_store_meta); a value of the wrong type; a .zarray chunk too big to
// allocate. Each is one FormatError naming the file.
TEST(StoreMetadata, ShortArraysWrongTypesHugeChunks_FormatErrors) {
  const MultiVolume mv = test_volume({16, 16, 16}, 1, 3);
  const fs::path out = temp_dir("meta");
  build_store(*memory_source(mv), out.string(), small_options());
  std::ifstream in(out / ".zattrs");
  const nlohmann::json good = nlohmann::json::parse(in);
  const auto reopen = [&](const nlohmann::json& attrs) {
    std::ofstream(out / ".zattrs") << attrs.dump();
    try {
      const Store s(out.string());
      return std::string("opened");
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
  };
  nlohmann::json j = good;
  j["mvtf_store"]["dims"] = {16, 16};
  EXPECT_NE(reopen(j).find(".zattrs: mvtf_store: malformed"), std::string::npos) << reopen(j);
  j = good;
  j["mvtf_store"]["direction"][2] = {0.0};
  EXPECT_NE(reopen(j).find("malformed"), std::string::npos);
  j = good;
  j["mvtf_store"]["attributes"][0]["range"] = {0.0};
  EXPECT_NE(reopen(j).find("malformed"), std::string::npos);
  j = good;
  j["mvtf_store"]["dims"][1] = 8.6e72;  // a float where an integer goes: its conversion was undefined
  EXPECT_NE(reopen(j).find("mvtf_store.dims: must be an integer"), std::string::npos) << reopen(j);
  j = good;
  j["mvtf_store"]["levels"] = 2.5;
  EXPECT_NE(reopen(j).find("mvtf_store.levels: must be an integer"), std::string::npos) << reopen(j);
  EXPECT_EQ(reopen(good), "opened");
  // A .zarray of one level with a wrong type, then with a chunk of 2^30 values, then with a
  // chunk size beyond int64 (a float; found by fuzz_zarr_array).
  const fs::path level0 = out / good["mvtf_store"]["attributes"][0]["path"].get<std::string>() / "0" / ".zarray";
  std::ifstream zin(level0);
  nlohmann::json z = nlohmann::json::parse(zin);
  const nlohmann::json zgood = z;
  z["order"] = 7;
  std::ofstream(level0) << z.dump();
  EXPECT_NE(reopen(good).find(".zarray: .zarray: malformed"), std::string::npos) << reopen(good);
  z = zgood;
  z["chunks"] = {1024, 1024, 1024};
  std::ofstream(level0) << z.dump();
  EXPECT_NE(reopen(good).find("a chunk of over 2^28 values"), std::string::npos) << reopen(good);
  z = zgood;
  z["chunks"][1] = 8.6e72;
  std::ofstream(level0) << z.dump();
  EXPECT_NE(reopen(good).find("chunks: dimensions must be integers"), std::string::npos) << reopen(good);
  fs::remove_all(out);
}
