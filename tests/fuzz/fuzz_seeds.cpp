// Writes the seed corpus of the fuzz targets: small valid NRRD, NIfTI and MetaImage files of every
// layout the readers handle (mvtf's own writers plus hand-written headers for encodings,
// byte orders and fields our writers never produce), so fuzzing starts from deep paths.
// usage: fuzz_seeds DIR   (writes DIR/nrrd/*, nifti/*, metaimage/*, vti/*, vtk/*, pvti/*, raw_sidecar/*
// segy/*, manifest/*, zarr_array/* and http/*; scripts/fuzz adds docs/examples' TF files as DIR/tf_json/*)
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mvtf/io/metaimage.hpp"
#include "mvtf/io/vtk_image.hpp"
#include "mvtf/io/nifti.hpp"
#include "mvtf/io/nrrd.hpp"
#include "mvtf/store/zarr.hpp"

namespace {

using namespace mvtf;

AnyVolume small_volume(DType t, int components, Index3 dims = {4, 3, 2}) {
  AnyVolume v;
  v.grid.dims = dims;
  v.grid.spacing = {0.5, 1.5, 2};
  v.grid.origin = {-1, 2, 3};
  v.dtype = t;
  v.components = components;
  v.bytes.resize(static_cast<std::size_t>(v.voxel_count()) * static_cast<std::size_t>(components) * dtype_size(t));
  for (std::size_t i = 0; i < v.bytes.size(); ++i) v.bytes[i] = static_cast<std::byte>(i * 37 + 11);
  return v;
}

void put(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string nrrd(const std::string& fields, const std::string& payload) {
  return "NRRD0004\n" + fields + "\n" + payload;
}

std::string nifti_header(std::int16_t datatype, std::vector<std::int16_t> dims, bool big) {
  std::array<unsigned char, 352> h{};
  auto set = [&](std::size_t off, auto v) {
    unsigned char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    if (big) std::reverse(b, b + sizeof v);
    std::memcpy(h.data() + off, b, sizeof v);
  };
  set(0, std::int32_t{348});
  for (std::size_t i = 0; i < dims.size(); ++i) set(40 + 2 * i, dims[i]);
  set(70, datatype);
  for (std::size_t i = 0; i < 8; ++i) set(76 + 4 * i, 1.0f);
  set(108, 352.0f);
  set(252, std::int16_t{1});  // qform only
  set(264, 0.70710677f);
  std::memcpy(h.data() + 344, "n+1\0", 4);
  return std::string(reinterpret_cast<const char*>(h.data()), h.size());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seeds DIR\n");
    return 2;
  }
  const std::filesystem::path dir(argv[1]), nd = dir / "nrrd", nid = dir / "nifti", md = dir / "metaimage",
                              vd = dir / "vti", ld = dir / "vtk", pd = dir / "pvti", rd = dir / "raw_sidecar",
                              sd = dir / "segy", fd = dir / "manifest", zd = dir / "zarr_array", hd = dir / "http";
  for (const auto& d : {nd, ld, vd, nid, md, pd, rd, sd, fd, zd, hd}) std::filesystem::create_directories(d);

  // Requests of fuzz_http: a route byte (its index in fuzz_http.cpp's table), the query, a
  // newline, the body; one per route family the studio uses.
  const std::pair<int, std::string> requests[] = {
      {4, "attribute=a&axis=z&index=6&colormap=gray&format=png\n"},
      {6, "axis=z&index=6&attributes=a,b\n"},
      {7, "\n{\"index\": 6, \"boundary\": [\"a\"], \"anchor\": [7, 12]}"},
      {8, "\n{\"index\": 6, \"boundary\": [\"a\"], \"from\": [7, 12], \"to\": [12, 7]}"},
      {11, "\n{\"index\": 6, \"axis\": \"z\", \"boundary\": [\"a\"], \"anchors\": [[7, 12], [12, 7], [17, 12], [12, 17]]}"},
      {13, "\n{\"name\": \"core\", \"color\": \"#ff0000\", \"visible\": false}"},
      {17, "\n"},
      {19, "azimuth=30&elevation=20&width=64&height=48&level=0&client=c\n"},
      {22, "\n{\"axis\": \"z\", \"index\": 6, \"polygon\": [[7, 7], [17, 7], [17, 17], [7, 17]]}"},
      {28, "x=a&y=b&bins=32\n"},
      {31, "\n{\"spec\": \"gradmag\"}"},
      {36, "\n{\"tf\": {\"mvtf_tf\": 1, \"kind\": \"1d\", \"group\": {\"id\": 9, \"name\": \"g\", \"color\": [1, 0, 0]}, "
           "\"tf\": {\"attribute\": {\"name\": \"a\"}, \"points\": [], \"widgets\": [{\"shape\": \"box\", \"lo\": 150, "
           "\"hi\": 250, \"opacity\": 1}]}}}"},
      {39, "axis=z&ids=1&boundary=a&count=8\n"},
      {40, "\n{\"path\": \"out.nii.gz\"}"},
      {42, "\n{\"name\": \"s1\", \"view\": {\"axis\": \"z\"}}"},
  };
  for (const auto& [route, text] : requests)
    put(hd / ("route_" + std::to_string(route)), std::string(1, static_cast<char>(route)) + text);

  // Manifests over the volumes fuzz_manifest writes beside its input.
  put(fd / "one.json", R"({"mvtf_dataset": 1, "attributes": [{"file": "fuzz_a.nrrd"}]})");
  put(fd / "full.json",
      R"({"mvtf_dataset": 1, "name": "f", "description": "d", "context": "T2", "attributes": [)"
      R"({"name": "A", "file": "fuzz_a.nrrd"}, {"name": "T2", "file": "fuzz_multi.nrrd", "component": 1}],)"
      R"( "labels": {"file": "fuzz_labels.nrrd", "names": {"1": {"name": "core", "color": [255, 0, 0]}}},)"
      R"( "display": {"geometry": "index", "z_down": true}})");

  // A Zarr array's .zarray, a NUL, then one chunk of 8³ floats as each codec writes it.
  for (const auto& [name, codec] : {std::pair{"blosc", "blosc"}, std::pair{"zstd", "zstd"}, std::pair{"none", "none"}}) {
    store::ZarrArray a;
    a.dims = {16, 16, 16};
    a.chunk = {8, 8, 8};
    a.codec = store::parse_codec(codec);
    const auto tmp = std::filesystem::temp_directory_path() / ("mvtf_fuzz_seed_" + std::string(name));
    std::filesystem::create_directories(tmp);
    store::write_zarray(tmp, a);
    std::ifstream in(tmp / ".zarray", std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::filesystem::remove_all(tmp);
    std::vector<float> values(512);
    for (std::size_t i = 0; i < values.size(); ++i) values[i] = static_cast<float>(i % 17) * 0.25f;
    const std::vector<std::byte> chunk = store::encode_floats(a.codec, values.data(), values.size());
    put(zd / (std::string(name) + ".bin"),
        text + std::string(1, '\0') + std::string(reinterpret_cast<const char*>(chunk.data()), chunk.size()));
  }

  // Raw sidecars: the layouts read_raw knows, with every optional key somewhere.
  put(rd / "u8.json", R"({"dims": [16, 16, 16], "dtype": "uint8"})");
  put(rd / "f32_big.json",
      R"({"dims": [8, 8, 8], "dtype": "float", "endian": "big", "components": 2, "spacing": [1, 2, 3],)"
      R"( "origin": [0, -1, 2], "direction": [[0, 1, 0], [1, 0, 0], [0, 0, 1]], "component_names": ["a", "b"],)"
      R"( "slope": 2, "intercept": -1})");
  put(rd / "i16_skip.json", R"({"dims": [4, 4, 4], "dtype": "int16", "header_bytes": 16, "file": "other.raw"})");

  // A parallel image file over one piece (which the fuzzer's copy will not find beside it).
  put(pd / "one_piece.pvti",
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"PImageData\" version=\"0.1\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt32\">\n<PImageData WholeExtent=\"0 3 0 2 0 1\" GhostLevel=\"0\" Origin=\"0 0 0\" "
      "Spacing=\"1 1 1\" Direction=\"1 0 0 0 1 0 0 0 1\">\n<PPointData Scalars=\"v\"><PDataArray type=\"UInt8\" "
      "Name=\"v\" NumberOfComponents=\"1\"/></PPointData>\n<Piece Extent=\"0 3 0 2 0 1\" Source=\"u8_raw.vti\"/>\n"
      "</PImageData>\n</VTKFile>\n");

  // SEG-Y rev 1: a 2 x 2 cube of 4 IEEE float samples (format 5), big-endian, inline and
  // crossline at trace bytes 189/193, CDP X/Y at 181/185.
  {
    std::string segy(3600, '\0');
    std::fill(segy.begin(), segy.begin() + 3200, ' ');
    auto be16 = [](std::string& b, std::size_t at, int v) {
      b[at] = static_cast<char>((v >> 8) & 0xff);
      b[at + 1] = static_cast<char>(v & 0xff);
    };
    auto be32 = [](std::string& b, std::size_t at, std::int32_t v) {
      for (int k = 0; k < 4; ++k) b[at + static_cast<std::size_t>(k)] = static_cast<char>((v >> (24 - 8 * k)) & 0xff);
    };
    be16(segy, 3216, 4000);  // sample interval (us)
    be16(segy, 3220, 4);     // samples per trace
    be16(segy, 3224, 5);     // IEEE float
    be16(segy, 3500, 0x0100);  // revision 1
    for (int il = 0; il < 2; ++il)
      for (int xl = 0; xl < 2; ++xl) {
        std::string t(240 + 16, '\0');
        be32(t, 180, 1000 + 25 * il);
        be32(t, 184, 2000 + 25 * xl);
        be32(t, 188, 100 + il);
        be32(t, 192, 200 + xl);
        be16(t, 114, 4);
        be16(t, 116, 4000);
        for (int k = 0; k < 4; ++k) {
          const float f = static_cast<float>(il * 8 + xl * 4 + k);
          std::uint32_t u;
          std::memcpy(&u, &f, 4);
          be32(t, 240 + 4 * static_cast<std::size_t>(k), static_cast<std::int32_t>(u));
        }
        segy += t;
      }
    put(sd / "cube_2x2x4.sgy", segy);
  }

  io::NrrdWriteOptions raw;
  raw.gzip = false;
  io::write_nrrd((nd / "u8_raw.nrrd").string(), small_volume(DType::u8, 1), raw);
  AnyVolume named = small_volume(DType::i16, 3);
  named.component_names = {"a", "b", "c"};
  io::NrrdWriteOptions kv;
  kv.key_values = {{"Segment0_ID", "Segment_1"}, {"note", "multi\nline"}};
  io::write_nrrd((nd / "i16_gzip_labels.nrrd").string(), named, kv);
  AnyVolume oblique = small_volume(DType::f64, 1);
  oblique.grid.direction = {{{0.6, 0, -0.8}, {0, 1, 0}, {0.8, 0, 0.6}}};
  raw.space = "RAS";
  io::write_nrrd((nd / "f64_oblique.nrrd").string(), oblique, raw);
  io::write_nrrd((nd / "f32_slice.nrrd").string(), small_volume(DType::f32, 2, {5, 4, 1}));

  const std::string fields = "type: short\ndimension: 3\nsizes: 3 2 1\n";
  put(nd / "ascii.nrrd", nrrd(fields + "encoding: ascii\nspacings: 1 2 nan\n", "1 -2 3\n4,5 6\n"));
  put(nd / "hex.nrrd", nrrd(fields + "endian: big\nencoding: hex\n", "0001 0002 0003\nfffe 8000 7fff\n"));
  put(nd / "big_raw.nrrd",
      nrrd("type: uint\ndimension: 3\nsizes: 2 1 1\nendian: big\nencoding: raw\nbyte skip: -1\n",
           std::string("junk\0\0\0\1\0\0\0\2", 12)));
  put(nd / "old_fields.nrrd",
      nrrd("type: uchar\ndimension: 3\nsizes: 2 2 1\nencoding: raw\nlineskip: 1\nbyteskip: 2\ncenterings: cell cell cell\n"
           "units: \"mm\" \"mm\" \"mm\"\naxis mins: 0 0 0\nnumber: 4\nlabels: \"x\" \"y\" \"z\"\ncontent: seed\n",
           "skipped line\nxxabcd"));
  put(nd / "rgb_slice.nrrd",
      nrrd("type: float\ndimension: 3\nsizes: 3 2 1\nkinds: RGB-color domain domain\nendian: little\nencoding: raw\n"
           "space: left-posterior-superior\nspace directions: none (1,0,0) (0,1,0)\nspace origin: (1,2,3)\n",
           std::string(24, '\x3f')));
  put(nd / "line_1d.nrrd",
      nrrd("type: double\ndimension: 1\nsizes: 2\nendian: little\nencoding: raw\nspace dimension: 2\n"
           "space directions: (0,2)\nmy key:=my value\n",
           std::string(16, '\0')));
  put(nd / "crlf_4d.nrrd", "NRRD0005\r\n# comment\r\ntype: int8\r\ndimension: 4\r\nsizes: 2 2 1 1\r\n"
                            "kinds: list domain domain domain\r\nencoding: raw\r\n\r\nabcd");
  put(nd / "detached_list.nhdr", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1 1 2\nencoding: raw\n"
                                  "data file: LIST\na.raw\nb.raw\n");
  put(nd / "detached_pattern.nhdr", nrrd("type: uchar\ndimension: 3\nsizes: 1 1 2\nencoding: gzip\n"
                                         "data file: s%03d.raw.gz 1 2 1 2\n", ""));

  io::write_nifti((nid / "u8.nii").string(), small_volume(DType::u8, 1));
  io::write_nifti((nid / "f32_names.nii").string(), named);
  io::write_nifti((nid / "i16.nii.gz").string(), small_volume(DType::i16, 1));
  AnyVolume sheared = small_volume(DType::u16, 2);
  sheared.grid.direction = {{{1, 0.5, 0}, {0, 1, 0}, {0, 0, 1}}};
  sheared.slope = 0.5;
  io::write_nifti((nid / "u16_sheared.nii").string(), sheared);
  put(nid / "big_qform.nii", nifti_header(512, {4, 2, 2, 1, 2}, true) + std::string(16, '\x01'));
  put(nid / "little_qform.nii", nifti_header(16, {3, 2, 1, 1}, false) + std::string(8, '\x02'));

  io::MetaImageWriteOptions plain;
  plain.compress = false;
  io::write_metaimage((md / "u8_raw.mha").string(), small_volume(DType::u8, 1), plain);
  io::write_metaimage((md / "f32_zlib_channels.mha").string(), oblique);
  io::write_metaimage((md / "i16_zlib.mha").string(), small_volume(DType::i16, 2));
  put(md / "itk_2d_big.mha", "ObjectType = Image\nNDims = 2\nBinaryData = True\nBinaryDataByteOrderMSB = True\n"
                             "TransformMatrix = 0.8660254 0.5 -0.5 0.8660254\nOffset = 1 2\nElementSpacing = 0.5 2\n"
                             "DimSize = 2 2\nAnatomicalOrientation = ??\nElementType = MET_USHORT_ARRAY\n"
                             "ElementDataFile = LOCAL\n" + std::string(8, '\x03'));
  put(md / "minimal_1d.mha", "NDims = 1\nDimSize = 3\nElementType = MET_DOUBLE\nElementSize = 2\n"
                             "HeaderSize = 0\nElementDataFile = LOCAL\n" + std::string(24, '\0'));
  put(md / "list.mhd", "NDims = 3\nDimSize = 1 1 2\nElementType = MET_UCHAR\nElementDataFile = LIST 2D\na.raw\nb.raw\n");
  put(md / "pattern.mhd", "NDims = 3\nDimSize = 1 1 2\nElementType = MET_UCHAR\nCompressedData = True\n"
                          "ElementDataFile = s%03d.zraw 1 2 1\n");

  io::VtiWriteOptions unpacked;
  unpacked.compress = false;
  io::write_vti((vd / "u8_raw.vti").string(), small_volume(DType::u8, 1), unpacked);
  io::write_vti((vd / "f32_zlib_arrays.vti").string(), oblique);
  io::write_vti((vd / "i16_zlib.vti").string(), small_volume(DType::i16, 2));
  put(vd / "ascii_base64_cells.vti",
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"0.1\" byte_order=\"BigEndian\" "
      "header_type=\"UInt32\" compressor=\"vtkZLibDataCompressor\">\n<ImageData WholeExtent=\"0 2 0 1 0 1\" "
      "Origin=\"1 2 3\" Spacing=\"0.5 1 2\" Direction=\"0 -1 0 1 0 0 0 0 1\">\n<Piece Extent=\"0 1 0 1 0 1\"><CellData>"
      "<DataArray type=\"Int8\" Name=\"m\" format=\"ascii\">-1</DataArray>"
      "<DataArray type=\"Float32\" Name=\"t\" NumberOfComponents=\"3\" format=\"binary\">"
      "AAAAAQAAgAAAAAAMAAAAEQ==eJyzb2BgcGAAYiABAAxAAYA=</DataArray></CellData></Piece>\n"
      "<Piece Extent=\"1 2 0 1 0 1\"><CellData><DataArray type=\"Int8\" Name=\"m\" format=\"appended\" offset=\"0\"/>"
      "<DataArray type=\"Float32\" Name=\"t\" NumberOfComponents=\"3\" format=\"ascii\">4 5 6</DataArray>"
      "</CellData></Piece>\n</ImageData>\n<AppendedData encoding=\"base64\">_AAAAAQAAgAAAAAABAAAACQ==eJxjAgAAAwAD</AppendedData></VTKFile>\n");

  const std::string legacy = "# vtk DataFile Version 5.1\nt\n";
  put(ld / "ascii.vtk", legacy + "ASCII\nDATASET STRUCTURED_POINTS\nFIELD FieldData 1\nTIME 1 1 double\n1\n"
                        "DIMENSIONS 2 2 1\nSPACING 0.5 1 2\nORIGIN 1 2 3\nCELL_DATA 1\nSCALARS c int 1\n"
                        "LOOKUP_TABLE default\n-4\nPOINT_DATA 4\nSCALARS s float 2\nLOOKUP_TABLE default\n1 2 3 4 5 6 7 8\n"
                        "METADATA\nINFORMATION 0\n\nCOLOR_SCALARS rgb 3\n0 0.5 1 1 1 1 0 0 0 0.2 0.4 0.6\n"
                        "LOOKUP_TABLE lut 1\n0 0 0 1\nFIELD FieldData 1\nm 1 4 unsigned_char\n1 2 3 4\n");
  std::string vec(4 * 3 * 2, '\0');
  vec[1] = 1;
  put(ld / "binary.vtk", legacy + "BINARY\nDATASET STRUCTURED_POINTS\nDIMENSIONS 4 1 1\nORIGIN 0 0 0\n"
                         "SPACING 1 1 1\nPOINT_DATA 4\nVECTORS v short\n" + vec + "\nCOLOR_SCALARS c 1\nabcd\n"
                         "TENSORS t vtktypeint64\n" + std::string(4 * 9 * 8, '\x01') + "\n");
  return 0;
}
