// The fuzz targets hand their input to the readers as a file (the readers take paths):
// one file per process, rewritten for every input, under $TMPDIR.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace mvtf::fuzz {

inline const std::string& input_path(const char* suffix) {
  static const std::string path = [&] {
    const char* tmp = std::getenv("TMPDIR");
    return std::string(tmp && *tmp ? tmp : "/tmp") + "/mvtf_fuzz_" + std::to_string(getpid()) + suffix;
  }();
  return path;
}

inline void write_input(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
}

// Caps what a header may make the reader allocate, far below libFuzzer's RSS limit, so a
// plausible-but-large size is a FormatError rather than an out-of-memory report.
inline void limit_volume_bytes() { setenv("MVTF_MAX_MEMORY", "67108864", 1); }

}  // namespace mvtf::fuzz
