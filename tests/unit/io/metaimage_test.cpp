#include "mvtf/io/metaimage.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <tuple>

#include "io_fixtures.hpp"
#include "mvtf/io/dataset_io.hpp"
#include "mvtf/io/nrrd.hpp"

using namespace mvtf;
using namespace mvtf::io;
using namespace mvtf::test;
using io::testing::write_bytes;

namespace {

// MetaImage carries no component names: the round trips compare everything else.
AnyVolume unnamed(AnyVolume v) {
  v.component_names.clear();
  return v;
}

AnyVolume read_back(const std::string& path) { return read_metaimage(path); }

std::vector<std::uint8_t> ramp_bytes(std::size_t n) {
  std::vector<std::uint8_t> b(n);
  for (std::size_t i = 0; i < n; ++i) b[i] = static_cast<std::uint8_t>(i * 7 + 1);
  return b;
}

std::string as_string(const std::vector<std::uint8_t>& b) { return {reinterpret_cast<const char*>(b.data()), b.size()}; }

std::vector<std::uint8_t> voxels(const AnyVolume& v) {
  return {reinterpret_cast<const std::uint8_t*>(v.bytes.data()),
          reinterpret_cast<const std::uint8_t*>(v.bytes.data()) + v.bytes.size()};
}

}  // namespace

using MetaCase = std::tuple<DType, int, std::string, bool>;
class MetaImageRoundTrip : public ::testing::TestWithParam<MetaCase> {};

TEST_P(MetaImageRoundTrip, WriteRead_BitExact) {
  const auto [dtype, components, ext, compress] = GetParam();
  TempDir dir;
  AnyVolume v = unnamed(random_volume(dtype, components, {5, 3, 4}, static_cast<std::uint64_t>(dtype) + 7));
  v.grid.direction = {{{0.6, 0, -0.8}, {0, 1, 0}, {0.8, 0, 0.6}}};
  v.grid.spacing = {0.1, 0.2, 1.0 / 3.0};
  MetaImageWriteOptions o;
  o.compress = compress;
  write_metaimage(dir.file("v" + ext), v, o);
  expect_same_volume(read_back(dir.file("v" + ext)), v);
  // .mhd puts the voxels beside the header, named as ITK names them.
  if (ext == ".mhd") {
    EXPECT_TRUE(std::filesystem::exists(dir.file(compress ? "v.zraw" : "v.raw")));
  }
}

INSTANTIATE_TEST_SUITE_P(AllLayouts, MetaImageRoundTrip,
                         ::testing::Combine(::testing::ValuesIn(kAllDTypes), ::testing::Values(1, 3),
                                            ::testing::Values(std::string(".mha"), std::string(".mhd")),
                                            ::testing::Bool()),
                         [](const ::testing::TestParamInfo<MetaCase>& i) {
                           return dtype_test_name(std::get<0>(i.param)) + "_c" + std::to_string(std::get<1>(i.param)) +
                                  "_" + std::get<2>(i.param).substr(1) + (std::get<3>(i.param) ? "_zlib" : "_raw");
                         });

TEST(MetaImageWrite, Header_AsItkWritesIt_AxisDirectionsOneAfterAnother) {
  TempDir dir;
  AnyVolume v;
  v.grid = test_grid({2, 1, 1});  // axis 0 points along +y, axis 1 along -x
  v.dtype = DType::i16;
  const std::vector<std::int16_t> vals = {-2, 300};
  v.bytes.resize(4);
  std::memcpy(v.bytes.data(), vals.data(), 4);
  MetaImageWriteOptions o;
  o.compress = false;
  write_metaimage(dir.file("h.mha"), v, o);
  const std::string expected_msb = std::endian::native == std::endian::big ? "True" : "False";
  EXPECT_EQ(read_file(dir.file("h.mha")),
            "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = " + expected_msb +
                "\nCompressedData = False\nTransformMatrix = 0 1 0 -1 0 0 0 0 1\nOffset = -10.5 20.25 3\n"
                "ElementSpacing = 0.5 1.25 2\nDimSize = 2 1 1\nElementType = MET_SHORT\nElementDataFile = LOCAL\n" +
                bytes_of(vals));
}

TEST(MetaImageWrite, Compressed_ZlibStreamOfStatedSize) {
  TempDir dir;
  const AnyVolume v = unnamed(random_volume(DType::f32, 2, {6, 5, 4}));
  write_metaimage(dir.file("z.mhd"), v);
  const std::string header = read_file(dir.file("z.mhd"));
  const std::string data = read_file(dir.file("z.zraw"));
  EXPECT_NE(header.find("CompressedData = True\nCompressedDataSize = " + std::to_string(data.size()) + "\n"),
            std::string::npos);
  EXPECT_NE(header.find("ElementNumberOfChannels = 2\nElementType = MET_FLOAT\nElementDataFile = z.zraw\n"),
            std::string::npos);
  // A zlib header (CMF 0x78), not gzip's 0x1f 0x8b: MetaIO inflates zlib streams.
  ASSERT_GE(data.size(), 2u);
  EXPECT_EQ(static_cast<unsigned char>(data[0]), 0x78);
}

TEST(MetaImageRead, ItkStyle2D_RotatedAxesCompressedBeside) {
  TempDir dir;
  const auto b = ramp_bytes(12);
  // The first example of ITK's data folder: 2D, rotated by +30 degrees, zlib data beside.
  MetaImageWriteOptions o;
  AnyVolume src;
  src.grid.dims = {4, 3, 1};
  src.dtype = DType::u8;
  src.bytes.resize(12);
  std::memcpy(src.bytes.data(), b.data(), 12);
  write_metaimage(dir.file("tmp.mhd"), src, o);  // only for its .zraw
  std::filesystem::rename(dir.file("tmp.zraw"), dir.file("slice.zraw"));
  write_text(dir.file("slice.mhd"),
             "ObjectType = Image\nNDims = 2\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
             "CompressedData = True\nTransformMatrix = 0.8660254    0.5  -0.5   0.8660254\nOffset = 3 -4\n"
             "CenterOfRotation = 0 0\nElementSpacing = 0.5 2\nDimSize = 4 3\nAnatomicalOrientation = ??\n"
             "ElementType = MET_UCHAR\nElementDataFile = slice.zraw\n");
  const AnyVolume v = read_metaimage(dir.file("slice.mhd"));
  EXPECT_EQ(v.grid.dims, (Index3{4, 3, 1}));
  EXPECT_EQ(v.grid.spacing, (Vec3{0.5, 2, 1}));
  EXPECT_EQ(v.grid.origin, (Vec3{3, -4, 0}));
  // Axis 0 = (cos 30, sin 30), axis 1 = (-sin 30, cos 30): the columns of the direction.
  EXPECT_NEAR(v.grid.direction[0][0], 0.8660254, 1e-7);
  EXPECT_NEAR(v.grid.direction[1][0], 0.5, 1e-7);
  EXPECT_NEAR(v.grid.direction[0][1], -0.5, 1e-7);
  EXPECT_NEAR(v.grid.direction[1][1], 0.8660254, 1e-7);
  EXPECT_EQ(v.grid.direction[2], (Vec3{0, 0, 1}));
  EXPECT_EQ(voxels(v), b);
}

TEST(MetaImageRead, MinimalHeader_BinaryByDefault_ElementSizeAndBigEndian) {
  TempDir dir;
  // ITK's BrainProtonDensity3Slices.mha has no BinaryData line; ElementByteOrderMSB is the
  // older name of the byte order, ElementSize the fallback for the spacing.
  const std::vector<std::uint8_t> be = {0x01, 0x02, 0xA0, 0xB0, 0x00, 0x10};
  write_bytes(dir.file("v.raw"), be);
  write_text(dir.file("v.mha"),
             "NDims = 3\nDimSize = 3 1 1\nElementType = MET_USHORT\nElementSize = 1.5 2 3\n"
             "ElementByteOrderMSB = True\nElementDataFile = v.raw\n");
  const AnyVolume v = read_metaimage(dir.file("v.mha"));
  EXPECT_EQ(v.dtype, DType::u16);
  EXPECT_EQ(v.grid.spacing, (Vec3{1.5, 2, 3}));
  EXPECT_EQ(v.as<std::uint16_t>()[0], 0x0102);
  EXPECT_EQ(v.as<std::uint16_t>()[1], 0xA0B0);
  EXPECT_EQ(v.as<std::uint16_t>()[2], 0x0010);
}

TEST(MetaImageRead, HeaderSize_SkipsOrTakesTheLastBytes) {
  TempDir dir;
  const auto b = ramp_bytes(6);
  write_text(dir.file("d.bin"), "JUNK" + as_string(b));
  write_text(dir.file("skip.mhd"), "NDims = 1\nDimSize = 6\nElementType = MET_CHAR\nHeaderSize = 4\nElementDataFile = d.bin\n");
  write_text(dir.file("tail.mhd"), "NDims = 1\nDimSize = 6\nElementType = MET_UCHAR\nHeaderSize = -1\nElementDataFile = d.bin\n");
  EXPECT_EQ(voxels(read_metaimage(dir.file("skip.mhd"))), b);
  EXPECT_EQ(read_metaimage(dir.file("skip.mhd")).dtype, DType::i8);
  EXPECT_EQ(voxels(read_metaimage(dir.file("tail.mhd"))), b);
}

TEST(MetaImageRead, SliceFiles_ListAndPattern) {
  TempDir dir;
  const auto b = ramp_bytes(2 * 2 * 3);
  for (int k = 0; k < 3; ++k)
    write_bytes(dir.file("s" + std::to_string(k + 1) + ".raw"),
                std::vector<std::uint8_t>(b.begin() + 4 * k, b.begin() + 4 * (k + 1)));
  write_text(dir.file("list.mhd"),
             "NDims = 3\nDimSize = 2 2 3\nElementType = MET_UCHAR\nElementDataFile = LIST\ns1.raw\ns2.raw\ns3.raw\n");
  write_text(dir.file("list2d.mhd"),
             "NDims = 3\nDimSize = 2 2 3\nElementType = MET_UCHAR\nElementDataFile = LIST 2D\ns1.raw\ns2.raw\ns3.raw\n");
  write_text(dir.file("pattern.mhd"), "NDims = 3\nDimSize = 2 2 3\nElementType = MET_UCHAR\nElementDataFile = s%d.raw 1 3 1\n");
  write_text(dir.file("down.mhd"), "NDims = 3\nDimSize = 2 2 3\nElementType = MET_UCHAR\nElementDataFile = s%01d.raw 3 1 -1\n");
  EXPECT_EQ(voxels(read_metaimage(dir.file("list.mhd"))), b);
  EXPECT_EQ(voxels(read_metaimage(dir.file("list2d.mhd"))), b);
  EXPECT_EQ(voxels(read_metaimage(dir.file("pattern.mhd"))), b);
  std::vector<std::uint8_t> reversed;
  for (int k = 2; k >= 0; --k) reversed.insert(reversed.end(), b.begin() + 4 * k, b.begin() + 4 * (k + 1));
  EXPECT_EQ(voxels(read_metaimage(dir.file("down.mhd"))), reversed);
}

TEST(MetaImageRead, OpenedAsADataset_ChannelsBecomeAttributes) {
  TempDir dir;
  AnyVolume v = unnamed(random_volume(DType::f32, 2, {4, 3, 2}));
  write_metaimage(dir.file("mri.mha"), v);
  const Dataset d = open_dataset(dir.file("mri.mha"));
  ASSERT_EQ(d.attributes.size(), 2u);
  EXPECT_EQ(d.attributes.at(0).name, "mri_0");
  EXPECT_EQ(d.attributes.grid().direction, v.grid.direction);
  EXPECT_EQ(d.attributes.at(1).volume->view()(1, 2, 1), v.as<float>()[(1 + 4 * (2 + 3 * 1)) * 2 + 1]);
}

TEST(MetaImageRead, BadInputs_NameFileAndKey) {
  TempDir dir;
  const std::string raw = dir.file("d.raw");
  write_bytes(raw, ramp_bytes(8));
  auto error = [&](const std::string& name, const std::string& header) {
    write_text(dir.file(name), header);
    return error_of<FormatError>([&] { read_metaimage(dir.file(name)); });
  };
  const std::string f = dir.file("x.mha") + ": ";
  EXPECT_EQ(error("x.mha", "NRRD0004\ntype: float\n"), f + "header: not a MetaImage header (first line \"NRRD0004\")");
  EXPECT_EQ(error("x.mha", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n"),
            f + "ElementDataFile: missing: the header's last line must say where the data is");
  EXPECT_EQ(error("x.mha", "NDims = 3\nDimSize = 2 2 2\nthis is not a field\nElementDataFile = d.raw\n"),
            f + "header: line 3 is not \"Key = Value\": \"this is not a field\"");
  EXPECT_EQ(error("x.mha", "NDims = 3\nNDims = 2\nElementDataFile = d.raw\n"), f + "NDims: is given twice");
  EXPECT_EQ(error("x.mha", "ObjectType = Transform\nNDims = 3\nElementDataFile = d.raw\n"),
            f + "ObjectType: is \"Transform\"; only Image objects hold volumes");
  EXPECT_EQ(error("x.mha", "NDims = 4\nDimSize = 2 2 2 1\nElementType = MET_UCHAR\nElementDataFile = d.raw\n"),
            f + "NDims: is 4; mvtf reads 1 to 3 dimensions (components go in ElementNumberOfChannels)");
  EXPECT_EQ(error("x.mha", "NDims = 3\nDimSize = 2 2\nElementType = MET_UCHAR\nElementDataFile = d.raw\n"),
            f + "DimSize: has 2 values, NDims needs 3");
  EXPECT_EQ(error("x.mha", "NDims = 3\nDimSize = 2 0 2\nElementType = MET_UCHAR\nElementDataFile = d.raw\n"),
            f + "DimSize: \"0\" is not a positive whole size");
  EXPECT_EQ(error("x.mha", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_HALF\nElementDataFile = d.raw\n"),
            f + "ElementType: \"MET_HALF\" is not a voxel type (MET_CHAR, MET_UCHAR, ..., MET_FLOAT, MET_DOUBLE)");
  EXPECT_EQ(error("x.mha", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nBinaryData = False\nElementDataFile = LOCAL\n1 2"),
            f + "BinaryData: False (ASCII voxels) is not supported; write the image with BinaryData = True");
  EXPECT_EQ(error("x.mha", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nCompressedData = maybe\nElementDataFile = d.raw\n"),
            f + "CompressedData: \"maybe\" is not True or False");
  EXPECT_EQ(error("x.mha", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementSpacing = 1 -1 1\nElementDataFile = d.raw\n"),
            f + "ElementSpacing: must be positive");
  EXPECT_EQ(error("x.mha", "NDims = 1\nDimSize = 2\nElementType = MET_UCHAR\nElementSize = 0\nElementDataFile = d.raw\n"),
            f + "ElementSize: must be positive");
  EXPECT_EQ(error("x.mha", "NDims = 2\nDimSize = 2 2\nElementType = MET_UCHAR\nTransformMatrix = 0 0 0 1\nElementDataFile = d.raw\n"),
            f + "TransformMatrix: axis 0 has no direction");
  EXPECT_EQ(error("x.mha", "NDims = 3\nDimSize = 2 2 3\nElementType = MET_UCHAR\nElementDataFile = d.raw\n"),
            f + "data: data in d.raw has 8 bytes, DimSize and ElementType need 12");
  EXPECT_EQ(error("x.mha", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\nabc"),
            f + "data: data has 3 bytes, DimSize and ElementType need 8");
  EXPECT_EQ(error("x.mha", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nCompressedData = True\nHeaderSize = -1\nElementDataFile = d.raw\n"),
            f + "HeaderSize: -1 (data at the end) applies to raw data only");
  EXPECT_EQ(error("x.mha", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nCompressedData = True\nElementDataFile = d.raw\n"),
            dir.file("d.raw") + ": data: corrupt gzip stream (incorrect header check)");
  EXPECT_EQ(error("x.mha", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = LIST\nd.raw\n"),
            f + "ElementDataFile: names 1 files; DimSize needs 2 of 2D each");
  EXPECT_EQ(error("x.mha", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = s%s.raw 1 2 1\n"),
            f + "ElementDataFile: \"s%s.raw\": the pattern must hold one %d (e.g. slice%03d.raw)");
  EXPECT_EQ(error("x.mha", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = s%d.raw 2 1 1\n"),
            f + "ElementDataFile: \"s%d.raw 2 1 1\": a pattern needs whole min, max and a step towards max");
  // A step away from max that integer division rounds to zero steps (found by fuzz_metaimage_header).
  EXPECT_EQ(error("x.mha", "NDims = 3\nDimSize = 1 1 1\nElementType = MET_CHAR\nElementDataFile = s%27d 1 2 -5\n"),
            f + "ElementDataFile: \"s%27d 1 2 -5\": a pattern needs whole min, max and a step towards max");
  EXPECT_EQ(error_of<IoError>([&] {
              write_text(dir.file("y.mhd"), "NDims = 1\nDimSize = 2\nElementType = MET_UCHAR\nElementDataFile = gone.raw\n");
              read_metaimage(dir.file("y.mhd"));
            }),
            dir.file("y.mhd") + ": ElementDataFile: cannot open data file \"" + dir.file("gone.raw") +
                "\": No such file or directory");
}

TEST(MetaImageWrite, BadInputs_ExtensionAndScaling) {
  TempDir dir;
  AnyVolume v = unnamed(random_volume(DType::i16, 1));
  EXPECT_EQ(error_of<ArgumentError>([&] { write_metaimage(dir.file("v.mh"), v); }),
            dir.file("v.mh") + ": path: a MetaImage file name ends in .mha (one file) or .mhd (header + data file)");
  v.slope = 2;
  EXPECT_EQ(error_of<ArgumentError>([&] { write_metaimage(dir.file("v.mha"), v); }),
            dir.file("v.mha") + ": slope: MetaImage has no value scaling (slope 2, intercept 0); convert the values to float first");
}

TEST(MetaImageRead, ItkExampleData_SameVoxelsAsItsNrrdTwin) {
  // Files ITK itself wrote (Debian insighttoolkit5-examples): the same slice as .mhd with
  // raw data, as .mhd with zlib data and a rotation, and as a detached NRRD.
  const std::string d = "/usr/share/doc/insighttoolkit5-examples/examples/Data/";
  if (!std::filesystem::exists(d + "BrainProtonDensitySliceBorder20.nhdr"))
    GTEST_SKIP() << "insighttoolkit5-examples is not installed";
  const AnyVolume nrrd = read_nrrd(d + "BrainProtonDensitySliceBorder20.nhdr");
  const AnyVolume plain = read_volume(d + "BrainProtonDensitySliceBorder20.mhd");
  const AnyVolume rotated = read_volume(d + "BrainProtonDensitySliceBorder20DirectionPlus30.mhd");
  EXPECT_EQ(plain.grid.dims, (Index3{221, 257, 1}));
  EXPECT_EQ(plain.bytes, nrrd.bytes);
  EXPECT_EQ(rotated.bytes, nrrd.bytes);
  EXPECT_NEAR(rotated.grid.direction[1][0], 0.5, 1e-7);
  const AnyVolume three = read_volume(d + "BrainProtonDensity3Slices.mha");
  EXPECT_EQ(three.grid.dims, (Index3{181, 217, 3}));
  EXPECT_EQ(three.dtype, DType::u8);
}
