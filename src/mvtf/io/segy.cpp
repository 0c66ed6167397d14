// SEG-Y reader (SEG Technical Standards Committee, "SEG-Y rev 1 Data Exchange Format",
// 2002) on top of segyio's C core (Equinor, lib/include/segyio/segy.h).
//
//   | 3200 text | 400 binary | (3200 ext text) x N | 240 trace header | samples | 240 | ...
//
// segyio finds the geometry (sorting, line counts, line numbers) from the trace headers;
// we then place every trace by its own inline/crossline numbers, so a trace that is
// missing, duplicated or outside the grid is reported instead of shifting the cube.
// Little-endian files (SEG-Y rev 2, Seismic Unix) are recognised by their byte-swapped
// format code, the one field whose valid values (1..8) cannot be confused across orders.
#include "mvtf/io/segy.hpp"

#include <segyio/segy.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>

namespace mvtf::io {

namespace {

struct SegyCloser {
  void operator()(segy_file* f) const { segy_close(f); }
};
using SegyHandle = std::unique_ptr<segy_file, SegyCloser>;

const char* segy_error_name(int rc) {
  switch (rc) {
    case SEGY_FOPEN_ERROR: return "cannot open";
    case SEGY_FSEEK_ERROR: return "seek failed";
    case SEGY_FREAD_ERROR: return "read failed (file truncated?)";
    case SEGY_INVALID_FIELD: return "invalid header field";
    case SEGY_INVALID_SORTING: return "traces are sorted neither by inline nor by crossline";
    case SEGY_MISSING_LINE_INDEX: return "missing line number";
    case SEGY_INVALID_OFFSETS: return "inconsistent offsets";
    case SEGY_TRACE_SIZE_MISMATCH: return "file size is not a whole number of traces";
    case SEGY_INVALID_ARGS: return "invalid arguments";
    default: return "segyio error";
  }
}

bool supported_format(int f) {
  return f == SEGY_IBM_FLOAT_4_BYTE || f == SEGY_SIGNED_INTEGER_4_BYTE ||
         f == SEGY_SIGNED_SHORT_2_BYTE || f == SEGY_IEEE_FLOAT_4_BYTE || f == SEGY_SIGNED_CHAR_1_BYTE;
}

int header_field(const char* header, int field, const std::string& path, const std::string& what) {
  std::int32_t v = 0;
  if (segy_get_field(header, field, &v) != SEGY_OK)
    throw FormatError("cannot decode trace header field", path, what);
  return v;
}

// Samples of one trace, already in native order (after segy_to_native), as float.
void trace_to_float(int format, const char* buf, int n, float* out) {
  for (int i = 0; i < n; ++i) {
    switch (format) {
      case SEGY_SIGNED_SHORT_2_BYTE: {
        std::int16_t v;
        std::memcpy(&v, buf + 2 * i, 2);
        out[i] = v;
        break;
      }
      case SEGY_SIGNED_INTEGER_4_BYTE: {
        std::int32_t v;
        std::memcpy(&v, buf + 4 * i, 4);
        out[i] = static_cast<float>(v);
        break;
      }
      case SEGY_SIGNED_CHAR_1_BYTE: out[i] = static_cast<std::int8_t>(buf[i]); break;
      default: std::memcpy(out + i, buf + 4 * i, 4); break;  // IBM (converted) or IEEE float
    }
  }
}

// World displacement per line step between two traces `steps` lines apart.
std::array<double, 2> per_step(const std::array<double, 2>& a, const std::array<double, 2>& b, int steps) {
  if (steps <= 0) return {0, 0};
  return {(b[0] - a[0]) / steps, (b[1] - a[1]) / steps};
}

}  // namespace

SegyCube read_segy(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw IoError("no such file", path);
  const auto file_size = std::filesystem::file_size(path, ec);
  if (ec) throw IoError("cannot stat: " + ec.message(), path);
  if (file_size < SEGY_TEXT_HEADER_SIZE + SEGY_BINARY_HEADER_SIZE)
    throw FormatError("file has " + std::to_string(file_size) +
                          " bytes, fewer than the 3600-byte SEG-Y text + binary header",
                      path, "header");

  SegyHandle fp(segy_open(path.c_str(), "rb"));
  if (!fp) throw IoError("cannot open", path);
  // Memory-mapped reads are much faster on large cubes; segyio falls back to stdio if the
  // mapping is unavailable, so the result code does not matter.
  (void)segy_mmap(fp.get());

  std::vector<char> bin(static_cast<std::size_t>(segy_binheader_size()));
  if (segy_binheader(fp.get(), bin.data()) != SEGY_OK)
    throw FormatError("cannot read the binary header", path, "binary header");

  SegyCube cube;
  int format = segy_format(bin.data());
  if (!supported_format(format)) {
    const int swapped = ((format & 0xff) << 8) | ((format >> 8) & 0xff);
    if (!supported_format(swapped)) {
      if (format == SEGY_FIXED_POINT_WITH_GAIN_4_BYTE)
        throw FormatError("data sample format 4 (fixed point with gain) is not supported", path,
                          "binary header format (bytes 3225-3226)");
      throw FormatError("data sample format code " + std::to_string(format) +
                            " is not a supported SEG-Y format (1, 2, 3, 5, 8); not a SEG-Y file?",
                        path, "binary header format (bytes 3225-3226)");
    }
    cube.little_endian = true;
    // From here on segyio swaps every header and sample it hands us.
    if (segy_set_format(fp.get(), swapped | SEGY_LSB) != SEGY_OK ||
        segy_binheader(fp.get(), bin.data()) != SEGY_OK)
      throw FormatError("cannot re-read the little-endian binary header", path, "binary header");
    format = segy_format(bin.data());
  }
  cube.format = format;

  const int samples = segy_samples(bin.data());
  if (samples <= 0)
    throw FormatError("sample count is " + std::to_string(samples) + ", must be positive", path,
                      "binary header samples (bytes 3221-3222)");
  const long trace0 = segy_trace0(bin.data());
  if (trace0 < SEGY_TEXT_HEADER_SIZE + SEGY_BINARY_HEADER_SIZE ||
      static_cast<std::uintmax_t>(trace0) >= file_size)
    throw FormatError("extended text headers reach past the end of the file", path,
                      "binary header extended headers (bytes 3505-3506)");
  const int trsize = segy_trsize(format, samples);
  if (trsize <= 0) throw FormatError("cannot size traces of this format", path, "binary header format");
  if (segy_set_format(fp.get(), format | (cube.little_endian ? SEGY_LSB : SEGY_MSB)) != SEGY_OK)
    throw FormatError("segyio rejected format " + std::to_string(format), path, "binary header format");

  int traces = 0;
  if (int rc = segy_traces(fp.get(), &traces, trace0, trsize); rc != SEGY_OK || traces <= 0) {
    const auto payload = file_size - static_cast<std::uintmax_t>(trace0);
    const auto per_trace = static_cast<std::uintmax_t>(SEGY_TRACE_HEADER_SIZE + trsize);
    throw FormatError("data after the headers is " + std::to_string(payload) +
                          " bytes, not a whole number of " + std::to_string(per_trace) + "-byte traces (" +
                          std::to_string(samples) + " samples of format " + std::to_string(format) +
                          "); file truncated or sample count wrong",
                      path, "traces");
  }

  float dt_us = 0;
  // segyio falls back to 4 ms when neither the binary nor the first trace header gives an
  // interval, as its Python front end does; we do the same.
  if (segy_sample_interval(fp.get(), 4000.0f, &dt_us) != SEGY_OK || !(dt_us > 0))
    throw FormatError("cannot determine the sample interval", path, "binary header interval (bytes 3217-3218)");
  cube.sample_interval_ms = dt_us / 1000.0;

  const std::string geometry_field = "inline/crossline (trace header bytes 189/193)";
  int sorting = SEGY_UNKNOWN_SORTING;
  if (int rc = segy_sorting(fp.get(), kSegyInlineByte, kSegyCrosslineByte, SEGY_TR_OFFSET, &sorting, trace0,
                            trsize);
      rc != SEGY_OK || sorting == SEGY_UNKNOWN_SORTING)
    throw FormatError(std::string("irregular geometry: ") +
                          (rc != SEGY_OK ? segy_error_name(rc) : "traces are sorted neither by inline nor by crossline"),
                      path, geometry_field);
  int offsets = 0;
  if (int rc = segy_offsets(fp.get(), kSegyInlineByte, kSegyCrosslineByte, traces, &offsets, trace0, trsize);
      rc != SEGY_OK)
    throw FormatError(std::string("cannot count offsets: ") + segy_error_name(rc), path, "offset (byte 37)");
  if (offsets != 1)
    throw FormatError(std::to_string(offsets) + " offsets per bin: a pre-stack file; only post-stack cubes are read",
                      path, "offset (byte 37)");
  int il_count = 0, xl_count = 0;
  if (int rc = segy_lines_count(fp.get(), kSegyInlineByte, kSegyCrosslineByte, sorting, offsets, &il_count,
                                &xl_count, trace0, trsize);
      rc != SEGY_OK || il_count <= 0 || xl_count <= 0)
    throw FormatError("irregular geometry: cannot count lines", path, geometry_field);
  if (static_cast<long long>(il_count) * xl_count != traces)
    throw FormatError("irregular geometry: " + std::to_string(il_count) + " inlines x " + std::to_string(xl_count) +
                          " crosslines != " + std::to_string(traces) + " traces",
                      path, geometry_field);
  cube.inlines.resize(static_cast<std::size_t>(il_count));
  cube.crosslines.resize(static_cast<std::size_t>(xl_count));
  if (segy_inline_indices(fp.get(), kSegyInlineByte, sorting, il_count, xl_count, offsets, cube.inlines.data(),
                          trace0, trsize) != SEGY_OK ||
      segy_crossline_indices(fp.get(), kSegyCrosslineByte, sorting, il_count, xl_count, offsets,
                             cube.crosslines.data(), trace0, trsize) != SEGY_OK)
    throw FormatError("cannot read the line numbers", path, geometry_field);
  std::map<int, int> il_index, xl_index;
  for (int i = 0; i < il_count; ++i)
    if (!il_index.emplace(cube.inlines[static_cast<std::size_t>(i)], i).second)
      throw FormatError("irregular geometry: inline " + std::to_string(cube.inlines[static_cast<std::size_t>(i)]) +
                            " occurs in two places",
                        path, geometry_field);
  for (int i = 0; i < xl_count; ++i)
    if (!xl_index.emplace(cube.crosslines[static_cast<std::size_t>(i)], i).second)
      throw FormatError("irregular geometry: crossline " +
                            std::to_string(cube.crosslines[static_cast<std::size_t>(i)]) + " occurs in two places",
                        path, geometry_field);

  Grid grid;
  grid.dims = {il_count, xl_count, samples};
  checked_byte_count(grid.dims, 1, sizeof(float), path, "dimensions", sizeof(float));
  cube.samples = Volume<float>(grid);

  std::vector<char> header(SEGY_TRACE_HEADER_SIZE);
  std::vector<char> buf(static_cast<std::size_t>(trsize));
  std::vector<bool> filled(static_cast<std::size_t>(traces), false);
  std::vector<std::array<double, 2>> cdp(static_cast<std::size_t>(traces), {0, 0});
  std::vector<float> values(static_cast<std::size_t>(samples));
  for (int t = 0; t < traces; ++t) {
    const std::string trace_field = "trace " + std::to_string(t);
    if (int rc = segy_traceheader(fp.get(), t, header.data(), trace0, trsize); rc != SEGY_OK)
      throw FormatError(std::string("cannot read trace header: ") + segy_error_name(rc), path, trace_field);
    const int il = header_field(header.data(), kSegyInlineByte, path, trace_field + " inline (byte 189)");
    const int xl = header_field(header.data(), kSegyCrosslineByte, path, trace_field + " crossline (byte 193)");
    const auto ii = il_index.find(il), xi = xl_index.find(xl);
    if (ii == il_index.end() || xi == xl_index.end())
      throw FormatError("irregular geometry: (inline " + std::to_string(il) + ", crossline " + std::to_string(xl) +
                            ") is not on the grid of the other traces",
                        path, trace_field + " " + geometry_field);
    const std::size_t cell = static_cast<std::size_t>(ii->second) + static_cast<std::size_t>(il_count) *
                                                                         static_cast<std::size_t>(xi->second);
    if (filled[cell])
      throw FormatError("irregular geometry: (inline " + std::to_string(il) + ", crossline " + std::to_string(xl) +
                            ") occurs twice",
                        path, trace_field + " " + geometry_field);
    filled[cell] = true;

    const int scalar = header_field(header.data(), SEGY_TR_SOURCE_GROUP_SCALAR, path, trace_field + " scalar (byte 71)");
    const double scale = scalar > 0 ? scalar : scalar < 0 ? 1.0 / -scalar : 1.0;
    cdp[cell] = {header_field(header.data(), SEGY_TR_CDP_X, path, trace_field + " CDP X (byte 181)") * scale,
                 header_field(header.data(), SEGY_TR_CDP_Y, path, trace_field + " CDP Y (byte 185)") * scale};
    if (t == 0)
      cube.first_sample_ms = header_field(header.data(), SEGY_TR_DELAY_REC_TIME, path, trace_field + " delay (byte 109)");

    if (int rc = segy_readtrace(fp.get(), t, buf.data(), trace0, trsize); rc != SEGY_OK)
      throw FormatError(std::string("cannot read samples: ") + segy_error_name(rc), path, trace_field);
    if (segy_to_native(format, samples, buf.data()) != SEGY_OK)
      throw FormatError("cannot convert samples of format " + std::to_string(format), path, trace_field);
    trace_to_float(format, buf.data(), samples, values.data());
    for (int k = 0; k < samples; ++k) cube.samples(ii->second, xi->second, k) = values[static_cast<std::size_t>(k)];
  }

  auto at = [&](int i, int j) { return cdp[static_cast<std::size_t>(i) + static_cast<std::size_t>(il_count) * j]; };
  cube.cdp_origin = at(0, 0);
  cube.inline_step = per_step(at(0, 0), at(il_count - 1, 0), il_count - 1);
  cube.crossline_step = per_step(at(0, 0), at(0, xl_count - 1), xl_count - 1);
  cube.has_coordinates = cube.cdp_origin != std::array<double, 2>{0, 0} ||
                         cube.inline_step != std::array<double, 2>{0, 0} ||
                         cube.crossline_step != std::array<double, 2>{0, 0};

  Grid& g = cube.samples.grid();
  const double il_bin = std::hypot(cube.inline_step[0], cube.inline_step[1]);
  const double xl_bin = std::hypot(cube.crossline_step[0], cube.crossline_step[1]);
  g.spacing = {il_bin > 0 ? il_bin : 1.0, xl_bin > 0 ? xl_bin : 1.0, cube.sample_interval_ms};
  g.origin = {0, 0, cube.first_sample_ms};
  return cube;
}

}  // namespace mvtf::io
