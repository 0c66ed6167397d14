// DICOM series through GDCM (layout and rules in dicom.hpp). Two passes over the files: the
// headers first (up to the pixel data), so that order, geometry and consistency are known
// and every error is raised before the volume is allocated; then each file's pixels are
// decoded straight into their slice of the volume.
#include "mvtf/io/dicom.hpp"


#include <gdcmImageHelper.h>
#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmScanner.h>
#include <gdcmTrace.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <sstream>

#include "mvtf/io/abort_guard.hpp"
#include "mvtf/io/bytes_io.hpp"
#include "mvtf/io/read_guard.hpp"

namespace mvtf::io {

namespace {

namespace fs = std::filesystem;

const gdcm::Tag kSeriesUid(0x0020, 0x000e), kModality(0x0008, 0x0060), kDescription(0x0008, 0x103e);
const gdcm::Tag kPixelData(0x7fe0, 0x0010);

// A folder with more files than this is not one series (a whole PACS export, a home folder).
constexpr std::size_t kMaxFiles = 200000;

// GDCM reports through its own streams; mvtf says what went wrong in its errors instead.
void quiet_gdcm() {
  static const bool once = [] {
    gdcm::Trace::SetDebug(false);
    gdcm::Trace::SetWarning(false);
    gdcm::Trace::SetError(false);
    return true;
  }();
  (void)once;
}

std::string trimmed(const char* s) {
  std::string t = s ? s : "";
  while (!t.empty() && (t.back() == ' ' || t.back() == '\0')) t.pop_back();
  const auto b = t.find_first_not_of(' ');
  return b == std::string::npos ? std::string() : t.substr(b);
}

std::string mm(double x) {
  std::ostringstream s;
  s.precision(4);
  s << x;
  return s.str();
}

// What one file's header says, enough to order and check the series.
struct SliceHeader {
  std::string file;
  std::array<unsigned, 3> dims{};
  gdcm::PixelFormat format;
  std::array<double, 3> origin{}, spacing{};
  std::array<double, 6> cosines{};
  double slope = 1, intercept = 0;
  double position = 0;  // along the slice normal
};

// The most one GDCM allocation may take while reading `file`'s header: no value before the
// pixel data can be longer than the file (a claimed length beyond it is GDCM's CVE-2026-3650).
std::size_t header_allocation_limit(const std::string& file) {
  std::error_code ec;
  const auto size = fs::file_size(file, ec);
  return (ec ? 0 : static_cast<std::size_t>(size)) + (std::size_t{1} << 20);
}

// GDCM's ImageHelper reads an RT Dose's frame spacing from its Number of Frames without
// checking that it is there (an assertion fails: pydicom's rtdose_1frame.dcm).
void check_frames(const gdcm::DataSet& ds, const std::string& file) {
  if (ds.FindDataElement(gdcm::Tag(0x3004, 0x000c)) && !ds.FindDataElement(gdcm::Tag(0x0028, 0x0008)))
    throw FormatError("has a Grid Frame Offset Vector (3004,000C) but no Number of Frames (0028,0008)", file,
                      "NumberOfFrames");
}

SliceHeader read_header(const std::string& file) {
  SliceHeader h;
  h.file = file;
  std::vector<unsigned> dims;
  std::vector<double> origin, cosines, spacing, rescale;
  contain_abort(
      [&] {
        gdcm::Reader reader;
        reader.SetFileName(file.c_str());
        if (!reader.ReadUpToTag(kPixelData)) throw FormatError("not a DICOM file GDCM can read", file, "header");
        const gdcm::File& f = reader.GetFile();
        check_frames(f.GetDataSet(), file);
        dims = gdcm::ImageHelper::GetDimensionsValue(f);
        h.format = gdcm::ImageHelper::GetPixelFormatValue(f);
        origin = gdcm::ImageHelper::GetOriginValue(f);
        cosines = gdcm::ImageHelper::GetDirectionCosinesValue(f);
        spacing = gdcm::ImageHelper::GetSpacingValue(f);
        rescale = gdcm::ImageHelper::GetRescaleInterceptSlopeValue(f);
      },
      "GDCM cannot read its header", file, "header", header_allocation_limit(file));
  for (std::size_t a = 0; a < 3; ++a) h.dims[a] = a < dims.size() ? dims[a] : 1;
  if (h.dims[0] == 0 || h.dims[1] == 0) throw FormatError("has no Rows or Columns", file, "dims");
  if (h.format.GetSamplesPerPixel() != 1)
    throw FormatError("has " + std::to_string(h.format.GetSamplesPerPixel()) +
                          " samples per pixel (a colour image); mvtf reads grey-level volumes",
                      file, "SamplesPerPixel");
  for (std::size_t a = 0; a < 3; ++a) {
    h.origin[a] = a < origin.size() ? origin[a] : 0;
    h.spacing[a] = a < spacing.size() && spacing[a] > 0 ? spacing[a] : 1;
  }
  for (std::size_t k = 0; k < 6; ++k) h.cosines[k] = k < cosines.size() ? cosines[k] : (k == 0 || k == 4 ? 1 : 0);
  if (rescale.size() == 2) {
    h.intercept = rescale[0];
    h.slope = rescale[1] != 0 ? rescale[1] : 1;
  }
  return h;
}

Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }

DType dtype_of_format(const gdcm::PixelFormat& p, const std::string& file) {
  switch (p.GetScalarType()) {
    case gdcm::PixelFormat::UINT8: return DType::u8;
    case gdcm::PixelFormat::INT8: return DType::i8;
    case gdcm::PixelFormat::UINT12:
    case gdcm::PixelFormat::UINT16: return DType::u16;
    case gdcm::PixelFormat::INT12:
    case gdcm::PixelFormat::INT16: return DType::i16;
    case gdcm::PixelFormat::UINT32: return DType::u32;
    case gdcm::PixelFormat::INT32: return DType::i32;
    case gdcm::PixelFormat::FLOAT32: return DType::f32;
    case gdcm::PixelFormat::FLOAT64: return DType::f64;
    default: break;
  }
  throw FormatError(std::string("pixels of type ") + p.GetScalarTypeAsString() + " are not supported", file,
                    "BitsAllocated");
}

// Stored values keep only BitsStored bits (the rest may hold overlays); signed ones are
// sign-extended from the top stored bit.
template <class T>
void keep_stored_bits(std::span<std::byte> bytes, unsigned stored, bool is_signed) {
  using U = std::make_unsigned_t<T>;
  const U mask = static_cast<U>((U{1} << stored) - 1);
  const U sign = static_cast<U>(U{1} << (stored - 1));
  for (std::size_t i = 0; i + sizeof(T) <= bytes.size(); i += sizeof(T)) {
    U u;
    std::memcpy(&u, bytes.data() + i, sizeof u);
    u &= mask;
    if (is_signed && (u & sign)) u = static_cast<U>(u | static_cast<U>(~mask));
    std::memcpy(bytes.data() + i, &u, sizeof u);
  }
}

void decode_into(const SliceHeader& h, std::span<std::byte> out) {
  bool big_endian = false;
  contain_abort(
      [&] {
        gdcm::ImageReader reader;
        reader.SetFileName(h.file.c_str());
        if (!reader.Read()) throw FormatError("GDCM cannot decode its pixel data", h.file, "PixelData");
        const gdcm::Image& image = reader.GetImage();
        if (image.GetBufferLength() != out.size())
          throw FormatError("pixel data holds " + std::to_string(image.GetBufferLength()) +
                                " bytes, Rows, Columns and BitsAllocated need " + std::to_string(out.size()),
                            h.file, "PixelData");
        if (!image.GetBuffer(reinterpret_cast<char*>(out.data())))
          throw FormatError("GDCM cannot decode its pixel data (transfer syntax " +
                                std::string(gdcm::TransferSyntax::GetTSString(image.GetTransferSyntax())) + ")",
                            h.file, "PixelData");
        big_endian = image.GetTransferSyntax() == gdcm::TransferSyntax::ExplicitVRBigEndian;
      },
      // The pixel data (no longer than the file) and the decoded image, each perhaps twice.
      "GDCM cannot decode its pixel data", h.file, "PixelData",
      2 * (header_allocation_limit(h.file) + out.size()) + (std::size_t{64} << 20));
  const unsigned stored = h.format.GetBitsStored(), allocated = h.format.GetBitsAllocated();
  // GDCM byte-swaps Explicit VR Big Endian pixel data in 16-bit units whatever BitsAllocated
  // is: a 32-bit value comes back with its two halves exchanged (pydicom's rtdose_expb.dcm
  // read 1249000 as 250085395).
  if (big_endian && allocated == 32)
    for (std::size_t i = 0; i + 4 <= out.size(); i += 4) {
      std::swap(out[i], out[i + 2]);
      std::swap(out[i + 1], out[i + 3]);
    }
  const bool is_signed = h.format.GetPixelRepresentation() == 1;
  if (stored > 0 && stored < allocated) {
    if (allocated == 16) keep_stored_bits<std::int16_t>(out, stored, is_signed);
    else if (allocated == 32) keep_stored_bits<std::int32_t>(out, stored, is_signed);
  }
}

// What makes slice `s` unfit to stack on `first` ("" when nothing does).
std::string mismatch(const SliceHeader& s, const SliceHeader& first) {
  if (s.dims[0] != first.dims[0] || s.dims[1] != first.dims[1]) return "size";
  if (dtype_of_format(s.format, s.file) != dtype_of_format(first.format, first.file) ||
      s.format.GetBitsStored() != first.format.GetBitsStored())
    return "pixel type";
  for (std::size_t a = 0; a < 2; ++a)
    if (std::abs(s.spacing[a] - first.spacing[a]) > 1e-4 * first.spacing[a]) return "pixel spacing";
  for (std::size_t k = 0; k < 6; ++k)
    if (std::abs(s.cosines[k] - first.cosines[k]) > 1e-4) return "orientation";
  return "";
}

std::string describe(const DicomSeries& s) {
  std::string d = s.uid;
  if (!s.modality.empty() || !s.description.empty())
    d += " (" + s.modality + (s.modality.empty() || s.description.empty() ? "" : " ") + s.description + ")";
  return d + ", " + std::to_string(s.files.size()) + " file" + (s.files.size() == 1 ? "" : "s");
}

// What one file says of its series; nothing when it is no DICOM file GDCM can parse.
struct SeriesTags {
  std::string uid, modality, description;
};
std::optional<SeriesTags> scan_series_tags(const std::string& file) {
  std::optional<SeriesTags> tags;
  // The scanner lives inside the contained call: after an abort it is left, not destroyed.
  contain_abort(
      [&] {
        gdcm::Scanner scanner;
        scanner.AddTag(kSeriesUid);
        scanner.AddTag(kModality);
        scanner.AddTag(kDescription);
        scanner.Scan({file});
        if (!scanner.IsKey(file.c_str())) return;
        const auto& m = scanner.GetMapping(file.c_str());
        const auto uid = m.find(kSeriesUid);
        if (uid == m.end()) return;
        tags.emplace();
        tags->uid = trimmed(uid->second);
        if (auto v = m.find(kModality); v != m.end()) tags->modality = trimmed(v->second);
        if (auto v = m.find(kDescription); v != m.end()) tags->description = trimmed(v->second);
      },
      "GDCM cannot scan it for its series", file, "series", header_allocation_limit(file));
  return tags;
}

// The image series among `files` (sorted), by UID. In a folder, a file GDCM fails on is
// left out as any other file that is not DICOM; a file opened on its own says why.
std::vector<DicomSeries> group_series(const gdcm::Directory::FilenamesType& files) {
  std::map<std::string, DicomSeries> by_uid;
  for (const std::string& file : files) {
    std::optional<SeriesTags> tags;
    try {
      tags = scan_series_tags(file);
    } catch (const FormatError&) {
      if (files.size() == 1) throw;
    }
    if (!tags || tags->uid.empty()) continue;
    DicomSeries& s = by_uid[tags->uid];
    if (s.uid.empty()) {
      s.uid = tags->uid;
      s.modality = tags->modality;
      s.description = tags->description;
    }
    s.files.push_back(file);
  }
  std::vector<DicomSeries> out;
  for (auto& [uid, s] : by_uid) out.push_back(std::move(s));
  return out;
}

// The regular files in `folder` (and below it when `recursive`), sorted, DICOMDIR left out;
// each passes the read guard.
gdcm::Directory::FilenamesType list_files(const fs::path& folder, bool recursive) {
  gdcm::Directory::FilenamesType files;
  std::error_code ec;
  const auto take = [&](const fs::directory_entry& e) {
    if (!e.is_regular_file(ec) || e.path().filename() == "DICOMDIR") return;
    if (files.size() == kMaxFiles)
      throw ArgumentError("holds more than " + std::to_string(kMaxFiles) + " files; point at one series' folder",
                          folder.string(), "series");
    ReadGuard::check(e.path().string());
    files.push_back(e.path().string());
  };
  const auto options = fs::directory_options::skip_permission_denied;
  if (recursive)
    for (fs::recursive_directory_iterator it(folder, options, ec), end; !ec && it != end; it.increment(ec)) take(*it);
  else
    for (fs::directory_iterator it(folder, options, ec), end; !ec && it != end; it.increment(ec)) take(*it);
  if (ec) throw IoError("cannot list the folder: " + ec.message(), folder.string());
  std::sort(files.begin(), files.end());
  return files;
}

DicomSeries choose_series(const std::string& folder, const std::string& uid) {
  std::vector<DicomSeries> all = scan_dicom_folder(folder);
  if (all.empty()) throw FormatError("holds no DICOM images", folder, "series");
  if (!uid.empty()) {
    for (auto& s : all)
      if (s.uid == uid) return std::move(s);
    std::string have;
    for (const auto& s : all) have += (have.empty() ? "" : "; ") + describe(s);
    throw ArgumentError("no series " + uid + " here (have: " + have + ")", folder, "series");
  }
  if (all.size() == 1) return std::move(all[0]);
  std::string list;
  for (const auto& s : all) list += (list.empty() ? "" : "; ") + describe(s);
  throw ArgumentError("holds " + std::to_string(all.size()) +
                          " series; open one of a series' files, or name its UID (the manifest's \"series\"): " +
                          list,
                      folder, "series");
}

}  // namespace

std::vector<DicomSeries> scan_dicom_folder(const std::string& folder) {
  quiet_gdcm();
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw IoError("not a folder", folder);
  return group_series(list_files(folder, true));
}

DicomVolume read_dicom(const std::string& path, const std::string& series_uid) {
  quiet_gdcm();
  std::error_code ec;
  DicomVolume result;
  DicomSeries& series = result.series;
  if (fs::is_directory(path, ec)) {
    series = choose_series(path, series_uid);
  } else {
    const auto own = group_series({path});
    if (!own.empty()) series = own.front();
    series.files = {path};
    // A multi-frame file is a volume of its own; one slice stands for its series, as in
    // ITK-SNAP and Slicer: the files beside it with its SeriesInstanceUID (its folder only).
    if (!series.uid.empty() && read_header(path).dims[2] == 1) {
      const fs::path folder = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
      for (auto& s : group_series(list_files(folder, false)))
        if (s.uid == series.uid) series.files = std::move(s.files);
    }
  }

  std::vector<SliceHeader> slices;
  for (const auto& f : series.files) slices.push_back(read_header(f));
  const SliceHeader& first = slices.front();
  const Vec3 row{first.cosines[0], first.cosines[1], first.cosines[2]};
  const Vec3 col{first.cosines[3], first.cosines[4], first.cosines[5]};
  const Vec3 normal = cross(row, col);
  if (norm(normal) < 0.5) throw FormatError("ImageOrientationPatient is degenerate", first.file, "ImageOrientationPatient");
  const DType dtype = dtype_of_format(first.format, first.file);
  bool same_rescale = true;
  for (auto& s : slices) {
    const std::string why = mismatch(s, first);
    if (!why.empty())
      throw FormatError("differs in " + why + " from " + detail::file_name(first.file) + " of the same series", s.file, why);
    if (slices.size() > 1 && s.dims[2] != 1)
      throw FormatError("is a multi-frame file in a series of several files; open it on its own", s.file,
                        "NumberOfFrames");
    s.position = dot({s.origin[0], s.origin[1], s.origin[2]}, normal);
    same_rescale = same_rescale && s.slope == first.slope && s.intercept == first.intercept;
  }
  std::stable_sort(slices.begin(), slices.end(), [](const SliceHeader& a, const SliceHeader& b) {
    return a.position < b.position;
  });

  AnyVolume& v = result.volume;
  v.grid.dims = {static_cast<std::int64_t>(first.dims[0]), static_cast<std::int64_t>(first.dims[1]),
                 static_cast<std::int64_t>(slices.size() > 1 ? slices.size() : first.dims[2])};
  const SliceHeader& lo = slices.front();
  v.grid.origin = {lo.origin[0], lo.origin[1], lo.origin[2]};
  // PixelSpacing is (row spacing, column spacing): x steps along a row by the second.
  v.grid.spacing = {lo.spacing[0], lo.spacing[1], lo.spacing[2]};
  Vec3 axis2 = normal;
  if (slices.size() > 1) {
    // A missing file makes one step a multiple of the others: judge every step against the
    // smallest, and name the file after the step that strays most.
    const double extent = slices.back().position - lo.position;
    double smallest = extent;
    for (std::size_t k = 1; k < slices.size(); ++k) {
      const double step = slices[k].position - slices[k - 1].position;
      if (step < 1e-6 * std::max(extent, 1.0))
        throw FormatError("is at the same position as " + detail::file_name(slices[k - 1].file) +
                              " (several echoes, phases or time points in one series?)",
                          slices[k].file, "ImagePositionPatient");
      smallest = std::min(smallest, step);
    }
    std::size_t worst = 0;
    double worst_error = 0;
    for (std::size_t k = 1; k < slices.size(); ++k) {
      const double error = slices[k].position - slices[k - 1].position - smallest;
      if (error > worst_error) worst = k, worst_error = error;
    }
    if (worst_error > 0.01 * smallest)
      throw FormatError("lies " + mm(slices[worst].position - slices[worst - 1].position) + " mm from " +
                            detail::file_name(slices[worst - 1].file) + " where the series steps by " + mm(smallest) +
                            " mm (a missing file?)",
                        slices[worst].file, "ImagePositionPatient");
    const SliceHeader& hi = slices.back();
    const Vec3 span{hi.origin[0] - lo.origin[0], hi.origin[1] - lo.origin[1], hi.origin[2] - lo.origin[2]};
    const double length = norm(span);
    v.grid.spacing[2] = length / static_cast<double>(slices.size() - 1);
    axis2 = {span[0] / length, span[1] / length, span[2] / length};
  }
  for (std::size_t r = 0; r < 3; ++r) {
    v.grid.direction[r][0] = row[r];
    v.grid.direction[r][1] = col[r];
    v.grid.direction[r][2] = axis2[r];
  }
  v.grid.frame = WorldFrame::lps;
  v.dtype = dtype;
  v.components = 1;
  const std::size_t elem = dtype_size(dtype);
  const std::uint64_t total = checked_byte_count(v.grid.dims, 1, elem, path, "dims", sizeof(float));
  v.bytes.resize(static_cast<std::size_t>(total));
  const std::size_t per_file = static_cast<std::size_t>(total) / slices.size();
  for (std::size_t k = 0; k < slices.size(); ++k)
    decode_into(slices[k], std::span<std::byte>(v.bytes).subspan(k * per_file, per_file));
  if (same_rescale) {
    v.slope = first.slope;
    v.intercept = first.intercept;
  } else {
    // Each slice its own rescale (PET, some MR): one float volume of physical values.
    AnyVolume f;
    f.grid = v.grid;
    f.dtype = DType::f32;
    f.bytes.resize(static_cast<std::size_t>(v.voxel_count()) * sizeof(float));
    float* out = f.as<float>();
    const std::size_t per_slice = per_file / elem;
    dispatch(v.dtype, [&](auto tag) {
      using T = decltype(tag);
      const T* in = v.as<T>();
      for (std::size_t k = 0; k < slices.size(); ++k)
        for (std::size_t i = k * per_slice; i < (k + 1) * per_slice; ++i)
          out[i] = static_cast<float>(static_cast<double>(in[i]) * slices[k].slope + slices[k].intercept);
    });
    v = std::move(f);
  }
  if (!series.modality.empty()) v.component_names = {series.modality};
  return result;
}

}  // namespace mvtf::io
