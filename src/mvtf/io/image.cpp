// PNG (W3C "Portable Network Graphics Specification", 2nd ed.) through libpng 1.6 and
// baseline JPEG (ITU-T T.81) through libjpeg-turbo.
//
// Both libraries report fatal errors by calling a handler that must not return; C++
// exceptions cannot unwind through their C frames, so the handlers longjmp back to the
// function that called the library, which then throws. The frames that call setjmp own
// no C++ objects constructed after it.
#include "mvtf/io/image.hpp"

#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <vector>

#include <jpeglib.h>
#include <png.h>

#include "mvtf/core/error.hpp"
#include "mvtf/io/read_guard.hpp"

namespace mvtf::io {

namespace {

void check_raster(const Raster& image, bool allow_alpha, const char* what) {
  if (image.width <= 0 || image.height <= 0)
    throw ArgumentError(std::string(what) + " needs a positive size, got " + std::to_string(image.width) + "x" +
                            std::to_string(image.height),
                        {}, "size");
  if (image.channels != 1 && image.channels != 3 && !(allow_alpha && image.channels == 4))
    throw ArgumentError(std::string(what) + " cannot hold " + std::to_string(image.channels) +
                            " channels (use 1, 3" + (allow_alpha ? " or 4)" : ")"),
                        {}, "channels");
  const auto expected = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) *
                        static_cast<std::size_t>(image.channels);
  if (image.pixels.size() != expected)
    throw ArgumentError("pixel buffer has " + std::to_string(image.pixels.size()) + " bytes, " +
                            std::to_string(image.width) + "x" + std::to_string(image.height) + "x" +
                            std::to_string(image.channels) + " needs " + std::to_string(expected),
                        {}, "pixels");
}

void write_file(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  WriteGuard::check(path);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError("cannot create file", path);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw IoError("write failed (disk full?)", path);
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

// ---- PNG reading (classic API: exact control of every transform) ----

struct PngError {
  std::jmp_buf jump;
  char message[200] = {};
};

void png_error_to_jump(png_structp png, png_const_charp msg) {
  auto* e = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(e->message, sizeof e->message, "%s", msg);
  std::longjmp(e->jump, 1);
}

void png_warning_ignore(png_structp, png_const_charp) {}

// Reads the header and sets the transforms to 8-bit gray, RGB or RGBA; false with
// err->message set when libpng failed.
bool read_png_header(std::FILE* file, png_structp png, png_infop info, PngError* err, Raster* out) {
  if (setjmp(err->jump)) return false;
  png_init_io(png, file);
  png_read_info(png, info);
  const png_byte color = png_get_color_type(png, info);
  if (png_get_bit_depth(png, info) == 16) png_set_strip_16(png);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(png, info) < 8) png_set_expand_gray_1_2_4_to_8(png);
  const bool alpha = (color & PNG_COLOR_MASK_ALPHA) || png_get_valid(png, info, PNG_INFO_tRNS);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  // Gray with alpha has no Raster layout of its own; it becomes RGBA.
  if (!(color & PNG_COLOR_MASK_COLOR) && alpha) png_set_gray_to_rgb(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  out->width = static_cast<int>(png_get_image_width(png, info));
  out->height = static_cast<int>(png_get_image_height(png, info));
  out->channels = png_get_channels(png, info);
  return png_get_rowbytes(png, info) ==
         static_cast<std::size_t>(out->width) * static_cast<std::size_t>(out->channels);
}

bool read_png_rows(png_structp png, png_bytepp rows, PngError* err) {
  if (setjmp(err->jump)) return false;
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  return true;
}

// ---- JPEG ----

struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX] = {};
};

void jpeg_error_to_jump(j_common_ptr cinfo) {
  auto* e = reinterpret_cast<JpegError*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, e->message);
  std::longjmp(e->jump, 1);
}

// Level -1 is a warning about corrupt data (libjpeg then invents the missing pixels);
// treat it as an error so a damaged frame is never decoded silently. Trace messages
// (levels >= 0) are dropped.
void jpeg_warning_is_error(j_common_ptr cinfo, int level) {
  if (level < 0) jpeg_error_to_jump(cinfo);
}

bool encode_jpeg_into(const Raster& image, int quality, JpegError* err, jpeg_compress_struct* cinfo,
                      unsigned char** buffer, unsigned long* size) {
  if (setjmp(err->jump)) return false;
  jpeg_create_compress(cinfo);
  jpeg_mem_dest(cinfo, buffer, size);
  cinfo->image_width = static_cast<JDIMENSION>(image.width);
  cinfo->image_height = static_cast<JDIMENSION>(image.height);
  // libjpeg-turbo's RGBX input skips the alpha byte without a copy of the frame.
  cinfo->input_components = image.channels;
  cinfo->in_color_space = image.channels == 1 ? JCS_GRAYSCALE : image.channels == 4 ? JCS_EXT_RGBX : JCS_RGB;
  jpeg_set_defaults(cinfo);
  jpeg_set_quality(cinfo, quality, TRUE);
  jpeg_start_compress(cinfo, TRUE);
  const auto stride = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.channels);
  while (cinfo->next_scanline < cinfo->image_height) {
    auto* row = const_cast<JSAMPLE*>(image.pixels.data() + stride * cinfo->next_scanline);
    jpeg_write_scanlines(cinfo, &row, 1);
  }
  jpeg_finish_compress(cinfo);
  return true;
}

bool decode_jpeg_into(const std::vector<std::uint8_t>& bytes, JpegError* err, jpeg_decompress_struct* cinfo,
                      Raster* out) {
  if (setjmp(err->jump)) return false;
  jpeg_create_decompress(cinfo);
  jpeg_mem_src(cinfo, bytes.data(), static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(cinfo, TRUE);
  cinfo->out_color_space = cinfo->jpeg_color_space == JCS_GRAYSCALE ? JCS_GRAYSCALE : JCS_RGB;
  jpeg_start_decompress(cinfo);
  out->width = static_cast<int>(cinfo->output_width);
  out->height = static_cast<int>(cinfo->output_height);
  out->channels = cinfo->output_components;
  const auto stride = static_cast<std::size_t>(out->width) * static_cast<std::size_t>(out->channels);
  out->pixels.resize(stride * static_cast<std::size_t>(out->height));
  while (cinfo->output_scanline < cinfo->output_height) {
    JSAMPLE* row = out->pixels.data() + stride * cinfo->output_scanline;
    jpeg_read_scanlines(cinfo, &row, 1);
  }
  jpeg_finish_decompress(cinfo);
  return true;
}

}  // namespace

std::vector<std::uint8_t> encode_png(const Raster& image) {
  check_raster(image, true, "PNG");
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  img.width = static_cast<png_uint_32>(image.width);
  img.height = static_cast<png_uint_32>(image.height);
  img.format = image.channels == 1 ? PNG_FORMAT_GRAY : image.channels == 3 ? PNG_FORMAT_RGB : PNG_FORMAT_RGBA;
  // One pass into a buffer of libpng's worst-case size (a size query would encode twice),
  // favouring speed over size: slices are encoded per request by the studio's server.
  img.flags = PNG_IMAGE_FLAG_FAST;
  png_alloc_size_t size = PNG_IMAGE_PNG_SIZE_MAX(img);
  std::vector<std::uint8_t> out(size);
  if (!png_image_write_to_memory(&img, out.data(), &size, 0, image.pixels.data(), 0, nullptr))
    throw ArgumentError(std::string("libpng: ") + img.message, {}, "png");
  out.resize(size);
  return out;
}

void write_png(const std::string& path, const Raster& image) { write_file(path, encode_png(image)); }

Raster read_png(const std::string& path) {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) throw IoError("cannot open file", path);
  unsigned char signature[8] = {};
  if (std::fread(signature, 1, 8, file.get()) != 8 || png_sig_cmp(signature, 0, 8) != 0)
    throw FormatError("not a PNG file (bad signature)", path, "signature");
  std::rewind(file.get());

  PngError err;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, png_error_to_jump, png_warning_ignore);
  if (!png) throw IoError("libpng: out of memory", path);
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    throw IoError("libpng: out of memory", path);
  }
  Raster out;
  bool ok = read_png_header(file.get(), png, info, &err, &out);
  if (ok) {
    const auto stride = static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.channels);
    out.pixels.resize(stride * static_cast<std::size_t>(out.height));
    std::vector<png_bytep> rows(static_cast<std::size_t>(out.height));
    for (std::size_t y = 0; y < rows.size(); ++y) rows[y] = out.pixels.data() + stride * y;
    ok = read_png_rows(png, rows.data(), &err);
  } else if (err.message[0] == '\0') {
    std::snprintf(err.message, sizeof err.message, "unexpected row layout");
  }
  png_destroy_read_struct(&png, &info, nullptr);
  if (!ok) throw FormatError(std::string("invalid PNG: ") + err.message, path, "data");
  return out;
}

std::vector<std::uint8_t> encode_jpeg(const Raster& image, int quality) {
  check_raster(image, true, "JPEG");
  if (quality < 1 || quality > 100)
    throw ArgumentError("JPEG quality " + std::to_string(quality) + " is outside 1..100", {}, "quality");
  JpegError err;
  jpeg_compress_struct cinfo;
  std::memset(&cinfo, 0, sizeof cinfo);  // lets jpeg_destroy run even if create failed
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = jpeg_error_to_jump;
  err.mgr.emit_message = jpeg_warning_is_error;
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  const bool ok = encode_jpeg_into(image, quality, &err, &cinfo, &buffer, &size);
  std::vector<std::uint8_t> out;
  if (ok) out.assign(buffer, buffer + size);
  jpeg_destroy_compress(&cinfo);
  std::free(buffer);
  if (!ok) throw ArgumentError(std::string("libjpeg: ") + err.message, {}, "jpeg");
  return out;
}

void write_jpeg(const std::string& path, const Raster& image, int quality) {
  write_file(path, encode_jpeg(image, quality));
}

Raster decode_jpeg(const std::vector<std::uint8_t>& bytes) {
  if (bytes.size() < 4 || bytes[0] != 0xFF || bytes[1] != 0xD8)
    throw FormatError("not a JPEG stream (no SOI marker)", {}, "signature");
  JpegError err;
  jpeg_decompress_struct cinfo;
  std::memset(&cinfo, 0, sizeof cinfo);
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = jpeg_error_to_jump;
  err.mgr.emit_message = jpeg_warning_is_error;
  Raster out;
  const bool ok = decode_jpeg_into(bytes, &err, &cinfo, &out);
  jpeg_destroy_decompress(&cinfo);
  if (!ok) throw FormatError(std::string("invalid JPEG: ") + err.message, {}, "data");
  return out;
}

}  // namespace mvtf::io
