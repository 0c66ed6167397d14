// Writes the seed corpus of the fuzz targets: small valid NRRD, NIfTI and MetaImage files of every
// layout the readers handle (mvtf's own writers plus hand-written headers for encodings,
// byte orders and fields our writers never produce), so fuzzing starts from deep paths.
// usage: fuzz_seeds DIR   (writes DIR/nrrd/*, DIR/nifti/*, DIR/metaimage/*, DIR/vti/* and DIR/vtk/*)
#include <algorithm>
#include <array>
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
                              vd = dir / "vti", ld = dir / "vtk";
  std::filesystem::create_directories(nd);
  std::filesystem::create_directories(ld);
  std::filesystem::create_directories(vd);
  std::filesystem::create_directories(nid);
  std::filesystem::create_directories(md);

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
