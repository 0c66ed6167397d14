// Label volumes as segmentations the common tools open.
//
// NRRD (.seg.nrrd, .nrrd, .nhdr): a 3D label map (uint8 when every id fits, else uint16)
// carrying 3D Slicer's segmentation metadata (vtkMRMLSegmentationStorageNode, Slicer >= 4.11
// "shared labelmap" layout): Segmentation_* keys and, per segment k = 0, 1, ...,
// Segment<k>_ID, _Name, _Color ("r g b" in 0..1), _LabelValue, _Layer (0: one layer) and
// _Extent (the segment's IJK bounding box "i0 i1 j0 j1 k0 k1"). Slicer loads it as a
// segmentation with these names and colours.
//
// NIfTI (.nii, .nii.gz), MetaImage (.mha, .mhd) and VTK image data (.vti, for ParaView: one
// point-data array "labels"): the label map plus an ITK-SNAP label description file (PATH without its extension + ".label.txt"), one line per label:
//     IDX   -R-  -G-  -B-  -A--  VIS MSH  LABEL
//       1   255    0    0     1   1   1   "tumour"
// Id 0 is the background in both (Slicer has no segment for it, ITK-SNAP calls it "Clear
// Label"); read_labels returns no info for it.
//
// Atlases in MRIcron's layout (its templates: AAL, JHU, AICHA, Brodmann) are read too, when
// no ITK-SNAP file is there: names from the text file named like the map with its last
// extension replaced by ".txt" (aal.nii.gz -> aal.nii.txt), one "ID NAME [CODE]" per line,
// and colours from the ".lut" beside it (768 bytes: 256 reds, greens, blues, ImageJ's LUT).
// The ".txt" is guessed from the name, so a file that is not such a list is not an error:
// it is left unread.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <limits>
#include <locale>
#include <map>
#include <optional>
#include <sstream>

#include "mvtf/io/bytes_io.hpp"
#include "mvtf/io/dataset_io.hpp"
#include "mvtf/io/metaimage.hpp"
#include "mvtf/io/nifti.hpp"
#include "mvtf/io/nrrd.hpp"
#include "mvtf/io/read_guard.hpp"
#include "mvtf/io/vtk_image.hpp"

namespace mvtf::io {

namespace {

enum class LabelFormat { nrrd, nifti, metaimage, vti };

LabelFormat label_format(const std::string& path) {
  if (detail::ends_with_icase(path, ".nrrd") || detail::ends_with_icase(path, ".nhdr")) return LabelFormat::nrrd;
  if (detail::ends_with_icase(path, ".nii") || detail::ends_with_icase(path, ".nii.gz")) return LabelFormat::nifti;
  if (detail::ends_with_icase(path, ".mha") || detail::ends_with_icase(path, ".mhd")) return LabelFormat::metaimage;
  if (detail::ends_with_icase(path, ".vti")) return LabelFormat::vti;
  throw ArgumentError("labels are written as .seg.nrrd, .nrrd, .nhdr, .nii, .nii.gz, .mha, .mhd or .vti", path, "path");
}

std::string label_description_path(const std::string& path) {
  const std::size_t ext = detail::ends_with_icase(path, ".nii.gz") ? 7 : 4;
  return path.substr(0, path.size() - ext) + ".label.txt";
}

struct Segment {
  Label id;
  std::string name;
  std::array<std::uint8_t, 3> color;
  bool name_generated;
};

// Every id that has an info or occurs in the voxels, ascending, 0 excluded.
std::vector<Segment> segments_of(const LabelVolume& labels) {
  std::vector<Label> ids = labels.present_ids();
  for (const auto& i : labels.infos())
    if (i.id != 0) ids.push_back(i.id);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::vector<Segment> out;
  for (Label id : ids) {
    const LabelInfo* info = labels.info(id);
    const bool named = info && !info->name.empty();
    out.push_back({id, named ? info->name : default_label_name(id),
                   info ? info->color : default_label_color(id), !named});
  }
  return out;
}

AnyVolume label_map(const LabelVolume& labels, const std::vector<Segment>& segments) {
  Label max_id = 0;
  for (Label v : labels.voxels().values()) max_id = std::max(max_id, v);
  for (const auto& s : segments) max_id = std::max(max_id, s.id);
  AnyVolume a;
  a.grid = labels.grid();
  const auto& v = labels.voxels().values();
  if (max_id <= 255) {
    a.dtype = DType::u8;
    a.bytes.resize(v.size());
    std::transform(v.begin(), v.end(), a.bytes.begin(), [](Label l) { return static_cast<std::byte>(l); });
  } else {
    a.dtype = DType::u16;
    a.bytes.resize(v.size() * sizeof(Label));
    std::memcpy(a.bytes.data(), v.data(), a.bytes.size());
  }
  return a;
}

std::string color01(const std::array<std::uint8_t, 3>& c) {
  std::string s;
  for (int i = 0; i < 3; ++i) {
    char buf[32];
    auto r = std::to_chars(buf, buf + sizeof buf, c[static_cast<std::size_t>(i)] / 255.0, std::chars_format::general, 6);
    if (i) s += ' ';
    s.append(buf, r.ptr);
  }
  return s;
}

void write_slicer_nrrd(const std::string& path, const LabelVolume& labels, const std::vector<Segment>& segments) {
  const Grid& g = labels.grid();
  const auto max_id = segments.empty() ? 0 : segments.back().id;
  // IJK bounding box per id, one pass over the voxels.
  std::vector<std::array<std::int64_t, 6>> box(static_cast<std::size_t>(max_id) + 1,
                                               {INT64_MAX, -1, INT64_MAX, -1, INT64_MAX, -1});
  const auto& v = labels.voxels();
  for (std::int64_t z = 0; z < g.dims[2]; ++z)
    for (std::int64_t y = 0; y < g.dims[1]; ++y)
      for (std::int64_t x = 0; x < g.dims[0]; ++x) {
        const Label l = v(x, y, z);
        if (l == 0 || l > max_id) continue;
        auto& b = box[l];
        b = {std::min(b[0], x), std::max(b[1], x), std::min(b[2], y), std::max(b[3], y), std::min(b[4], z),
             std::max(b[5], z)};
      }
  NrrdWriteOptions opt;
  opt.space = "left-posterior-superior";  // 3D Slicer places a segmentation in a named space
  opt.key_values["Segmentation_MasterRepresentation"] = "Binary labelmap";
  opt.key_values["Segmentation_ContainedRepresentationNames"] = "Binary labelmap|";
  opt.key_values["Segmentation_ReferenceImageExtentOffset"] = "0 0 0";
  for (std::size_t k = 0; k < segments.size(); ++k) {
    const Segment& s = segments[k];
    const std::string p = "Segment" + std::to_string(k) + "_";
    const auto& b = box[s.id];
    const std::string extent = b[1] < 0 ? "0 -1 0 -1 0 -1"  // Slicer's empty extent
                                        : std::to_string(b[0]) + " " + std::to_string(b[1]) + " " +
                                              std::to_string(b[2]) + " " + std::to_string(b[3]) + " " +
                                              std::to_string(b[4]) + " " + std::to_string(b[5]);
    opt.key_values[p + "ID"] = "Segment_" + std::to_string(s.id);
    opt.key_values[p + "Name"] = s.name;
    opt.key_values[p + "NameAutoGenerated"] = s.name_generated ? "1" : "0";
    opt.key_values[p + "Color"] = color01(s.color);
    opt.key_values[p + "ColorAutoGenerated"] = "0";
    opt.key_values[p + "LabelValue"] = std::to_string(s.id);
    opt.key_values[p + "Layer"] = "0";
    opt.key_values[p + "Extent"] = extent;
  }
  write_nrrd(path, label_map(labels, segments), opt);
}

void write_itksnap(const std::string& path, LabelFormat fmt, const LabelVolume& labels,
                   const std::vector<Segment>& segments) {
  for (const auto& s : segments)
    if (s.name.find_first_of("\"\n\r") != std::string::npos)
      throw ArgumentError("label " + std::to_string(s.id) + " name has a quote or line break, which ITK-SNAP label files cannot carry",
                          path, "name");
  if (fmt == LabelFormat::metaimage) {
    write_metaimage(path, label_map(labels, segments));
  } else if (fmt == LabelFormat::vti) {
    AnyVolume map = label_map(labels, segments);
    map.component_names = {"labels"};
    write_vti(path, map);
  } else {
    write_nifti(path, label_map(labels, segments));
  }
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out << "################################################\n"
         "# ITK-SnAP Label Description File\n"
         "# File format: \n"
         "# IDX   -R-  -G-  -B-  -A--  VIS MSH  LABEL\n"
         "# Fields: \n"
         "#    IDX:   Zero-based index \n"
         "#    -R-:   Red color component (0..255)\n"
         "#    -G-:   Green color component (0..255)\n"
         "#    -B-:   Blue color component (0..255)\n"
         "#    -A-:   Label transparency (0.00 .. 1.00)\n"
         "#    VIS:   Label visibility (0 or 1)\n"
         "#    IDX:   Label mesh visibility (0 or 1)\n"
         "#  LABEL:   Label description \n"
         "################################################\n";
  auto line = [&](int id, int r, int g, int b, int a, int vis, const std::string& name) {
    out << std::setw(5) << id << std::setw(6) << r << std::setw(5) << g << std::setw(5) << b << std::setw(9) << a
        << std::setw(3) << vis << std::setw(3) << vis << "    \"" << name << "\"\n";
  };
  line(0, 0, 0, 0, 0, 0, "Clear Label");
  for (const auto& s : segments) line(s.id, s.color[0], s.color[1], s.color[2], 1, 1, s.name);
  const std::string desc = label_description_path(path);
  WriteGuard::check(desc);
  std::ofstream f(desc, std::ios::binary);
  f << out.str();
  f.close();
  if (!f) throw IoError("cannot write the label description file", desc);
}

Volume<Label> label_voxels(const AnyVolume& a, const std::string& path) {
  Volume<Label> v(a.grid);
  const bool scaled = a.slope != 1.0 || a.intercept != 0.0;
  dispatch(a.dtype, [&](auto tag) {
    using T = decltype(tag);
    const T* src = a.as<T>();
    for (std::int64_t i = 0; i < v.size(); ++i) {
      const double x = scaled ? static_cast<double>(src[i]) * a.slope + a.intercept : static_cast<double>(src[i]);
      if (!(x >= 0 && x <= 65535) || x != std::floor(x))
        throw FormatError("voxel " + std::to_string(i) + " holds " + std::to_string(x) + ", not a label id 0-65535", path,
                          "data");
      v[i] = static_cast<Label>(x);
    }
  });
  return v;
}

void read_slicer_segments(LabelVolume& labels, const std::map<std::string, std::string>& kv, const std::string& path) {
  auto get = [&](const std::string& k) -> const std::string* {
    auto it = kv.find(k);
    return it == kv.end() ? nullptr : &it->second;
  };
  // Slicer's own reader walks Segment0_ID, Segment1_ID, ... until one is missing.
  for (int k = 0; get("Segment" + std::to_string(k) + "_ID"); ++k) {
    const std::string p = "Segment" + std::to_string(k) + "_";
    if (const auto* layer = get(p + "Layer"); layer && detail::parse_int(*layer) != 0)
      throw FormatError("segment " + std::to_string(k) + " is in layer " + *layer + "; this file has one layer", path,
                        p + "Layer");
    Label id = 1;  // Slicer's default label value
    if (const auto* lv = get(p + "LabelValue")) {
      const auto v = detail::parse_int(*lv);
      if (!v || *v < 1 || *v > 65535) throw FormatError("\"" + *lv + "\" is not a label id 1-65535", path, p + "LabelValue");
      id = static_cast<Label>(*v);
    }
    if (labels.info(id))
      throw FormatError("label value " + std::to_string(id) + " belongs to two segments", path, p + "LabelValue");
    LabelInfo info;
    info.id = id;
    const auto* name = get(p + "Name");
    info.name = name ? *name : *get(p + "ID");
    info.color = default_label_color(id);
    if (const auto* c = get(p + "Color")) {
      const auto w = detail::split_ws(*c);
      if (w.size() != 3) throw FormatError("\"" + *c + "\" is not three numbers r g b", path, p + "Color");
      for (std::size_t i = 0; i < 3; ++i) {
        double x;
        auto r = std::from_chars(w[i].data(), w[i].data() + w[i].size(), x);
        if (r.ec != std::errc() || r.ptr != w[i].data() + w[i].size() || !(x >= 0 && x <= 1))
          throw FormatError("\"" + *c + "\" is not three numbers in 0..1", path, p + "Color");
        info.color[i] = static_cast<std::uint8_t>(std::lround(x * 255));
      }
    }
    labels.set_info(std::move(info));
  }
}

void read_itksnap(LabelVolume& labels, const std::string& desc) {
  ReadGuard::check(desc);
  std::ifstream f(desc, std::ios::binary);
  if (!f) throw IoError("cannot open the label description file", desc);
  std::string text;
  int line_no = 0;
  while (std::getline(f, text)) {
    ++line_no;
    const auto w = detail::split_ws(text);
    if (w.empty() || w[0][0] == '#') continue;
    const std::string field = "line " + std::to_string(line_no);
    if (w.size() < 7) throw FormatError("expected IDX R G B A VIS MSH \"LABEL\"", desc, field);
    int v[4];
    for (std::size_t i = 0; i < 4; ++i) {
      const auto x = detail::parse_int(w[i]);
      const std::int64_t hi = i == 0 ? 65535 : 255;
      if (!x || *x < 0 || *x > hi) throw FormatError("\"" + w[i] + "\" is not a number 0-" + std::to_string(hi), desc, field);
      v[i] = static_cast<int>(*x);
    }
    if (v[0] == 0) continue;  // "Clear Label", the background
    const auto q0 = text.find('"'), q1 = text.rfind('"');
    LabelInfo info;
    info.id = static_cast<Label>(v[0]);
    info.name = q0 != std::string::npos && q1 > q0 ? text.substr(q0 + 1, q1 - q0 - 1) : std::string();
    info.color = {static_cast<std::uint8_t>(v[1]), static_cast<std::uint8_t>(v[2]), static_cast<std::uint8_t>(v[3])};
    labels.set_info(std::move(info));
  }
}

// aal.nii.gz -> aal.nii + ext; seg.mha -> seg + ext.
std::string mricron_sidecar(const std::string& path, const char* ext) {
  const std::size_t dot = path.find_last_of('.');
  return path.substr(0, dot) + ext;
}

// The names of an MRIcron label list, or nothing when a line is not "ID NAME ...". Lines are
// tab-separated in some (JHU) and space-separated in others (AAL); CRLF ends them all.
std::optional<std::map<Label, std::string>> read_mricron_names(const std::string& txt) {
  ReadGuard::check(txt);
  std::ifstream f(txt, std::ios::binary);
  if (!f) return std::nullopt;
  std::map<Label, std::string> names;
  std::string text;
  while (std::getline(f, text)) {
    if (!text.empty() && text.back() == '\r') text.pop_back();
    std::vector<std::string> w;
    if (text.find('\t') != std::string::npos) {
      std::stringstream ss(text);
      for (std::string field; std::getline(ss, field, '\t');)
        if (const std::string t = detail::trim(field); !t.empty()) w.push_back(t);
    } else {
      w = detail::split_ws(text);
    }
    if (w.empty()) continue;
    const auto id = detail::parse_int(w[0]);
    if (w.size() < 2 || !id || *id < 0 || *id > 65535) return std::nullopt;
    if (*id != 0) names[static_cast<Label>(*id)] = w[1];
  }
  return names;
}

void read_mricron(LabelVolume& labels, const std::string& path) {
  const std::string txt = mricron_sidecar(path, ".txt"), lut = mricron_sidecar(path, ".lut");
  if (!std::filesystem::exists(txt)) return;
  const auto names = read_mricron_names(txt);
  if (!names) return;
  std::vector<std::uint8_t> rgb;
  std::error_code ec;
  if (std::filesystem::file_size(lut, ec) == 768 && !ec) {
    ReadGuard::check(lut);
    std::ifstream f(lut, std::ios::binary);
    rgb.resize(768);
    if (!f.read(reinterpret_cast<char*>(rgb.data()), 768)) rgb.clear();
  }
  for (const auto& [id, name] : *names) {
    const auto color = rgb.empty() || id > 255 ? default_label_color(id)
                                               : std::array<std::uint8_t, 3>{rgb[id], rgb[256 + id], rgb[512 + id]};
    labels.set_info({id, name, color});
  }
}

}  // namespace

void write_labels(const std::string& path, const LabelVolume& labels) {
  const LabelFormat fmt = label_format(path);
  const auto segments = segments_of(labels);
  if (fmt == LabelFormat::nrrd) write_slicer_nrrd(path, labels, segments);
  else write_itksnap(path, fmt, labels, segments);
}

LabelVolume read_labels(const std::string& path) {
  const LabelFormat fmt = label_format(path);
  AnyVolume a;
  std::map<std::string, std::string> kv;
  if (fmt == LabelFormat::nrrd) {
    NrrdFile nf = read_nrrd_file(path);
    a = std::move(nf.volume);
    kv = std::move(nf.key_values);
  } else if (fmt == LabelFormat::metaimage) {
    a = read_metaimage(path);
  } else if (fmt == LabelFormat::vti) {
    // The array named "labels" (what write_labels writes), else the file's only array.
    const VtkImageInfo info = read_vti_info(path);
    const bool named = std::any_of(info.arrays.begin(), info.arrays.end(), [](const auto& x) { return x.name == "labels"; });
    if (!named && info.arrays.size() > 1)
      throw FormatError("has " + std::to_string(info.arrays.size()) + " arrays and none is named \"labels\"", path,
                        "DataArray");
    a = read_vti(path, named ? "labels" : info.arrays.front().name);
  } else {
    a = read_nifti(path);
  }
  if (a.components != 1)
    throw FormatError("a label map has one value per voxel, this file has " + std::to_string(a.components) +
                          " (a segmentation with overlapping layers?)",
                      path, fmt == LabelFormat::nrrd        ? "sizes"
                            : fmt == LabelFormat::nifti     ? "dim"
                            : fmt == LabelFormat::metaimage ? "ElementNumberOfChannels"
                                                            : "NumberOfComponents");
  LabelVolume labels(label_voxels(a, path));
  if (fmt == LabelFormat::nrrd) {
    read_slicer_segments(labels, kv, path);
  } else if (const std::string desc = label_description_path(path); std::filesystem::exists(desc)) {
    read_itksnap(labels, desc);
  } else {
    read_mricron(labels, path);
  }
  return labels;
}

}  // namespace mvtf::io
