// `mvtf convert IN OUT`: between formats. OUT's extension picks the writer; a folder
// (trailing slash or no extension) gets a whole dataset (manifest + NRRDs).
#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "load.hpp"
#include "mvtf/io/dataset_io.hpp"

namespace mvtf::cli {

namespace {
void add_convert(CLI::App& app) {
  auto* sub = app.add_subcommand("convert", "Convert a dataset or volume between formats");
  struct Args {
    std::string in, out;
    std::optional<std::string> attribute;
    bool labels = false, raw_encoding = false, big_endian = false;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("IN", a->in, "input dataset or volume")->required();
  sub->add_option("OUT", a->out,
                  "output: .nrrd .nhdr .nii .nii.gz .mha .mhd .vti .raw (+ .raw.json sidecar), or a folder for a dataset")
      ->required();
  sub->add_option("--attribute", a->attribute, "write only this attribute (default: all, as components)");
  sub->add_flag("--labels", a->labels, "write the dataset's label volume as a segmentation instead");
  sub->add_flag("--raw-encoding", a->raw_encoding, "NRRD, MetaImage, VTK image data: no compression");
  sub->add_flag("--big-endian", a->big_endian, "raw: write big-endian voxels");
  sub->callback([a] {
    const std::filesystem::path out(a->out);
    const bool to_folder = ends_with(a->out, "/") || !out.has_extension();
    if (a->labels) {
      io::write_labels(a->out, load_labels(a->in));
    } else if (to_folder) {
      io::save_dataset(io::open_dataset(a->in), a->out);
    } else {
      const Dataset d = io::open_dataset(a->in);
      const AnyVolume v = attributes_as_volume(d, a->attribute);
      io::VolumeWriteOptions o;
      o.compress = !a->raw_encoding;
      o.big_endian = a->big_endian;
      io::write_volume(a->out, v, o);
    }
    std::cout << "wrote " << a->out << "\n";
  });
}

const bool registered = register_command(20, add_convert);
}  // namespace

}  // namespace mvtf::cli
