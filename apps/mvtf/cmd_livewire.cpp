// `mvtf livewire DATA --axis z --index 80 --boundary T1c --anchors "x,y ..." --out path.json
// --png path.png`: the live-wire lasso through the anchors (§5.2.3), as JSON and drawn over
// the slice.
#include <cstdio>
#include <fstream>

#include "cli.hpp"
#include "guideme_args.hpp"
#include "mvtf/io/dataset_io.hpp"

namespace mvtf::cli {

namespace {
void add_livewire(CLI::App& app) {
  auto* sub = app.add_subcommand("livewire", "Write the live-wire lasso through anchor clicks on a slice (§5.2.3)");
  struct Args {
    std::string data, axis = "z", anchors, out, png;
    std::int64_t index = 0;
    std::vector<std::string> boundary;
    GuideMeOptions options;
    bool open = false;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("DATA", a->data, "dataset (manifest or volume file)")->required();
  sub->add_option("--axis", a->axis, "slice axis: x, y, z (or inline, crossline, time)")->capture_default_str();
  sub->add_option("--index", a->index, "slice index along the axis")->required();
  sub->add_option("--boundary", a->boundary, "attribute(s) whose edges guide the path, comma-separated")
      ->required()
      ->delimiter(',');
  sub->add_option("--anchors", a->anchors, "anchor clicks, in order: \"x,y x,y ...\"")->required();
  sub->add_flag("--open", a->open, "an open path through the anchors (>= 2) instead of a closed lasso");
  a->options.add_boundary(sub);
  sub->add_option("--out", a->out, "output JSON: {\"pixels\": [[x,y], ...], \"anchors\": ..., \"closed\": ...}")
      ->required();
  sub->add_option("--png", a->png, "also draw the path (yellow) and anchors (red) over the slice");
  sub->callback([a] {
    const Dataset d = io::open_dataset(a->data);
    const Axis axis = parse_axis(a->axis);
    for (const auto& name : a->boundary) (void)d.attributes[name];
    guideme::check_slice_index(d.attributes.grid(), axis, a->index);
    const auto anchors = parse_anchors(a->anchors);
    const auto conf =
        guideme::boundary_confidence(d.attributes, axis, a->index, a->boundary, a->options.params.boundary);
    std::vector<imgproc::Pixel> path;
    if (a->open) {
      if (anchors.size() < 2)
        throw ArgumentError("an open path needs at least 2 anchors, got " + std::to_string(anchors.size()), {},
                            "--anchors");
      guideme::check_anchors(anchors, conf.width, conf.height);
      for (std::size_t i = 0; i + 1 < anchors.size(); ++i) {
        auto seg = guideme::live_wire_path(conf, anchors[i], anchors[i + 1]);
        path.insert(path.end(), seg.begin() + (i == 0 ? 0 : 1), seg.end());
      }
    } else {
      path = guideme::closed_live_wire(conf, anchors);
    }
    // Eq. 5.2 along the path (the closed lasso's step back to its first pixel included).
    double cost = 0;
    const std::size_t steps = a->open ? path.size() - 1 : path.size();
    for (std::size_t i = 0; i < steps; ++i) {
      const auto& p = path[i];
      const auto& q = path[(i + 1) % path.size()];
      const bool diagonal = p.x != q.x && p.y != q.y;
      cost += (diagonal ? 1.4142135623730951 : 1.0) * (1.0 - conf(q.x, q.y));
    }
    nlohmann::json j;
    j["axis"] = std::string(axis_name(axis));
    j["index"] = a->index;
    j["closed"] = !a->open;
    for (const auto& p : anchors) j["anchors"].push_back({p.x, p.y});
    for (const auto& p : path) j["pixels"].push_back({p.x, p.y});
    j["energy"] = cost;
    std::ofstream f(a->out);
    f << j.dump() << "\n";
    if (!f) throw IoError("cannot write the path", a->out);
    if (!a->png.empty()) {
      io::write_png(a->png, lasso_picture(d.attributes[a->boundary[0]], axis, a->index, {}, {}, path, anchors));
    }
    std::printf("%s path of %zu pixels through %zu anchors, energy %.3f; wrote %s%s%s\n", a->open ? "open" : "closed",
                path.size(), anchors.size(), cost, a->out.c_str(), a->png.empty() ? "" : " and ", a->png.c_str());
  });
}

const bool registered = register_command(62, add_livewire);
}  // namespace

}  // namespace mvtf::cli
