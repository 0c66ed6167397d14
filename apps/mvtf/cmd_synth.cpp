// `mvtf synth NAME --out DIR`: a synthetic dataset with ground truth.
#include <iostream>

#include "cli.hpp"
#include "load.hpp"
#include "mvtf/io/dataset_io.hpp"
#include "mvtf/synth/synth.hpp"

namespace mvtf::cli {

namespace {
void add_synth(CLI::App& app) {
  std::string names;
  for (const auto& n : synth::dataset_names()) names += (names.empty() ? "" : ", ") + n;
  auto* sub = app.add_subcommand("synth", "Generate a synthetic dataset with ground truth (" + names + ")");
  struct Args {
    std::string name, out, size;
    std::uint64_t seed = 1;
    bool quiet = false;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("NAME", a->name, "dataset: " + names)->required();
  sub->add_option("--out", a->out, "output folder (manifest.json + NRRD volumes)")->required();
  sub->add_option("--size", a->size, "N or X,Y,Z (default: the dataset's own size)");
  sub->add_option("--seed", a->seed, "random seed; the same seed gives the same bytes");
  sub->add_flag("--quiet", a->quiet, "no progress output");
  sub->callback([a] {
    synth::SynthOptions o;
    if (!a->size.empty()) o.size = parse_extent(a->size, "--size");
    o.seed = a->seed;
    o.progress = progress_bar(a->quiet);
    const Dataset d = synth::make_dataset(a->name, o);
    io::save_dataset(d, a->out);
    std::cout << "wrote " << a->name << " (" << d.attributes.grid().describe() << ", "
              << d.attributes.size() << " attributes) to " << a->out << "\n";
  });
}

const bool registered = register_command(30, add_synth);
}  // namespace

}  // namespace mvtf::cli
