#include <gtest/gtest.h>

#include <cstring>

#include "io_fixtures.hpp"
#include "mvtf/io/dataset_io.hpp"
#include "mvtf/io/vtk_image.hpp"

using namespace mvtf;
using namespace mvtf::io;
using namespace mvtf::test;

namespace {

// Component c of an interleaved volume as a volume of its own.
AnyVolume component(const AnyVolume& v, int c) {
  AnyVolume out;
  out.grid = v.grid;
  out.dtype = v.dtype;
  const std::size_t size = dtype_size(v.dtype), n = static_cast<std::size_t>(v.voxel_count());
  out.bytes.resize(n * size);
  for (std::size_t i = 0; i < n; ++i)
    std::memcpy(out.bytes.data() + i * size, v.bytes.data() + (i * v.components + c) * size, size);
  out.component_names = {v.component_names[c]};
  return out;
}

// A hand-written file: 3x2x1 points, the given data arrays inside <PointData>.
std::string vti(const std::string& arrays, const std::string& root_extra = {}, const std::string& tail = {}) {
  return "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\"" +
         root_extra + ">\n<ImageData WholeExtent=\"0 2 0 1 0 0\" Origin=\"1 2 3\" Spacing=\"0.5 1 2\">\n" +
         "<Piece Extent=\"0 2 0 1 0 0\"><PointData>\n" + arrays + "</PointData></Piece>\n</ImageData>\n" + tail +
         "</VTKFile>\n";
}

}  // namespace

class VtiRoundTrip : public ::testing::TestWithParam<DType> {};

// Each component becomes an array and comes back bit for bit in its own type, with the
// grid (rotation included) and the names.
TEST_P(VtiRoundTrip, EveryComponentBitForBit) {
  TempDir dir;
  for (bool compress : {true, false}) {
    const AnyVolume v = random_volume(GetParam(), 3, {6, 5, 4});
    VtiWriteOptions o;
    o.compress = compress;
    write_vti(dir.file("v.vti"), v, o);
    const VtkImageInfo info = read_vti_info(dir.file("v.vti"));
    ASSERT_EQ(info.arrays.size(), 3u);
    EXPECT_FALSE(info.cell_data);
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(info.arrays[c].name, v.component_names[c]);
      EXPECT_EQ(info.arrays[c].dtype, v.dtype);
      expect_same_volume(read_vti(dir.file("v.vti"), v.component_names[c]), component(v, c));
    }
    const AnyVolume one = random_volume(GetParam(), 1, {7, 3, 2}, 5);
    write_vti(dir.file("one.vti"), one, o);
    expect_same_volume(read_vti(dir.file("one.vti")), one);  // a lone array keeps its type
  }
}

INSTANTIATE_TEST_SUITE_P(AllTypes, VtiRoundTrip, ::testing::ValuesIn(kAllDTypes),
                         [](const auto& info) { return dtype_test_name(info.param); });

TEST(Vti, OpenedAsADataset_ArraysAreAttributesAndVariablePicksOne) {
  TempDir dir;
  AnyVolume v = random_volume(DType::f32, 3, {6, 5, 4});
  for (std::size_t i = 0; i < v.bytes.size(); i += 4) {  // ordinary floats: ranges are compared
    const float x = static_cast<float>(i % 101) - 50;
    std::memcpy(v.bytes.data() + i, &x, 4);
  }
  v.component_names = {"temperature", "pressure", "density"};
  write_vti(dir.file("sim.vti"), v);
  const Dataset d = open_dataset(dir.file("sim.vti"));
  EXPECT_EQ(d.attributes.names(), (std::vector<std::string>{"temperature", "pressure", "density"}));
  EXPECT_EQ(d.attributes["pressure"].volume->values(), v.to_float(1).values());
  write_text(dir.file("manifest.json"), R"({"mvtf_dataset": 1, "attributes": [
    {"file": "sim.vti", "variable": "density"}, {"name": "p", "file": "sim.vti", "variable": "pressure"}]})");
  const Dataset m = open_dataset(dir.file("manifest.json"));
  EXPECT_EQ(m.attributes.names(), (std::vector<std::string>{"density", "p"}));
  EXPECT_EQ(m.attributes["density"].volume->values(), v.to_float(2).values());
  EXPECT_EQ(m.attributes.grid().frame, WorldFrame::unknown);
  // The same volume through write_volume, by extension.
  write_volume(dir.file("again.vti"), v, {});
  EXPECT_EQ(read_vti_info(dir.file("again.vti")).arrays.size(), 3u);
}

TEST(Vti, HandWritten_AsciiInt8AndSignedBytes) {
  TempDir dir;
  write_text(dir.file("a.vti"), vti("<DataArray type=\"Int8\" Name=\"m\" format=\"ascii\">-128 -1 0\n 1 2 127</DataArray>\n"
                                    "<DataArray type=\"Float64\" Name=\"t\" format=\"ascii\">1e-3 2 3 4 5 6.5</DataArray>\n"));
  const AnyVolume m = read_vti(dir.file("a.vti"), "m");
  EXPECT_EQ(m.dtype, DType::i8);
  EXPECT_EQ(m.to_float().values(), (std::vector<float>{-128, -1, 0, 1, 2, 127}));
  EXPECT_EQ(m.grid.origin, (Vec3{1, 2, 3}));
  EXPECT_EQ(m.grid.spacing, (Vec3{0.5, 1, 2}));
  EXPECT_EQ(read_vti(dir.file("a.vti"), "t").as<double>()[0], 1e-3);
  // Unnamed arrays are named by their place.
  write_text(dir.file("n.vti"), vti("<DataArray type=\"UInt8\" format=\"ascii\">1 2 3 4 5 6</DataArray>\n"
                                    "<DataArray type=\"UInt8\" format=\"ascii\">6 5 4 3 2 1</DataArray>\n"));
  EXPECT_EQ(read_vti(dir.file("n.vti")).component_names, (std::vector<std::string>{"array 1", "array 2"}));
  EXPECT_EQ(read_vti(dir.file("n.vti"), "array 2").to_float().values(), (std::vector<float>{6, 5, 4, 3, 2, 1}));
}

TEST(Vti, BadInputs_OneClearErrorEach) {
  TempDir dir;
  const std::string f = dir.file("bad.vti");
  auto format_error = [&](const std::string& text) {
    write_text(f, text);
    return error_of<FormatError>([&] { read_vti(f); });
  };
  const std::string ascii6 = "<DataArray type=\"Float32\" Name=\"t\" format=\"ascii\">1 2 3 4 5 6</DataArray>\n";
  EXPECT_EQ(format_error("<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid/></VTKFile>"),
            f + ": type: a VTK file of type UnstructuredGrid, not ImageData: mvtf reads regular grids (.vti)");
  EXPECT_EQ(format_error(vti(ascii6, " compressor=\"vtkLZ4DataCompressor\"")),
            f + ": compressor: vtkLZ4DataCompressor is not supported: save with ZLib or no compression");
  EXPECT_EQ(format_error("<VTKFile type=\"ImageData\"><ImageData").rfind(f + ": xml: not well-formed XML: ", 0), 0u);
  EXPECT_EQ(format_error("<VTKFile type=\"ImageData\"><ImageData Origin=\"0 0 0\"/></VTKFile>"),
            f + ": WholeExtent: <ImageData> has no WholeExtent");
  EXPECT_EQ(format_error(vti("<DataArray type=\"String\" Name=\"s\" format=\"ascii\">a</DataArray>\n")),
            f + ": DataArray s: type \"String\" is not a number type (Int8 to Float64)");
  EXPECT_EQ(format_error(vti("<DataArray type=\"Float32\" Name=\"t\" format=\"ascii\">1 2 3 4 5</DataArray>\n")),
            f + ": DataArray t: has 5 values, its extent needs 6");
  EXPECT_EQ(format_error(vti("<DataArray type=\"Float32\" Name=\"t\" format=\"ascii\">1 2 x 4 5 6</DataArray>\n")),
            f + ": DataArray t: \"x\" is not a Float32");
  EXPECT_EQ(format_error(vti("<DataArray type=\"UInt8\" Name=\"u\" format=\"ascii\">1 2 3 4 5 256</DataArray>\n")),
            f + ": DataArray u: 256 does not fit UInt8");
  EXPECT_EQ(format_error(vti(ascii6 + ascii6)), f + ": Name: two arrays are named \"t\"");
  EXPECT_EQ(format_error(vti("")), f + ": DataArray: the file has no point or cell data arrays");
  // Binary: 4-byte header saying 24 bytes, then only 8 of them.
  EXPECT_EQ(format_error(vti("<DataArray type=\"Float32\" Name=\"t\" format=\"binary\">GAAAAAAAgD8AAABA</DataArray>\n", " header_type=\"UInt32\"")),
            f + ": DataArray t: data ends after 8 of 24 bytes");
  EXPECT_EQ(format_error(vti("<DataArray type=\"Float32\" Name=\"t\" format=\"binary\">EAAAAAAAgD8AAABA</DataArray>\n", " header_type=\"UInt32\"")),
            f + ": DataArray t: holds 16 bytes, its extent and type need 24");
  EXPECT_EQ(format_error(vti("<DataArray type=\"Float32\" Name=\"t\" format=\"binary\">GAA*AAAA</DataArray>\n")),
            f + ": DataArray t: not base64 data");
  EXPECT_EQ(format_error(vti("<DataArray type=\"Float32\" Name=\"t\" format=\"appended\" offset=\"0\"/>\n")),
            f + ": DataArray t: is appended but the file has no <AppendedData>");
  EXPECT_EQ(format_error(vti("<DataArray type=\"Float32\" Name=\"t\" format=\"appended\" offset=\"99\"/>\n", {},
                             "<AppendedData encoding=\"raw\">_abcd</AppendedData>\n")),
            f + ": DataArray t: offset: offset 99 lies past the appended data");
  // zlib: one block of 24 bytes whose 4 compressed bytes are not a zlib stream.
  std::string header = "AQAAABgAAAAYAAAABAAAAA==";  // UInt32: 1 block, 24, 24, 4 compressed bytes
  EXPECT_EQ(format_error(vti("<DataArray type=\"Float32\" Name=\"t\" format=\"binary\">" + header + "AAAAAA==</DataArray>\n",
                             " header_type=\"UInt32\" compressor=\"vtkZLibDataCompressor\"")),
            f + ": DataArray t: compressed block 0 is corrupt");
  EXPECT_EQ(format_error("<VTKFile type=\"ImageData\"><ImageData WholeExtent=\"0 4 0 1 0 0\"><Piece Extent=\"0 2 0 1 0 0\">"
                         "<PointData>" + ascii6 + "</PointData></Piece></ImageData></VTKFile>"),
            f + ": Extent: the Pieces do not cover the WholeExtent");
  EXPECT_EQ(format_error("<VTKFile type=\"ImageData\"><ImageData WholeExtent=\"0 2 0 1 0 0\"><Piece Extent=\"0 3 0 1 0 0\">"
                         "<PointData>" + ascii6 + "</PointData></Piece></ImageData></VTKFile>"),
            f + ": Extent: a Piece's Extent reaches outside the WholeExtent");
  // Cells: a flat piece inside the whole extent's points still has a cell layer outside it.
  EXPECT_EQ(format_error("<VTKFile type=\"ImageData\"><ImageData WholeExtent=\"0 2 0 1 0 1\"><Piece Extent=\"0 2 0 1 1 1\">"
                         "<CellData><DataArray type=\"UInt8\" Name=\"c\" format=\"ascii\">1 2</DataArray></CellData>"
                         "</Piece></ImageData></VTKFile>"),
            f + ": Extent: a Piece's cells reach outside the WholeExtent");
  write_text(f, vti(ascii6));
  EXPECT_EQ(error_of<ArgumentError>([&] { read_vti(f, "pressure"); }),
            f + ": variable: no array \"pressure\" in the file (it has t)");
}

// Legacy .vtk written by hand: the sections vtkDataReader knows but mvtf skips (dataset FIELD
// data, a LOOKUP_TABLE, version 5.1 METADATA), ASPECT_RATIO, two-component SCALARS, TENSORS.
TEST(VtkLegacy, HandWritten_SkippedSectionsAndAttributeKinds) {
  TempDir dir;
  write_text(dir.file("h.vtk"),
             "# vtk DataFile Version 5.1\nsimulation step 7\nASCII\nDATASET STRUCTURED_POINTS\n"
             "FIELD FieldData 1\nTIME 1 1 double\n12.5\n"
             "DIMENSIONS 2 1 1\nASPECT_RATIO 0.5 1 2\nORIGIN 1 2 3\n"
             "POINT_DATA 2\nSCALARS uv float 2\nLOOKUP_TABLE custom\n1 2 3 4\n"
             "METADATA\nCOMPONENT_NAMES\nu\nv\n\n"
             "LOOKUP_TABLE custom 2\n0 0 0 1 1 1 1 1\n"
             "TENSORS stress double\n1 2 3 4 5 6 7 8 9 -1 -2 -3 -4 -5 -6 -7 -8 -9\n");
  const VtkImageInfo info = read_vtk_legacy_info(dir.file("h.vtk"));
  EXPECT_EQ(info.grid.dims, (Index3{2, 1, 1}));
  EXPECT_EQ(info.grid.spacing, (Vec3{0.5, 1, 2}));
  EXPECT_EQ(info.grid.origin, (Vec3{1, 2, 3}));
  ASSERT_EQ(info.arrays.size(), 2u);
  const AnyVolume uv = read_vtk_legacy(dir.file("h.vtk"), "uv");
  EXPECT_EQ(uv.component_names, (std::vector<std::string>{"uv_0", "uv_1"}));
  EXPECT_EQ(uv.to_float(1).values(), (std::vector<float>{2, 4}));
  const AnyVolume stress = read_vtk_legacy(dir.file("h.vtk"), "stress");
  EXPECT_EQ(stress.components, 9);
  EXPECT_EQ(stress.to_float(8).values(), (std::vector<float>{9, -9}));
  EXPECT_EQ(open_dataset(dir.file("h.vtk")).attributes.size(), 11u);
}

TEST(VtkLegacy, BadInputs_OneClearErrorEach) {
  TempDir dir;
  const std::string f = dir.file("bad.vtk");
  auto error = [&](const std::string& text) {
    write_text(f, text);
    return error_of<FormatError>([&] { read_vtk_legacy(f); });
  };
  const std::string head = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\n";
  EXPECT_EQ(error("hello\n"), f + ": header: not a legacy VTK file (no \"# vtk DataFile Version\")");
  EXPECT_EQ(error("# vtk DataFile Version 3.0\nt\nTEXT\n"), f + ": format: the third line must say ASCII or BINARY");
  EXPECT_EQ(error("# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 0 float\n"),
            f + ": DATASET: a POLYDATA dataset, not STRUCTURED_POINTS: mvtf reads regular grids");
  EXPECT_EQ(error(head + "SPACING 1 1 1\nPOINT_DATA 1\nSCALARS s float\nLOOKUP_TABLE default\n1\n"),
            f + ": DIMENSIONS: no DIMENSIONS");
  EXPECT_EQ(error(head + "DIMENSIONS 2 2 0\n"), f + ": DIMENSIONS: \"0\" is not a whole number 1-2147483648");
  EXPECT_EQ(error(head + "DIMENSIONS 2 1 1\nPOINT_DATA 3\n"), f + ": POINT_DATA: 3 values, DIMENSIONS make 2 points");
  EXPECT_EQ(error(head + "DIMENSIONS 2 1 1\nPOINT_DATA 2\nSCALARS s bit\nLOOKUP_TABLE default\n1 0\n"),
            f + ": SCALARS s: type \"bit\" is not a number type mvtf reads (unsigned_char to double)");
  EXPECT_EQ(error(head + "DIMENSIONS 2 1 1\nPOINT_DATA 2\nSCALARS s float\n1 2\n"),
            f + ": SCALARS s: SCALARS must be followed by LOOKUP_TABLE");
  EXPECT_EQ(error(head + "DIMENSIONS 2 1 1\nPOINT_DATA 2\nSCALARS s short\nLOOKUP_TABLE default\n1 40000\n"),
            f + ": s: \"40000\" is not a int16");
  EXPECT_EQ(error(head + "DIMENSIONS 2 1 1\nPOINT_DATA 2\nSCALARS s float\nLOOKUP_TABLE default\n1\n"),
            f + ": SCALARS s: the file ends where SCALARS s should be");
  EXPECT_EQ(error(head + "DIMENSIONS 2 1 1\nPOINT_DATA 2\nGLYPHS g float\n"),
            f + ": keyword: \"GLYPHS\" is not a data attribute keyword (SCALARS, VECTORS, FIELD, ...)");
  EXPECT_EQ(error(head + "DIMENSIONS 2 1 1\nPOINT_DATA 2\n"), f + ": POINT_DATA: the file has no point or cell data arrays");
  EXPECT_EQ(error("# vtk DataFile Version 3.0\nt\nBINARY\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 1 1\nPOINT_DATA 2\n"
                  "VECTORS v float\n" + std::string(20, 'x')),
            f + ": VECTORS v: binary data ends after 20 of 24 bytes");
  write_text(f, head + "DIMENSIONS 2 1 1\nPOINT_DATA 2\nSCALARS s float\nLOOKUP_TABLE default\n1 2\n");
  EXPECT_EQ(error_of<ArgumentError>([&] { read_vtk_legacy(f, "t"); }), f + ": variable: no array \"t\" in the file (it has s)");
}
