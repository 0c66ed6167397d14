// `mvtf refine LABELS --seed x,y,z --mode add --group NAME --out refined.nrrd`: feature
// refinement (§4.4) of a TF classification (LABELS, e.g. from `mvtf classify`): region
// growing from seeds within the classified voxels — voxels (--seed), a brush on a slice
// (--brush), or clicks on the 3D view (--screen-seed, picked with the renderer) — or the
// classified voxels inside a screen lasso (--lasso3d); applied to a named group in mode
// new / add / remove, then closed by one voxel. --into continues an earlier refinement.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "guideme_args.hpp"
#include "load.hpp"
#include "mvtf/io/dataset_io.hpp"
#include "mvtf/render/camera.hpp"
#include "mvtf/render/raycaster.hpp"
#include "mvtf/sampling/refine.hpp"
#include "tf_cli.hpp"

namespace mvtf::cli {

namespace {

Index3 parse_voxel(const std::string& s) {
  std::stringstream in(s);
  Index3 v{};
  char c1 = 0, c2 = 0;
  if (!(in >> v[0] >> c1 >> v[1] >> c2 >> v[2]) || c1 != ',' || c2 != ',' || !in.eof())
    throw ArgumentError("expected x,y,z, got '" + s + "'", {}, "--seed");
  return v;
}

void add_refine(CLI::App& app) {
  auto* sub = app.add_subcommand("refine", "Refine TF-classified voxels into named groups (§4.4): region growing, lassos");
  struct Args {
    std::string labels, out, mode = "add", group = "feature";
    std::optional<std::string> into, classes, brush, lasso3d, color;
    std::vector<std::string> seeds, screen_seeds;
    int brush_radius = 2, connectivity = 26;
    LassoView view;
    float pick_threshold = 0.1f;
    bool no_closing = false;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("LABELS", a->labels, "the TF classification (.nrrd, .nii[.gz] or a dataset with labels)")->required();
  sub->add_option("--classes", a->classes, "grow only within these classification ids/names (default: any non-zero)");
  sub->add_option("--seed", a->seeds, "seed voxel x,y,z (repeatable)");
  sub->add_option("--brush", a->brush, "brush on a slice: \"AXIS,INDEX:x,y x,y ...\" (e.g. \"z,40:10,12 20,12\")");
  sub->add_option("--brush-radius", a->brush_radius, "brush radius in pixels")->capture_default_str();
  sub->add_option("--screen-seed", a->screen_seeds, "click on the 3D view sx,sy (repeatable; see --azimuth, --viewport)");
  sub->add_option("--lasso3d", a->lasso3d, "screen lasso on the 3D view \"x,y x,y ...\": the classified voxels inside");
  a->view.add(sub);
  sub->add_option("--pick-threshold", a->pick_threshold, "3D view: opacity a picked voxel must exceed")
      ->capture_default_str();
  sub->add_option("--connectivity", a->connectivity, "region growing: 6, 18 or 26")->capture_default_str();
  sub->add_option("--mode", a->mode, "new, add or remove")->capture_default_str();
  sub->add_option("--group", a->group, "name of the refined group (created if new)")->capture_default_str();
  sub->add_option("--color", a->color, "group colour r,g,b in [0, 1]");
  sub->add_flag("--no-closing", a->no_closing, "skip the one-voxel morphological closing");
  sub->add_option("--into", a->into, "earlier refinement to continue (label file; default: start empty)");
  sub->add_option("--out", a->out, "refined label volume: .nrrd (3D Slicer) or .nii[.gz] (ITK-SNAP)")->required();
  sub->callback([a] {
    const SelectionMode mode = parse_selection_mode(a->mode);
    const LabelVolume classification = load_labels(a->labels);
    const Grid& grid = classification.grid();
    const std::vector<Label> classes =
        a->classes ? parse_label_ids(*a->classes, classification, "--classes") : std::vector<Label>{};
    const Volume<std::uint8_t> allowed = classified_mask(classification, classes);

    Refinement r = a->into ? Refinement(load_labels(*a->into)) : Refinement(grid);
    if (r.grid().dims != grid.dims)
      throw ArgumentError("refinement " + r.grid().describe() + " differs from " + grid.describe(), *a->into, "--into");
    Label id = 0;
    for (const auto& g : r.groups())
      if (g.name == a->group) id = g.id;
    if (id == 0) id = r.add_group(a->group);
    if (a->color) {
      std::stringstream in(*a->color);
      Color c;
      char k1 = 0, k2 = 0;
      if (!(in >> c.r >> k1 >> c.g >> k2 >> c.b) || k1 != ',' || k2 != ',' || !in.eof() || c.r < 0 || c.r > 1 ||
          c.g < 0 || c.g > 1 || c.b < 0 || c.b > 1)
        throw ArgumentError("expected r,g,b in [0, 1], got '" + *a->color + "'", {}, "--color");
      r.set_color(id, c);
    }

    std::vector<Index3> seeds;
    for (const auto& s : a->seeds) seeds.push_back(parse_voxel(s));
    if (a->brush) {
      const auto colon = a->brush->find(':');
      if (colon == std::string::npos) throw ArgumentError("expected AXIS,INDEX:x,y ...", {}, "--brush");
      const std::string head = a->brush->substr(0, colon);
      const auto comma = head.find(',');
      if (comma == std::string::npos) throw ArgumentError("expected AXIS,INDEX before ':'", {}, "--brush");
      const Axis ax = parse_axis(head.substr(0, comma));
      const std::int64_t index = std::stoll(head.substr(comma + 1));
      const auto more = slice_brush_seeds(grid, ax, index, parse_anchors(a->brush->substr(colon + 1)), a->brush_radius);
      seeds.insert(seeds.end(), more.begin(), more.end());
    }
    const auto [width, height] = parse_viewport(a->view.viewport);
    // The 3D view as `mvtf render` draws it with the same options: its layout of the grid.
    const Grid display = a->view.display(grid);
    const render::Camera camera = a->view.camera(grid);
    if (!a->screen_seeds.empty()) {
      // The 3D view shows the classification as tags; picking finds its first opaque voxel.
      auto mv = std::make_shared<MultiVolume>(grid);
      Volume<float> ids(grid);
      for (std::int64_t i = 0; i < ids.size(); ++i) ids[i] = allowed[i];
      mv->add("classified", std::move(ids));
      render::Renderer scene(std::make_shared<render::MultiVolumeSource>(mv, display));
      auto tags = std::make_shared<LabelVolume>(grid);
      for (std::int64_t i = 0; i < allowed.size(); ++i) tags->voxels()[i] = allowed[i];
      scene.set_tags(tags);
      std::vector<imgproc::Point2> pts;
      for (const auto& s : a->screen_seeds) {
        const auto p = parse_pair(s, "--screen-seed");
        pts.push_back({p[0], p[1]});
      }
      const auto more = screen_seeds(scene, camera, width, height, pts, a->pick_threshold);
      std::cout << more.size() << " of " << pts.size() << " screen seeds hit a classified voxel\n";
      seeds.insert(seeds.end(), more.begin(), more.end());
    }
    Volume<std::uint8_t> region(grid);
    if (!seeds.empty()) {
      region = grow_region(allowed, seeds, imgproc::parse_connectivity(a->connectivity));
    } else if (!a->lasso3d) {
      throw ArgumentError("give --seed, --brush, --screen-seed or --lasso3d", {}, "--seed");
    }
    if (a->lasso3d) {
      std::vector<imgproc::Point2> poly;
      for (const auto& p : parse_anchors(*a->lasso3d)) poly.push_back({double(p.x), double(p.y)});
      const VolumeView<const std::uint8_t> placed(allowed.data(), display);  // where the view drew them
      const Volume<std::uint8_t> inside = screen_lasso_region(placed, poly, camera, width, height);
      for (std::int64_t i = 0; i < region.size(); ++i) region[i] = region[i] || inside[i];
    }
    const std::int64_t n = r.apply(id, region, mode, !a->no_closing);
    io::write_labels(a->out, r.export_labels(false));
    std::cout << "group " << id << " '" << a->group << "' (" << selection_mode_name(mode) << "): " << n << " voxels -> "
              << a->out << "\n";
  });
}

const bool registered = register_command(65, add_refine);
}  // namespace

}  // namespace mvtf::cli
