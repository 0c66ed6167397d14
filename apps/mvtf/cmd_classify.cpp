// `mvtf classify DATA --tf tf.json --out labels.nrrd [--rgba rgba.nrrd]`: classify every
// voxel with a TF file of any kind into a label volume (one label per TF group, named and
// coloured after the groups) and optionally an RGBA volume of the TF's colours.
#include <cstdio>
#include <iostream>

#include "cli.hpp"
#include "load.hpp"
#include "mvtf/io/dataset_io.hpp"
#include "mvtf/tf/classify.hpp"
#include "tf_cli.hpp"

namespace mvtf::cli {

namespace {
void add_classify(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "classify", "Classify a dataset with a transfer function (any kind, see docs/tf-json.md) into labels");
  struct Args {
    std::string data, tf, out;
    std::optional<std::string> rgba;
    bool quiet = false;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("DATA", a->data, "dataset manifest, folder or volume file")->required();
  sub->add_option("--tf", a->tf, "TF file (JSON, \"mvtf_tf\": 1)")->required();
  sub->add_option("--out", a->out, "label volume: .nrrd (3D Slicer segments), .nii, .nii.gz or .mha (ITK-SNAP), .vti (ParaView)")->required();
  sub->add_option("--rgba", a->rgba, "also write the TF's colours and opacities as a 4-component uint8 volume (.nrrd, .nii(.gz), .mha, ...)");
  sub->add_flag("--quiet", a->quiet, "no progress output");
  sub->callback([a] {
    const TransferFunction tf = read_tf(a->tf);
    const Dataset d = io::open_dataset(a->data);
    const CompiledTF compiled = compile_tf_file(tf, a->tf, d.attributes);
    Classification c;
    c.labels = LabelVolume(d.attributes.grid());
    for (const auto& g : compiled.groups()) c.labels.set_info(to_label_info(g));
    if (a->rgba) c.rgba.emplace(d.attributes.grid());
    classify(compiled, d.attributes, c.labels.voxels().view(), c.rgba ? c.rgba->view() : VolumeView<Rgba8>{},
             progress_bar(a->quiet));
    io::write_labels(a->out, c.labels);
    if (a->rgba) {
      io::write_volume(*a->rgba, rgba_volume_to_any(*c.rgba));
    }
    std::vector<std::int64_t> counts(65536, 0);
    for (Label l : c.labels.voxels().values()) ++counts[l];
    const double total = static_cast<double>(c.labels.voxels().size());
    std::cout << "classified " << d.attributes.grid().describe() << " with a " << kind_name(tf.kind) << " TF"
              << (tf.name.empty() ? "" : " '" + tf.name + "'") << " -> " << a->out << "\n";
    for (const auto& g : tf_groups(tf))
      std::printf("  %5u %-24s %12lld voxels (%.2f%%)\n", static_cast<unsigned>(g.id),
                  (g.name.empty() ? "group " + std::to_string(g.id) : g.name).c_str(),
                  static_cast<long long>(counts[g.id]), 100.0 * static_cast<double>(counts[g.id]) / total);
    std::printf("  %5u %-24s %12lld voxels (%.2f%%)\n", 0u, "(none)", static_cast<long long>(counts[0]),
                100.0 * static_cast<double>(counts[0]) / total);
  });
}

const bool registered = register_command(60, add_classify);
}  // namespace

}  // namespace mvtf::cli
