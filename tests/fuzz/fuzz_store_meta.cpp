// libFuzzer target: a bricked store's metadata (its .zattrs, "mvtf_store") as arbitrary
// bytes, over a real 16³ store built at start (two levels, 8³ chunks): mvtf::store::Store
// opens it (metadata, every array's .zarray, the block ranges) and open_store_dataset
// reads its finest level. Any outcome but a dataset or an mvtf::Error (a crash, a
// sanitizer report, another exception, a leak) is a bug.
//
// With MVTF_FUZZ_SEED_DIR set it writes the store's own .zattrs there as the seed and
// exits (scripts/fuzz does that before fuzzing).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>

#include "fuzz_input.hpp"
#include "mvtf/io/dataset_io.hpp"
#include "mvtf/store/build.hpp"
#include "mvtf/store/source.hpp"
#include "mvtf/store/store.hpp"

namespace {
namespace fs = std::filesystem;
const fs::path& store_dir() {
  static const fs::path p = mvtf::fuzz::input_path(".zarr");
  return p;
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  mvtf::fuzz::limit_volume_bytes();
  const fs::path work = store_dir().string() + ".src";
  fs::create_directories(work);
  mvtf::AnyVolume v;
  v.grid.dims = {16, 16, 16};
  v.dtype = mvtf::DType::f32;
  v.bytes.resize(16 * 16 * 16 * sizeof(float));
  float* p = v.as<float>();
  for (int i = 0; i < 16 * 16 * 16; ++i) p[i] = static_cast<float>((i * 37) % 101);
  mvtf::io::write_volume((work / "v.nrrd").string(), v);
  mvtf::store::BuildOptions o;
  o.chunk = {8, 8, 8};
  o.gmm_components = 0;
  const auto source = mvtf::store::open_source((work / "v.nrrd").string(), work.string());
  mvtf::store::build_store(*source, store_dir().string(), o);
  if (const char* seeds = std::getenv("MVTF_FUZZ_SEED_DIR")) {
    fs::create_directories(seeds);
    fs::copy_file(store_dir() / ".zattrs", fs::path(seeds) / "built.zattrs", fs::copy_options::overwrite_existing);
    fs::remove_all(store_dir());
    fs::remove_all(work);
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mvtf::fuzz::write_input((store_dir() / ".zattrs").string(), data, size);
  try {
    const mvtf::store::Store s(store_dir().string());
    const mvtf::Dataset d = mvtf::store::open_store_dataset(store_dir().string(), 64u << 20);
    (void)d;
  } catch (const mvtf::Error&) {
  }
  return 0;
}
