// libFuzzer target: arbitrary bytes as the JSON sidecar of a raw volume for
// mvtf::io::read_raw, with a fixed 4 KiB data file beside it (the sidecar's name less
// ".json", its default "file"). Any outcome but a volume or an mvtf::Error (a crash, a
// sanitizer report, another exception, a leak) is a bug.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fuzz_input.hpp"
#include "mvtf/io/raw.hpp"

namespace {
const std::string& sidecar() { return mvtf::fuzz::input_path(".raw.json"); }
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  mvtf::fuzz::limit_volume_bytes();
  std::vector<std::uint8_t> data(4096);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i * 37 + 11);
  const std::string& s = sidecar();
  mvtf::fuzz::write_input(s.substr(0, s.size() - 5), data.data(), data.size());
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mvtf::fuzz::write_input(sidecar(), data, size);
  try {
    const mvtf::AnyVolume v = mvtf::io::read_raw(sidecar());
    volatile std::size_t sink = v.bytes.empty() ? 0 : static_cast<std::size_t>(v.bytes.back());
    (void)sink;
  } catch (const mvtf::Error&) {
  }
  return 0;
}
