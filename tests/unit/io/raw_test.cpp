#include "mvtf/io/raw.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <tuple>

#include "io_fixtures.hpp"
#include "mvtf/io/dataset_io.hpp"

using namespace mvtf;
using namespace mvtf::io;
using namespace mvtf::test;
using mvtf::io::testing::write_bytes;

using RawCase = std::tuple<DType, int, bool>;
class RawRoundTrip : public ::testing::TestWithParam<RawCase> {};

TEST_P(RawRoundTrip, WriteRead_BitExact) {
  const auto [dtype, components, big] = GetParam();
  TempDir dir;
  AnyVolume v = random_volume(dtype, components, {5, 3, 4}, static_cast<std::uint64_t>(dtype) + 99);
  v.slope = 0.1;
  v.intercept = -1024;
  v.grid.direction = {{{0.6, 0, -0.8}, {0, 1, 0}, {0.8, 0, 0.6}}};
  v.grid.spacing = {0.1, 0.2, 1.0 / 3.0};
  write_raw(dir.file("v.raw"), v, big);
  expect_same_volume(read_raw(dir.file("v.raw")), v);
  expect_same_volume(read_raw(dir.file("v.raw.json")), v);
}

INSTANTIATE_TEST_SUITE_P(AllLayouts, RawRoundTrip,
                         ::testing::Combine(::testing::ValuesIn(kAllDTypes), ::testing::Values(1, 3), ::testing::Bool()),
                         [](const ::testing::TestParamInfo<RawCase>& i) {
                           return dtype_test_name(std::get<0>(i.param)) + "_c" + std::to_string(std::get<1>(i.param)) +
                                  (std::get<2>(i.param) ? "_big" : "_little");
                         });

TEST(RawWrite, BigEndian_BytesReversedOnDiskAndSidecarSaysSo) {
  TempDir dir;
  AnyVolume v;
  v.grid.dims = {2, 1, 1};
  v.dtype = DType::u32;
  const std::vector<std::uint32_t> vals = {0x01020304, 0xA0B0C0D0};
  v.bytes.resize(8);
  std::memcpy(v.bytes.data(), vals.data(), 8);
  write_raw(dir.file("b.raw"), v, true);
  EXPECT_EQ(read_file(dir.file("b.raw")), std::string("\x01\x02\x03\x04\xA0\xB0\xC0\xD0", 8));
  const auto j = nlohmann::json::parse(read_file(dir.file("b.raw.json")));
  EXPECT_EQ(j["endian"], "big");
  EXPECT_EQ(j["file"], "b.raw");
  EXPECT_EQ(j["dtype"], "uint32");
  EXPECT_EQ(j["dims"], nlohmann::json({2, 1, 1}));
  EXPECT_EQ(j["header_bytes"], 0);
  EXPECT_FALSE(j.contains("slope"));
  EXPECT_FALSE(j.contains("component_names"));
}

TEST(RawRead, MinimalSidecar_DefaultsAndHeaderBytes) {
  TempDir dir;
  const std::vector<std::int16_t> vals = {-1, 2, -3, 4, -5, 6};
  write_text(dir.file("ct.bin"), "HDR!" + bytes_of(vals));
  write_text(dir.file("ct.json"), R"({"file": "ct.bin", "dims": [3, 2], "dtype": "short", "header_bytes": 4})");
  const AnyVolume v = read_raw(dir.file("ct.json"));
  EXPECT_EQ(v.grid.dims, (Index3{3, 2, 1}));
  EXPECT_EQ(v.dtype, DType::i16);
  EXPECT_EQ(v.components, 1);
  EXPECT_EQ(v.grid.spacing, (Vec3{1, 1, 1}));
  EXPECT_EQ(v.grid.origin, (Vec3{0, 0, 0}));
  EXPECT_EQ(v.grid.direction, kIdentity3);
  std::vector<std::int16_t> back(6);
  std::memcpy(back.data(), v.bytes.data(), 12);
  EXPECT_EQ(back, vals);
}

TEST(RawRead, SidecarWithoutFile_UsesItsOwnStem) {
  TempDir dir;
  write_text(dir.file("a.raw"), std::string("\x01\x02\x03\x04", 4));
  write_text(dir.file("a.raw.json"), R"({"dims": [2, 1, 1], "dtype": "uint16", "endian": "big", "components": 1})");
  const AnyVolume v = read_raw(dir.file("a.raw.json"));
  std::uint16_t back[2];
  std::memcpy(back, v.bytes.data(), 4);
  EXPECT_EQ(back[0], 0x0102);
  EXPECT_EQ(back[1], 0x0304);
}

class RawBad : public ::testing::Test {
 protected:
  TempDir dir;
  std::string side = dir.file("v.raw.json");
  std::string read_error(const std::string& json, const std::string& raw = std::string(24, '\0')) {
    write_text(dir.file("v.raw"), raw);
    write_text(side, json);
    return error_of<FormatError>([&] { read_raw(side); });
  }
};

TEST_F(RawBad, SidecarErrors_NameTheKey) {
  EXPECT_EQ(read_error(R"({"dtype": "float"})"), side + ": dims: required key is missing");
  EXPECT_EQ(read_error(R"({"dims": [2, 3], "dtype": "quux"})"), side + ": dtype: unknown voxel type 'quux'");
  EXPECT_EQ(read_error(R"({"dims": [2, 3]})"), side + ": dtype: required key is missing");
  EXPECT_EQ(read_error(R"({"dims": "2x3", "dtype": "float"})"), side + ": dims: must be an array of 1 to 3 integers");
  EXPECT_EQ(read_error(R"({"dims": [2, 3.5], "dtype": "float"})"), side + ": dims: must be an integer");
  EXPECT_EQ(read_error(R"({"dims": [2, 0], "dtype": "float"})"), side + ": dims: is 0, must be at least 1");
  EXPECT_EQ(read_error(R"({"dims": [2], "dtype": "float", "endian": "middle"})"), side + ": endian: must be \"little\" or \"big\"");
  EXPECT_EQ(read_error(R"({"dims": [2], "dtype": "float", "components": 0})"), side + ": components: is 0, must be at least 1");
  EXPECT_EQ(read_error(R"({"dims": [2], "dtype": "float", "spacing": [1, -1, 1]})"), side + ": spacing: must be positive");
  EXPECT_EQ(read_error(R"({"dims": [2], "dtype": "float", "origin": [1, 2]})"), side + ": origin: must be an array of 3 numbers");
  EXPECT_EQ(read_error(R"({"dims": [2], "dtype": "float", "direction": [[1, 0, 0]]})"), side + ": direction: must be 3 rows of 3 numbers");
  EXPECT_EQ(read_error(R"({"dims": [2], "dtype": "float", "component_names": ["a", "b"]})"),
            side + ": component_names: must be an array of one string per component");
  EXPECT_EQ(read_error(R"({"dims": [2], "dtype": "float", "header_bytes": -4})"), side + ": header_bytes: is -4, must be at least 0");
  EXPECT_EQ(read_error(R"({"dims": [2], "dtype": "float", "slope": "x"})"), side + ": slope: must be a number");
  EXPECT_EQ(read_error(R"({"dims": [2], "dtype": "float", "file": 7})"), side + ": file: must be a non-empty string");
  EXPECT_EQ(read_error(R"({"dims": [2], "dtype": )"), side + ": json: not valid JSON");
  EXPECT_EQ(read_error(R"([2, 3])"), side + ": json: must be a JSON object");
}

TEST_F(RawBad, TruncatedAndOversized_NameDataOrDims) {
  EXPECT_EQ(read_error(R"({"dims": [2, 2, 2], "dtype": "float"})"),
            dir.file("v.raw") + ": data: has 24 bytes after header_bytes, dims, components and dtype need 32");
  EXPECT_EQ(read_error(R"({"dims": [2, 3], "dtype": "float", "header_bytes": 4})"),
            dir.file("v.raw") + ": data: has 20 bytes after header_bytes, dims, components and dtype need 24");
  EXPECT_EQ(read_error(R"({"dims": [4294967296, 4294967296, 4294967296], "dtype": "float"})"),
            side + ": dims: dimensions overflow a 64-bit byte count");
  const std::string e = read_error(R"({"dims": [100000, 100000, 1000], "dtype": "uint8"})");
  EXPECT_EQ(e.rfind(side + ": dims: volume needs 50000000000000 bytes as read (10000000000000 stored + 40000000000000 "
                       "as float32), more than the memory budget of ", 0), 0u) << e;
}

TEST_F(RawBad, MissingFiles_IoErrorNamesThem) {
  EXPECT_EQ(error_of<IoError>([&] { read_raw(dir.file("none.raw")); }),
            dir.file("none.raw.json") + ": cannot open: No such file or directory");
  write_text(side, R"({"dims": [2], "dtype": "float", "file": "gone.raw"})");
  EXPECT_EQ(error_of<IoError>([&] { read_raw(side); }), dir.file("gone.raw") + ": file: cannot open: No such file or directory");
}

// The Open SciVis datasets' names: NAME_XxYxZ_TYPE.raw, little-endian, spacing 1.
TEST(RawRead, LayoutFromTheOpenSciVisName_WhenThereIsNoSidecar) {
  TempDir dir;
  std::vector<std::uint8_t> bytes(6 * 5 * 4);
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>(i * 7);
  write_bytes(dir.file("bonsai_6x5x4_uint8.raw"), bytes);
  EXPECT_TRUE(raw_read_by_name(dir.file("bonsai_6x5x4_uint8.raw")));
  const AnyVolume v = read_raw(dir.file("bonsai_6x5x4_uint8.raw"));
  EXPECT_EQ(v.grid.dims, (Index3{6, 5, 4}));
  EXPECT_EQ(v.dtype, DType::u8);
  EXPECT_EQ(v.grid.spacing, (Vec3{1, 1, 1}));
  EXPECT_EQ(v.to_float()(5, 4, 3), static_cast<float>(static_cast<std::uint8_t>(119 * 7)));
  // Opened as a dataset by its extension, with a note of what was assumed.
  const Dataset d = open_dataset(dir.file("bonsai_6x5x4_uint8.raw"));
  EXPECT_EQ(d.attributes.names(), (std::vector<std::string>{"bonsai"}));
  EXPECT_NE(d.description.find("dims and type from its name, spacing 1"), std::string::npos) << d.description;

  const std::vector<float> f = {1.5f, -2.0f, 3.25f};
  write_bytes(dir.file("a_b_3x1x1_float32.raw"), {reinterpret_cast<const std::uint8_t*>(f.data()),
                                                  reinterpret_cast<const std::uint8_t*>(f.data()) + 12});
  EXPECT_EQ(read_raw(dir.file("a_b_3x1x1_float32.raw")).to_float().values(), f);

  // A size the name does not account for is an error naming both; a sidecar wins over the name.
  write_bytes(dir.file("c_4x4x4_uint16.raw"), bytes);
  EXPECT_EQ(error_of<FormatError>([&] { read_raw(dir.file("c_4x4x4_uint16.raw")); }),
            dir.file("c_4x4x4_uint16.raw") +
                ": name: has 120 bytes; its name (NAME_XxYxZ_TYPE.raw) says 128 (give a .raw.json sidecar if the name is "
                "not its layout)");
  write_text(dir.file("c_4x4x4_uint16.raw.json"), R"({"dims": [120], "dtype": "uint8"})");
  EXPECT_FALSE(raw_read_by_name(dir.file("c_4x4x4_uint16.raw")));
  EXPECT_EQ(read_raw(dir.file("c_4x4x4_uint16.raw")).grid.dims, (Index3{120, 1, 1}));
  for (const char* name : {"plain.raw", "x_4x4_uint8.raw", "x_4x4x4_pixels.raw", "x_0x4x4_uint8.raw", "x_4x-4x4_uint8.raw"})
    EXPECT_FALSE(raw_read_by_name(dir.file(name))) << name;
}
