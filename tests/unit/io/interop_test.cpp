// Interoperability with independent readers and writers: nibabel (NIfTI), VTK's
// vtkNrrdReader (NRRD), vtkMetaImageReader and vtkMetaImageWriter (MetaImage), pydicom
// (DICOM series) and NRRD files written by hand in Python. The scripts in
// tests/interop/ print JSON; these tests compare it with what mvtf wrote or reads.
// /usr/bin/python3 is used explicitly: it is the interpreter with nibabel and VTK.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <Eigen/Dense>
#include <cstring>
#include <nlohmann/json.hpp>

#include "io_fixtures.hpp"
#include "mvtf/io/dataset_io.hpp"
#include "mvtf/io/dicom.hpp"
#include "mvtf/io/metaimage.hpp"
#include "mvtf/io/nifti.hpp"
#include "mvtf/io/nrrd.hpp"
#include "mvtf/io/vtk_image.hpp"

using namespace mvtf;
using namespace mvtf::io;
using namespace mvtf::test;
using nlohmann::json;

namespace {

// Runs tests/interop/SCRIPT with ARGS; returns its stdout parsed as JSON. Fails the test
// (with the script's stderr) if it exits non-zero or prints something else.
json run_script(const TempDir& dir, const std::string& script, const std::string& args) {
  const std::string err = dir.file("stderr.txt");
  const std::string cmd = "/usr/bin/python3 '" + std::string(MVTF_SOURCE_DIR) + "/tests/interop/" + script + "' " +
                          args + " 2> '" + err + "'";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) {
    ADD_FAILURE() << "cannot run " << cmd;
    return {};
  }
  std::string out;
  char buf[65536];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int status = pclose(p);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code != 0) {
    ADD_FAILURE() << cmd << " exited with " << code << ":\n" << read_file(err);
    return {};
  }
  json j = json::parse(out, nullptr, false);
  if (j.is_discarded()) ADD_FAILURE() << script << " printed no JSON:\n" << out << "\n" << read_file(err);
  return j;
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

// A volume of ordinary values (no NaN: JSON has none), x > 9 so that vtkNrrdReader's
// "a first axis of 9 or fewer is a component axis" guess does not fire.
template <class T>
AnyVolume ramp_volume(int components, Index3 dims, double scale, double offset) {
  AnyVolume v;
  v.grid = test_grid(dims);
  v.dtype = dtype_of<T>();
  v.components = components;
  const std::size_t n = static_cast<std::size_t>(v.voxel_count()) * static_cast<std::size_t>(components);
  v.bytes.resize(n * sizeof(T));
  T* p = v.as<T>();
  for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<T>(static_cast<double>(i % 977) * scale + offset);
  return v;
}

template <class T>
double value(const AnyVolume& v, std::size_t i) {
  return static_cast<double>(v.as<T>()[i]);
}

}  // namespace

TEST(Interop, NibabelReadsOurNifti_SameValuesAffineAndScaling) {
  TempDir dir;
  AnyVolume f = ramp_volume<float>(1, {11, 7, 5}, 0.25, -30);
  write_nifti(dir.file("f.nii"), f);
  AnyVolume s = ramp_volume<std::int16_t>(3, {6, 4, 3}, 7, -1000);
  s.slope = 2.5;
  s.intercept = -3;
  s.component_names = {"x", "y", "z"};
  write_nifti(dir.file("s.nii.gz"), s);

  for (const AnyVolume* v : {&f, &s}) {
    const std::string path = dir.file(v == &f ? "f.nii" : "s.nii.gz");
    const json j = run_script(dir, "nibabel_read.py", quoted(path));
    ASSERT_FALSE(j.is_null());
    const auto& g = v->grid;
    std::vector<std::int64_t> shape = {g.dims[0], g.dims[1], g.dims[2]};
    if (v->components > 1) shape.insert(shape.end(), {1, v->components});
    EXPECT_EQ(j["shape"].get<std::vector<std::int64_t>>(), shape);
    EXPECT_EQ(j["dtype"], v == &f ? "float32" : "int16");
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) EXPECT_EQ(j["affine"][r][c].get<double>(), g.direction[r][c] * g.spacing[c]) << r << c;
      EXPECT_EQ(j["affine"][r][3].get<double>(), g.origin[r]);
    }
    EXPECT_EQ(j["slope"].get<double>(), v->slope);
    EXPECT_EQ(j["inter"].get<double>(), v->intercept);
    EXPECT_EQ(j["sform_code"], 1);
    EXPECT_EQ(j["qform_code"], 1);
    // nibabel's values: x fastest, components last; ours: components interleaved.
    const auto& vals = j["values"];
    const std::size_t n = static_cast<std::size_t>(v->voxel_count()), comps = static_cast<std::size_t>(v->components);
    ASSERT_EQ(vals.size(), n * comps);
    for (std::size_t c = 0; c < comps; ++c)
      for (std::size_t i = 0; i < n; ++i) {
        const double ours = v == &f ? value<float>(*v, i * comps + c) : value<std::int16_t>(*v, i * comps + c);
        ASSERT_EQ(vals[c * n + i].get<double>(), ours) << "voxel " << i << " component " << c;
      }
  }
  const json s_info = run_script(dir, "nibabel_read.py", quoted(dir.file("s.nii.gz")));
  EXPECT_EQ(s_info["intent_code"], 1007);
  ASSERT_EQ(s_info["extensions"].size(), 1u);
  EXPECT_EQ(s_info["extensions"][0][0], 6);
  EXPECT_EQ(s_info["extensions"][0][1], R"({"mvtf_component_names":["x","y","z"]})");
}

namespace {

// What VTK's reader sees of a file of ours equals the volume written.
void expect_vtk_sees(const json& j, const AnyVolume& v, const std::string& name) {
  ASSERT_FALSE(j.is_null()) << name;
  const Grid& g = v.grid;
  EXPECT_EQ(j["dims"].get<std::vector<std::int64_t>>(), (std::vector<std::int64_t>{g.dims[0], g.dims[1], g.dims[2]}))
      << name;
  EXPECT_EQ(j["spacing"].get<std::vector<double>>(), (std::vector<double>{g.spacing[0], g.spacing[1], g.spacing[2]}))
      << name;
  EXPECT_EQ(j["origin"].get<std::vector<double>>(), (std::vector<double>{g.origin[0], g.origin[1], g.origin[2]}))
      << name;
  EXPECT_EQ(j["components"], v.components) << name;
  const auto& vals = j["values"];
  const std::size_t n = static_cast<std::size_t>(v.voxel_count()) * static_cast<std::size_t>(v.components);
  ASSERT_EQ(vals.size(), n) << name;
  for (std::size_t i = 0; i < n; ++i) {
    const double ours = dispatch(v.dtype, [&](auto tag) { return value<decltype(tag)>(v, i); });
    ASSERT_EQ(vals[i].get<double>(), ours) << name << " value " << i;
  }
}

}  // namespace

TEST(Interop, VtkReadsOurNrrd_SameValuesSpacingOrigin) {
  TempDir dir;
  struct Case {
    std::string name;
    AnyVolume v;
    NrrdWriteOptions opt;
  };
  std::vector<Case> cases;
  // vtkNrrdReader's gzip path reads only voxel-count values, so multi-component data goes raw.
  cases.push_back({"f.nrrd", ramp_volume<float>(1, {12, 7, 5}, 0.5, -100), {}});
  cases.push_back({"s.nrrd", ramp_volume<std::int16_t>(3, {12, 7, 5}, 3, -1500), {}});
  cases.back().v.component_names = {"a", "b", "c"};
  cases.back().opt.gzip = false;
  cases.push_back({"u.nhdr", ramp_volume<std::uint8_t>(1, {13, 6, 4}, 1, 0), {}});
  cases.back().opt.detached = true;
  cases.back().opt.gzip = false;
  for (auto& c : cases) {
    c.v.grid.direction = kIdentity3;  // vtkNrrdReader keeps spacing and origin, not orientation
    write_nrrd(dir.file(c.name), c.v, c.opt);
    expect_vtk_sees(run_script(dir, "vtk_read_image.py", quoted(dir.file(c.name))), c.v, c.name);
  }
}

TEST(Interop, VtkReadsOurMetaImage_SameValuesSpacingOrigin) {
  TempDir dir;
  struct Case {
    std::string name;
    AnyVolume v;
    bool compress;
  };
  std::vector<Case> cases;
  cases.push_back({"f.mha", ramp_volume<float>(1, {12, 7, 5}, 0.5, -100), true});
  cases.push_back({"s.mhd", ramp_volume<std::int16_t>(3, {12, 7, 5}, 3, -1500), false});
  cases.push_back({"u.mhd", ramp_volume<std::uint8_t>(1, {13, 6, 4}, 1, 0), true});
  for (auto& c : cases) {
    c.v.grid.direction = kIdentity3;  // vtkImageData of VTK 9.1's reader keeps no orientation
    MetaImageWriteOptions o;
    o.compress = c.compress;
    write_metaimage(dir.file(c.name), c.v, o);
    expect_vtk_sees(run_script(dir, "vtk_read_image.py", quoted(dir.file(c.name))), c.v, c.name);
  }
}

TEST(Interop, WeReadVtkMetaImage_CompressedChannelsAndDetachedFloat) {
  TempDir dir;
  const json written = run_script(dir, "vtk_write_metaimage.py", quoted(dir.path().string()));
  ASSERT_TRUE(written.is_object());
  for (const auto& [name, w] : written.items()) {
    const AnyVolume v = read_metaimage(dir.file(name));
    EXPECT_EQ(w["dims"].get<std::vector<std::int64_t>>(),
              (std::vector<std::int64_t>{v.grid.dims[0], v.grid.dims[1], v.grid.dims[2]}))
        << name;
    EXPECT_EQ(w["spacing"].get<std::vector<double>>(),
              (std::vector<double>{v.grid.spacing[0], v.grid.spacing[1], v.grid.spacing[2]}))
        << name;
    EXPECT_EQ(w["origin"].get<std::vector<double>>(),
              (std::vector<double>{v.grid.origin[0], v.grid.origin[1], v.grid.origin[2]}))
        << name;
    EXPECT_EQ(v.components, w["components"].get<int>()) << name;
    EXPECT_EQ(v.dtype, name == "s.mha" ? DType::i16 : DType::f32) << name;
    const auto& vals = w["values"];
    ASSERT_EQ(vals.size(), static_cast<std::size_t>(v.voxel_count() * v.components)) << name;
    for (std::size_t i = 0; i < vals.size(); ++i) {
      const double ours = dispatch(v.dtype, [&](auto tag) { return value<decltype(tag)>(v, i); });
      ASSERT_EQ(ours, vals[i].get<double>()) << name << " value " << i;
    }
  }
}

namespace {

// What tests/interop/vtk_vti.py printed of a file's grid, against what mvtf read.
void expect_vtk_grid(const json& w, const VtkImageInfo& info, const std::string& name) {
  EXPECT_EQ(info.cell_data, w["cell_data"].get<bool>()) << name;
  const Grid& g = info.grid;
  // VTK's dimensions count points; a cell-data file has one voxel fewer along each axis.
  const int less = info.cell_data ? 1 : 0;
  EXPECT_EQ(w["dims"].get<std::vector<std::int64_t>>(),
            (std::vector<std::int64_t>{g.dims[0] + less, g.dims[1] + less, g.dims[2] + less}))
      << name;
  EXPECT_EQ(w["spacing"].get<std::vector<double>>(), (std::vector<double>{g.spacing[0], g.spacing[1], g.spacing[2]}))
      << name;
  std::vector<double> dir9;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) dir9.push_back(g.direction[r][c]);
  EXPECT_EQ(w["direction"].get<std::vector<double>>(), dir9) << name;
  // The first voxel: VTK's first point, or half a spacing in from it for cells.
  const auto first = w["origin"].get<std::vector<double>>();
  for (int a = 0; a < 3; ++a) {
    double expect = first[a];
    if (info.cell_data)
      for (int c = 0; c < 3; ++c) expect += g.direction[a][c] * 0.5 * g.spacing[c];
    EXPECT_DOUBLE_EQ(g.origin[a], expect) << name << " axis " << a;
  }
  EXPECT_EQ(g.frame, WorldFrame::unknown) << name;
}

// One array as the script printed it (VTK's type name, components, values) against ours.
void expect_vtk_array(const json& wa, const AnyVolume& v, const std::string& label) {
  static const std::map<std::string, DType> types = {
      {"double", DType::f64}, {"float", DType::f32}, {"unsigned char", DType::u8}, {"int", DType::i32}};
  EXPECT_EQ(v.dtype, types.at(wa["type"].get<std::string>())) << label;
  EXPECT_EQ(v.components, wa["components"].get<int>()) << label;
  const auto& vals = wa["values"];
  ASSERT_EQ(vals.size(), static_cast<std::size_t>(v.voxel_count() * v.components)) << label;
  for (std::size_t i = 0; i < vals.size(); ++i) {
    const double ours = dispatch(v.dtype, [&](auto tag) { return value<decltype(tag)>(v, i); });
    ASSERT_EQ(ours, vals[i].get<double>()) << label << " value " << i;
  }
}

}  // namespace

// Every encoding vtkXMLImageDataWriter has (tests/interop/vtk_vti.py): ascii, inline base64,
// appended base64 and raw, zlib in several blocks, UInt32 and UInt64 headers, big-endian,
// three pieces, cell data, an extent that starts off zero with a rotation.
TEST(Interop, WeReadVtkVti_EveryEncodingPiecesCellsAndRotation) {
  TempDir dir;
  const json written = run_script(dir, "vtk_vti.py", "write " + quoted(dir.path().string()));
  ASSERT_TRUE(written.is_object());
  ASSERT_EQ(written.size(), 10u);
  for (const auto& [name, w] : written.items()) {
    const std::string path = dir.file(name);
    const VtkImageInfo info = read_vti_info(path);
    expect_vtk_grid(w, info, name);
    ASSERT_EQ(info.arrays.size(), w["arrays"].size()) << name;
    for (std::size_t k = 0; k < info.arrays.size(); ++k) {
      const std::string array = w["arrays"][k]["name"].get<std::string>();
      EXPECT_EQ(info.arrays[k].name, array) << name;
      expect_vtk_array(w["arrays"][k], read_vti(path, array), name + " " + array);
    }
    // All arrays at once: float32 components named as ParaView names a vector's elements.
    const AnyVolume all = read_vti(path);
    EXPECT_EQ(all.dtype, DType::f32) << name;
    EXPECT_EQ(all.component_names,
              (std::vector<std::string>{"temperature", "velocity_X", "velocity_Y", "velocity_Z", "material", "id"}))
        << name;
    EXPECT_EQ(all.to_float(5)[7], w["arrays"][3]["values"][7].get<float>()) << name;
  }
}

// Legacy .vtk from vtkStructuredPointsWriter: ASCII and BINARY, SCALARS, VECTORS, FIELD
// arrays, cell data, COLOR_SCALARS (bytes, written as floats 0..1 in ASCII).
TEST(Interop, WeReadVtkLegacyStructuredPoints_AsciiBinaryCellsColours) {
  TempDir dir;
  const json written = run_script(dir, "vtk_vti.py", "write-legacy " + quoted(dir.path().string()));
  ASSERT_TRUE(written.is_object());
  ASSERT_EQ(written.size(), 5u);
  for (const auto& [name, w] : written.items()) {
    const std::string path = dir.file(name);
    const VtkImageInfo info = read_vtk_legacy_info(path);
    expect_vtk_grid(w, info, name);
    ASSERT_EQ(info.arrays.size(), w["arrays"].size()) << name;
    for (const json& wa : w["arrays"]) {  // the file's order is SCALARS, VECTORS, FIELD: by name
      const std::string array = wa["name"].get<std::string>();
      expect_vtk_array(wa, read_vtk_legacy(path, array), name + " " + array);
    }
    EXPECT_EQ(read_vtk_legacy(path).components, name.rfind("colors", 0) == 0 ? 9 : 6) << name;
  }
  // Through open_dataset by extension: each array an attribute.
  const Dataset d = open_dataset(dir.file("binary.vtk"));
  EXPECT_EQ(d.attributes.names(),
            (std::vector<std::string>{"temperature", "velocity_X", "velocity_Y", "velocity_Z", "material", "id"}));
}

// A .pvti of three pieces streamed by vtkXMLPImageDataWriter (the extent starts at x = -2;
// neighbouring pieces share their boundary points), against vtkXMLPImageDataReader.
TEST(Interop, WeReadVtkParallelPvti_PiecesAssembledAsVtkDoes) {
  TempDir dir;
  const json w = run_script(dir, "vtk_vti.py", "write-parallel " + quoted(dir.path().string()));
  ASSERT_TRUE(w.is_object());
  const std::string path = dir.file("p.pvti");
  const VtkImageInfo info = read_pvti_info(path);
  expect_vtk_grid(w, info, "p.pvti");
  ASSERT_EQ(info.arrays.size(), 2u);
  for (const json& wa : w["arrays"]) {
    const std::string array = wa["name"].get<std::string>();
    expect_vtk_array(wa, read_pvti(path, array), "p.pvti " + array);
  }
  const Dataset d = open_dataset(path);
  EXPECT_EQ(d.attributes.names(), (std::vector<std::string>{"RTData", "derived"}));
  EXPECT_EQ(d.attributes.grid().origin, (Vec3{-2, 0, 1}));
  // A piece that is gone, or that holds something else, is named.
  std::filesystem::remove(dir.file("p_1.vti"));
  EXPECT_NE(error_of<IoError>([&] { read_pvti(path); }).find("p_1.vti"), std::string::npos);
  std::filesystem::copy_file(dir.file("p_0.vti"), dir.file("p_1.vti"));
  EXPECT_EQ(error_of<FormatError>([&] { read_pvti(path, "RTData"); }),
            path + ": Piece: piece p_1.vti does not hold RTData as the .pvti describes it");
}

TEST(Interop, VtkReadsOurVti_ArraysPerComponentCompressedOrNot) {
  TempDir dir;
  struct Case {
    std::string name;
    AnyVolume v;
    bool compress;
  };
  std::vector<Case> cases;
  cases.push_back({"f.vti", ramp_volume<float>(3, {12, 7, 5}, 0.5, -100), true});
  cases.back().v.component_names = {"T1", "T2 & <FLAIR>", "PD"};
  cases.push_back({"s.vti", ramp_volume<std::int16_t>(1, {12, 7, 5}, 3, -1500), false});
  cases.push_back({"u.vti", ramp_volume<std::uint8_t>(2, {1300, 700, 2}, 1, 0), true});  // 1.8 MB a component: 2 blocks
  cases.back().v.grid.direction = {{{0, 0, 1}, {1, 0, 0}, {0, 1, 0}}};
  for (auto& c : cases) {
    VtiWriteOptions o;
    o.compress = c.compress;
    write_vti(dir.file(c.name), c.v, o);
    const json j = run_script(dir, "vtk_vti.py", "read " + quoted(dir.file(c.name)));
    ASSERT_FALSE(j.is_null()) << c.name;
    const Grid& g = c.v.grid;
    EXPECT_EQ(j["dims"].get<std::vector<std::int64_t>>(), (std::vector<std::int64_t>{g.dims[0], g.dims[1], g.dims[2]}))
        << c.name;
    EXPECT_EQ(j["spacing"].get<std::vector<double>>(), (std::vector<double>{g.spacing[0], g.spacing[1], g.spacing[2]}))
        << c.name;
    EXPECT_EQ(j["origin"].get<std::vector<double>>(), (std::vector<double>{g.origin[0], g.origin[1], g.origin[2]}))
        << c.name;
    std::vector<double> dir9;
    for (int r = 0; r < 3; ++r)
      for (int col = 0; col < 3; ++col) dir9.push_back(g.direction[r][col]);
    EXPECT_EQ(j["direction"].get<std::vector<double>>(), dir9) << c.name;
    ASSERT_EQ(j["arrays"].size(), static_cast<std::size_t>(c.v.components)) << c.name;
    for (int k = 0; k < c.v.components; ++k) {
      const json& a = j["arrays"][k];
      EXPECT_EQ(a["name"], c.v.component_names.empty() ? (c.v.components == 1 ? "values" : "component " + std::to_string(k))
                                                      : c.v.component_names[k])
          << c.name;
      EXPECT_EQ(a["components"], 1) << c.name;
      const auto& vals = a["values"];
      ASSERT_EQ(vals.size(), static_cast<std::size_t>(c.v.voxel_count())) << c.name;
      for (std::size_t i = 0; i < vals.size(); i += 7) {
        const std::size_t at = i * static_cast<std::size_t>(c.v.components) + static_cast<std::size_t>(k);
        const double ours = dispatch(c.v.dtype, [&](auto tag) { return value<decltype(tag)>(c.v, at); });
        ASSERT_EQ(vals[i].get<double>(), ours) << c.name << " array " << k << " value " << i;
      }
    }
  }
}

TEST(Interop, WeReadNibabelNifti_ScaledInt16AndFourDimensional) {
  TempDir dir;
  const json j = run_script(dir, "nibabel_write.py", quoted(dir.path().string()));
  ASSERT_FALSE(j.is_null());

  const json& s = j["scaled"];
  const AnyVolume v = read_nifti(s["path"]);
  EXPECT_EQ(v.dtype, DType::i16);
  EXPECT_EQ(v.components, 1);
  EXPECT_EQ(v.grid.dims, (Index3{7, 5, 4}));
  ASSERT_FALSE(s["slope"].is_null());
  EXPECT_NE(s["slope"].get<double>(), 1.0);  // nibabel chose a real scaling
  EXPECT_EQ(v.slope, s["slope"].get<double>());
  EXPECT_EQ(v.intercept, s["inter"].get<double>());
  for (std::size_t i = 0; i < s["values"].size(); ++i) {
    ASSERT_EQ(value<std::int16_t>(v, i), s["values"][i].get<double>()) << i;
    ASSERT_NEAR(value<std::int16_t>(v, i) * v.slope + v.intercept, s["physical"][i].get<double>(), 1e-9) << i;
  }
  const auto& A = s["affine"];
  for (int c = 0; c < 3; ++c) {
    const double col[3] = {A[0][c].get<double>(), A[1][c].get<double>(), A[2][c].get<double>()};
    const double n = std::sqrt(col[0] * col[0] + col[1] * col[1] + col[2] * col[2]);
    EXPECT_DOUBLE_EQ(v.grid.spacing[c], n);
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(v.grid.direction[r][c], col[r] / n, 1e-15);
  }
  for (int r = 0; r < 3; ++r) EXPECT_EQ(v.grid.origin[r], A[r][3].get<double>());
  const Vec3 w = v.grid.world({6, 4, 3});
  for (int r = 0; r < 3; ++r)
    EXPECT_NEAR(w[r], A[r][0].get<double>() * 6 + A[r][1].get<double>() * 4 + A[r][2].get<double>() * 3 + A[r][3].get<double>(),
                1e-12);

  const json& t = j["vector"];
  const AnyVolume vec = read_nifti(t["path"]);
  EXPECT_EQ(vec.dtype, DType::f32);
  EXPECT_EQ(vec.components, 2);
  EXPECT_EQ(vec.grid.dims, (Index3{7, 5, 4}));
  EXPECT_EQ(vec.grid.spacing, (Vec3{0.5, 0.75, 1.5}));
  const std::size_t n = static_cast<std::size_t>(vec.voxel_count());
  ASSERT_EQ(t["values"].size(), 2 * n);
  for (std::size_t c = 0; c < 2; ++c)
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(value<float>(vec, i * 2 + c), t["values"][c * n + i].get<double>());
}

TEST(Interop, WeReadHandWrittenNrrd_GzipBigEndianDetachedAscii) {
  TempDir dir;
  const json files = run_script(dir, "write_nrrd.py", quoted(dir.path().string()));
  ASSERT_EQ(files.size(), 3u);
  for (const auto& f : files) {
    const std::string name = f["path"];
    const NrrdFile nf = read_nrrd_file(dir.file(name));
    const AnyVolume& v = nf.volume;
    EXPECT_EQ(nf.space, f["space"]) << name;
    EXPECT_EQ(std::string(dtype_name(v.dtype)), f["dtype"]) << name;
    EXPECT_EQ(v.components, f["components"]) << name;
    EXPECT_EQ((std::vector<std::int64_t>{v.grid.dims[0], v.grid.dims[1], v.grid.dims[2]}),
              f["dims"].get<std::vector<std::int64_t>>())
        << name;
    EXPECT_EQ((std::vector<double>{v.grid.spacing[0], v.grid.spacing[1], v.grid.spacing[2]}),
              f["spacing"].get<std::vector<double>>())
        << name;
    EXPECT_EQ((std::vector<double>{v.grid.origin[0], v.grid.origin[1], v.grid.origin[2]}),
              f["origin"].get<std::vector<double>>())
        << name;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(v.grid.direction[r][c], f["direction"][r][c].get<double>()) << name << r << c;
    EXPECT_EQ(v.component_names, f["names"].get<std::vector<std::string>>()) << name;
    const auto& vals = f["values"];
    ASSERT_EQ(vals.size(), static_cast<std::size_t>(v.voxel_count() * v.components)) << name;
    for (std::size_t i = 0; i < vals.size(); ++i) {
      const double ours = dispatch(v.dtype, [&](auto tag) { return value<decltype(tag)>(v, i); });
      ASSERT_EQ(ours, vals[i].get<double>()) << name << " value " << i;
    }
  }
  EXPECT_EQ(read_nrrd_file(dir.file("be.nrrd")).key_values.at("scanner"), "python");
}

// ---- DICOM: series written by pydicom, read through GDCM ----

namespace {

json write_series(const TempDir& dir, const std::string& folder, const std::string& kind) {
  std::filesystem::create_directories(dir.file(folder));
  return run_script(dir, "write_dicom_series.py", quoted(dir.file(folder)) + " " + kind);
}

}  // namespace

TEST(Interop, WeReadPydicomSeries_OrderedByPositionWithObliqueGeometry) {
  TempDir dir;
  const json w = write_series(dir, "ct", "plain");
  ASSERT_TRUE(w.is_object());
  const DicomVolume d = read_dicom(dir.file("ct"));
  const AnyVolume& v = d.volume;
  EXPECT_EQ(d.series.uid, w["uid"]);
  EXPECT_EQ(d.series.modality, "CT");
  EXPECT_EQ(d.series.files.size(), 4u);
  EXPECT_EQ(v.component_names, std::vector<std::string>{"CT"});
  EXPECT_EQ(w["dims"].get<std::vector<std::int64_t>>(), (std::vector<std::int64_t>{v.grid.dims[0], v.grid.dims[1], v.grid.dims[2]}));
  for (std::size_t a = 0; a < 3; ++a) {
    EXPECT_NEAR(v.grid.spacing[a], w["spacing"][a].get<double>(), 1e-9) << a;
    EXPECT_NEAR(v.grid.origin[a], w["origin"][a].get<double>(), 1e-9) << a;
    for (std::size_t r = 0; r < 3; ++r) EXPECT_NEAR(v.grid.direction[r][a], w["direction"][a][r].get<double>(), 1e-9);
  }
  EXPECT_EQ(v.dtype, DType::i16);
  EXPECT_EQ(v.slope, 1.0);
  EXPECT_EQ(v.intercept, -1024.0);
  const auto& vals = w["values"];
  ASSERT_EQ(vals.size(), static_cast<std::size_t>(v.voxel_count()));
  for (std::size_t i = 0; i < vals.size(); ++i) ASSERT_EQ(v.as<std::int16_t>()[i], vals[i].get<int>()) << "value " << i;

  // As a dataset: the folder opens on its own, the attribute named by the modality, in HU.
  const Dataset ds = open_dataset(dir.file("ct"));
  ASSERT_EQ(ds.attributes.size(), 1u);
  EXPECT_EQ(ds.attributes.at(0).name, "CT");
  EXPECT_EQ(ds.attributes.at(0).volume->view()(0, 0, 0), static_cast<float>(vals[0].get<int>() - 1024));
  EXPECT_NE(ds.description.find("DICOM series " + w["uid"].get<std::string>() + ", CT \"phantom CT\", 4 files"),
            std::string::npos)
      << ds.description;
}

TEST(Interop, WeReadPydicomSeries_PerSliceRescaleBecomesFloat) {
  TempDir dir;
  const json w = write_series(dir, "ct", "rescale");
  ASSERT_TRUE(w.is_object());
  const AnyVolume v = read_dicom(dir.file("ct")).volume;
  ASSERT_EQ(v.dtype, DType::f32);
  EXPECT_EQ(v.slope, 1.0);
  const std::size_t per_slice = static_cast<std::size_t>(v.grid.dims[0] * v.grid.dims[1]);
  const auto& vals = w["values"];
  for (std::size_t i = 0; i < vals.size(); ++i)
    ASSERT_EQ(v.as<float>()[i], static_cast<float>(vals[i].get<int>() * w["slopes"][i / per_slice].get<double>() - 1024))
        << "value " << i;
}

TEST(Interop, WeReadPydicomSeries_TwelveStoredBitsSignExtendedWithoutTheOverlayBits) {
  TempDir dir;
  const json w = write_series(dir, "ct", "bits12");
  ASSERT_TRUE(w.is_object());
  const AnyVolume v = read_dicom(dir.file("ct")).volume;
  ASSERT_EQ(v.dtype, DType::i16);
  const auto& vals = w["values"];  // -900 .. 1099: negative ones need the sign extension
  for (std::size_t i = 0; i < vals.size(); ++i) ASSERT_EQ(v.as<std::int16_t>()[i], vals[i].get<int>()) << "value " << i;
}

TEST(Interop, PydicomFolders_SeveralSeriesGapsAndEchoesRefusedByName) {
  TempDir dir;
  const json two = write_series(dir, "two", "two");
  ASSERT_TRUE(two.is_object());
  const std::string uid = two["uid"];
  const auto series = scan_dicom_folder(dir.file("two"));
  ASSERT_EQ(series.size(), 2u);
  EXPECT_EQ(error_of<ArgumentError>([&] { read_dicom(dir.file("two")); }),
            dir.file("two") + ": series: holds 2 series; open one of a series' files, or name its UID (the manifest's "
                              "\"series\"): " + uid +
                " (CT phantom CT), 4 files; " + uid + ".2 (MR phantom MR), 2 files");
  EXPECT_EQ(read_dicom(dir.file("two"), uid + ".2").volume.grid.dims, (Index3{7, 5, 2}));
  // One file of a series opens the whole series beside it (the folder holds both).
  const DicomVolume via_file = read_dicom(dir.file("two/MR0001"));
  EXPECT_EQ(via_file.series.uid, uid + ".2");
  EXPECT_EQ(via_file.volume.grid.dims, (Index3{7, 5, 2}));
  EXPECT_EQ(open_dataset(dir.file("two/IM0002")).attributes.grid().dims, (Index3{7, 5, 4}));
  // The manifest names the series.
  write_text(dir.file("m.json"), R"({"mvtf_dataset": 1, "attributes": [{"file": "two", "series": ")" + uid +
                                     R"(", "name": "ct"}]})");
  EXPECT_EQ(open_dataset(dir.file("m.json")).attributes.grid().dims, (Index3{7, 5, 4}));

  ASSERT_TRUE(write_series(dir, "gap", "gap").is_object());
  EXPECT_EQ(error_of<FormatError>([&] { read_dicom(dir.file("gap")); }),
            dir.file("gap/IM0002") + ": ImagePositionPatient: lies 5 mm from IM0003 where the series steps by 2.5 mm "
                                     "(a missing file?)");
  ASSERT_TRUE(write_series(dir, "sizes", "sizes").is_object());
  EXPECT_EQ(error_of<FormatError>([&] { read_dicom(dir.file("sizes")); }),
            dir.file("sizes/IM0003") + ": size: differs in size from IM0000 of the same series");
  ASSERT_TRUE(write_series(dir, "echoes", "echoes").is_object());
  EXPECT_EQ(error_of<FormatError>([&] { read_dicom(dir.file("echoes")); }),
            dir.file("echoes/IM9999") + ": ImagePositionPatient: is at the same position as IM0003 (several echoes, "
                                        "phases or time points in one series?)");
  std::filesystem::create_directories(dir.file("empty"));
  write_text(dir.file("empty/notes.txt"), "no images here");
  EXPECT_EQ(error_of<FormatError>([&] { read_dicom(dir.file("empty")); }), dir.file("empty") + ": series: holds no DICOM images");
  EXPECT_EQ(error_of<FormatError>([&] { open_dataset(dir.file("empty")); }),
            dir.file("empty") + ": folder has neither a manifest.json nor DICOM images");
}

namespace {

// dcm2niix (Debian's, its own DICOM parser and JPEG decoders) converts `in` into DIR/NAME.nii;
// false when it is not installed.
bool dcm2niix(const std::string& in, const std::string& dir, const std::string& name) {
  if (!std::filesystem::exists("/usr/bin/dcm2niix")) return false;
  const std::string cmd = "/usr/bin/dcm2niix -s y -b n -z n -f " + name + " -o " + quoted(dir) + " " + quoted(in) +
                          " > " + quoted(dir + "/dcm2niix.log") + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd << "\n" << read_file(dir + "/dcm2niix.log");
  return true;
}

double physical(const AnyVolume& v, std::size_t i) {
  return dispatch(v.dtype, [&](auto tag) { return value<decltype(tag)>(v, i); }) * v.slope + v.intercept;
}

}  // namespace

TEST(Interop, Dcm2niixFindsOurValuesAtTheSameWorldPositions_ObliqueSeriesToNifti) {
  // The series read by mvtf (LPS) and written as NIfTI (converted to RAS), against the NIfTI
  // dcm2niix makes of the same files: at every voxel's world position, the same value.
  TempDir dir;
  ASSERT_TRUE(write_series(dir, "ct", "plain").is_object());
  std::filesystem::create_directories(dir.file("nii"));
  if (!dcm2niix(dir.file("ct"), dir.file("nii"), "ct")) GTEST_SKIP() << "dcm2niix is not installed";
  write_nifti(dir.file("ours.nii"), read_dicom(dir.file("ct")).volume);
  const AnyVolume ours = read_nifti(dir.file("ours.nii"));
  const AnyVolume theirs = read_nifti(dir.file("nii/ct.nii"));  // whatever voxel order dcm2niix chose
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = theirs.grid.direction[r][c] * theirs.grid.spacing[c];
  const Eigen::Matrix3d to_index = m.inverse();
  const Eigen::Vector3d o(theirs.grid.origin[0], theirs.grid.origin[1], theirs.grid.origin[2]);
  const Index3 n = ours.grid.dims;
  const auto at = [](const Index3& d, const Index3& ijk) {
    return static_cast<std::size_t>(ijk[0] + d[0] * (ijk[1] + d[1] * ijk[2]));
  };
  for (std::int64_t k = 0; k < n[2]; ++k)
    for (std::int64_t j = 0; j < n[1]; ++j)
      for (std::int64_t i = 0; i < n[0]; ++i) {
        const Vec3 ras = ours.grid.world({double(i), double(j), double(k)});
        const Eigen::Vector3d q = to_index * (Eigen::Vector3d(ras[0], ras[1], ras[2]) - o);
        Index3 t;
        for (std::size_t a = 0; a < 3; ++a) {
          ASSERT_NEAR(q[static_cast<int>(a)], std::round(q[static_cast<int>(a)]), 1e-3) << "voxel " << i << "," << j << "," << k;
          t[a] = static_cast<std::int64_t>(std::round(q[static_cast<int>(a)]));
          ASSERT_TRUE(t[a] >= 0 && t[a] < theirs.grid.dims[a]);
        }
        ASSERT_EQ(physical(ours, at(n, {i, j, k})), physical(theirs, at(theirs.grid.dims, t)))
            << "voxel " << i << "," << j << "," << k;
      }
}

TEST(Interop, Dcm2niixDecodesTheSameJpegLosslessFrames_GdcmExample) {
  // A multi-frame X-ray angiogram in JPEG lossless (transfer syntax 1.2.840.10008.1.2.4.70)
  // that ships with Debian's GDCM: GDCM's decoder (ours) against dcm2niix's own.
  const std::string file = "/usr/share/doc/libgdcm3.0/examples/00191113.dcm";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "libgdcm3.0's example is not installed";
  TempDir dir;
  const DicomVolume d = read_dicom(file);
  EXPECT_EQ(d.volume.grid.dims, (Index3{512, 512, 4}));
  EXPECT_EQ(d.volume.dtype, DType::u8);
  EXPECT_EQ(d.series.modality, "XA");
  if (!dcm2niix(file, dir.path().string(), "xa")) GTEST_SKIP() << "dcm2niix is not installed";
  const AnyVolume theirs = read_nifti(dir.file("xa.nii"));
  ASSERT_EQ(theirs.grid.dims, d.volume.grid.dims);
  // dcm2niix stores rows bottom-up (NIfTI's habit); otherwise the bytes are the same.
  const std::int64_t w = 512, h = 512;
  std::size_t differ = 0;
  for (std::int64_t z = 0; z < 4; ++z)
    for (std::int64_t y = 0; y < h; ++y)
      differ += std::memcmp(d.volume.bytes.data() + (z * h + y) * w, theirs.bytes.data() + (z * h + (h - 1 - y)) * w,
                            static_cast<std::size_t>(w)) != 0;
  EXPECT_EQ(differ, 0u);
}
