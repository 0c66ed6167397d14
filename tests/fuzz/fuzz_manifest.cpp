// libFuzzer target: arbitrary bytes as a dataset manifest (or raw sidecar) for
// mvtf::io::open_dataset, with small NRRD volumes beside it that the seeds name
// (fuzz_a.nrrd, fuzz_multi.nrrd, fuzz_labels.nrrd). Any outcome but a dataset or an
// mvtf::Error (a crash, a sanitizer report, another exception, a leak) is a bug.
#include <cstddef>
#include <cstdint>
#include <filesystem>

#include "fuzz_input.hpp"
#include "mvtf/io/dataset_io.hpp"
#include "mvtf/io/nrrd.hpp"

namespace {
const std::string& manifest() { return mvtf::fuzz::input_path(".json"); }

mvtf::AnyVolume small(int components, mvtf::DType t) {
  mvtf::AnyVolume v;
  v.grid.dims = {4, 3, 2};
  v.dtype = t;
  v.components = components;
  v.bytes.resize(24u * static_cast<std::size_t>(components) * mvtf::dtype_size(t));
  for (std::size_t i = 0; i < v.bytes.size(); ++i) v.bytes[i] = static_cast<std::byte>(i % 3);
  return v;
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  mvtf::fuzz::limit_volume_bytes();
  const std::filesystem::path dir = std::filesystem::path(manifest()).parent_path();
  mvtf::io::write_nrrd((dir / "fuzz_a.nrrd").string(), small(1, mvtf::DType::f32));
  mvtf::io::write_nrrd((dir / "fuzz_multi.nrrd").string(), small(2, mvtf::DType::i16));
  mvtf::io::write_nrrd((dir / "fuzz_labels.nrrd").string(), small(1, mvtf::DType::u8));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mvtf::fuzz::write_input(manifest(), data, size);
  try {
    const mvtf::Dataset d = mvtf::io::open_dataset(manifest());
    (void)d;
  } catch (const mvtf::Error&) {
  }
  return 0;
}
