// Private helpers shared by the volume file formats (NRRD, NIfTI, raw+JSON): files as RAII
// handles with errors that name the path, byte-order swapping, and zlib streams that
// decode straight into the caller's buffer. Not part of the public io API.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "mvtf/core/volume.hpp"

namespace mvtf::io::detail {

// deflate cannot expand more than about 1032:1 (RFC 1951 length/distance limits), so a
// compressed payload of n bytes can never hold more than this many bytes. Checked before
// allocating, so a lying header cannot make us reserve memory the file cannot fill.
inline constexpr std::uint64_t kMaxDeflateRatio = 1032;
inline std::uint64_t max_inflated_size(std::uint64_t compressed) {
  return compressed * kMaxDeflateRatio + 1024;
}

// A FILE* that closes itself. Opening for reading requires a regular file: devices and
// pipes have no size, and "data file: /dev/zero" must not make us read forever.
class File {
 public:
  enum class Mode { read, write };
  File(const std::string& path, Mode mode, const std::string& field = {});
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  ~File();

  std::FILE* get() const { return f_; }
  const std::string& path() const { return path_; }
  std::uint64_t size() const { return size_; }  // at open time (read mode)
  std::uint64_t tell() const;
  void seek(std::uint64_t offset);
  // Reads out.size() bytes or throws FormatError(truncated) naming `field`.
  void read_exact(std::span<std::byte> out, const std::string& field);
  void write(const void* data, std::size_t n);
  void write(std::string_view s) { write(s.data(), s.size()); }
  // Flushes and closes, throwing IoError if the data did not reach the file.
  void close();

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  std::uint64_t size_ = 0;
};

// v with its bytes in reverse order (T of 2, 4 or 8 bytes: integers or floats).
template <class T>
T byteswapped(T v) {
  static_assert(sizeof(T) == 2 || sizeof(T) == 4 || sizeof(T) == 8);
  using U = std::conditional_t<sizeof(T) == 2, std::uint16_t,
                               std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>;
  U u;
  std::memcpy(&u, &v, sizeof v);
  if constexpr (sizeof(T) == 2) u = __builtin_bswap16(u);
  else if constexpr (sizeof(T) == 4) u = __builtin_bswap32(u);
  else u = __builtin_bswap64(u);
  std::memcpy(&v, &u, sizeof v);
  return v;
}

// Reverses the byte order of every element of `elem_size` bytes (1 is a no-op).
void swap_bytes(std::span<std::byte> data, std::size_t elem_size);

// Header text (NRRD, MetaImage, ITK-SNAP label descriptions): ASCII whitespace trimmed off
// the ends, or split on.
std::string trim(std::string_view s);
std::vector<std::string> split_ws(std::string_view s);
// Bytes from a file quoted in an error message: printable and short.
std::string printable(std::string_view s);

// A whole decimal integer ("+12" and "-3" too), or nothing.
std::optional<std::int64_t> parse_int(std::string_view s);

// Inflates a gzip (or zlib) stream read from `in` at its current position: discards the
// first `skip` decoded bytes, then fills `out`. Concatenated gzip members are one stream.
// Returns the number of bytes written to out (less than out.size() if the stream ended);
// throws FormatError(path, field) on corrupt data.
std::size_t inflate_into(File& in, std::uint64_t skip, std::span<std::byte> out,
                         const std::string& field);

// The container around a deflate stream: gzip (NRRD, .nii.gz) or zlib (MetaImage).
enum class Wrapper { gzip, zlib };

// Writes `data` to `out` as one gzip member (or zlib stream) at zlib `level` (0-9).
void deflate_to(File& out, std::span<const std::byte> data, int level, DType dtype, Wrapper wrapper = Wrapper::gzip);
// The same, into memory: for headers that state the compressed size before the data.
std::vector<std::byte> deflated(std::span<const std::byte> data, int level, DType dtype, Wrapper wrapper,
                                const std::string& path);

// Floating-point voxels almost never repeat as byte strings, so LZ77 matching finds next to
// nothing and costs most of the time; zlib's run-length strategy (runs of equal bytes, e.g.
// zeros, plus Huffman coding) gave the same size 3x faster on float32 volumes here (256^3
// smooth field: ratio 0.902 vs 0.905, 112 vs 34 MB/s). Integer data (CT, label maps) keeps
// the default strategy, where matching pays.
bool deflate_runs_only(DType dtype);

// Checks that an AnyVolume is self-consistent before it is written; returns its byte count.
std::uint64_t checked_volume_bytes(const AnyVolume& v, const std::string& path);

// The data files a detached header names, in order: a list, or a name pattern (NRRD's
// "data file: s%03d.raw 1 40 1", MetaImage's "ElementDataFile = s%03d.raw 1 40 1") made one
// name at a time. A 104-byte header may claim a billion files; readers stat them in order
// and stop at the first one missing, so names are never made ahead of use.
class FileSequence {
 public:
  FileSequence() = default;
  explicit FileSequence(std::vector<std::string> names) : names_(std::move(names)), count_(names_.size()) {}
  FileSequence(std::uint64_t count, std::function<std::string(std::uint64_t)> name)
      : count_(count), name_(std::move(name)) {}
  std::uint64_t size() const { return count_; }
  std::string operator[](std::uint64_t k) const { return name_ ? name_(k) : names_[static_cast<std::size_t>(k)]; }

 private:
  std::vector<std::string> names_;
  std::uint64_t count_ = 0;
  std::function<std::string(std::uint64_t)> name_;
};

// The size of data file `file` named by `header`'s `field`: IoError naming the header and
// field when it is missing or not a regular file.
std::uint64_t data_file_size(const std::string& file, const std::string& header, const std::string& field);

// "dir/name" for a name relative to the folder that holds `file` (absolute names kept);
// FormatError naming `file` when the name holds a NUL.
std::string sibling_path(const std::string& file, const std::string& name);
std::string file_name(const std::string& path);  // last path component ("a/b/" -> "b")
bool ends_with_icase(std::string_view s, std::string_view suffix);
std::string lower(std::string_view s);  // ASCII lower case (header keys, units, extensions)

// Exact, locale-independent double formatting (shortest form that reads back the same).
std::string format_double(double v);

}  // namespace mvtf::io::detail
