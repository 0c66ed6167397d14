// `mvtf derive DATA --attr SPEC ... --out DIR`: a new dataset with derived attributes added
// (gradient magnitude, occlusion, adaptive statistics, size; §3.2; and the seismic
// instantaneous attributes, semblance and phase entropy of §4.7.2).
#include <chrono>
#include <cstdio>

#include "cli.hpp"
#include "mvtf/attributes/derive.hpp"
#include "mvtf/io/dataset_io.hpp"

namespace mvtf::cli {

namespace {
void add_derive(CLI::App& app) {
  auto* sub =
      app.add_subcommand("derive", "Add derived attributes (gradient, occlusion, statistics, size, seismic) to a dataset");
  struct Args {
    std::string data, out, source;
    std::vector<std::string> attrs;
    bool quiet = false;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("DATA", a->data, "dataset manifest or volume file")->required();
  sub->add_option("--attr", a->attrs,
                  "attribute to derive, repeatable: gradmag | occlusion[:R=40,eta=0.005] | "
                  "stats[:rmax=8,conf=0.1,normality=0.999,radius=0|1] | "
                  "size[:range=LO-HI,min=2,max=32,levels=4,contrast=0.05,polarity=both|bright|dark] | "
                  "instantaneous | semblance[:traces=1,samples=4] | phase_entropy[:bins=16,traces=2,samples=1] "
                  "(seismic kinds: traces along z)")
      ->required();
  sub->add_option("--source", a->source, "attribute to derive from (default: the context attribute)");
  sub->add_option("--out", a->out, "output folder (manifest.json + NRRD volumes)")->required();
  sub->add_flag("--quiet", a->quiet, "no progress output");
  sub->callback([a] {
    std::vector<attributes::AttributeSpec> specs;
    for (const auto& text : a->attrs) specs.push_back(attributes::parse_attribute_spec(text));
    Dataset d = io::open_dataset(a->data);
    const std::string source =
        a->source.empty() ? d.attributes.at(d.attributes.context_index()).name : d.attributes[a->source].name;
    const Progress progress = progress_bar(a->quiet);
    std::string log;
    for (const auto& spec : specs) {
      const auto t0 = std::chrono::steady_clock::now();
      attributes::derive(d.attributes, source, spec, progress);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      for (const auto& name : attributes::derived_attribute_names(spec)) {
        const Attribute& at = d.attributes[name];
        std::printf("%-14s [%g, %g]  from %s by %s (%.2f s)\n", name.c_str(), at.range.min, at.range.max,
                    source.c_str(), spec.text.c_str(), s);
      }
      log += (log.empty() ? "" : "; ") + spec.text;
    }
    d.description += (d.description.empty() ? "" : " ") + std::string("Derived from ") + source + ": " + log + ".";
    io::save_dataset(d, a->out);
    std::printf("wrote %s (%zu attributes) to %s\n", d.name.c_str(), d.attributes.size(), a->out.c_str());
  });
}

const bool registered = register_command(70, add_derive);
}  // namespace

}  // namespace mvtf::cli
