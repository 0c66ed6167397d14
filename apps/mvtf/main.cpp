// mvtf: explore multivariate volumes from the command line. See `mvtf --help`.
#include <cstdio>
#include <exception>

#include "cli.hpp"
#include "load.hpp"
#include "mvtf/core/error.hpp"
#include "mvtf/core/grid.hpp"

int main(int argc, char** argv) {
  CLI::App app{"mvtf — multivariate transfer function design: read, derive, classify, render volumes"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "mvtf 0.1.0");
  // Before or after the command: its callback runs as the option is parsed, before any
  // command's work.
  app.add_option_function<std::string>(
      "--max-memory",
      [](const std::string& text) { mvtf::set_memory_budget(mvtf::cli::parse_bytes(text, "--max-memory")); },
      "memory one volume may take as read, its float32 copy included (e.g. 8G; default half the RAM, "
      "or MVTF_MAX_MEMORY bytes); a file claiming more is refused before anything is allocated");
  app.fallthrough();
  mvtf::cli::add_registered_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const mvtf::Error& e) {
    std::fprintf(stderr, "mvtf: error: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "mvtf: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mvtf: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
