// NIfTI-1 single-file images (.nii, .nii.gz), per nifti1.h of the NIfTI Data Format Working
// Group (2004, https://nifti.nimh.nih.gov/nifti-1):
//
//   0    348-byte header (sizeof_hdr = 348, possibly byte-swapped; magic "n+1\0" at 344)
//   348  4-byte extender; extender[0] != 0 -> extensions {int32 esize, int32 ecode, data}
//   vox_offset  voxels, x fastest, then y, z, t (dim[4]), u (dim[5]) ...
//
// Voxels with several values (dim[4] * dim[5] * ... > 1) are stored volume after volume;
// AnyVolume interleaves them (component fastest), so they are transposed on read and
// write. Geometry follows nibabel's choice of transform: the sform when sform_code > 0,
// else the qform (quaternion + qfac in pixdim[0]) when qform_code > 0, else pixdim alone
// ("method 1" of nifti1.h, origin 0). The world frame is NIfTI's RAS+, stored as-is: a
// Grid read from NIfTI is in RAS (WorldFrame::ras). Writing sets sform and qform (codes 1,
// scanner) from the grid in RAS: an LPS grid (DICOM, MetaImage, an LPS NRRD) is converted,
// one of unknown frame is taken to be RAS already. The header holds float32,
// so geometry and scl_slope/scl_inter round-trip exactly only where float32 represents them.
// Component names travel in a NIfTI comment extension (ecode 6) holding
// {"mvtf_component_names": [...]}; other readers skip it.
#include "mvtf/io/nifti.hpp"
#include "mvtf/core/json_limit.hpp"

#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <climits>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <vector>

#include "mvtf/io/bytes_io.hpp"
#include "mvtf/io/read_guard.hpp"

namespace mvtf::io {

namespace {

using detail::File;

// Byte offsets of the nifti_1_header fields used here.
constexpr std::size_t kSizeofHdr = 0, kDim = 40, kIntentCode = 68, kDatatype = 70, kBitpix = 72, kPixdim = 76,
                      kVoxOffset = 108, kSclSlope = 112, kSclInter = 116, kXyztUnits = 123, kDescrip = 148,
                      kQformCode = 252, kSformCode = 254, kQuatern = 256, kQoffset = 268, kSrow = 280, kMagic = 344;
constexpr std::size_t kHeaderSize = 348;
constexpr std::int32_t kEcodeComment = 6;
constexpr std::int16_t kIntentVector = 1007;
constexpr std::int16_t kXformScanner = 1;
constexpr const char* kNamesKey = "mvtf_component_names";

using detail::byteswapped;

struct Header {
  std::array<unsigned char, kHeaderSize> b{};
  bool swap = false;

  template <class T>
  T get(std::size_t off) const {
    T v;
    std::memcpy(&v, b.data() + off, sizeof v);
    if constexpr (sizeof(T) > 1)
      if (swap) return byteswapped(v);
    return v;
  }
  template <class T>
  void put(std::size_t off, T v) {
    std::memcpy(b.data() + off, &v, sizeof v);
  }
};

struct TypeCode {
  std::int16_t code;
  DType dtype;
};
constexpr TypeCode kTypes[] = {{2, DType::u8},    {4, DType::i16},   {8, DType::i32},   {16, DType::f32},
                               {64, DType::f64},  {256, DType::i8},  {512, DType::u16}, {768, DType::u32},
                               {1024, DType::i64}, {1280, DType::u64}};

DType dtype_from_code(std::int16_t code, const std::string& path) {
  for (const auto& t : kTypes)
    if (t.code == code) return t.dtype;
  const char* what = nullptr;
  switch (code) {
    case 1: what = "binary (1 bit)"; break;
    case 32: what = "complex64"; break;
    case 128: what = "RGB24"; break;
    case 1536: what = "float128"; break;
    case 1792: what = "complex128"; break;
    case 2048: what = "complex256"; break;
    case 2304: what = "RGBA32"; break;
    default: break;
  }
  if (what) throw FormatError(std::string(what) + " voxels (datatype " + std::to_string(code) + ") are not supported", path, "datatype");
  throw FormatError("unknown datatype code " + std::to_string(code), path, "datatype");
}

std::int16_t code_from_dtype(DType t) {
  for (const auto& c : kTypes)
    if (c.dtype == t) return c.code;
  return 0;
}

// planar: component c of voxel i at c * n + i; interleaved: at i * comps + c.
template <std::size_t E>
void transpose_fixed(const std::byte* src, std::byte* dst, std::size_t n, std::size_t comps, bool to_interleaved) {
  for (std::size_t c = 0; c < comps; ++c)
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t planar = (c * n + i) * E, inter = (i * comps + c) * E;
      if (to_interleaved) std::memcpy(dst + inter, src + planar, E);
      else std::memcpy(dst + planar, src + inter, E);
    }
}

void transpose(const std::byte* src, std::byte* dst, std::size_t n, std::size_t comps, std::size_t elem,
               bool to_interleaved) {
  switch (elem) {
    case 1: transpose_fixed<1>(src, dst, n, comps, to_interleaved); break;
    case 2: transpose_fixed<2>(src, dst, n, comps, to_interleaved); break;
    case 4: transpose_fixed<4>(src, dst, n, comps, to_interleaved); break;
    default: transpose_fixed<8>(src, dst, n, comps, to_interleaved); break;
  }
}

struct GzReader {
  gzFile g = nullptr;
  std::string path;
  ~GzReader() {
    if (g) gzclose(g);
  }
  // Reads n bytes; returns how many arrived before the end of the stream.
  std::size_t read(void* dst, std::size_t n) {
    std::size_t done = 0;
    while (done < n) {
      const auto chunk = static_cast<unsigned>(std::min<std::size_t>(n - done, 1u << 30));
      const int r = gzread(g, static_cast<char*>(dst) + done, chunk);
      int err = Z_OK;
      const char* msg = gzerror(g, &err);
      if (r < 0 || (err != Z_OK && err != Z_BUF_ERROR))
        throw FormatError(std::string("corrupt gzip stream (") + msg + ")", path, "data");
      done += static_cast<std::size_t>(std::max(r, 0));
      if (static_cast<unsigned>(std::max(r, 0)) < chunk) break;
    }
    return done;
  }
  void read_exact(void* dst, std::size_t n, const std::string& field) {
    const std::size_t got = read(dst, n);
    if (got < n)
      throw FormatError("truncated: " + std::to_string(got) + " of " + std::to_string(n) + " bytes", path, field);
  }
};

// Component names from a comment extension that mvtf wrote; anything else is skipped.
std::vector<std::string> names_from_extension(const std::string& text, int components) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.c_str(), json_depth_limit("", ""), false);  // c_str: stop at the NUL padding
  } catch (const FormatError&) {
    return {};  // too deep to be mvtf's: skipped as any other extension
  }
  if (!j.is_object() || !j.contains(kNamesKey) || !j[kNamesKey].is_array()) return {};
  const auto& a = j[kNamesKey];
  if (a.size() != static_cast<std::size_t>(components)) return {};
  std::vector<std::string> names;
  for (const auto& n : a) {
    if (!n.is_string()) return {};
    names.push_back(n.get<std::string>());
  }
  return names;
}

// Rotation matrix -> quaternion (b, c, d), as nifti1_io's nifti_mat44_to_quatern does
// for a proper rotation.
std::array<double, 3> quaternion(const Mat3& r) {
  double a = r[0][0] + r[1][1] + r[2][2] + 1, b, c, d;
  if (a > 0.5) {
    a = 0.5 * std::sqrt(a);
    b = 0.25 * (r[2][1] - r[1][2]) / a;
    c = 0.25 * (r[0][2] - r[2][0]) / a;
    d = 0.25 * (r[1][0] - r[0][1]) / a;
  } else {
    const double xd = 1 + r[0][0] - (r[1][1] + r[2][2]);
    const double yd = 1 + r[1][1] - (r[0][0] + r[2][2]);
    const double zd = 1 + r[2][2] - (r[0][0] + r[1][1]);
    if (xd > 1) {
      b = 0.5 * std::sqrt(xd);
      c = 0.25 * (r[0][1] + r[1][0]) / b;
      d = 0.25 * (r[0][2] + r[2][0]) / b;
      a = 0.25 * (r[2][1] - r[1][2]) / b;
    } else if (yd > 1) {
      c = 0.5 * std::sqrt(yd);
      b = 0.25 * (r[0][1] + r[1][0]) / c;
      d = 0.25 * (r[1][2] + r[2][1]) / c;
      a = 0.25 * (r[0][2] - r[2][0]) / c;
    } else {
      d = 0.5 * std::sqrt(zd);
      b = 0.25 * (r[0][2] + r[2][0]) / d;
      c = 0.25 * (r[1][2] + r[2][1]) / d;
      a = 0.25 * (r[1][0] - r[0][1]) / d;
    }
    if (a < 0) {  // the same rotation, with a >= 0 as the qform convention wants
      b = -b;
      c = -c;
      d = -d;
    }
  }
  return {b, c, d};
}

// Quaternion (b, c, d; a implied) -> rotation matrix, nifti1_io's nifti_quatern_to_mat44.
Mat3 rotation(double b, double c, double d) {
  double a = 1.0 - (b * b + c * c + d * d);
  if (a < 1e-7) {  // 180-degree rotation: renormalise (b, c, d), a = 0
    a = 1.0 / std::sqrt(b * b + c * c + d * d);
    b *= a;
    c *= a;
    d *= a;
    a = 0;
  } else {
    a = std::sqrt(a);
  }
  return {{{a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)},
           {2 * (b * c + a * d), a * a + c * c - b * b - d * d, 2 * (c * d - a * b)},
           {2 * (b * d - a * c), 2 * (c * d + a * b), a * a + d * d - c * c - b * b}}};
}

double det3(const Mat3& m) {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

bool orthonormal(const Mat3& m) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double dot = 0;
      for (int r = 0; r < 3; ++r) dot += m[r][i] * m[r][j];
      if (std::abs(dot - (i == j ? 1.0 : 0.0)) > 1e-6) return false;
    }
  return true;
}

void read_geometry(const Header& h, Grid& g, const std::string& path) {
  auto pixdim = [&](int i) {
    const double p = h.get<float>(kPixdim + 4 * static_cast<std::size_t>(i));
    if (!std::isfinite(p) || p < 0)
      throw FormatError("pixdim[" + std::to_string(i) + "] is " + std::to_string(p), path, "pixdim");
    return p == 0 ? 1.0 : p;  // nifti1_io reads an unset (0) voxel size as 1
  };
  const auto qform_code = h.get<std::int16_t>(kQformCode);
  const auto sform_code = h.get<std::int16_t>(kSformCode);
  if (sform_code > 0) {
    for (int c = 0; c < 3; ++c) {
      Vec3 col;
      for (int r = 0; r < 3; ++r) col[r] = h.get<float>(kSrow + 16 * static_cast<std::size_t>(r) + 4 * static_cast<std::size_t>(c));
      const double n = std::sqrt(col[0] * col[0] + col[1] * col[1] + col[2] * col[2]);
      if (!std::isfinite(n) || n == 0)
        throw FormatError("sform column " + std::to_string(c) + " is zero or not finite", path, "srow");
      g.spacing[c] = n;
      for (int r = 0; r < 3; ++r) g.direction[r][c] = col[r] / n;
    }
    for (int r = 0; r < 3; ++r) {
      g.origin[r] = h.get<float>(kSrow + 16 * static_cast<std::size_t>(r) + 12);
      if (!std::isfinite(g.origin[r])) throw FormatError("sform offset is not finite", path, "srow");
    }
    if (std::abs(det3(g.direction)) < 1e-6) throw FormatError("sform is singular", path, "srow");
  } else if (qform_code > 0) {
    double q[3];
    for (int i = 0; i < 3; ++i) {
      q[i] = h.get<float>(kQuatern + 4 * static_cast<std::size_t>(i));
      g.origin[i] = h.get<float>(kQoffset + 4 * static_cast<std::size_t>(i));
      if (!std::isfinite(q[i]) || !std::isfinite(g.origin[i]))
        throw FormatError("quaternion or offset is not finite", path, "qform");
    }
    g.direction = rotation(q[0], q[1], q[2]);
    if (h.get<float>(kPixdim) < 0)  // qfac: a left-handed grid flips the third axis
      for (int r = 0; r < 3; ++r) g.direction[r][2] = -g.direction[r][2];
    for (int i = 0; i < 3; ++i) g.spacing[i] = pixdim(i + 1);
  } else {
    for (int i = 0; i < 3; ++i) g.spacing[i] = pixdim(i + 1);
  }
}

}  // namespace

AnyVolume read_nifti(const std::string& path) {
  File f(path, File::Mode::read);
  const int fd = dup(fileno(f.get()));
  GzReader in;
  in.path = path;
  in.g = fd >= 0 ? gzdopen(fd, "rb") : nullptr;
  if (!in.g) {
    if (fd >= 0) close(fd);
    throw IoError("cannot open", path);
  }
  gzbuffer(in.g, 1u << 17);

  Header h;
  const std::size_t got = in.read(h.b.data(), kHeaderSize);
  if (got < kHeaderSize)
    throw FormatError("file has " + std::to_string(got) + " bytes, a NIfTI-1 header needs 348", path, "sizeof_hdr");
  const auto sizeof_hdr = h.get<std::int32_t>(kSizeofHdr);
  if (sizeof_hdr != 348) {
    if (byteswapped(sizeof_hdr) == 348) {
      h.swap = true;
    } else if (sizeof_hdr == 540 || byteswapped(sizeof_hdr) == 540) {
      throw FormatError("NIfTI-2 files are not supported", path, "sizeof_hdr");
    } else {
      throw FormatError("is " + std::to_string(sizeof_hdr) + ", a NIfTI-1 header has 348", path, "sizeof_hdr");
    }
  }
  if (std::memcmp(h.b.data() + kMagic, "ni1\0", 4) == 0)
    throw FormatError("\"ni1\" (separate .hdr/.img pair) is not supported, only single-file \"n+1\"", path, "magic");
  if (std::memcmp(h.b.data() + kMagic, "n+1\0", 4) != 0)
    throw FormatError("not a NIfTI-1 single file (magic is not \"n+1\")", path, "magic");

  const auto ndim = h.get<std::int16_t>(kDim);
  if (ndim < 1 || ndim > 7) throw FormatError("dim[0] is " + std::to_string(ndim) + ", must be 1 to 7", path, "dim");
  std::array<std::int64_t, 8> dim{};
  for (int i = 1; i <= 7; ++i) {
    dim[static_cast<std::size_t>(i)] = i <= ndim ? h.get<std::int16_t>(kDim + 2 * static_cast<std::size_t>(i)) : 1;
    if (dim[static_cast<std::size_t>(i)] < 1)
      throw FormatError("dim[" + std::to_string(i) + "] is " + std::to_string(dim[static_cast<std::size_t>(i)]) +
                            ", must be positive",
                        path, "dim");
  }
  std::uint64_t components = 1;
  for (std::size_t i = 4; i <= 7; ++i) components *= static_cast<std::uint64_t>(dim[i]);
  if (components > static_cast<std::uint64_t>(INT_MAX))
    throw FormatError(std::to_string(components) + " values per voxel are too many", path, "dim");

  AnyVolume vol;
  vol.dtype = dtype_from_code(h.get<std::int16_t>(kDatatype), path);
  vol.components = static_cast<int>(components);
  vol.grid.dims = {dim[1], dim[2], dim[3]};
  const std::size_t elem = dtype_size(vol.dtype);
  const std::uint64_t total = checked_byte_count(vol.grid.dims, components, elem, path, "dim", sizeof(float));

  const double vox = h.get<float>(kVoxOffset);
  if (!(vox >= static_cast<double>(kHeaderSize)) || vox != std::floor(vox) || vox > 1e12)
    throw FormatError("is " + std::to_string(vox) + ", must be a whole number of at least 348", path, "vox_offset");
  const auto vox_offset = static_cast<std::uint64_t>(vox);
  // What the file can hold: exactly its size if uncompressed, a deflate bound if not.
  const std::uint64_t payload = f.size() > vox_offset ? f.size() - vox_offset : 0;
  const bool compressed = gzdirect(in.g) == 0;
  if ((compressed ? detail::max_inflated_size(f.size()) : payload) < total)
    throw FormatError(std::string(compressed ? "compressed " : "") + "data has " +
                          std::to_string(compressed ? f.size() : payload) + " bytes, too few for the " +
                          std::to_string(total) + " bytes that dim and datatype need",
                      path, "data");

  read_geometry(h, vol.grid, path);
  vol.grid.frame = WorldFrame::ras;
  const double slope = h.get<float>(kSclSlope), inter = h.get<float>(kSclInter);
  if (slope != 0 && std::isfinite(slope)) {  // 0 (or nan, which nibabel writes) means unscaled
    vol.slope = slope;
    vol.intercept = std::isfinite(inter) ? inter : 0.0;
  }

  // Extensions, then skip to vox_offset.
  std::uint64_t pos = kHeaderSize;
  std::vector<char> scratch(1u << 16);
  auto skip = [&](std::uint64_t n) {
    while (n > 0) {
      const std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(n, scratch.size()));
      in.read_exact(scratch.data(), k, "vox_offset");
      n -= k;
      pos += k;
    }
  };
  if (vox_offset >= kHeaderSize + 4) {
    unsigned char extender[4];
    in.read_exact(extender, 4, "extension");
    pos += 4;
    while (extender[0] != 0 && pos + 8 <= vox_offset) {
      std::int32_t head[2];
      in.read_exact(head, 8, "extension");
      pos += 8;
      const std::int32_t esize = h.swap ? byteswapped(head[0]) : head[0];
      const std::int32_t ecode = h.swap ? byteswapped(head[1]) : head[1];
      // A malformed chain (as nifti1_io does) ends the extensions; voxels are unaffected.
      if (esize < 8 || pos - 8 + static_cast<std::uint64_t>(esize) > vox_offset) break;
      const auto body = static_cast<std::uint64_t>(esize) - 8;
      if (ecode == kEcodeComment && body <= (1u << 20)) {
        std::string text(static_cast<std::size_t>(body), '\0');
        in.read_exact(text.data(), text.size(), "extension");
        pos += body;
        auto names = names_from_extension(text, vol.components);
        if (!names.empty()) vol.component_names = std::move(names);
      } else {
        skip(body);
      }
    }
  }
  skip(vox_offset - pos);

  std::vector<std::byte> data(static_cast<std::size_t>(total));
  const std::size_t n = in.read(data.data(), data.size());
  if (n < data.size())
    throw FormatError("data has " + std::to_string(n) + " of the " + std::to_string(total) +
                          " bytes that dim and datatype need (truncated file)",
                      path, "data");
  if (h.swap) detail::swap_bytes(data, elem);
  if (vol.components > 1) {
    vol.bytes.resize(data.size());
    transpose(data.data(), vol.bytes.data(), static_cast<std::size_t>(vol.voxel_count()),
              static_cast<std::size_t>(vol.components), elem, true);
  } else {
    vol.bytes = std::move(data);
  }
  return vol;
}

void write_nifti(const std::string& path, const AnyVolume& volume) {
  detail::checked_volume_bytes(volume, path);
  const Grid g = volume.grid.in_frame(WorldFrame::ras);  // an LPS grid (DICOM, NRRD) turns to RAS
  for (int i = 0; i < 3; ++i)
    if (g.dims[static_cast<std::size_t>(i)] > 32767)
      throw ArgumentError("dimension " + std::to_string(g.dims[static_cast<std::size_t>(i)]) +
                              " exceeds NIfTI-1's 32767",
                          path, "dims");
  if (volume.components > 32767) throw ArgumentError("more than 32767 components", path, "components");

  Header h;
  h.put<std::int32_t>(kSizeofHdr, 348);
  const bool multi = volume.components > 1;
  const std::int16_t dims[8] = {static_cast<std::int16_t>(multi ? 5 : 3), static_cast<std::int16_t>(g.dims[0]),
                                static_cast<std::int16_t>(g.dims[1]),  static_cast<std::int16_t>(g.dims[2]),
                                1, static_cast<std::int16_t>(volume.components), 1, 1};
  for (std::size_t i = 0; i < 8; ++i) h.put<std::int16_t>(kDim + 2 * i, dims[i]);
  if (multi) h.put<std::int16_t>(kIntentCode, kIntentVector);  // dim[5] holds a vector per voxel
  h.put<std::int16_t>(kDatatype, code_from_dtype(volume.dtype));
  h.put<std::int16_t>(kBitpix, static_cast<std::int16_t>(8 * dtype_size(volume.dtype)));

  // qform: a rotation and qfac; only representable when the directions are orthonormal.
  Mat3 r = g.direction;
  float qfac = 1;
  const bool has_qform = orthonormal(r);
  if (has_qform && det3(r) < 0) {
    qfac = -1;
    for (int i = 0; i < 3; ++i) r[i][2] = -r[i][2];
  }
  h.put<float>(kPixdim, qfac);
  for (std::size_t i = 0; i < 3; ++i) h.put<float>(kPixdim + 4 * (i + 1), static_cast<float>(g.spacing[i]));
  for (std::size_t i = 4; i < 8; ++i) h.put<float>(kPixdim + 4 * i, 1.0f);
  h.put<float>(kSclSlope, static_cast<float>(volume.slope));
  h.put<float>(kSclInter, static_cast<float>(volume.intercept));
  h.put<char>(kXyztUnits, 0);  // unknown: the grid does not record units
  std::memcpy(h.b.data() + kDescrip, "mvtf", 4);
  if (has_qform) {
    h.put<std::int16_t>(kQformCode, kXformScanner);
    const auto q = quaternion(r);
    for (std::size_t i = 0; i < 3; ++i) h.put<float>(kQuatern + 4 * i, static_cast<float>(q[i]));
  }
  for (std::size_t i = 0; i < 3; ++i) h.put<float>(kQoffset + 4 * i, static_cast<float>(g.origin[i]));
  h.put<std::int16_t>(kSformCode, kXformScanner);
  for (std::size_t row = 0; row < 3; ++row) {
    for (std::size_t c = 0; c < 3; ++c)
      h.put<float>(kSrow + 16 * row + 4 * c, static_cast<float>(g.direction[row][c] * g.spacing[c]));
    h.put<float>(kSrow + 16 * row + 12, static_cast<float>(g.origin[row]));
  }
  std::memcpy(h.b.data() + kMagic, "n+1\0", 4);

  // Extender and the optional names extension (esize a multiple of 16, as the spec asks).
  std::vector<unsigned char> ext(4, 0);
  if (!volume.component_names.empty()) {
    const std::string text = nlohmann::json{{kNamesKey, volume.component_names}}.dump();
    const std::size_t esize = (8 + text.size() + 1 + 15) / 16 * 16;
    ext[0] = 1;
    ext.resize(4 + esize, 0);
    const auto es = static_cast<std::int32_t>(esize);
    std::memcpy(ext.data() + 4, &es, 4);
    std::memcpy(ext.data() + 8, &kEcodeComment, 4);
    std::memcpy(ext.data() + 12, text.data(), text.size());
  }
  h.put<float>(kVoxOffset, static_cast<float>(kHeaderSize + ext.size()));

  std::vector<std::byte> planar;
  const std::byte* data = volume.bytes.data();
  if (multi) {
    planar.resize(volume.bytes.size());
    transpose(volume.bytes.data(), planar.data(), static_cast<std::size_t>(volume.voxel_count()),
              static_cast<std::size_t>(volume.components), dtype_size(volume.dtype), false);
    data = planar.data();
  }

  if (detail::ends_with_icase(path, ".gz")) {
    // Level 1, as nibabel: voxel data gains little from more effort; "R" (run-length
    // strategy) for floating point, see detail::deflate_runs_only.
    WriteGuard::check(path);
    gzFile out = gzopen(path.c_str(), detail::deflate_runs_only(volume.dtype) ? "wb1R" : "wb1");
    if (!out) throw IoError(std::string("cannot create: ") + std::strerror(errno), path);
    gzbuffer(out, 1u << 20);
    bool ok = gzwrite(out, h.b.data(), kHeaderSize) == static_cast<int>(kHeaderSize) &&
              gzwrite(out, ext.data(), static_cast<unsigned>(ext.size())) == static_cast<int>(ext.size());
    for (std::size_t done = 0; ok && done < volume.bytes.size();) {
      const auto chunk = static_cast<unsigned>(std::min<std::size_t>(volume.bytes.size() - done, 1u << 30));
      ok = gzwrite(out, data + done, chunk) == static_cast<int>(chunk);
      done += chunk;
    }
    if (gzclose(out) != Z_OK || !ok) throw IoError("gzip write failed", path);
    return;
  }
  File out(path, File::Mode::write);
  out.write(h.b.data(), kHeaderSize);
  out.write(ext.data(), ext.size());
  out.write(data, volume.bytes.size());
  out.close();
}

}  // namespace mvtf::io
