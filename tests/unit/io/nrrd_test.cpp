#include "mvtf/io/nrrd.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <bit>
#include <cmath>
#include <random>
#include <tuple>

#include "io_fixtures.hpp"

using namespace mvtf;
using namespace mvtf::io;
using namespace mvtf::test;

namespace {

std::string gzip(const std::string& data) {
  z_stream zs{};
  deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
  std::string out(compressBound(static_cast<uLong>(data.size())) + 64, '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

std::string zlib_stream(const std::string& data) {
  uLongf n = compressBound(static_cast<uLong>(data.size()));
  std::string out(n, '\0');
  compress(reinterpret_cast<Bytef*>(out.data()), &n, reinterpret_cast<const Bytef*>(data.data()),
           static_cast<uLong>(data.size()));
  out.resize(n);
  return out;
}

template <class T>
std::string big_endian_bytes(const std::vector<T>& v) {
  std::string s = bytes_of(v);
  for (std::size_t i = 0; i < s.size(); i += sizeof(T)) std::reverse(s.begin() + static_cast<long>(i), s.begin() + static_cast<long>(i + sizeof(T)));
  return s;
}

template <class T>
std::vector<T> values_of(const AnyVolume& v) {
  std::vector<T> out(v.bytes.size() / sizeof(T));
  std::memcpy(out.data(), v.bytes.data(), v.bytes.size());
  return out;
}

// A 3x2x2 float volume 0..11 behind the given header lines.
const std::vector<float> kRamp = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};

// NRRD0004, the fields, the blank line.
std::string header(const std::string& fields) {
  return "NRRD0004\n" + fields + (fields.empty() || fields.back() != '\n' ? "\n" : "") + "\n";
}

const std::string kRampFields = "type: float\ndimension: 3\nsizes: 3 2 2\nendian: little\nencoding: raw\n";

}  // namespace

// ---------------------------------------------------------------------------------------
// Round trips: every type x {1, 3} components x {raw, gzip} x {attached, detached}

using NrrdCase = std::tuple<DType, int, bool, bool>;
class NrrdRoundTrip : public ::testing::TestWithParam<NrrdCase> {};

TEST_P(NrrdRoundTrip, WriteRead_BitExact) {
  const auto [dtype, components, gz, detached] = GetParam();
  TempDir dir;
  const std::string path = dir.file(detached ? "vol.nhdr" : "vol.nrrd");
  const AnyVolume v = random_volume(dtype, components, {7, 5, 3}, static_cast<std::uint64_t>(dtype) + 17);
  NrrdWriteOptions opt;
  opt.gzip = gz;
  opt.detached = detached;
  write_nrrd(path, v, opt);
  if (detached) {
    EXPECT_TRUE(std::filesystem::exists(dir.file(gz ? "vol.raw.gz" : "vol.raw")));
  }
  expect_same_volume(read_nrrd(path), v);
}

INSTANTIATE_TEST_SUITE_P(AllLayouts, NrrdRoundTrip,
                         ::testing::Combine(::testing::ValuesIn(kAllDTypes), ::testing::Values(1, 3), ::testing::Bool(),
                                            ::testing::Bool()),
                         [](const ::testing::TestParamInfo<NrrdCase>& i) {
                           return dtype_test_name(std::get<0>(i.param)) + "_c" + std::to_string(std::get<1>(i.param)) +
                                  (std::get<2>(i.param) ? "_gzip" : "_raw") +
                                  (std::get<3>(i.param) ? "_detached" : "_attached");
                         });

TEST(NrrdWrite, Header_HasFieldsInVtkCompatibleOrder) {
  TempDir dir;
  AnyVolume v = random_volume(DType::i16, 2, {2, 3, 4});
  v.component_names = {"T1", "FLAIR"};
  v.grid.frame = WorldFrame::lps;
  NrrdWriteOptions opt;
  opt.gzip = false;
  opt.key_values = {{"modality", "MR"}, {"note", "a\\b\nc"}};
  write_nrrd(dir.file("h.nrrd"), v, opt);
  const std::string text = read_file(dir.file("h.nrrd"));
  const std::string expected =
      "NRRD0004\n# Complete NRRD file format specification at:\n# http://teem.sourceforge.net/nrrd/format.html\n"
      "type: short\ndimension: 4\nsizes: 2 2 3 4\nspace: left-posterior-superior\n"
      "space directions: none (0,0.5,0) (-1.25,0,0) (0,0,2)\nkinds: vector domain domain domain\n"
      "endian: little\nencoding: raw\nspace origin: (-10.5,20.25,3)\nlabels: \"T1,FLAIR\" \"\" \"\" \"\"\n"
      "modality:=MR\nnote:=a\\\\b\\nc\n\n";
  ASSERT_GE(text.size(), expected.size());
  EXPECT_EQ(text.substr(0, expected.size()), expected);
  EXPECT_EQ(text.size(), expected.size() + v.bytes.size());
  const NrrdFile back = read_nrrd_file(dir.file("h.nrrd"));
  EXPECT_EQ(back.key_values.at("note"), "a\\b\nc");
  EXPECT_EQ(back.key_values.at("modality"), "MR");
  EXPECT_EQ(back.space, "left-posterior-superior");
}

TEST(NrrdWrite, DetachedHeader_NamesDataFileRelative) {
  TempDir dir;
  NrrdWriteOptions opt;
  opt.detached = true;
  write_nrrd(dir.file("a.nhdr"), random_volume(DType::u8, 1), opt);
  const std::string text = read_file(dir.file("a.nhdr"));
  EXPECT_NE(text.find("\ncontent: density\n"), std::string::npos);
  EXPECT_TRUE(text.ends_with("\ndata file: a.raw.gz\n")) << text;
  EXPECT_EQ(text.find("\n\n"), std::string::npos);  // a detached header has no payload separator
}

// A grid in no patient frame (raw, SEG-Y, synthetic data) is written in none, and one in
// RAS (NIfTI) in LPS, where it stays in place.
TEST(NrrdWrite, DefaultSpace_FollowsTheGridsFrame) {
  TempDir dir;
  AnyVolume v = random_volume(DType::f32, 1);
  write_nrrd(dir.file("none.nrrd"), v);
  EXPECT_NE(read_file(dir.file("none.nrrd")).find("\nspace dimension: 3\n"), std::string::npos);
  EXPECT_EQ(read_nrrd_file(dir.file("none.nrrd")).volume.grid.frame, WorldFrame::unknown);
  v.grid.frame = WorldFrame::ras;
  write_nrrd(dir.file("ras.nrrd"), v);
  const NrrdFile f = read_nrrd_file(dir.file("ras.nrrd"));
  EXPECT_EQ(f.space, "left-posterior-superior");
  EXPECT_EQ(f.volume.grid.origin[0], -v.grid.origin[0]);
  EXPECT_EQ(f.volume.grid.origin[2], v.grid.origin[2]);
}

TEST(NrrdWrite, EmptySpace_WritesSpaceDimension) {
  TempDir dir;
  NrrdWriteOptions opt;
  opt.space = "";
  write_nrrd(dir.file("a.nrrd"), random_volume(DType::f32, 1), opt);
  EXPECT_NE(read_file(dir.file("a.nrrd")).find("\nspace dimension: 3\n"), std::string::npos);
  const NrrdFile f = read_nrrd_file(dir.file("a.nrrd"));
  EXPECT_EQ(f.space, "");
  EXPECT_EQ(f.volume.grid.origin, test_grid().origin);
}

TEST(NrrdWrite, RasSpaceAbbreviation_WritesCanonicalName) {
  TempDir dir;
  NrrdWriteOptions opt;
  opt.space = "RAS";
  write_nrrd(dir.file("a.nrrd"), random_volume(DType::f32, 1), opt);
  EXPECT_EQ(read_nrrd_file(dir.file("a.nrrd")).space, "right-anterior-superior");
}

TEST(NrrdWrite, ObliqueGrid_RoundTripsWithinRounding) {
  TempDir dir;
  AnyVolume v = random_volume(DType::f32, 1);
  const double a = 0.3, b = -0.7;  // rotation about z by a, then about x by b
  const Mat3 rz = {{{std::cos(a), -std::sin(a), 0}, {std::sin(a), std::cos(a), 0}, {0, 0, 1}}};
  const Mat3 rx = {{{1, 0, 0}, {0, std::cos(b), -std::sin(b)}, {0, std::sin(b), std::cos(b)}}};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += rx[r][k] * rz[k][c];
      v.grid.direction[r][c] = s;
    }
  v.grid.spacing = {0.1, 0.7, 3.3};
  write_nrrd(dir.file("o.nrrd"), v);
  const AnyVolume back = read_nrrd(dir.file("o.nrrd"));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(back.grid.spacing[i], v.grid.spacing[i], 1e-14);
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(back.grid.direction[i][j], v.grid.direction[i][j], 1e-15);
  }
}

TEST(NrrdWrite, SingleSlice_KeepsDimsAndGeometry) {
  TempDir dir;
  const AnyVolume v = random_volume(DType::u16, 3, {6, 4, 1});
  write_nrrd(dir.file("s.nrrd"), v);
  expect_same_volume(read_nrrd(dir.file("s.nrrd")), v);
}

TEST(NrrdWrite, BadInputs_ThrowArgumentError) {
  TempDir dir;
  const std::string p = dir.file("bad.nrrd");
  AnyVolume v = random_volume(DType::f32, 2);
  v.component_names = {"a,b", "c"};
  EXPECT_EQ(error_of<ArgumentError>([&] { write_nrrd(p, v); }),
            p + ": component_names: component name \"a,b\" has a character NRRD labels cannot carry (comma, quote, "
                "backslash, control)");
  v.component_names = {"a"};
  EXPECT_EQ(error_of<ArgumentError>([&] { write_nrrd(p, v); }), p + ": component_names: 1 component names for 2 components");
  v.component_names.clear();
  v.bytes.pop_back();
  EXPECT_EQ(error_of<ArgumentError>([&] { write_nrrd(p, v); }),
            p + ": bytes: volume holds 479 bytes, its dims, components and float32 need 480");
  v = random_volume(DType::f32, 1);
  NrrdWriteOptions opt;
  opt.key_values = {{"a:=b", "c"}};
  EXPECT_EQ(error_of<ArgumentError>([&] { write_nrrd(p, v, opt); }),
            p + ": key_values: key \"a:=b\" cannot be written as a NRRD key:=value line");
  opt.key_values.clear();
  opt.space = "RAST";
  EXPECT_EQ(error_of<ArgumentError>([&] { write_nrrd(p, v, opt); }),
            p + ": space: space \"RAST\" has a time axis; mvtf volumes are 3D");
  v.grid.spacing[1] = 0;
  EXPECT_EQ(error_of<ArgumentError>([&] { write_nrrd(p, v); }), p + ": spacing: spacing must be positive and finite");
}

// ---------------------------------------------------------------------------------------
// Reading what other writers produce

TEST(NrrdRead, TypeAliases_AllMapToTheirDType) {
  const std::vector<std::pair<std::string, DType>> aliases = {
      {"signed char", DType::i8},        {"int8", DType::i8},
      {"int8_t", DType::i8},             {"uchar", DType::u8},
      {"unsigned char", DType::u8},      {"uint8", DType::u8},
      {"uint8_t", DType::u8},            {"short", DType::i16},
      {"short int", DType::i16},         {"signed short", DType::i16},
      {"signed short int", DType::i16},  {"int16", DType::i16},
      {"int16_t", DType::i16},           {"ushort", DType::u16},
      {"unsigned short", DType::u16},    {"unsigned short int", DType::u16},
      {"uint16", DType::u16},            {"uint16_t", DType::u16},
      {"int", DType::i32},               {"signed int", DType::i32},
      {"int32", DType::i32},             {"int32_t", DType::i32},
      {"uint", DType::u32},              {"unsigned int", DType::u32},
      {"uint32", DType::u32},            {"uint32_t", DType::u32},
      {"longlong", DType::i64},          {"long long", DType::i64},
      {"long long int", DType::i64},     {"signed long long", DType::i64},
      {"signed long long int", DType::i64}, {"int64", DType::i64},
      {"int64_t", DType::i64},           {"ulonglong", DType::u64},
      {"unsigned long long", DType::u64}, {"unsigned long long int", DType::u64},
      {"uint64", DType::u64},            {"uint64_t", DType::u64},
      {"float", DType::f32},             {"double", DType::f64},
      {"Unsigned  Short", DType::u16},
  };
  TempDir dir;
  for (const auto& [name, t] : aliases) {
    const std::string p = dir.file("t.nrrd");
    write_text(p, header("type: " + name + "\ndimension: 3\nsizes: 2 1 1\nendian: little\nencoding: raw") +
                      std::string(2 * dtype_size(t), '\x01'));
    const AnyVolume v = read_nrrd(p);
    EXPECT_EQ(v.dtype, t) << name;
    EXPECT_EQ(v.bytes.size(), 2 * dtype_size(t)) << name;
  }
}

TEST(NrrdRead, BigEndian_SwapsBytes) {
  TempDir dir;
  const std::vector<std::int32_t> v = {1, -2, 300000, 0x01020304};
  write_text(dir.file("b.nrrd"), header("type: int\ndimension: 3\nsizes: 4 1 1\nendian: big\nencoding: raw") +
                                     big_endian_bytes(v));
  EXPECT_EQ(values_of<std::int32_t>(read_nrrd(dir.file("b.nrrd"))), v);
  const std::vector<double> d = {1.5, -2.25e300};
  write_text(dir.file("g.nrrd"), header("type: double\ndimension: 3\nsizes: 2 1 1\nendian: big\nencoding: gzip") +
                                     gzip(big_endian_bytes(d)));
  EXPECT_EQ(values_of<double>(read_nrrd(dir.file("g.nrrd"))), d);
}

TEST(NrrdRead, AsciiEncodings_ParseValues) {
  TempDir dir;
  for (const char* enc : {"ascii", "text", "txt"}) {
    write_text(dir.file("a.nrrd"),
               header(std::string("type: short\ndimension: 3\nsizes: 3 2 1\nencoding: ") + enc) + "1 -2 3\n+4,5\t-32768\n");
    EXPECT_EQ(values_of<std::int16_t>(read_nrrd(dir.file("a.nrrd"))), (std::vector<std::int16_t>{1, -2, 3, 4, 5, -32768}))
        << enc;
  }
  write_text(dir.file("f.nrrd"), header("type: float\ndimension: 3\nsizes: 4 1 1\nencoding: ascii") + "0.1 -1e3 nan 2.0\n");
  const auto f = values_of<float>(read_nrrd(dir.file("f.nrrd")));
  EXPECT_EQ(f[0], 0.1f);
  EXPECT_EQ(f[1], -1000.0f);
  EXPECT_TRUE(std::isnan(f[2]));
  EXPECT_EQ(f[3], 2.0f);
  write_text(dir.file("i.nrrd"), header("type: uchar\ndimension: 3\nsizes: 2 1 1\nencoding: ascii") + "7.0 255\n");
  EXPECT_EQ(values_of<std::uint8_t>(read_nrrd(dir.file("i.nrrd"))), (std::vector<std::uint8_t>{7, 255}));
}

TEST(NrrdRead, HexEncoding_HonoursEndian) {
  TempDir dir;
  write_text(dir.file("h.nrrd"), header("type: ushort\ndimension: 3\nsizes: 2 1 1\nendian: big\nencoding: hex") +
                                     "01 02\nA0ff\n");
  EXPECT_EQ(values_of<std::uint16_t>(read_nrrd(dir.file("h.nrrd"))), (std::vector<std::uint16_t>{0x0102, 0xA0FF}));
}

TEST(NrrdRead, GzipVariants_ConcatenatedMembersAndZlibStream) {
  TempDir dir;
  const std::string raw = bytes_of(kRamp);
  write_text(dir.file("m.nrrd"), header(kRampFields.substr(0, kRampFields.size() - 14) + "encoding: gzip\n") +
                                     gzip(raw.substr(0, 20)) + gzip(raw.substr(20)));
  EXPECT_EQ(values_of<float>(read_nrrd(dir.file("m.nrrd"))), kRamp);
  write_text(dir.file("z.nrrd"), header(kRampFields.substr(0, kRampFields.size() - 14) + "encoding: gz\n") + zlib_stream(raw));
  EXPECT_EQ(values_of<float>(read_nrrd(dir.file("z.nrrd"))), kRamp);
}

TEST(NrrdRead, CommentsCrlfAndKeyValues_Parsed) {
  TempDir dir;
  write_text(dir.file("c.nrrd"), "NRRD0005\r\n# a comment: with colon\r\ntype: float\r\ndimension: 3\r\nsizes: 3 2 2\r\n"
                                 "endian: little\r\nencoding: raw\r\nmy key:=value: with colon\r\nurl:=http://x\r\n"
                                 "content: ramp\r\n\r\n" +
                                     bytes_of(kRamp));
  const NrrdFile f = read_nrrd_file(dir.file("c.nrrd"));
  EXPECT_EQ(values_of<float>(f.volume), kRamp);
  EXPECT_EQ(f.key_values.at("my key"), "value: with colon");
  EXPECT_EQ(f.key_values.at("url"), "http://x");
  EXPECT_EQ(f.volume.component_names, std::vector<std::string>{"ramp"});
}

TEST(NrrdRead, OldFieldSpellingsAndIgnoredFields_Accepted) {
  TempDir dir;
  write_text(dir.file("o.nrrd"), header("type: float\ndimension: 3\nsizes: 3 2 2\nendian: little\nencoding: raw\n"
                                        "lineskip: 0\nbyteskip: 0\ncenterings: cell cell cell\nunits: \"mm\" \"mm\" \"mm\"\n"
                                        "axismins: 0 0 0\naxis maxs: 3 2 2\nthicknesses: nan nan nan\nold min: 0\n"
                                        "oldmax: 11\nmin: 0\nmax: 11\nsample units: HU\nnumber: 12\nspacings: 1 2 3") +
                                     bytes_of(kRamp));
  const AnyVolume v = read_nrrd(dir.file("o.nrrd"));
  EXPECT_EQ(values_of<float>(v), kRamp);
  EXPECT_EQ(v.grid.spacing, (Vec3{1, 2, 3}));
}

TEST(NrrdRead, SpaceDirections_GiveSpacingDirectionOrigin) {
  TempDir dir;
  write_text(dir.file("d.nrrd"),
             header(kRampFields + "space: RAS\nspace directions: (0, 0, -2.5) ( 3,0,4 ) (0,1,0)\nspace origin: (1,-2,3.5)") +
                 bytes_of(kRamp));
  const NrrdFile f = read_nrrd_file(dir.file("d.nrrd"));
  EXPECT_EQ(f.space, "right-anterior-superior");
  const Grid& g = f.volume.grid;
  EXPECT_EQ(g.spacing, (Vec3{2.5, 5, 1}));
  EXPECT_EQ(g.direction, (Mat3{{{0, 0.6, 0}, {0, 0, 1}, {-1, 0.8, 0}}}));
  EXPECT_EQ(g.origin, (Vec3{1, -2, 3.5}));
  EXPECT_EQ(g.dims, (Index3{3, 2, 2}));
}

TEST(NrrdRead, Spacings_NegativeFlipsAxisAndNanIsOne) {
  TempDir dir;
  write_text(dir.file("s.nrrd"), header(kRampFields + "spacings: -0.5 nan 3") + bytes_of(kRamp));
  const Grid g = read_nrrd(dir.file("s.nrrd")).grid;
  EXPECT_EQ(g.spacing, (Vec3{0.5, 1, 3}));
  EXPECT_EQ(g.direction, (Mat3{{{-1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}));
}

TEST(NrrdRead, SpaceNames_AllRecognised) {
  const std::vector<std::pair<std::string, std::string>> names = {
      {"right-anterior-superior", "right-anterior-superior"}, {"RAS", "right-anterior-superior"},
      {"left-anterior-superior", "left-anterior-superior"},   {"LAS", "left-anterior-superior"},
      {"left-posterior-superior", "left-posterior-superior"}, {"LPS", "left-posterior-superior"},
      {"scanner-xyz", "scanner-xyz"},                         {"3D-right-handed", "3D-right-handed"},
      {"3D-left-handed", "3D-left-handed"}};
  TempDir dir;
  for (const auto& [name, canon] : names) {
    write_text(dir.file("n.nrrd"), header(kRampFields + "space: " + name) + bytes_of(kRamp));
    EXPECT_EQ(read_nrrd_file(dir.file("n.nrrd")).space, canon) << name;
  }
}

TEST(NrrdRead, ComponentAxis_KindsAndLabelsGiveComponents) {
  TempDir dir;
  // 2 components x 3 x 2 x 1; kinds name axis 0 "RGB-color"-like kinds; labels name them.
  for (const char* kind : {"vector", "list", "RGB-color", "3-color", "covariant-vector", "???"}) {
    write_text(dir.file("k.nrrd"),
               header(std::string("type: float\ndimension: 4\nsizes: 2 3 2 1\nendian: little\nencoding: raw\nkinds: ") +
                      kind + " domain space domain\nlabels: \"u,v\" \"x\" \"y\" \"z\"\n"
                             "space directions: none (1,0,0) (0,1,0) (0,0,1)") +
                   bytes_of(kRamp));
    const AnyVolume v = read_nrrd(dir.file("k.nrrd"));
    EXPECT_EQ(v.components, 2) << kind;
    EXPECT_EQ(v.grid.dims, (Index3{3, 2, 1})) << kind;
    EXPECT_EQ(v.component_names, (std::vector<std::string>{"u", "v"})) << kind;
    EXPECT_EQ(values_of<float>(v), kRamp) << kind;
  }
}

TEST(NrrdRead, LabelNotSplittingIntoComponents_LeavesNamesEmpty) {
  TempDir dir;
  write_text(dir.file("l.nrrd"), header("type: float\ndimension: 4\nsizes: 2 3 2 1\nendian: little\nencoding: raw\n"
                                        "labels: \"RGB\" \"\" \"\" \"\"") +
                                     bytes_of(kRamp));
  EXPECT_TRUE(read_nrrd(dir.file("l.nrrd")).component_names.empty());
}

TEST(NrrdRead, TwoDimensional_ScalarAndColourSlices) {
  TempDir dir;
  write_text(dir.file("s.nrrd"), header("type: float\ndimension: 2\nsizes: 4 3\nendian: little\nencoding: raw\n"
                                        "space dimension: 2\nspace directions: (0,2) (-1,0)\nspace origin: (5,6)") +
                                     bytes_of(kRamp));
  const AnyVolume s = read_nrrd(dir.file("s.nrrd"));
  EXPECT_EQ(s.grid.dims, (Index3{4, 3, 1}));
  EXPECT_EQ(s.components, 1);
  EXPECT_EQ(s.grid.spacing, (Vec3{2, 1, 1}));
  EXPECT_EQ(s.grid.direction, (Mat3{{{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}}));  // third axis completes a right-handed frame
  EXPECT_EQ(s.grid.origin, (Vec3{5, 6, 0}));
  write_text(dir.file("c.nrrd"), header("type: float\ndimension: 3\nsizes: 3 2 2\nendian: little\nencoding: raw\n"
                                        "kinds: RGB-color domain domain") +
                                     bytes_of(kRamp));
  const AnyVolume c = read_nrrd(dir.file("c.nrrd"));
  EXPECT_EQ(c.components, 3);
  EXPECT_EQ(c.grid.dims, (Index3{2, 2, 1}));
  write_text(dir.file("n.nrrd"), header("type: float\ndimension: 3\nsizes: 2 3 2\nendian: little\nencoding: raw\n"
                                        "space: LPS\nspace directions: none (1,0,0) (0,1,0)") +
                                     bytes_of(kRamp));
  const AnyVolume n = read_nrrd(dir.file("n.nrrd"));
  EXPECT_EQ(n.components, 2);
  EXPECT_EQ(n.grid.dims, (Index3{3, 2, 1}));
  EXPECT_EQ(n.grid.direction, kIdentity3);
  write_text(dir.file("1.nrrd"), header("type: float\ndimension: 1\nsizes: 12\nendian: little\nencoding: raw\n"
                                        "space directions: (0,0,3)") +
                                     bytes_of(kRamp));
  const AnyVolume one = read_nrrd(dir.file("1.nrrd"));
  EXPECT_EQ(one.grid.dims, (Index3{12, 1, 1}));
  EXPECT_EQ(one.grid.spacing[0], 3);
  EXPECT_EQ(one.grid.direction, (Mat3{{{0, 1, 0}, {0, 0, 1}, {1, 0, 0}}}));
}

TEST(NrrdRead, LineAndByteSkip_DetachedAndAttached) {
  TempDir dir;
  write_text(dir.file("d.raw"), "first line\nsecond\n" + std::string(5, 'x') + bytes_of(kRamp));
  write_text(dir.file("d.nhdr"), header(kRampFields + "line skip: 2\nbyte skip: 5\ndata file: d.raw"));
  EXPECT_EQ(values_of<float>(read_nrrd(dir.file("d.nhdr"))), kRamp);
  // byte skip -1: the data are the last bytes, whatever precedes them.
  write_text(dir.file("e.nrrd"), header(kRampFields + "byte skip: -1") + "junk of any length" + bytes_of(kRamp));
  EXPECT_EQ(values_of<float>(read_nrrd(dir.file("e.nrrd"))), kRamp);
  // gzip: line skip counts in the file, byte skip in the decompressed stream.
  write_text(dir.file("g.raw.gz"), "skip me\n" + gzip("abc" + bytes_of(kRamp)));
  write_text(dir.file("g.nhdr"), header("type: float\ndimension: 3\nsizes: 3 2 2\nendian: little\nencoding: gzip\n"
                                        "line skip: 1\nbyte skip: 3\ndata file: ./g.raw.gz"));
  EXPECT_EQ(values_of<float>(read_nrrd(dir.file("g.nhdr"))), kRamp);
}

TEST(NrrdRead, DetachedAbsolutePathAndNameWithSpaces) {
  TempDir dir;
  write_text(dir.file("my data.raw"), bytes_of(kRamp));
  write_text(dir.file("a.nhdr"), header(kRampFields + "data file: " + dir.file("my data.raw")));
  EXPECT_EQ(values_of<float>(read_nrrd(dir.file("a.nhdr"))), kRamp);
  write_text(dir.file("b.nhdr"), header(kRampFields + "data file: my data.raw"));
  EXPECT_EQ(values_of<float>(read_nrrd(dir.file("b.nhdr"))), kRamp);
}

TEST(NrrdRead, MultipleDataFiles_ListAndPattern) {
  TempDir dir;
  const std::string raw = bytes_of(kRamp);
  write_text(dir.file("s01.raw"), raw.substr(0, 24));
  write_text(dir.file("s03.raw"), raw.substr(24));
  write_text(dir.file("p.nhdr"), header(kRampFields + "data file: s%02d.raw 1 3 2"));
  EXPECT_EQ(values_of<float>(read_nrrd(dir.file("p.nhdr"))), kRamp);
  write_text(dir.file("l.nhdr"), "NRRD0004\n" + kRampFields + "data file: LIST\ns01.raw\ns03.raw\n");
  EXPECT_EQ(values_of<float>(read_nrrd(dir.file("l.nhdr"))), kRamp);
  // subdim 1: one row of 3 floats per file, four files.
  for (int i = 0; i < 4; ++i) write_text(dir.file("r" + std::to_string(i) + ".raw"), raw.substr(12 * static_cast<std::size_t>(i), 12));
  write_text(dir.file("r.nhdr"), header(kRampFields + "data file: r%d.raw 3 0 -1 1"));
  const auto back = values_of<float>(read_nrrd(dir.file("r.nhdr")));
  EXPECT_EQ(back, (std::vector<float>{9, 10, 11, 6, 7, 8, 3, 4, 5, 0, 1, 2}));  // 3, 2, 1, 0
}

// ---------------------------------------------------------------------------------------
// Bad input: each error names the file and the field

class NrrdBad : public ::testing::Test {
 protected:
  TempDir dir;
  std::string p = dir.file("bad.nrrd");
  std::string read_error(const std::string& content) {
    write_text(p, content);
    return error_of<FormatError>([&] { read_nrrd(p); });
  }
};

TEST_F(NrrdBad, TruncatedPayload_NamesData) {
  EXPECT_EQ(read_error(header(kRampFields) + bytes_of(kRamp).substr(0, 40)),
            p + ": data: data has 40 bytes, too few for the 48 bytes that sizes and type need");
  write_text(dir.file("t.raw"), "x\n" + bytes_of(kRamp).substr(0, 47));
  write_text(dir.file("t.nhdr"), header(kRampFields + "line skip: 1\ndata file: t.raw"));
  EXPECT_EQ(error_of<FormatError>([&] { read_nrrd(dir.file("t.nhdr")); }),
            dir.file("t.nhdr") + ": data: data in t.raw has 47 bytes, sizes and type need 48");
  EXPECT_EQ(read_error(header(kRampFields + "byte skip: 10") + bytes_of(kRamp)),
            p + ": data: data has 38 bytes, sizes and type need 48");
}

TEST_F(NrrdBad, TruncatedGzip_NamesData) {
  const std::string z = gzip(bytes_of(kRamp));
  const std::string e = read_error(header("type: float\ndimension: 3\nsizes: 3 2 2\nendian: little\nencoding: gzip") +
                                   z.substr(0, z.size() / 2));
  EXPECT_EQ(e.rfind(p + ": data: gzip data ends after ", 0), 0u) << e;  // the count depends on zlib's block layout
  EXPECT_TRUE(e.ends_with(" bytes, sizes and type need 48")) << e;
}

TEST_F(NrrdBad, CorruptGzip_NamesData) {
  EXPECT_EQ(read_error(header("type: float\ndimension: 3\nsizes: 3 2 2\nendian: little\nencoding: gzip") + bytes_of(kRamp)),
            p + ": data: corrupt gzip stream (unknown compression method)");
  std::string z = gzip(bytes_of(kRamp));
  z[12] = static_cast<char>(z[12] ^ 0x5a);
  z[13] = static_cast<char>(z[13] ^ 0xa5);
  const std::string e = read_error(header("type: float\ndimension: 3\nsizes: 3 2 2\nendian: little\nencoding: gzip") + z);
  EXPECT_EQ(e.rfind(p + ": data: ", 0), 0u) << e;
}

TEST_F(NrrdBad, WrongMagic_NamesMagic) {
  EXPECT_EQ(read_error("P6\n3 2\n255\n"), p + ": magic: not a NRRD file (it does not start with \"NRRD\")");
  EXPECT_EQ(read_error("NRRD\n"), p + ": magic: not a NRRD file (first line \"NRRD\")");
  EXPECT_EQ(read_error("NRRD0009\ntype: float\n\n"), p + ": magic: NRRD version 0009 is not supported (0001-0005 are)");
  EXPECT_EQ(read_error(""), p + ": magic: empty file");
}

TEST_F(NrrdBad, InconsistentCounts_NameTheField) {
  EXPECT_EQ(read_error(header("type: float\ndimension: 3\nsizes: 3 2\nendian: little\nencoding: raw") + bytes_of(kRamp)),
            p + ": sizes: has 2 values, dimension is 3");
  EXPECT_EQ(read_error(header(kRampFields + "space directions: (1,0,0) (0,1,0)") + bytes_of(kRamp)),
            p + ": space directions: has 2 entries, dimension is 3");
  EXPECT_EQ(read_error(header(kRampFields + "space: LPS\nspace directions: (1,0) (0,1,0) (0,0,1)") + bytes_of(kRamp)),
            p + ": space directions: vector (1,0) does not have 3 components");
  EXPECT_EQ(read_error(header(kRampFields + "kinds: domain domain") + bytes_of(kRamp)), p + ": kinds: has 2 kinds, dimension is 3");
  EXPECT_EQ(read_error(header(kRampFields + "labels: \"a\"") + bytes_of(kRamp)), p + ": labels: has 1 labels, dimension is 3");
  EXPECT_EQ(read_error(header(kRampFields + "spacings: 1 1") + bytes_of(kRamp)), p + ": spacings: has 2 values, dimension is 3");
  EXPECT_EQ(read_error(header(kRampFields + "number: 13") + bytes_of(kRamp)), p + ": number: \"13\" is not the product of the sizes");
  EXPECT_EQ(read_error(header(kRampFields + "space: LPS\nspace origin: (1,2)") + bytes_of(kRamp)),
            p + ": space origin: does not have 3 components");
  EXPECT_EQ(read_error(header(kRampFields + "space: LPS\nspace dimension: 2") + bytes_of(kRamp)),
            p + ": space dimension: is 2 but space \"left-posterior-superior\" is 3D");
  EXPECT_EQ(read_error(header(kRampFields + "space dimension: 2") + bytes_of(kRamp)),
            p + ": space dimension: space dimension 2 is smaller than the 3 space axes");
}

TEST_F(NrrdBad, GeometryErrors_NameTheField) {
  EXPECT_EQ(read_error(header(kRampFields + "space directions: (1,0,0) (0,0,0) (0,0,1)") + bytes_of(kRamp)),
            p + ": space directions: direction of axis 1 is zero");
  EXPECT_EQ(read_error(header(kRampFields + "space directions: (1,0,0) (2,0,0) (0,0,1)") + bytes_of(kRamp)),
            p + ": space directions: space directions are linearly dependent");
  EXPECT_EQ(read_error(header(kRampFields + "space directions: (1,0,0) none (0,0,1)") + bytes_of(kRamp)),
            p + ": space directions: space axis 1 has no direction");
  EXPECT_EQ(read_error(header(kRampFields + "space directions: (1,0,0) (0,1,0) (0,0,nan)") + bytes_of(kRamp)),
            p + ": space directions: vector (0,0,nan) is not finite");
  EXPECT_EQ(read_error(header(kRampFields + "space directions: (1,0,0) [0,1,0] (0,0,1)") + bytes_of(kRamp)),
            p + ": space directions: \"[0,1,0]\" is not a vector like (1,0,0)");
  EXPECT_EQ(read_error(header(kRampFields + "spacings: 1 0 1") + bytes_of(kRamp)), p + ": spacings: spacing of axis 1 is 0");
  EXPECT_EQ(read_error(header(kRampFields + "spacings: 1 1 1\nspace directions: (1,0,0) (0,1,0) (0,0,1)") + bytes_of(kRamp)),
            p + ": spacings: cannot be given together with space directions");
  EXPECT_EQ(read_error(header(kRampFields + "space: RAST") + bytes_of(kRamp)),
            p + ": space: space \"RAST\" has a time axis; mvtf volumes are 3D");
  EXPECT_EQ(read_error(header(kRampFields + "space: mars") + bytes_of(kRamp)), p + ": space: unknown space \"mars\"");
}

TEST_F(NrrdBad, ComponentAxisMisuse_NamesKindsOrDirections) {
  EXPECT_EQ(read_error(header("type: float\ndimension: 4\nsizes: 2 3 2 1\nendian: little\nencoding: raw\n"
                              "kinds: domain domain domain list") +
                       bytes_of(kRamp)),
            p + ": kinds: axis 0 of a 4D file must be the component axis, its kind is \"domain\"");
  EXPECT_EQ(read_error(header("type: float\ndimension: 4\nsizes: 2 3 2 1\nendian: little\nencoding: raw\n"
                              "kinds: vector domain list domain") +
                       bytes_of(kRamp)),
            p + ": kinds: axis 2 has kind \"list\"; only axis 0 may hold components");
  EXPECT_EQ(read_error(header("type: float\ndimension: 4\nsizes: 2 3 2 1\nendian: little\nencoding: raw\n"
                              "space directions: (1,0,0) (1,0,0) (0,1,0) (0,0,1)") +
                       bytes_of(kRamp)),
            p + ": space directions: the component axis 0 must have direction \"none\"");
  EXPECT_EQ(read_error(header(kRampFields + "kinds: domain domain flavour") + bytes_of(kRamp)),
            p + ": kinds: unknown kind \"flavour\"");
}

TEST_F(NrrdBad, OversizedDimensions_RejectedBeforeAllocating) {
  EXPECT_EQ(read_error(header("type: double\ndimension: 3\nsizes: 4294967296 4294967296 2\nendian: little\nencoding: raw")),
            p + ": sizes: dimensions overflow a 64-bit byte count");
  const std::string e = read_error(header("type: float\ndimension: 3\nsizes: 100000 100000 1000\nendian: little\nencoding: raw"));
  EXPECT_EQ(e.rfind(p + ": sizes: volume needs 80000000000000 bytes as read (40000000000000 stored + 40000000000000 "
                    "as float32), more than the memory budget of ", 0), 0u) << e;
  // Plausible size, but a 10-byte gzip payload cannot inflate to 400 MB.
  EXPECT_EQ(read_error(header("type: float\ndimension: 3\nsizes: 1000 1000 100\nendian: little\nencoding: gzip") + "0123456789"),
            p + ": data: data has 10 encoded bytes, too few for the 400000000 bytes that sizes and type need");
  EXPECT_EQ(read_error(header("type: float\ndimension: 3\nsizes: 0 2 2\nendian: little\nencoding: raw")),
            p + ": sizes: size of axis 0 is 0, must be positive");
  EXPECT_EQ(read_error(header("type: float\ndimension: 3\nsizes: 3 2 99999999999999999999\nendian: little\nencoding: raw")),
            p + ": sizes: \"99999999999999999999\" is not an integer");
}

TEST_F(NrrdBad, UnsupportedEncodingAndType_Named) {
  EXPECT_EQ(read_error(header("type: float\ndimension: 3\nsizes: 3 2 2\nendian: little\nencoding: bzip2") + "BZh9"),
            p + ": encoding: \"bzip2\" is not supported (mvtf reads raw, gzip, ascii and hex)");
  EXPECT_EQ(read_error(header("type: float\ndimension: 3\nsizes: 3 2 2\nendian: little\nencoding: bz2") + "BZh9"),
            p + ": encoding: \"bz2\" is not supported (mvtf reads raw, gzip, ascii and hex)");
  EXPECT_EQ(read_error(header("type: float\ndimension: 3\nsizes: 3 2 2\nendian: little\nencoding: zip")),
            p + ": encoding: unknown encoding \"zip\"");
  EXPECT_EQ(read_error(header("type: quux\ndimension: 3\nsizes: 3 2 2\nendian: little\nencoding: raw")),
            p + ": type: unknown type \"quux\"");
  EXPECT_EQ(read_error(header("type: block\nblock size: 4\ndimension: 3\nsizes: 3 2 2\nencoding: raw")),
            p + ": type: type \"block\" is not supported");
  EXPECT_EQ(read_error(header("type: float\ndimension: 5\nsizes: 1 3 2 2 1\nendian: little\nencoding: raw")),
            p + ": dimension: dimension 5 is not supported (mvtf reads 1 to 3 space axes plus an optional component axis)");
}

TEST_F(NrrdBad, MissingRequiredFields_Named) {
  EXPECT_EQ(read_error(header("type: float\ndimension: 3\nsizes: 3 2 2\nencoding: raw") + bytes_of(kRamp)),
            p + ": endian: required field is missing");
  EXPECT_EQ(read_error(header("type: float\ndimension: 3\nsizes: 3 2 2\nendian: little") + bytes_of(kRamp)),
            p + ": encoding: required field is missing");
  EXPECT_EQ(read_error(header("type: float\nsizes: 3 2 2\nendian: little\nencoding: raw")), p + ": dimension: required field is missing");
  EXPECT_EQ(read_error(header("dimension: 3\nsizes: 3 2 2\nendian: little\nencoding: raw")), p + ": type: required field is missing");
  EXPECT_EQ(read_error("NRRD0004\n" + kRampFields), p + ": data file: the header has neither a blank line with data after it nor a data file");
  EXPECT_EQ(read_error(header("type: float\ndimension: 3\nsizes: 3 2 2\nendian: middle\nencoding: raw")),
            p + ": endian: \"middle\" is not little or big");
}

TEST_F(NrrdBad, MalformedHeaderLines_Named) {
  EXPECT_EQ(read_error(header(kRampFields + "colour: blue") + bytes_of(kRamp)), p + ": colour: unknown field");
  EXPECT_EQ(read_error(header(kRampFields + "type: float") + bytes_of(kRamp)), p + ": type: given twice");
  EXPECT_EQ(read_error(header(kRampFields + "just words") + bytes_of(kRamp)),
            p + ": header: line 7 (\"just words\") is not a field, a key:=value pair or a comment");
  EXPECT_EQ(read_error(header(kRampFields + "labels: \"a\" \"b") + bytes_of(kRamp)), p + ": labels: unterminated quoted string");
  EXPECT_EQ(read_error(header(kRampFields + "labels: a b c") + bytes_of(kRamp)), p + ": labels: expected a quoted string");
  EXPECT_EQ(read_error(header(kRampFields + "line skip: -1") + bytes_of(kRamp)), p + ": line skip: must not be negative");
  EXPECT_EQ(read_error(header(kRampFields + "byte skip: -2") + bytes_of(kRamp)), p + ": byte skip: must be -1 or more");
  EXPECT_EQ(read_error(header("type: float\ndimension: 3\nsizes: 3 2 2\nendian: little\nencoding: gzip\nbyte skip: -1")),
            p + ": byte skip: -1 (data at the end of the file) needs raw encoding");
  EXPECT_EQ(read_error(header(kRampFields + "line skip: 3") + "one line\n" + bytes_of(kRamp)),
            p + ": line skip: skipping 3 lines runs past the end of bad.nrrd");
  EXPECT_EQ(read_error("NRRD0004\n" + std::string(17u << 20, 'x')), p + ": header: header runs past 16 MiB without a blank line");
}

TEST_F(NrrdBad, BadTextPayload_NamesData) {
  EXPECT_EQ(read_error(header("type: uchar\ndimension: 3\nsizes: 2 1 1\nencoding: ascii") + "1 256\n"),
            p + ": data: \"256\" is not a uint8 value");
  EXPECT_EQ(read_error(header("type: short\ndimension: 3\nsizes: 2 1 1\nencoding: ascii") + "1 2.5\n"),
            p + ": data: \"2.5\" is not a int16 value");
  EXPECT_EQ(read_error(header("type: float\ndimension: 3\nsizes: 3 1 1\nencoding: ascii") + "1 2      \n"),
            p + ": data: ascii data has 2 values, sizes need 3");
  EXPECT_EQ(read_error(header("type: uchar\ndimension: 3\nsizes: 2 1 1\nencoding: hex") + "0g12"),
            p + ": data: 'g' is not a hex digit");
}

TEST_F(NrrdBad, DetachedDataProblems_NameDataFile) {
  write_text(dir.file("m.nhdr"), header(kRampFields + "data file: missing.raw"));
  EXPECT_EQ(error_of<IoError>([&] { read_nrrd(dir.file("m.nhdr")); }),
            dir.file("m.nhdr") + ": data file: cannot open data file \"" + dir.file("missing.raw") +
                "\": No such file or directory");
  write_text(dir.file("l.nhdr"), "NRRD0004\n" + kRampFields + "data file: LIST\nonly-one.raw\n");
  EXPECT_EQ(error_of<FormatError>([&] { read_nrrd(dir.file("l.nhdr")); }),
            dir.file("l.nhdr") + ": data file: LIST names 1 files, sizes need 2");
  write_text(dir.file("p.nhdr"), header(kRampFields + "data file: s%s.raw 1 2 1"));
  EXPECT_EQ(error_of<FormatError>([&] { read_nrrd(dir.file("p.nhdr")); }),
            dir.file("p.nhdr") + ": data file: \"s%s.raw\" is not a file name pattern with one %d");
  write_text(dir.file("q.nhdr"), header(kRampFields + "data file: s%d.raw 1 5 1"));
  EXPECT_EQ(error_of<FormatError>([&] { read_nrrd(dir.file("q.nhdr")); }),
            dir.file("q.nhdr") + ": data file: pattern names 5 files, sizes need 2");
  write_text(dir.file("r.nhdr"), header(kRampFields + "data file: s%d.raw 1 5 0"));
  EXPECT_EQ(error_of<FormatError>([&] { read_nrrd(dir.file("r.nhdr")); }),
            dir.file("r.nhdr") + ": data file: bad range in \"s%d.raw 1 5 0\"");
  write_text(dir.file("dev.nhdr"), header(kRampFields + "data file: /dev/zero"));
  EXPECT_EQ(error_of<IoError>([&] { read_nrrd(dir.file("dev.nhdr")); }), dir.file("dev.nhdr") + ": data file: data file \"/dev/zero\" is not a regular file");
  EXPECT_EQ(error_of<IoError>([&] { read_nrrd(dir.file("none.nrrd")); }),
            dir.file("none.nrrd") + ": cannot open: No such file or directory");
}

// Arbitrary corruption of valid files: every outcome is a volume or an mvtf::Error.
TEST(NrrdRobustness, MutatedHeaders_OnlyMvtfErrors) {
  TempDir dir;
  std::vector<std::string> seeds;
  for (bool gz : {false, true}) {
    NrrdWriteOptions opt;
    opt.gzip = gz;
    opt.key_values = {{"k", "v"}};
    write_nrrd(dir.file("s.nrrd"), random_volume(DType::i16, 3, {4, 3, 2}), opt);
    seeds.push_back(read_file(dir.file("s.nrrd")));
  }
  seeds.push_back(header("type: float\ndimension: 2\nsizes: 3 4\nencoding: ascii\nspacings: 1 2") + "1 2 3 4 5 6 7 8 9 10 11 12");
  std::mt19937 rng(7);
  int ok = 0, errors = 0;
  for (int iter = 0; iter < 400; ++iter) {
    std::string s = seeds[static_cast<std::size_t>(iter) % seeds.size()];
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const std::size_t limit = std::min<std::size_t>(s.size(), 260);  // mostly the header
      const std::size_t at = rng() % std::max<std::size_t>(limit, 1);
      switch (rng() % 4) {
        case 0: s[at] = static_cast<char>(rng()); break;
        case 1: s.erase(at, 1 + rng() % 8); break;
        case 2: s.insert(at, std::string(1 + rng() % 4, "0123456789 :-\n(),"[rng() % 17])); break;
        default: s.resize(at); break;
      }
    }
    write_text(dir.file("m.nrrd"), s);
    try {
      read_nrrd(dir.file("m.nrrd"));
      ++ok;
    } catch (const mvtf::Error&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, 150);
  EXPECT_GT(ok, 10);
}
