// mvtf_import_real: converts the real volumes that Debian packages ship into mvtf datasets
// (manifest + NRRD) under data/real/<name>/, using the library's own readers. Run by
// scripts/fetch-data, which installs the packages, unpacks archives and turns XML plists
// into JSON first (Python's plistlib); every voxel is read here, by mvtf.
//
//   mvtf_import_real invesalius OUT PROJECT_DIR --label NAME=MASK_INDEX ...
//       InVesalius 3 project (.inv3 unpacked): main.json + matrix.dat (numpy memmap,
//       C order (z, y, x)) and mask_N.json + mask_N.dat (uint8 (z+1, y+1, x+1): the first
//       slice, row and column are InVesalius' bookkeeping, voxels are 0 or 255). Labels are
//       numbered in the order given; a later label paints over an earlier one.
//   mvtf_import_real itk-kmeans OUT T1.nii.gz SEGMENTATION.nii.gz
//   mvtf_import_real levitus OUT levitus_climatology.cdf VARIABLE...
//       manifest of netCDF variables beside a link to the file
//   mvtf_import_real f3 OUT f3.sgy            manifest beside a copy of the SEG-Y file
//   mvtf_import_real colin27 OUT TEMPLATES_DIR
//       MRIcron's templates: the Colin27 T1 (ch2.nii.gz) with the AAL atlas (aal.nii.gz and
//       its names and colours, aal.nii.txt and aal.nii.lut), copied as MRIcron ships them
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "mvtf/io/dataset_io.hpp"
#include "mvtf/io/nifti.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;
using ordered = nlohmann::ordered_json;
using namespace mvtf;

namespace {

json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw IoError("cannot open file", p.string());
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw FormatError(e.what(), p.string(), "json");
  }
}

template <class T>
T field(const json& j, const char* key, const fs::path& file) {
  if (!j.contains(key)) throw FormatError("missing key", file.string(), key);
  try {
    return j.at(key).get<T>();
  } catch (const json::exception& e) {
    throw FormatError(e.what(), file.string(), key);
  }
}

std::vector<std::byte> read_exact(const fs::path& p, std::uint64_t bytes) {
  std::error_code ec;
  const auto size = fs::file_size(p, ec);
  if (ec) throw IoError("cannot stat: " + ec.message(), p.string());
  if (size != bytes)
    throw FormatError("file has " + std::to_string(size) + " bytes, the header promises " + std::to_string(bytes),
                      p.string(), "size");
  std::vector<std::byte> data(bytes);
  std::ifstream in(p, std::ios::binary);
  in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(bytes));
  if (!in) throw IoError("read failed", p.string());
  return data;
}

std::string file_name(const fs::path& p) { return p.filename().string(); }

void write_manifest(const fs::path& out, const ordered& manifest) {
  std::ofstream f(out / "manifest.json");
  f << manifest.dump(2) << "\n";
  if (!f) throw IoError("write failed", (out / "manifest.json").string());
}

void report(const fs::path& out) {
  const Dataset d = io::open_dataset(out.string());
  std::cout << out.string() << ": " << d.attributes.grid().describe();
  for (const auto& a : d.attributes.attributes()) std::cout << "; " << a.name << " [" << a.range.min << ", " << a.range.max << "]";
  if (d.labels) std::cout << "; labels " << d.labels->present_ids().size();
  std::cout << "\n";
}

int import_invesalius(const fs::path& project, const fs::path& out, const std::vector<std::pair<std::string, int>>& labels) {
  const fs::path main_file = project / "main.json";
  const json main = read_json(main_file);
  const json matrix = field<json>(main, "matrix", main_file);
  const auto shape = field<std::vector<std::int64_t>>(matrix, "shape", main_file);  // (z, y, x)
  const auto spacing = field<std::vector<double>>(main, "spacing", main_file);       // (x, y, z)
  if (shape.size() != 3 || spacing.size() != 3) throw FormatError("shape and spacing need 3 values", main_file.string(), "matrix.shape");
  AnyVolume ct;
  ct.dtype = parse_dtype(field<std::string>(matrix, "dtype", main_file));
  ct.grid.dims = {shape[2], shape[1], shape[0]};
  ct.grid.spacing = {spacing[0], spacing[1], spacing[2]};
  ct.bytes = read_exact(project / field<std::string>(matrix, "filename", main_file),
                        checked_byte_count(ct.grid.dims, 1, dtype_size(ct.dtype), main_file.string(), "matrix.shape"));

  Dataset d;
  d.name = "invesalius-cranium";
  d.attributes.add("CT", ct.to_float());
  std::ostringstream desc;
  desc << "InVesalius 3 example project Cranium.inv3 (Debian invesalius-examples): "
       << field<std::string>(main, "name", main_file) << ", modality " << field<std::string>(main, "modality", main_file)
       << ", Hounsfield units.";

  const json masks = main.value("masks", json::object());
  LabelVolume lv(ct.grid);
  Label id = 0;
  for (const auto& [label_name, mask_index] : labels) {
    ++id;
    const std::string key = std::to_string(mask_index);
    if (!masks.contains(key)) throw ArgumentError("project has no mask " + key, main_file.string(), "masks");
    const fs::path mask_file = project / (fs::path(masks[key].get<std::string>()).stem().string() + ".json");
    const json mask = read_json(mask_file);
    const auto mshape = field<std::vector<std::int64_t>>(mask, "mask_shape", mask_file);
    if (mshape != std::vector<std::int64_t>{shape[0] + 1, shape[1] + 1, shape[2] + 1})
      throw FormatError("mask shape is not the image shape + 1 in each axis", mask_file.string(), "mask_shape");
    const auto bytes = read_exact(project / field<std::string>(mask, "mask_file", mask_file),
                                  static_cast<std::uint64_t>(mshape[0] * mshape[1] * mshape[2]));
    const auto nx = ct.grid.dims[0], ny = ct.grid.dims[1], nz = ct.grid.dims[2];
    for (std::int64_t z = 0; z < nz; ++z)
      for (std::int64_t y = 0; y < ny; ++y)
        for (std::int64_t x = 0; x < nx; ++x) {
          const auto m = std::to_integer<int>(bytes[static_cast<std::size_t>((x + 1) + mshape[2] * ((y + 1) + mshape[1] * (z + 1)))]);
          if (m >= 127) lv.voxels()(x, y, z) = id;
        }
    const auto colour = field<std::vector<double>>(mask, "colour", mask_file);
    const auto threshold = field<std::vector<double>>(mask, "threshold_range", mask_file);
    LabelInfo info{id, label_name, {}};
    for (int c = 0; c < 3; ++c) info.color[static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(std::lround(255 * colour.at(static_cast<std::size_t>(c))));
    lv.set_info(info);
    desc << " Label " << id << " '" << label_name << "' = InVesalius mask " << mask_index << " ('"
         << field<std::string>(mask, "name", mask_file) << "', threshold " << threshold.at(0) << ".." << threshold.at(1)
         << " HU)" << (id > 1 ? ", painted over the labels before it." : ".");
  }
  if (!labels.empty()) d.labels = std::move(lv);
  d.description = desc.str();
  io::save_dataset(d, out.string());
  report(out);
  return 0;
}

int import_itk_kmeans(const fs::path& t1, const fs::path& seg, const fs::path& out) {
  Dataset d;
  d.name = "itk-kmeans-t1";
  d.attributes.add("T1", io::read_nifti(t1.string()).to_float());
  LabelVolume labels = io::read_labels(seg.string());
  for (Label id : labels.present_ids())
    if (!labels.info(id)) labels.set_info({id, "k-means class " + std::to_string(id), default_label_color(id)});
  d.labels = std::move(labels);
  d.description = "ITK example data (Debian insighttoolkit5-examples): real T1-weighted MRI " + file_name(t1) +
                  " with ITK's preliminary k-means segmentation " + file_name(seg) + " (6 classes; class 1 is the background).";
  io::save_dataset(d, out.string());
  report(out);
  return 0;
}

void link_or_copy(const fs::path& source, const fs::path& target, bool copy) {
  std::error_code ec;
  fs::remove(target, ec);
  if (copy) {
    fs::copy_file(source, target, fs::copy_options::overwrite_existing);
    fs::permissions(target, fs::perms::owner_write, fs::perm_options::add);  // source may be read-only
  } else
    fs::create_symlink(fs::absolute(source), target);
}

int import_levitus(const fs::path& file, const fs::path& out, const std::vector<std::string>& variables) {
  fs::create_directories(out);
  // A link, not a copy: the Debian package keeps the file, and it is 10 MB.
  link_or_copy(file, out / file.filename(), false);
  ordered attrs = ordered::array();
  for (const auto& v : variables) attrs.push_back({{"name", v}, {"file", file.filename().string()}, {"variable", v}});
  write_manifest(out, {{"mvtf_dataset", 1},
                       {"name", out.filename().string()},
                       {"description", "netCDF " + file_name(file) + " (Debian ferret-datasets): Levitus 1994 world ocean "
                                       "annual climatology on a 1-degree grid; land is NaN."},
                       {"attributes", attrs}});
  report(out);
  return 0;
}

int import_f3(const fs::path& file, const fs::path& out) {
  fs::create_directories(out);
  link_or_copy(file, out / file.filename(), true);
  write_manifest(out, {{"mvtf_dataset", 1},
                       {"name", out.filename().string()},
                       {"description", "Crop of the F3 Netherlands 3D seismic survey (dGB Earth Sciences, CC BY-SA 3.0), "
                                       "the test cube of equinor/segyio."},
                       {"attributes", ordered::array({{{"name", "amplitude"}, {"file", file.filename().string()}}})}});
  report(out);
  return 0;
}

int import_colin27(const fs::path& templates, const fs::path& out) {
  fs::create_directories(out);
  // Copies of the files as shipped, so that the dataset reads them the way a user's would.
  for (const char* f : {"ch2.nii.gz", "aal.nii.gz", "aal.nii.txt", "aal.nii.lut"})
    link_or_copy(templates / f, out / f, true);
  write_manifest(out, {{"mvtf_dataset", 1},
                       {"name", "colin27"},
                       {"description", "MRIcron templates (Debian mricron-data): the Colin27 single-subject T1 (ch2, MNI "
                                       "space, 1 mm) with the AAL atlas of 116 regions drawn on it (Tzourio-Mazoyer 2002)."},
                       {"attributes", ordered::array({{{"name", "T1"}, {"file", "ch2.nii.gz"}}})},
                       {"labels", {{"file", "aal.nii.gz"}}}});
  report(out);
  return 0;
}

int usage() {
  std::cerr << "usage: mvtf_import_real invesalius OUT PROJECT_DIR [--label NAME=MASK_INDEX]...\n"
               "       mvtf_import_real itk-kmeans OUT T1.nii.gz SEGMENTATION.nii.gz\n"
               "       mvtf_import_real levitus OUT FILE.cdf VARIABLE...\n"
               "       mvtf_import_real f3 OUT FILE.sgy\n"
               "       mvtf_import_real colin27 OUT TEMPLATES_DIR\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (args.size() >= 3 && args[0] == "invesalius") {
      std::vector<std::pair<std::string, int>> labels;
      for (std::size_t i = 3; i < args.size(); ++i) {
        if (args[i] != "--label" || i + 1 >= args.size()) return usage();
        const std::string spec = args[++i];
        const auto eq = spec.find('=');
        if (eq == std::string::npos) return usage();
        labels.emplace_back(spec.substr(0, eq), std::stoi(spec.substr(eq + 1)));
      }
      return import_invesalius(args[2], args[1], labels);
    }
    if (args.size() == 4 && args[0] == "itk-kmeans") return import_itk_kmeans(args[2], args[3], args[1]);
    if (args.size() >= 4 && args[0] == "levitus")
      return import_levitus(args[2], args[1], std::vector<std::string>(args.begin() + 3, args.end()));
    if (args.size() == 3 && args[0] == "f3") return import_f3(args[2], args[1]);
    if (args.size() == 3 && args[0] == "colin27") return import_colin27(args[2], args[1]);
    return usage();
  } catch (const std::exception& e) {
    std::cerr << "mvtf_import_real: " << e.what() << "\n";
    return 1;
  }
}
