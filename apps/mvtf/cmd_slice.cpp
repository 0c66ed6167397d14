// `mvtf slice DATA --axis z --index 40 --attribute T1c --out s.png`: one slice as a
// colour-mapped PNG, optionally with the dataset's labels blended over it; --origin lower
// draws row 0 at the bottom (maps).
#include <algorithm>
#include <iostream>

#include "cli.hpp"
#include "load.hpp"
#include "mvtf/core/quantize.hpp"
#include "mvtf/core/slice.hpp"
#include "mvtf/io/dataset_io.hpp"
#include "mvtf/render/colormap.hpp"

namespace mvtf::cli {

namespace {
void flip_rows(io::Raster& r) {
  const std::size_t row = static_cast<std::size_t>(r.width) * static_cast<std::size_t>(r.channels);
  for (int y = 0; y < r.height / 2; ++y)
    std::swap_ranges(r.pixels.begin() + static_cast<std::ptrdiff_t>(row * static_cast<std::size_t>(y)),
                     r.pixels.begin() + static_cast<std::ptrdiff_t>(row * static_cast<std::size_t>(y + 1)),
                     r.pixels.begin() + static_cast<std::ptrdiff_t>(row * static_cast<std::size_t>(r.height - 1 - y)));
}

void add_slice(CLI::App& app) {
  auto* sub = app.add_subcommand("slice", "Write an axis-aligned slice of one attribute as a PNG");
  struct Args {
    std::string data, axis = "z", colormap = "gray", out, origin = "upper";
    std::optional<std::int64_t> index;
    std::optional<std::string> attribute;
    std::vector<float> window;
    bool labels = false;
    std::string label_file;
    float opacity = 0.4f;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("DATA", a->data, "dataset or volume file")->required();
  sub->add_option("--axis", a->axis, "x, y, z (or inline, crossline, time)");
  sub->add_option("--index", a->index, "slice index (default: the middle one)");
  sub->add_option("--attribute", a->attribute, "attribute name (default: the context attribute)");
  sub->add_option("--colormap", a->colormap, "gray, viridis, magma, seismic, hot");
  sub->add_option("--window", a->window, "LO HI value window (default: 1st-99th percentile of the attribute)")
      ->expected(2);
  sub->add_flag("--labels", a->labels, "blend the dataset's label colours over the slice");
  sub->add_option("--label-file", a->label_file, "blend this label volume (.nrrd, .nii) over the slice instead");
  sub->add_option("--opacity", a->opacity, "label overlay opacity (0..1)")->check(CLI::Range(0.0f, 1.0f));
  sub->add_option("--origin", a->origin,
                  "where row 0 of the slice goes: upper (default, as medical viewers draw) or lower (maps, whose "
                  "latitude grows with y: north up)")
      ->check(CLI::IsMember({"upper", "lower"}));
  sub->add_option("--out", a->out, "output PNG")->required();
  sub->callback([a] {
    const Dataset d = io::open_dataset(a->data);
    const Attribute& attr =
        a->attribute ? d.attributes[*a->attribute] : d.attributes.at(d.attributes.context_index());
    const Axis axis = parse_axis(a->axis);
    const std::int64_t index = a->index.value_or(slice_count(d.attributes.grid(), axis) / 2);
    const Range window = a->window.size() == 2 ? Range{a->window[0], a->window[1]}
                                               : robust_range(attr.volume->view(), 1, 99);
    const auto img = extract_slice<float>(attr.volume->view(), axis, index);
    io::Raster raster = colorize(img, Colormap::named(a->colormap), window);
    if (!a->label_file.empty()) {
      const LabelVolume l = load_labels(a->label_file);
      if (l.grid().dims != d.attributes.grid().dims)
        throw ArgumentError("label volume " + l.grid().describe() + " does not match the dataset grid " +
                                d.attributes.grid().describe(),
                            a->label_file, "--label-file");
      overlay_labels(raster, extract_slice<Label>(l.voxels().view(), axis, index), l, a->opacity);
    } else if (a->labels) {
      if (!d.labels) throw ArgumentError("dataset has no label volume", a->data, "--labels");
      overlay_labels(raster, extract_slice<Label>(d.labels->voxels().view(), axis, index), *d.labels, a->opacity);
    }
    if (a->origin == "lower") flip_rows(raster);
    io::write_png(a->out, raster);
    std::cout << "wrote " << a->out << " (" << attr.name << ", " << axis_name(axis) << " = " << index << ", "
              << raster.width << "x" << raster.height << ")\n";
  });
}

const bool registered = register_command(40, add_slice);
}  // namespace

}  // namespace mvtf::cli
