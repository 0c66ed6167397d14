// mvtf.io: every reader and writer of src/mvtf/io — datasets (manifest + NRRDs), volumes
// (NRRD, NIfTI, raw + JSON, SEG-Y and netCDF read-only), label volumes, PNG and JPEG.
// Volumes come back as mvtf.Volume (zero-copy arrays over what the reader allocated),
// except SEG-Y samples, which are copied once from the reader's float volume into the
// Volume's byte buffer.
#include "bindings.hpp"
#include "mvtf/io/dataset_io.hpp"
#include "mvtf/io/dicom.hpp"
#include "mvtf/io/image.hpp"
#include "mvtf/io/metaimage.hpp"
#include "mvtf/io/vtk_image.hpp"
#include "mvtf/io/netcdf.hpp"
#include "mvtf/io/nifti.hpp"
#include "mvtf/io/nrrd.hpp"
#include "mvtf/io/raw.hpp"
#include "mvtf/io/segy.hpp"

namespace mvtf::python {

namespace {

std::shared_ptr<AnyVolume> shared(AnyVolume&& v) { return std::make_shared<AnyVolume>(std::move(v)); }

// (height, width) gray or (height, width, channels) uint8, copied into a Raster.
io::Raster raster_from(const carray<std::uint8_t>& a) {
  io::Raster r;
  if (a.ndim() == 2) {
    r.channels = 1;
  } else if (a.ndim() == 3 && (a.shape(2) == 1 || a.shape(2) == 3 || a.shape(2) == 4)) {
    r.channels = static_cast<int>(a.shape(2));
  } else {
    throw ArgumentError("expected (height, width) or (height, width, 1|3|4) uint8 pixels", {}, "image");
  }
  r.height = static_cast<int>(a.shape(0));
  r.width = static_cast<int>(a.shape(1));
  r.pixels.assign(a.data(), a.data() + a.size());
  return r;
}

py::bytes bytes_of(const std::vector<std::uint8_t>& b) {
  return py::bytes(reinterpret_cast<const char*>(b.data()), b.size());
}

py::dict axis_dict(const io::NetcdfAxis& a) {
  py::dict d;
  d["dimension"] = a.dimension;
  d["units"] = a.units;
  d["values"] = a.values;
  d["uniform"] = a.uniform;
  return d;
}

py::dict info_dict(const io::NetcdfVolumeInfo& i) {
  py::dict d;
  d["name"] = i.name;
  d["long_name"] = i.long_name;
  d["units"] = i.units;
  d["dims"] = py::make_tuple(i.dims[0], i.dims[1], i.dims[2]);
  d["dimensions"] = py::make_tuple(i.dimensions[0], i.dimensions[1], i.dimensions[2]);
  return d;
}

}  // namespace

py::array raster_array(io::Raster&& r) {
  const int h = r.height, w = r.width, c = r.channels;
  if (c == 1) return adopt(std::move(r.pixels), {h, w});
  return adopt(std::move(r.pixels), {h, w, c});
}

void bind_io(py::module_& m) {
  m.def("open_dataset", [](const std::string& path) { return PyDataset::from(io::open_dataset(path)); },
        py::arg("path"), "A dataset manifest (JSON, docs/volume-formats.md), its folder, or one volume file.");
  m.def(
      "save_dataset", [](const PyDataset& d, const std::string& dir) { io::save_dataset(d.to_dataset(), dir); },
      py::arg("dataset"), py::arg("dir"), "Writes DIR/manifest.json, one NRRD per attribute and the labels.");
  m.def("read_volume", [](const std::string& path) { return shared(io::read_volume(path)); }, py::arg("path"),
        "Any supported volume file, chosen by extension (.nrrd .nhdr .nii .nii.gz .mha .mhd .json/.raw .sgy .segy "
        ".cdf .nc).");
  m.def(
      "write_volume",
      [](const std::string& path, const AnyVolume& v, bool compress, bool big_endian) {
        io::VolumeWriteOptions o;
        o.compress = compress;
        o.big_endian = big_endian;
        io::write_volume(path, v, o);
      },
      py::arg("path"), py::arg("volume"), py::kw_only(), py::arg("compress") = true, py::arg("big_endian") = false,
      "In the format the extension names: .nrrd .nhdr .nii .nii.gz .mha .mhd .raw.");
  m.def("read_labels", [](const std::string& path) { return std::make_shared<LabelVolume>(io::read_labels(path)); },
        py::arg("path"));
  m.def("write_labels", &io::write_labels, py::arg("path"), py::arg("labels"),
        "NRRD label map (3D Slicer segments), or NIfTI / MetaImage (ITK-SNAP, with a label description file).");

  m.def(
      "read_nrrd",
      [](const std::string& path) {
        io::NrrdFile f = io::read_nrrd_file(path);
        return py::make_tuple(shared(std::move(f.volume)), f.space, f.key_values);
      },
      py::arg("path"), "(Volume, space name, {key: value}) of a .nrrd/.nhdr file.");
  m.def(
      "write_nrrd",
      [](const std::string& path, const AnyVolume& v, bool gzip, bool detached, int gzip_level, std::optional<std::string> space,
         std::map<std::string, std::string> key_values) {
        io::NrrdWriteOptions o;
        o.gzip = gzip;
        o.detached = detached;
        o.gzip_level = gzip_level;
        o.space = std::move(space);
        o.key_values = std::move(key_values);
        io::write_nrrd(path, v, o);
      },
      py::arg("path"), py::arg("volume"), py::kw_only(), py::arg("gzip") = true, py::arg("detached") = false,
      py::arg("gzip_level") = 1, py::arg("space") = std::nullopt,
      py::arg("key_values") = std::map<std::string, std::string>{});
  m.def("read_nifti", [](const std::string& path) { return shared(io::read_nifti(path)); }, py::arg("path"));
  m.def("write_nifti", &io::write_nifti, py::arg("path"), py::arg("volume"), "Gzip-compressed when path ends in .gz.");
  m.def("read_metaimage", [](const std::string& path) { return shared(io::read_metaimage(path)); }, py::arg("path"),
        "A .mha (data in the file) or .mhd (data beside it) MetaImage, as ITK, VTK and Slicer write them.");
  m.def(
      "write_metaimage",
      [](const std::string& path, const AnyVolume& v, bool compress) {
        io::MetaImageWriteOptions o;
        o.compress = compress;
        io::write_metaimage(path, v, o);
      },
      py::arg("path"), py::arg("volume"), py::kw_only(), py::arg("compress") = true,
      ".mha: header and voxels in one file; .mhd: voxels in .raw (.zraw when compressed) beside it.");
  m.def(
      "vti_arrays",
      [](const std::string& path) {
        const io::VtkImageInfo info = io::read_vti_info(path);
        py::list out;
        for (const auto& a : info.arrays) {
          py::dict d;
          d["name"] = a.name;
          d["dtype"] = std::string(dtype_name(a.dtype));
          d["components"] = a.components;
          d["cell_data"] = info.cell_data;
          out.append(d);
        }
        return out;
      },
      py::arg("path"), "The data arrays of a VTK .vti file: dicts of name, dtype, components, cell_data.");
  m.def(
      "read_vti",
      [](const std::string& path, const std::string& array) { return shared(io::read_vti(path, array)); },
      py::arg("path"), py::arg("array") = "",
      "One array of a VTK .vti file in its own type, or (array empty) every array as float32 components.");
  m.def(
      "read_vtk_legacy",
      [](const std::string& path, const std::string& array) { return shared(io::read_vtk_legacy(path, array)); },
      py::arg("path"), py::arg("array") = "",
      "A legacy VTK STRUCTURED_POINTS file (.vtk): one array in its own type, or (array empty) every array as "
      "float32 components.");
  m.def(
      "write_vti",
      [](const std::string& path, const AnyVolume& v, bool compress) {
        io::VtiWriteOptions o;
        o.compress = compress;
        io::write_vti(path, v, o);
      },
      py::arg("path"), py::arg("volume"), py::kw_only(), py::arg("compress") = true,
      "VTK XML image data, one point-data array per component (zlib unless compress=False), for ParaView.");
  const auto series_dict = [](const io::DicomSeries& s) {
    py::dict d;
    d["uid"] = s.uid;
    d["modality"] = s.modality;
    d["description"] = s.description;
    d["files"] = s.files;
    return d;
  };
  m.def(
      "list_dicom_series",
      [series_dict](const std::string& folder) {
        py::list out;
        for (const auto& s : io::scan_dicom_folder(folder)) out.append(series_dict(s));
        return out;
      },
      py::arg("folder"), "The DICOM image series under a folder (recursively): dicts of uid, modality, description, files.");
  m.def(
      "read_dicom",
      [series_dict](const std::string& path, const std::string& series) {
        io::DicomVolume d = io::read_dicom(path, series);
        return py::make_tuple(shared(std::move(d.volume)), series_dict(d.series));
      },
      py::arg("path"), py::arg("series") = "",
      "(Volume, series dict) of a DICOM folder's series (by UID when it holds several) or of one DICOM file; "
      "geometry in the patient frame (LPS).");
  m.def("read_raw", [](const std::string& path) { return shared(io::read_raw(path)); }, py::arg("path"),
        "A raw file with its JSON sidecar (give either).");
  m.def("write_raw", &io::write_raw, py::arg("path"), py::arg("volume"), py::kw_only(), py::arg("big_endian") = false,
        "Writes PATH and PATH.json.");
  m.def(
      "read_segy",
      [](const std::string& path) {
        io::SegyCube c = io::read_segy(path);
        py::dict d;
        d["volume"] = shared(to_any(c.samples));
        d["inlines"] = c.inlines;
        d["crosslines"] = c.crosslines;
        d["sample_interval_ms"] = c.sample_interval_ms;
        d["first_sample_ms"] = c.first_sample_ms;
        d["format"] = c.format;
        d["little_endian"] = c.little_endian;
        d["has_coordinates"] = c.has_coordinates;
        d["cdp_origin"] = c.cdp_origin;
        d["inline_step"] = c.inline_step;
        d["crossline_step"] = c.crossline_step;
        return d;
      },
      py::arg("path"), "A post-stack 3D SEG-Y cube: {'volume': Volume (x = inline, y = crossline, z = time), ...}.");
  m.def(
      "list_netcdf_volumes",
      [](const std::string& path) {
        py::list out;
        for (const auto& i : io::list_netcdf_volumes(path)) out.append(info_dict(i));
        return out;
      },
      py::arg("path"));
  m.def(
      "read_netcdf",
      [](const std::string& path, std::optional<std::string> variable) {
        return shared(variable ? io::read_netcdf(path, *variable) : io::read_netcdf_all(path));
      },
      py::arg("path"), py::arg("variable") = py::none(),
      "One variable, or every volume variable sharing the first one's dimensions as components.");
  m.def(
      "read_netcdf_volume",
      [](const std::string& path, const std::string& variable) {
        io::NetcdfVolume v = io::read_netcdf_volume(path, variable);
        py::dict d;
        d["info"] = info_dict(v.info);
        d["axes"] = py::make_tuple(axis_dict(v.axes[0]), axis_dict(v.axes[1]), axis_dict(v.axes[2]));
        d["missing_count"] = v.missing_count;
        d["describe_axes"] = v.describe_axes();
        d["volume"] = shared(std::move(v.volume));
        return d;
      },
      py::arg("path"), py::arg("variable"));

  m.def("read_png", [](const std::string& path) { return raster_array(io::read_png(path)); }, py::arg("path"),
        "(height, width) gray or (height, width, 3|4) uint8.");
  m.def(
      "write_png", [](const std::string& path, const carray<std::uint8_t>& a) { io::write_png(path, raster_from(a)); },
      py::arg("path"), py::arg("image"));
  m.def(
      "encode_png", [](const carray<std::uint8_t>& a) { return bytes_of(io::encode_png(raster_from(a))); },
      py::arg("image"));
  m.def(
      "write_jpeg",
      [](const std::string& path, const carray<std::uint8_t>& a, int quality) {
        io::write_jpeg(path, raster_from(a), quality);
      },
      py::arg("path"), py::arg("image"), py::arg("quality") = 90);
  m.def(
      "encode_jpeg",
      [](const carray<std::uint8_t>& a, int quality) { return bytes_of(io::encode_jpeg(raster_from(a), quality)); },
      py::arg("image"), py::arg("quality") = 90);
  m.def(
      "decode_jpeg",
      [](py::bytes data) {
        const std::string s = data;
        return raster_array(io::decode_jpeg(std::vector<std::uint8_t>(s.begin(), s.end())));
      },
      py::arg("data"));
}

}  // namespace mvtf::python
