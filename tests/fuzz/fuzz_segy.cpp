// libFuzzer target: arbitrary bytes as a SEG-Y file for mvtf::io::read_segy (through
// segyio). Any outcome but a cube or an mvtf::Error (a crash, a sanitizer report, another
// exception, a leak) is a bug.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "mvtf/io/segy.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  mvtf::fuzz::limit_volume_bytes();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = mvtf::fuzz::input_path(".sgy");
  mvtf::fuzz::write_input(path, data, size);
  try {
    const mvtf::io::SegyCube c = mvtf::io::read_segy(path);
    volatile float sink = c.samples.size() ? c.samples[c.samples.size() - 1] : 0.0f;
    (void)sink;
  } catch (const mvtf::Error&) {
  }
  return 0;
}
