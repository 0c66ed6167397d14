// libFuzzer target: arbitrary bytes as a TF file's text for mvtf::tf_from_string, the
// parser behind --tf, the studio's feature edits and Python. Any outcome but a TF or an
// mvtf::Error (a crash, a sanitizer report, another exception, a leak) is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "mvtf/tf/tf_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const mvtf::TransferFunction tf = mvtf::tf_from_string(std::string(reinterpret_cast<const char*>(data), size));
    (void)tf;
  } catch (const mvtf::Error&) {
  }
  return 0;
}
