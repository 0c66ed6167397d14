// mvtf.sampling: sample-based TFs and feature refinement (src/mvtf/sampling, §4.3–§4.4) —
// slice selections (lasso, brush, magic wand), sample queries, KDE HDTFs and Gaussian TFs
// on a FastMap projection, and the spatial refinement of classified voxels into named
// feature groups (region growing, 3D lasso, closing).
#include "bind_learn.hpp"
#include "bind_render.hpp"
#include "bind_tf.hpp"
#include "mvtf/sampling/generate.hpp"
#include "mvtf/sampling/lock.hpp"
#include "mvtf/sampling/query.hpp"
#include "mvtf/sampling/refine.hpp"
#include "mvtf/sampling/selection.hpp"

namespace mvtf::python {

namespace {

std::vector<imgproc::Pixel> stroke_of(const py::handle& obj, const char* what) {
  auto a = to_carray<std::int64_t>(obj, what);
  if (a.ndim() != 2 || a.shape(1) != 2) throw ArgumentError("expected (x, y) pairs", {}, what);
  std::vector<imgproc::Pixel> out;
  for (py::ssize_t i = 0; i < a.shape(0); ++i) out.push_back({static_cast<int>(a.at(i, 0)), static_cast<int>(a.at(i, 1))});
  return out;
}

std::vector<imgproc::Point2> points_of(const py::handle& obj, const char* what) {
  auto a = to_carray<double>(obj, what);
  if (a.ndim() != 2 || a.shape(1) != 2) throw ArgumentError("expected (x, y) points", {}, what);
  std::vector<imgproc::Point2> out;
  for (py::ssize_t i = 0; i < a.shape(0); ++i) out.push_back({a.at(i, 0), a.at(i, 1)});
  return out;
}

std::vector<Index3> voxels_of(const py::handle& obj, const char* what) {
  auto a = to_carray<std::int64_t>(obj, what);
  if (a.ndim() != 2 || a.shape(1) != 3) throw ArgumentError("expected (x, y, z) voxels", {}, what);
  std::vector<Index3> out;
  for (py::ssize_t i = 0; i < a.shape(0); ++i) out.push_back({a.at(i, 0), a.at(i, 1), a.at(i, 2)});
  return out;
}

py::array voxels_array(const std::vector<Index3>& v) {
  std::vector<std::int64_t> flat;
  flat.reserve(v.size() * 3);
  for (const auto& p : v) flat.insert(flat.end(), p.begin(), p.end());
  return adopt(std::move(flat), {static_cast<py::ssize_t>(v.size()), 3});
}

// A 0/1 (z, y, x) mask copied into a library volume (the kernels take owning volumes or
// views of uint8; non-zero = set).
Volume<std::uint8_t> mask_volume(const py::handle& obj, const Grid& like, const char* what) {
  auto m = nonzero_mask(obj, what);
  const auto view = view_of<std::uint8_t>(m, what, &like);
  return Volume<std::uint8_t>(view.grid(), std::vector<std::uint8_t>(view.data(), view.data() + view.size()));
}

Grid grid_of(const py::object& obj) {
  if (py::isinstance<PyDataset>(obj)) return obj.cast<const PyDataset&>().attributes.grid();
  if (py::isinstance<LabelVolume>(obj)) return obj.cast<const LabelVolume&>().grid();
  return obj.cast<Grid>();
}

TfGroup group_of(const py::handle& obj) {
  TfGroup g;
  if (py::isinstance<py::int_>(obj)) {
    g.id = checked_label(obj.cast<int>(), "groups");
    return g;
  }
  const auto d = obj.cast<py::dict>();
  g.id = checked_label(d["id"].cast<int>(), "groups");
  if (d.contains("name")) g.name = d["name"].cast<std::string>();
  if (d.contains("color")) {
    const auto c = d["color"].cast<std::array<float, 3>>();
    g.color = {c[0], c[1], c[2]};
  } else {
    const auto c = default_label_color(g.id);
    g.color = {c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f};
  }
  return g;
}

SelectionMode mode_of(const std::string& s) { return parse_selection_mode(s); }

MagicWandParams wand_params(double K, double v, int iterations, int brush_radius, double threshold) {
  MagicWandParams p;
  p.K = K;
  p.v = v;
  p.iterations = iterations;
  p.brush_radius = brush_radius;
  p.threshold = threshold;
  return p;
}

py::list groups_list(const Refinement& r) {
  py::list out;
  for (const auto& g : r.groups()) {
    py::dict d;
    d["id"] = g.id;
    d["name"] = g.name;
    d["color"] = py::make_tuple(g.color.r, g.color.g, g.color.b);
    d["visible"] = g.visible;
    out.append(d);
  }
  return out;
}

std::optional<Color> color_of(const std::optional<std::array<float, 3>>& c) {
  if (!c) return std::nullopt;
  return Color{(*c)[0], (*c)[1], (*c)[2]};
}

void bind_selection(py::module_& m) {
  m.def(
      "lasso_selection",
      [](py::object polygon, int width, int height) {
        return adopt_image(lasso_selection(points_of(polygon, "polygon"), width, height));
      },
      py::arg("polygon"), py::arg("width"), py::arg("height"),
      "The pixels of a width x height slice inside the closed polygon ((n, 2) x, y) plus its outline, (height, "
      "width) uint8.");
  m.def(
      "brush_selection",
      [](py::object stroke, int radius, int width, int height) {
        return adopt_image(brush_selection(stroke_of(stroke, "stroke"), radius, width, height));
      },
      py::arg("stroke"), py::arg("radius"), py::arg("width"), py::arg("height"));
  m.def(
      "magic_wand",
      [](const carray<float>& slice, std::pair<float, float> range, py::object stroke, double K, double v,
         int iterations, int brush_radius, double threshold, bool density) {
        const auto img = image_from<float>(slice, "slice");
        const auto s = stroke_of(stroke, "stroke");
        const auto p = wand_params(K, v, iterations, brush_radius, threshold);
        const Range r{range.first, range.second};
        if (density) {
          Image<float> d;
          {
            py::gil_scoped_release nogil;
            d = magic_wand_density(img, r, s, p);
          }
          return adopt_image(std::move(d));
        }
        Image<std::uint8_t> w;
        {
          py::gil_scoped_release nogil;
          w = magic_wand(img, r, s, p);
        }
        return adopt_image(std::move(w));
      },
      py::arg("slice"), py::arg("range"), py::arg("stroke"), py::kw_only(), py::arg("K") = 30.0, py::arg("v") = 1.0,
      py::arg("iterations") = 100, py::arg("brush_radius") = 2, py::arg("threshold") = 0.1,
      py::arg("density") = false,
      "Magic wand (eq. 4.3): seeds brushed along `stroke` diffused over the slice; 1 where the density exceeds "
      "`threshold` ((height, width) uint8), or the float density itself with density=True.");
  m.def(
      "combine_selection",
      [](const carray<std::uint8_t>& target, const carray<std::uint8_t>& region, const std::string& mode) {
        auto t = target.size() ? image_from<std::uint8_t>(target, "target") : Image<std::uint8_t>{};
        combine_selection(t, image_from<std::uint8_t>(region, "region"), mode_of(mode));
        return adopt_image(std::move(t));
      },
      py::arg("target"), py::arg("region"), py::arg("mode") = "add",
      "target with region applied: 'new', 'add' (union) or 'remove' (difference); a new 0/1 array.");
}

void bind_samples(py::module_& m) {
  py::class_<SampleSet, std::shared_ptr<SampleSet>>(m, "SampleSet",
                                                    "Selected voxels and their values (§4.2.1).")
      .def_readonly("attributes", &SampleSet::attributes)
      .def_property_readonly("ranges",
                             [](const SampleSet& s) {
                               py::list out;
                               for (const auto& r : s.ranges) out.append(py::make_tuple(r.min, r.max));
                               return out;
                             })
      .def_property_readonly("values",
                             [](py::object self) {
                               auto& s = self.cast<SampleSet&>();
                               return py::array(py::dtype::of<float>(),
                                                {static_cast<py::ssize_t>(s.count()), static_cast<py::ssize_t>(s.dim())},
                                                s.values.data(), self);
                             },
                             "(count, attributes) float32, a view")
      .def_property_readonly("voxels", [](const SampleSet& s) { return voxels_array(s.voxels); },
                             "(count, 3) int64 (x, y, z)")
      .def("__len__", &SampleSet::count)
      .def("append", &SampleSet::append, py::arg("other"));
  m.def(
      "query_samples",
      [](const PyDataset& d, py::object axis, py::object index, py::object selection, py::object mask,
         std::vector<std::string> attributes) {
        const MultiVolume mv = snapshot(d);
        if (!mask.is_none()) {
          if (!axis.is_none()) throw ArgumentError("give either axis/index/selection or mask", {}, "mask");
          const auto m = mask_volume(mask, mv.grid(), "mask");
          return std::make_shared<SampleSet>(query_samples(mv, m.view(), attributes));
        }
        if (axis.is_none() || index.is_none() || selection.is_none())
          throw ArgumentError("needs axis, index and selection (or mask)", {}, "selection");
        const auto sel = image_from<std::uint8_t>(nonzero_mask(selection, "selection"), "selection");
        return std::make_shared<SampleSet>(
            query_samples(mv, parse_axis(axis.cast<std::string>()), index.cast<std::int64_t>(), sel, attributes));
      },
      py::arg("dataset"), py::kw_only(), py::arg("axis") = py::none(), py::arg("index") = py::none(),
      py::arg("selection") = py::none(), py::arg("mask") = py::none(),
      py::arg("attributes") = std::vector<std::string>{},
      "The samples of a slice selection ((height, width), non-zero = selected) or of a (z, y, x) mask, over "
      "`attributes` (default all).");
  m.def(
      "sample_joint_histograms",
      [](const PyDataset& d, std::vector<std::string> order, const std::string& axis, std::int64_t index,
         const carray<std::uint8_t>& selection, int bins) {
        const MultiVolume mv = snapshot(d);
        auto hs = sample_joint_histograms(mv, order, parse_axis(axis), index, image_from<std::uint8_t>(selection, "selection"), bins);
        py::list out;
        for (auto& h : hs) out.append(joint_histogram_tuple(std::move(h)));
        return out;
      },
      py::arg("dataset"), py::arg("order"), py::arg("axis"), py::arg("index"), py::arg("selection"),
      py::arg("bins") = kDefaultBins,
      "jch(a_1, a_2) ... jch(a_N-1, a_N) over the selected slice region: [(counts[bx, by], xedges, yedges)].");
}

void bind_generate(py::module_& m) {
  m.def(
      "kde_transfer_function",
      [](std::vector<std::shared_ptr<SampleSet>> samples, py::list groups, int bins, double threshold, double factor,
         float opacity, const std::string& name) {
        std::vector<SampleSet> sets;
        for (const auto& s : samples) sets.push_back(*s);
        std::vector<TfGroup> g;
        for (auto item : groups) g.push_back(group_of(item));
        KdeTfParams p{bins, threshold, factor, opacity};
        py::gil_scoped_release nogil;
        return std::make_shared<TransferFunction>(kde_transfer_function(sets, g, p, name));
      },
      py::arg("samples"), py::arg("groups"), py::kw_only(), py::arg("bins") = kDefaultBins,
      py::arg("threshold") = 0.15, py::arg("factor") = 0.0, py::arg("opacity") = 1.0f, py::arg("name") = "kde",
      "A KDE HDTF (§4.3.2), one group per sample set; groups: ids or {'id', 'name', 'color'}.");
  m.def(
      "add_kde_group",
      [](TransferFunction& tf, const SampleSet& samples, py::object group, int bins, double threshold, double factor,
         float opacity) { add_kde_group(tf, samples, group_of(group), {bins, threshold, factor, opacity}); },
      py::arg("tf"), py::arg("samples"), py::arg("group"), py::kw_only(), py::arg("bins") = kDefaultBins,
      py::arg("threshold") = 0.15, py::arg("factor") = 0.0, py::arg("opacity") = 1.0f,
      "Adds (or replaces) a KDE group of an HDTF, in place.");
  m.def("selection_coverage", &selection_coverage, py::arg("tf"), py::arg("samples"),
        "The fraction of the samples the TF classifies, each at its own values.");
  m.def(
      "kde_threshold_keeping",
      [](const SampleSet& samples, double keep, int bins, double factor, const std::vector<std::string>& locked) {
        std::vector<HdAxis> axes = hdtf_axes(samples);
        lock_named_axes(axes, locked);
        return kde_threshold_keeping(samples, axes, keep, {bins, 0.15, factor, 1.0f});
      },
      py::arg("samples"), py::arg("keep"), py::kw_only(), py::arg("bins") = kDefaultBins, py::arg("factor") = 0.0,
      py::arg("locked") = std::vector<std::string>{},
      "The largest KDE threshold whose HDTF keeps at least the share `keep` of the samples.");
  m.def(
      "gmm_transfer_function",
      [](const SampleSet& samples, int k, int max_iterations, double tolerance, std::uint64_t seed, int bins,
         float opacity, float cutoff, int first_id, std::string group_name, const std::string& name) {
        GmmTfParams p;
        p.gmm.k = k;
        p.gmm.max_iterations = max_iterations;
        p.gmm.tolerance = tolerance;
        p.gmm.seed = seed;
        p.fastmap.seed = seed;
        p.bins = bins;
        p.opacity = opacity;
        p.cutoff = cutoff;
        p.first_id = checked_label(first_id, "first_id");
        p.group_name = std::move(group_name);
        GmmTf r;
        {
          py::gil_scoped_release nogil;
          r = gmm_transfer_function(samples, p, name);
        }
        py::dict d;
        d["tf"] = std::make_shared<TransferFunction>(std::move(r.tf));
        d["mixture"] = std::make_shared<GaussianMixture>(std::move(r.mixture));
        d["projection"] = PyProjection{r.projection};
        const auto n = static_cast<py::ssize_t>(r.coordinates.size() / 2);
        d["coordinates"] = adopt(std::move(r.coordinates), {n, 2});
        return d;
      },
      py::arg("samples"), py::kw_only(), py::arg("k") = 3, py::arg("max_iterations") = 100,
      py::arg("tolerance") = 1e-3, py::arg("seed") = 1, py::arg("bins") = kDefaultBins, py::arg("opacity") = 1.0f,
      py::arg("cutoff") = 3.0f, py::arg("first_id") = 1, py::arg("group_name") = "component",
      py::arg("name") = "gmm",
      "Gaussian TFs on a projection (§4.3.3): FastMap of the samples, k-means + EM, one Gaussian widget and group "
      "per component: {'tf' (kind 'projected'), 'mixture', 'projection', 'coordinates'}.");
}

void bind_refinement(py::module_& m) {
  m.def(
      "classified_mask",
      [](const LabelVolume& labels, std::vector<int> groups) {
        std::vector<Label> g;
        for (int id : groups) g.push_back(checked_label(id, "groups"));
        return adopt_volume(classified_mask(labels, g));
      },
      py::arg("labels"), py::arg("groups") = std::vector<int>{},
      "1 where the label is in `groups` (default: any non-zero), (z, y, x) uint8.");
  m.def(
      "grow_region",
      [](py::object allowed, py::object seeds, int connectivity) {
        auto a = nonzero_mask(allowed, "allowed");
        const auto view = view_of<std::uint8_t>(a, "allowed");
        const auto s = voxels_of(seeds, "seeds");
        Volume<std::uint8_t> out;
        {
          py::gil_scoped_release nogil;
          out = grow_region(view, s, imgproc::parse_connectivity(connectivity));
        }
        return adopt_volume(std::move(out));
      },
      py::arg("allowed"), py::arg("seeds"), py::kw_only(), py::arg("connectivity") = 26,
      "The connected components of `allowed` ((z, y, x), non-zero) containing a seed ((n, 3) x, y, z).");
  m.def(
      "close_one_voxel",
      [](py::object mask) {
        py::array a = py::array::ensure(mask);
        if (!a || a.ndim() != 3) throw ArgumentError("expected a (z, y, x) array", {}, "mask");
        Grid g;
        g.dims = {a.shape(2), a.shape(1), a.shape(0)};
        auto v = mask_volume(mask, g, "mask");
        close_one_voxel(v);
        return adopt_volume(std::move(v));
      },
      py::arg("mask"), "Morphological closing by the 3x3x3 cube (a new 0/1 array).");
  m.def(
      "slice_brush_seeds",
      [](py::object grid, const std::string& axis, std::int64_t index, py::object stroke, int radius) {
        return voxels_array(slice_brush_seeds(grid_of(grid), parse_axis(axis), index, stroke_of(stroke, "stroke"), radius));
      },
      py::arg("grid"), py::arg("axis"), py::arg("index"), py::arg("stroke"), py::arg("radius") = 2,
      "§4.4.3: the voxels (x, y, z) under a brush stroke on a slice, as seeds.");
  m.def(
      "screen_seeds",
      [](const PyRenderer& r, const render::Camera& camera, int width, int height, py::object points,
         float threshold) {
        return voxels_array(screen_seeds(r.renderer, camera, width, height, points_of(points, "points"), threshold));
      },
      py::arg("renderer"), py::arg("camera"), py::arg("width"), py::arg("height"), py::arg("points"),
      py::arg("threshold") = 0.3f, "§4.4.1: the first voxel along each screen point's ray above the opacity threshold.");
  m.def(
      "screen_lasso_region",
      [](py::object allowed, py::object polygon, const render::Camera& camera, int width, int height) {
        auto a = nonzero_mask(allowed, "allowed");
        return adopt_volume(
            screen_lasso_region(view_of<std::uint8_t>(a, "allowed"), points_of(polygon, "polygon"), camera, width, height));
      },
      py::arg("allowed"), py::arg("polygon"), py::arg("camera"), py::arg("width"), py::arg("height"),
      "§4.4.2: the voxels of `allowed` inside the back-projection of the screen polygon.");

  py::class_<Refinement, std::shared_ptr<Refinement>>(
      m, "Refinement", "Named feature groups refined from classified voxels (§4.4); a voxel belongs to one group.")
      .def(py::init([](py::object obj) {
             if (py::isinstance<LabelVolume>(obj)) return std::make_shared<Refinement>(obj.cast<LabelVolume>());
             return std::make_shared<Refinement>(grid_of(obj));
           }),
           py::arg("grid"), "Empty over a Grid or Dataset's grid, or continuing from a Labels (copied).")
      .def_property_readonly("voxels",
                             [](py::object self) {
                               const auto& v = self.cast<const Refinement&>().voxels();
                               py::array a = volume_array(const_cast<Label*>(v.data()), v.grid(), 1, self);
                               a.attr("setflags")(py::arg("write") = false);
                               return a;
                             },
                             "(z, y, x) uint16 group ids, a read-only view (edit through apply())")
      .def_property_readonly("groups", &groups_list)
      .def("add_group",
           [](Refinement& r, const std::string& name, std::optional<std::array<float, 3>> color) {
             return r.add_group(name, color_of(color));
           },
           py::arg("name"), py::arg("color") = py::none(), "A new group with the lowest unused id; returns the id.")
      .def("set_visible", [](Refinement& r, int id, bool v) { r.set_visible(checked_label(id, "id"), v); },
           py::arg("id"), py::arg("visible"))
      .def("set_color",
           [](Refinement& r, int id, std::array<float, 3> c) {
             r.set_color(checked_label(id, "id"), {c[0], c[1], c[2]});
           },
           py::arg("id"), py::arg("color"))
      .def("remove_group", [](Refinement& r, int id) { r.remove_group(checked_label(id, "id")); }, py::arg("id"))
      .def(
          "apply",
          [](Refinement& r, int id, py::object region, const std::string& mode, bool closing) {
            const auto v = mask_volume(region, r.grid(), "region");
            py::gil_scoped_release nogil;
            return r.apply(checked_label(id, "id"), v.view(), mode_of(mode), closing);
          },
          py::arg("id"), py::arg("region"), py::arg("mode") = "new", py::kw_only(), py::arg("closing") = true,
          "Applies a (z, y, x) region (non-zero = in) to group `id` in mode 'new', 'add' or 'remove', then closes "
          "it by one voxel; returns the group's voxel count.")
      .def("voxel_count", [](const Refinement& r, int id) { return r.voxel_count(checked_label(id, "id")); },
           py::arg("id"))
      .def("export_labels",
           [](const Refinement& r, bool visible_only) { return std::make_shared<LabelVolume>(r.export_labels(visible_only)); },
           py::arg("visible_only") = true, "The groups as mvtf.Labels, for mvtf.io.write_labels.");
}

}  // namespace

void bind_sampling(py::module_& m) {
  bind_selection(m);
  bind_samples(m);
  bind_generate(m);
  bind_refinement(m);
}

}  // namespace mvtf::python
