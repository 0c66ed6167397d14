// Runs the built `mvtf` command for the end-to-end tests: its exit status and everything it
// printed (stdout and stderr together, as a user sees it).
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace mvtf::testing {

struct Cli {
  int status;  // exit status, -1 when it did not exit normally
  std::string out;
};

inline Cli mvtf_cli(const std::string& args) {
  const std::string cmd = std::string(MVTF_BIN_DIR) + "/mvtf " + args + " 2>&1";
  Cli r{-1, {}};
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), p)) r.out += buf.data();
  const int status = pclose(p);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace mvtf::testing
