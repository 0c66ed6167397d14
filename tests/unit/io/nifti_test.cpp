#include "mvtf/io/nifti.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <array>
#include <cmath>
#include <random>
#include <tuple>

#include "io_fixtures.hpp"
#include "mvtf/io/metaimage.hpp"
#include "mvtf/io/nrrd.hpp"

using namespace mvtf;
using namespace mvtf::io;
using namespace mvtf::test;

namespace {

// nifti_1_header byte offsets (nifti1.h).
constexpr std::size_t kDim = 40, kIntentCode = 68, kDatatype = 70, kBitpix = 72, kPixdim = 76, kVoxOffset = 108,
                      kSclSlope = 112, kSclInter = 116, kQformCode = 252, kSformCode = 254, kQuatern = 256,
                      kQoffset = 268, kSrow = 280, kMagic = 344;

// Builds NIfTI-1 files by hand, in either byte order, to test the reader against
// layouts our writer never produces.
struct NiftiBuilder {
  std::array<unsigned char, 348> h{};
  bool big = false;

  explicit NiftiBuilder(std::int16_t datatype, std::vector<std::int16_t> dims, bool big_endian = false)
      : big(big_endian) {
    set<std::int32_t>(0, 348);
    for (std::size_t i = 0; i < dims.size(); ++i) set<std::int16_t>(kDim + 2 * i, dims[i]);
    set<std::int16_t>(kDatatype, datatype);
    for (std::size_t i = 0; i < 8; ++i) set<float>(kPixdim + 4 * i, 1.0f);
    set<float>(kVoxOffset, 352.0f);
    std::memcpy(h.data() + kMagic, "n+1\0", 4);
  }
  template <class T>
  void set(std::size_t off, T v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof v);
    if (big) std::reverse(b, b + sizeof(T));
    std::memcpy(h.data() + off, b, sizeof v);
  }
  void sform(const std::array<std::array<float, 4>, 3>& rows) {
    set<std::int16_t>(kSformCode, 1);
    for (std::size_t r = 0; r < 3; ++r)
      for (std::size_t c = 0; c < 4; ++c) set<float>(kSrow + 16 * r + 4 * c, rows[r][c]);
  }
  // Values of T in the builder's byte order.
  template <class T>
  std::string payload(const std::vector<T>& v) const {
    std::string s = bytes_of(v);
    if (big)
      for (std::size_t i = 0; i < s.size(); i += sizeof(T))
        std::reverse(s.begin() + static_cast<long>(i), s.begin() + static_cast<long>(i + sizeof(T)));
    return s;
  }
  std::string file(const std::string& data) const {
    return std::string(reinterpret_cast<const char*>(h.data()), h.size()) + std::string(4, '\0') + data;
  }
};

template <class T>
T field(const std::string& file, std::size_t off) {
  T v;
  std::memcpy(&v, file.data() + off, sizeof v);
  return v;
}

void write_gz(const std::string& path, const std::string& data) {
  gzFile g = gzopen(path.c_str(), "wb");
  gzwrite(g, data.data(), static_cast<unsigned>(data.size()));
  gzclose(g);
}

}  // namespace

// ---------------------------------------------------------------------------------------

using NiftiCase = std::tuple<DType, int, bool>;
class NiftiRoundTrip : public ::testing::TestWithParam<NiftiCase> {};

TEST_P(NiftiRoundTrip, WriteRead_BitExact) {
  const auto [dtype, components, gz] = GetParam();
  TempDir dir;
  const std::string path = dir.file(gz ? "vol.nii.gz" : "vol.nii");
  AnyVolume v = random_volume(dtype, components, {6, 5, 3}, static_cast<std::uint64_t>(dtype) + 3);
  v.slope = 2.5;
  v.intercept = -100;
  write_nifti(path, v);
  EXPECT_EQ(read_file(path).substr(0, 2) == "\x1f\x8b", gz);
  expect_same_volume(read_nifti(path), v);
}

INSTANTIATE_TEST_SUITE_P(AllLayouts, NiftiRoundTrip,
                         ::testing::Combine(::testing::ValuesIn(kAllDTypes), ::testing::Values(1, 3), ::testing::Bool()),
                         [](const ::testing::TestParamInfo<NiftiCase>& i) {
                           return dtype_test_name(std::get<0>(i.param)) + "_c" + std::to_string(std::get<1>(i.param)) +
                                  (std::get<2>(i.param) ? "_niigz" : "_nii");
                         });

TEST(NiftiWrite, MultiComponent_PlanarVectorLayoutOnDisk) {
  TempDir dir;
  AnyVolume v;
  v.grid = test_grid({2, 2, 1});
  v.dtype = DType::u16;
  v.components = 2;
  const std::vector<std::uint16_t> inter = {10, 20, 11, 21, 12, 22, 13, 23};  // voxel-major
  v.bytes.resize(16);
  std::memcpy(v.bytes.data(), inter.data(), 16);
  write_nifti(dir.file("v.nii"), v);
  const std::string f = read_file(dir.file("v.nii"));
  ASSERT_EQ(f.size(), 352u + 16u);
  EXPECT_EQ(field<std::int32_t>(f, 0), 348);
  const std::int16_t dims[8] = {5, 2, 2, 1, 1, 2, 1, 1};
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(field<std::int16_t>(f, kDim + 2 * i), dims[i]) << i;
  EXPECT_EQ(field<std::int16_t>(f, kIntentCode), 1007);  // NIFTI_INTENT_VECTOR
  EXPECT_EQ(field<std::int16_t>(f, kDatatype), 512);
  EXPECT_EQ(field<std::int16_t>(f, kBitpix), 16);
  EXPECT_EQ(field<float>(f, kVoxOffset), 352.0f);
  EXPECT_EQ(f.substr(kMagic, 4), std::string("n+1\0", 4));
  EXPECT_EQ(f.substr(348, 4), std::string(4, '\0'));  // no extension without names
  std::vector<std::uint16_t> planar(8);
  std::memcpy(planar.data(), f.data() + 352, 16);
  EXPECT_EQ(planar, (std::vector<std::uint16_t>{10, 11, 12, 13, 20, 21, 22, 23}));
}

TEST(NiftiWrite, Geometry_SformQformAndPixdim) {
  TempDir dir;
  AnyVolume v = random_volume(DType::f32, 1);
  v.grid.direction = {{{-1, 0, 0}, {0, -1, 0}, {0, 0, 1}}};  // LPS-like flip: a proper rotation
  write_nifti(dir.file("g.nii"), v);
  const std::string f = read_file(dir.file("g.nii"));
  EXPECT_EQ(field<std::int16_t>(f, kQformCode), 1);
  EXPECT_EQ(field<std::int16_t>(f, kSformCode), 1);
  EXPECT_EQ(field<float>(f, kPixdim), 1.0f);  // qfac
  EXPECT_EQ(field<float>(f, kPixdim + 4), 0.5f);
  EXPECT_EQ(field<float>(f, kPixdim + 8), 1.25f);
  EXPECT_EQ(field<float>(f, kPixdim + 12), 2.0f);
  const float srow[3][4] = {{-0.5f, 0, 0, -10.5f}, {0, -1.25f, 0, 20.25f}, {0, 0, 2, 3}};
  for (std::size_t r = 0; r < 3; ++r)
    for (std::size_t c = 0; c < 4; ++c) EXPECT_EQ(field<float>(f, kSrow + 16 * r + 4 * c), srow[r][c]) << r << c;
  // 180 degrees about z: quaternion (b, c, d) = (0, 0, 1).
  EXPECT_EQ(field<float>(f, kQuatern), 0.0f);
  EXPECT_EQ(field<float>(f, kQuatern + 4), 0.0f);
  EXPECT_EQ(field<float>(f, kQuatern + 8), 1.0f);
  EXPECT_EQ(field<float>(f, kQoffset), -10.5f);
  // A left-handed grid: qfac -1.
  v.grid.direction = {{{1, 0, 0}, {0, 1, 0}, {0, 0, -1}}};
  write_nifti(dir.file("l.nii"), v);
  const std::string l = read_file(dir.file("l.nii"));
  EXPECT_EQ(field<float>(l, kPixdim), -1.0f);
  EXPECT_EQ(field<float>(l, kQuatern + 8), 0.0f);
  // Sheared directions have no qform; the sform still carries them.
  v.grid.direction = {{{1, 0.5, 0}, {0, 1, 0}, {0, 0, 1}}};
  write_nifti(dir.file("s.nii"), v);
  const std::string s = read_file(dir.file("s.nii"));
  EXPECT_EQ(field<std::int16_t>(s, kQformCode), 0);
  EXPECT_EQ(field<float>(s, kSrow + 4), 0.5f * 1.25f);
}

TEST(NiftiWrite, TooLargeForInt16Dims_ThrowsArgumentError) {
  TempDir dir;
  AnyVolume v;
  v.grid.dims = {40000, 1, 1};
  v.dtype = DType::u8;
  v.bytes.resize(40000);
  const std::string p = dir.file("big.nii");
  EXPECT_EQ(error_of<ArgumentError>([&] { write_nifti(p, v); }), p + ": dims: dimension 40000 exceeds NIfTI-1's 32767");
}

// ---------------------------------------------------------------------------------------

TEST(NiftiRead, BigEndianFile_SwapsHeaderAndVoxels) {
  TempDir dir;
  NiftiBuilder b(4, {3, 3, 2, 1}, true);  // int16
  b.sform({{{2, 0, 0, -1}, {0, 3, 0, -2}, {0, 0, 4, -3}}});
  const std::vector<std::int16_t> vals = {1, -2, 300, -400, 0x0102, 32767};
  write_text(dir.file("be.nii"), b.file(b.payload(vals)));
  const AnyVolume v = read_nifti(dir.file("be.nii"));
  EXPECT_EQ(v.dtype, DType::i16);
  EXPECT_EQ(v.grid.dims, (Index3{3, 2, 1}));
  EXPECT_EQ(v.grid.spacing, (Vec3{2, 3, 4}));
  EXPECT_EQ(v.grid.origin, (Vec3{-1, -2, -3}));
  EXPECT_EQ(v.grid.direction, kIdentity3);
  std::vector<std::int16_t> back(6);
  std::memcpy(back.data(), v.bytes.data(), 12);
  EXPECT_EQ(back, vals);
  EXPECT_EQ(v.slope, 1.0);  // scl_slope 0: unscaled
  EXPECT_EQ(v.intercept, 0.0);
}

TEST(NiftiRead, QformOnly_QuaternionAndQfac) {
  TempDir dir;
  NiftiBuilder b(16, {3, 2, 2, 2});
  b.set<std::int16_t>(kQformCode, 1);
  b.set<float>(kQuatern + 8, std::sqrt(0.5f));  // 90 degrees about z
  b.set<float>(kPixdim, -1.0f);                 // qfac: flip the third axis
  b.set<float>(kPixdim + 4, 2.0f);
  b.set<float>(kPixdim + 8, 3.0f);
  b.set<float>(kPixdim + 12, 4.0f);
  b.set<float>(kQoffset, 1.0f);
  b.set<float>(kQoffset + 4, 2.0f);
  b.set<float>(kQoffset + 8, 3.0f);
  write_text(dir.file("q.nii"), b.file(std::string(32, '\0')));
  const Grid g = read_nifti(dir.file("q.nii")).grid;
  const Mat3 expected = {{{0, -1, 0}, {1, 0, 0}, {0, 0, -1}}};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(g.direction[r][c], expected[r][c], 1e-7) << r << c;
  EXPECT_EQ(g.spacing, (Vec3{2, 3, 4}));
  EXPECT_EQ(g.origin, (Vec3{1, 2, 3}));
}

TEST(NiftiRead, NoTransform_PixdimOnlyAndZeroPixdimIsOne) {
  TempDir dir;
  NiftiBuilder b(2, {3, 2, 2, 2});
  b.set<float>(kPixdim + 4, 0.75f);
  b.set<float>(kPixdim + 8, 0.0f);
  b.set<float>(kQoffset, 9.0f);  // ignored: qform_code is 0
  write_text(dir.file("m.nii"), b.file(std::string(8, '\x05')));
  const Grid g = read_nifti(dir.file("m.nii")).grid;
  EXPECT_EQ(g.spacing, (Vec3{0.75, 1, 1}));
  EXPECT_EQ(g.origin, (Vec3{0, 0, 0}));
  EXPECT_EQ(g.direction, kIdentity3);
}

TEST(NiftiRead, FourDimensional_VolumesBecomeInterleavedComponents) {
  TempDir dir;
  NiftiBuilder b(16, {4, 2, 1, 1, 3});  // 2 voxels x 3 time points
  b.set<float>(kSclSlope, 0.5f);
  b.set<float>(kSclInter, 10.0f);
  write_text(dir.file("t.nii"), b.file(b.payload(std::vector<float>{1, 2, 10, 20, 100, 200})));
  const AnyVolume v = read_nifti(dir.file("t.nii"));
  EXPECT_EQ(v.components, 3);
  std::vector<float> back(6);
  std::memcpy(back.data(), v.bytes.data(), 24);
  EXPECT_EQ(back, (std::vector<float>{1, 10, 100, 2, 20, 200}));
  EXPECT_EQ(v.slope, 0.5);
  EXPECT_EQ(v.intercept, 10.0);
  EXPECT_EQ(v.to_float(2)[1], 110.0f);
}

TEST(NiftiRead, NanSlope_MeansUnscaled) {
  TempDir dir;
  NiftiBuilder b(2, {3, 1, 1, 1});
  b.set<float>(kSclSlope, std::nanf(""));
  b.set<float>(kSclInter, 5.0f);
  write_text(dir.file("n.nii"), b.file("x"));
  const AnyVolume v = read_nifti(dir.file("n.nii"));
  EXPECT_EQ(v.slope, 1.0);
  EXPECT_EQ(v.intercept, 0.0);
}

TEST(NiftiRead, ForeignExtensions_Skipped) {
  TempDir dir;
  NiftiBuilder b(2, {3, 2, 1, 1});
  b.set<float>(kVoxOffset, 384.0f);
  std::string ext = std::string("\x01\0\0\0", 4);
  const std::int32_t esize = 32, ecode = 4;  // an AFNI extension
  ext += std::string(reinterpret_cast<const char*>(&esize), 4) + std::string(reinterpret_cast<const char*>(&ecode), 4);
  ext += std::string(24, 'a');
  const std::string hdr(reinterpret_cast<const char*>(b.h.data()), 348);
  write_text(dir.file("e.nii"), hdr + ext + "\x07\x08");
  const AnyVolume v = read_nifti(dir.file("e.nii"));
  EXPECT_EQ(v.bytes.size(), 2u);
  EXPECT_EQ(v.bytes[0], std::byte{7});
  EXPECT_EQ(v.bytes[1], std::byte{8});
  EXPECT_TRUE(v.component_names.empty());
}

// ---------------------------------------------------------------------------------------

class NiftiBad : public ::testing::Test {
 protected:
  TempDir dir;
  std::string p = dir.file("bad.nii");
  std::string read_error(const std::string& content) {
    write_text(p, content);
    return error_of<FormatError>([&] { read_nifti(p); });
  }
};

TEST_F(NiftiBad, DimZeroOutOfRange_NamesDim) {
  NiftiBuilder b(2, {9, 2, 2, 2});
  EXPECT_EQ(read_error(b.file(std::string(8, '\0'))), p + ": dim: dim[0] is 9, must be 1 to 7");
  NiftiBuilder z(2, {3, 2, 0, 2});
  EXPECT_EQ(read_error(z.file(std::string(8, '\0'))), p + ": dim: dim[2] is 0, must be positive");
}

TEST_F(NiftiBad, WrongMagicAndSize_Named) {
  NiftiBuilder b(2, {3, 1, 1, 1});
  std::memcpy(b.h.data() + kMagic, "abcd", 4);
  EXPECT_EQ(read_error(b.file("x")), p + ": magic: not a NIfTI-1 single file (magic is not \"n+1\")");
  std::memcpy(b.h.data() + kMagic, "ni1\0", 4);
  EXPECT_EQ(read_error(b.file("x")), p + ": magic: \"ni1\" (separate .hdr/.img pair) is not supported, only single-file \"n+1\"");
  NiftiBuilder s(2, {3, 1, 1, 1});
  s.set<std::int32_t>(0, 349);
  EXPECT_EQ(read_error(s.file("x")), p + ": sizeof_hdr: is 349, a NIfTI-1 header has 348");
  s.set<std::int32_t>(0, 540);
  EXPECT_EQ(read_error(s.file("x")), p + ": sizeof_hdr: NIfTI-2 files are not supported");
  EXPECT_EQ(read_error(std::string(100, 'x')), p + ": sizeof_hdr: file has 100 bytes, a NIfTI-1 header needs 348");
}

TEST_F(NiftiBad, UnsupportedDatatypes_NameDatatype) {
  EXPECT_EQ(read_error(NiftiBuilder(32, {3, 1, 1, 1}).file(std::string(8, '\0'))),
            p + ": datatype: complex64 voxels (datatype 32) are not supported");
  EXPECT_EQ(read_error(NiftiBuilder(128, {3, 1, 1, 1}).file(std::string(3, '\0'))),
            p + ": datatype: RGB24 voxels (datatype 128) are not supported");
  EXPECT_EQ(read_error(NiftiBuilder(2304, {3, 1, 1, 1}).file(std::string(4, '\0'))),
            p + ": datatype: RGBA32 voxels (datatype 2304) are not supported");
  EXPECT_EQ(read_error(NiftiBuilder(1792, {3, 1, 1, 1}).file(std::string(16, '\0'))),
            p + ": datatype: complex128 voxels (datatype 1792) are not supported");
  EXPECT_EQ(read_error(NiftiBuilder(77, {3, 1, 1, 1}).file("x")), p + ": datatype: unknown datatype code 77");
}

TEST_F(NiftiBad, TruncatedPayload_NamesData) {
  NiftiBuilder b(16, {3, 4, 4, 4});
  EXPECT_EQ(read_error(b.file(std::string(100, '\0'))),
            p + ": data: data has 100 bytes, too few for the 256 bytes that dim and datatype need");
  const std::string gz = dir.file("bad.nii.gz");
  write_gz(gz, b.file(std::string(100, '\0')));
  EXPECT_EQ(error_of<FormatError>([&] { read_nifti(gz); }),
            gz + ": data: data has 100 of the 256 bytes that dim and datatype need (truncated file)");
}

TEST_F(NiftiBad, BadGzipStream_NamesData) {
  const std::string gz = dir.file("c.nii.gz");
  NiftiBuilder b(16, {3, 4, 4, 4});
  write_gz(gz, b.file(std::string(256, '\x11')));
  std::string bytes = read_file(gz);
  bytes[10] = '\xff';  // first deflate block header: BTYPE 3, which does not exist
  write_text(gz, bytes);
  const std::string e = error_of<FormatError>([&] { read_nifti(gz); });
  EXPECT_EQ(e.rfind(gz + ": data: corrupt gzip stream (", 0), 0u) << e;
}

TEST_F(NiftiBad, OversizedDimensions_RejectedBeforeAllocating) {
  NiftiBuilder o(64, {5, 32767, 32767, 32767, 32767, 32767});
  EXPECT_EQ(read_error(o.file("x")), p + ": dim: dimensions overflow a 64-bit byte count");
  NiftiBuilder m(16, {3, 32767, 32767, 32767});
  const std::string e = read_error(m.file("x"));
  EXPECT_EQ(e.rfind(p + ": dim: volume needs 281449207693304 bytes as read (140724603846652 stored + 140724603846652 "
                    "as float32), more than the memory budget of ", 0), 0u) << e;
  NiftiBuilder g(16, {3, 1000, 1000, 100});  // plausible, but 60 compressed bytes cannot hold 400 MB
  const std::string gz = dir.file("g.nii.gz");
  write_gz(gz, g.file(""));
  const std::string ge = error_of<FormatError>([&] { read_nifti(gz); });
  EXPECT_EQ(ge.rfind(gz + ": data: compressed data has ", 0), 0u) << ge;
  EXPECT_TRUE(ge.ends_with(" bytes, too few for the 400000000 bytes that dim and datatype need")) << ge;
}

TEST_F(NiftiBad, BadVoxOffsetPixdimSform_Named) {
  NiftiBuilder b(2, {3, 1, 1, 1});
  b.set<float>(kVoxOffset, 100.0f);
  EXPECT_EQ(read_error(b.file("x")), p + ": vox_offset: is 100.000000, must be a whole number of at least 348");
  b.set<float>(kVoxOffset, 352.5f);
  EXPECT_EQ(read_error(b.file("x")), p + ": vox_offset: is 352.500000, must be a whole number of at least 348");
  b.set<float>(kVoxOffset, 352.0f);
  b.set<float>(kPixdim + 8, -2.0f);
  EXPECT_EQ(read_error(b.file("x")), p + ": pixdim: pixdim[2] is -2.000000");
  NiftiBuilder s(2, {3, 1, 1, 1});
  s.sform({{{1, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}}});
  EXPECT_EQ(read_error(s.file("x")), p + ": srow: sform column 1 is zero or not finite");
  NiftiBuilder v(2, {3, 2, 1, 1});
  v.set<float>(kVoxOffset, 1000.0f);
  EXPECT_EQ(read_error(v.file("xy")), p + ": data: data has 0 bytes, too few for the 2 bytes that dim and datatype need");
}

TEST_F(NiftiBad, MissingFile_IoError) {
  EXPECT_EQ(error_of<IoError>([&] { read_nifti(dir.file("nope.nii")); }),
            dir.file("nope.nii") + ": cannot open: No such file or directory");
}

TEST(NiftiRobustness, MutatedHeaders_OnlyMvtfErrors) {
  TempDir dir;
  std::vector<std::string> seeds;
  write_nifti(dir.file("s.nii"), random_volume(DType::f32, 3, {3, 2, 2}));
  seeds.push_back(read_file(dir.file("s.nii")));
  NiftiBuilder b(512, {4, 2, 2, 1, 2}, true);
  b.set<std::int16_t>(kQformCode, 1);
  seeds.push_back(b.file(std::string(16, '\x03')));
  std::mt19937 rng(11);
  int ok = 0, errors = 0;
  for (int iter = 0; iter < 400; ++iter) {
    std::string s = seeds[static_cast<std::size_t>(iter) % seeds.size()];
    for (int e = 0, n = 1 + static_cast<int>(rng() % 6); e < n && !s.empty(); ++e) {
      const std::size_t at = rng() % std::min<std::size_t>(s.size(), 420);
      if (rng() % 8 == 0) s.resize(at);
      else s[at] = static_cast<char>(rng());
    }
    write_text(dir.file("m.nii"), s);
    try {
      read_nifti(dir.file("m.nii"));
      ++ok;
    } catch (const mvtf::Error&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, 100);
  EXPECT_GT(ok, 20);
}

TEST(WorldFrame, LpsGridWrittenAsNiftiIsRas_AndBackToLpsInNrrdAndMetaImage) {
  TempDir dir;
  AnyVolume v = random_volume(DType::i16, 1);
  v.component_names.clear();
  v.grid.frame = WorldFrame::lps;  // as read from DICOM, MetaImage or an LPS NRRD
  write_nifti(dir.file("v.nii"), v);
  const AnyVolume ras = read_nifti(dir.file("v.nii"));
  EXPECT_EQ(ras.grid.frame, WorldFrame::ras);
  const Vec3 p = v.grid.world({1, 2, 3}), q = ras.grid.world({1, 2, 3});
  EXPECT_EQ(q, (Vec3{-p[0], -p[1], p[2]}));  // the same place, in the other frame
  EXPECT_EQ(ras.bytes, v.bytes);

  // Back to LPS: NRRD (space left-posterior-superior by default) and MetaImage.
  write_nrrd(dir.file("v.nrrd"), ras);
  write_metaimage(dir.file("v.mha"), ras);
  for (const AnyVolume& back : {read_nrrd(dir.file("v.nrrd")), read_metaimage(dir.file("v.mha"))}) {
    EXPECT_EQ(back.grid.frame, WorldFrame::lps);
    EXPECT_EQ(back.grid.origin, v.grid.origin);
    EXPECT_EQ(back.grid.direction, v.grid.direction);
  }
  // A NRRD asked to be RAS converts an LPS grid; a grid of unknown frame is written as it is.
  NrrdWriteOptions o;
  o.space = "RAS";
  write_nrrd(dir.file("r.nrrd"), v, o);
  EXPECT_EQ(read_nrrd(dir.file("r.nrrd")).grid.origin, ras.grid.origin);
  AnyVolume unknown = v;
  unknown.grid.frame = WorldFrame::unknown;
  write_nifti(dir.file("u.nii"), unknown);
  EXPECT_EQ(read_nifti(dir.file("u.nii")).grid.origin, v.grid.origin);
}
