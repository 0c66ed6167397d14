// libFuzzer target: a bricked store's Zarr array as arbitrary bytes: the text before the
// first NUL is the array's .zarray (mvtf::store::read_zarray), the bytes after it one
// chunk, decoded with the codec it names (decode_floats), as the brick cache reads it.
// Any outcome but an array and its floats or an mvtf::Error (a crash, a sanitizer report,
// another exception, a leak) is a bug.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "fuzz_input.hpp"
#include "mvtf/core/error.hpp"
#include "mvtf/store/zarr.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path dir = mvtf::fuzz::input_path(".zarr");
  std::filesystem::create_directories(dir);
  const std::size_t meta = static_cast<std::size_t>(std::find(data, data + size, 0) - data);
  mvtf::fuzz::write_input((dir / ".zarray").string(), data, meta);
  try {
    const mvtf::store::ZarrArray a = mvtf::store::read_zarray(dir);
    // A chunk of at most 64³ floats: read_zarray bounds what the array may claim, and the
    // decoder must refuse bytes that do not decode to exactly that many.
    const auto count = static_cast<std::size_t>(std::min<std::int64_t>(a.chunk_voxels(), 64 * 64 * 64));
    std::vector<float> out(count);
    const std::size_t chunk = meta < size ? size - meta - 1 : 0;
    mvtf::store::decode_floats(a.codec, reinterpret_cast<const std::byte*>(data + meta + (meta < size ? 1 : 0)), chunk,
                               out.data(), count, "chunk");
  } catch (const mvtf::Error&) {
  }
  return 0;
}
