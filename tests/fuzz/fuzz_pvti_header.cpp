// libFuzzer target: arbitrary bytes as a .pvti file for mvtf::io::read_pvti (its pieces
// resolve beside it, where there are none). Any outcome but a volume or an mvtf::Error (a
// crash, a sanitizer report, another exception, a leak) is a bug.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "mvtf/io/vtk_image.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  mvtf::fuzz::limit_volume_bytes();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = mvtf::fuzz::input_path(".pvti");
  mvtf::fuzz::write_input(path, data, size);
  try {
    const mvtf::AnyVolume v = mvtf::io::read_pvti(path);
    volatile std::size_t sink = v.bytes.empty() ? 0 : static_cast<std::size_t>(v.bytes.back());
    (void)sink;
  } catch (const mvtf::Error&) {
  }
  return 0;
}
