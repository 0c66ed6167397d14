// Zarr v2 arrays of float32 (the Zarr storage specification, version 2): a folder with a
// `.zarray` JSON and one file per chunk, named "cz.cy.cx" (dimension_separator "."),
// shape and chunks listed slowest axis first, C order. mvtf volumes are x fastest, so
// a Zarr array of shape (z, y, x) holds exactly our memory layout. Edge chunks are
// stored full size, padded with the fill value, as the specification requires.
//
// Compressors are the numcodecs ones zarr-python decodes without plug-ins:
//   blosc  {"id":"blosc","cname":"lz4"|"zstd","clevel":L,"shuffle":1,"blocksize":0}
//   zstd   {"id":"zstd","level":L}
//   none   null
// blosc with byte shuffle and lz4 is the default: float seismic data barely compresses,
// and lz4 keeps the build above disk speed on two cores.
#pragma once

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "mvtf/core/grid.hpp"

namespace mvtf::store {

struct Codec {
  enum class Kind { blosc_lz4, blosc_zstd, zstd, none };
  Kind kind = Kind::blosc_lz4;
  int level = 5;  // blosc clevel 0-9, zstd level 1-22
  bool operator==(const Codec&) const = default;
};

// "blosc" (= "blosc-lz4"), "blosc-zstd", "zstd", "none"; an optional ":LEVEL" suffix.
Codec parse_codec(std::string_view text);
std::string codec_name(const Codec& c);
nlohmann::json codec_to_json(const Codec& c);
// The "compressor" of a .zarray; FormatError naming `file` for anything numcodecs-only.
Codec codec_from_json(const nlohmann::json& j, const std::string& file);

// Compressed bytes of `count` floats.
std::vector<std::byte> encode_floats(const Codec& c, const float* data, std::size_t count);
// Decodes into exactly `count` floats; FormatError naming `file` when the bytes do not
// decode to that size.
void decode_floats(const Codec& c, const std::byte* data, std::size_t size, float* out, std::size_t count,
                   const std::string& file);

// A float32 3D Zarr v2 array. dims and chunk are x, y, z here (reversed in the JSON).
struct ZarrArray {
  Index3 dims{0, 0, 0};
  Index3 chunk{64, 64, 64};
  Codec codec;
  float fill_value = 0;

  Index3 chunk_grid() const;
  std::int64_t chunk_voxels() const { return chunk[0] * chunk[1] * chunk[2]; }
  static std::string chunk_key(const Index3& c);  // "cz.cy.cx"
};

void write_zarray(const std::filesystem::path& dir, const ZarrArray& a);
ZarrArray read_zarray(const std::filesystem::path& dir);

// Writes `bytes` to `file` through a temporary file in the same folder and a rename, so
// a killed writer leaves either the whole file or none (a stale temp file at worst, which
// readers ignore: it does not have a chunk's name).
void write_file_atomic(const std::filesystem::path& file, const void* data, std::size_t size);
void write_json_atomic(const std::filesystem::path& file, const nlohmann::json& j);
nlohmann::json read_json_file(const std::filesystem::path& file);
// Whole file into `out`; false when it does not exist.
bool read_file(const std::filesystem::path& file, std::vector<std::byte>& out);
// Removes the temporary files a killed writer left in `dir`.
void remove_stale_temporaries(const std::filesystem::path& dir);

}  // namespace mvtf::store
