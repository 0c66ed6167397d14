// mvtf.guideme: GuideME (§5) from Python — boundary confidence (§5.2.1–5.2.2), live-wire
// (§5.2.3), lasso image, automated binary TF tuning (Alg. 5.1/5.2), 3D extraction
// (§5.3.2), the whole pipeline, its evaluation against ground truth (§5.6) and the
// screen-space lasso refinement (§5.4). Slices are (height, width) arrays exactly as
// indexing a (z, y, x) volume gives them; pixels are (x, y) = (column, row) pairs.
#include <Eigen/Core>

#include "bind_tf.hpp"
#include "mvtf/core/json_limit.hpp"
#include "mvtf/guideme/evaluate.hpp"
#include "mvtf/guideme/guideme.hpp"
#include "mvtf/guideme/prompts.hpp"
#include "mvtf/render/camera.hpp"

namespace mvtf::python {

namespace {

using guideme::Pixel;

std::vector<Pixel> pixels_from(const py::handle& obj, const std::string& what) {
  auto a = to_carray<std::int64_t>(obj, what);
  if ((a.size() > 0 && (a.ndim() != 2 || a.shape(1) != 2)))
    throw ArgumentError("expected (x, y) pairs: a list of pairs or an (n, 2) array", {}, what);
  std::vector<Pixel> out;
  for (py::ssize_t i = 0; i < (a.size() ? a.shape(0) : 0); ++i)
    out.push_back({static_cast<int>(a.at(i, 0)), static_cast<int>(a.at(i, 1))});
  return out;
}

py::array pixels_array(const std::vector<Pixel>& p) {
  std::vector<std::int32_t> v;
  v.reserve(p.size() * 2);
  for (const auto& q : p) {
    v.push_back(q.x);
    v.push_back(q.y);
  }
  return adopt(std::move(v), {static_cast<py::ssize_t>(p.size()), 2});
}

template <class T>
py::array image_view(const Image<T>& img, py::handle owner) {
  return py::array(py::dtype::of<T>(), {img.height, img.width}, {sizeof(T) * img.width, sizeof(T)},
                   img.pixels.data(), owner);
}

py::dict response_dict(const guideme::Response& r) {
  py::dict d;
  d["R"] = r.R;
  d["r"] = r.r;
  d["s"] = r.s;
  d["N_c"] = r.N_c;
  d["N_min"] = r.N_min;
  d["feasible"] = r.feasible();
  return d;
}

py::dict extraction_dict(const guideme::Extraction& e) {
  py::dict d;
  d["component"] = e.component;
  d["component_count"] = e.component_count;
  d["voxels"] = e.voxels;
  d["lasso_votes"] = e.lasso_votes;
  d["classified_voxels"] = e.classified_voxels;
  d["cut_voxels"] = e.cut_voxels;
  d["filled_voxels"] = e.filled_voxels;
  d["slice_voxels"] = e.slice_voxels;
  d["slice_dice"] = e.slice_dice;
  d["classify_ms"] = e.classify_ms;
  d["label_ms"] = e.label_ms;
  return d;
}

py::dict tuning_dict(const guideme::TuningResult& t) {
  py::dict d;
  d["tf"] = binary_transfer_function(t.tf, "feature");
  d["f0"] = binary_transfer_function(t.f0, "f0");
  d["order"] = t.order;
  py::list hist;
  for (const auto& h : t.histograms) hist.append(adopt(std::vector<std::int64_t>(h), {static_cast<py::ssize_t>(h.size())}));
  d["histograms"] = hist;
  py::list steps;
  for (const auto& s : t.steps) {
    py::dict e = response_dict(s.response);
    e["phase"] = s.phase;
    e["attribute"] = s.attribute;
    e["end"] = s.end;
    e["bin"] = s.bin;
    e["accepted"] = s.accepted;
    steps.append(e);
  }
  d["steps"] = steps;
  d["initial"] = response_dict(t.initial);
  d["final"] = response_dict(t.final);
  d["iterations"] = t.iterations();
  return d;
}

// The feature as label 1 named `name` (uint16: a converted copy of the uint8 mask).
std::shared_ptr<LabelVolume> feature_labels(const Volume<std::uint8_t>& feature, const std::string& name) {
  auto l = std::make_shared<LabelVolume>(feature.grid());
  auto& v = l->voxels();
  for (std::int64_t i = 0; i < v.size(); ++i) v[i] = feature[i] ? 1 : 0;
  l->set_info({1, name, default_label_color(1)});
  return l;
}

std::vector<Label> label_ids(const py::handle& ids, const LabelVolume* table) {
  std::vector<Label> out;
  for (auto item : py::iter(ids)) {
    if (py::isinstance<py::str>(item)) {
      const std::string name = item.cast<std::string>();
      bool found = false;
      if (table)
        for (const auto& info : table->infos())
          if (info.name == name) {
            out.push_back(info.id);
            found = true;
          }
      if (!found) throw ArgumentError("no label named '" + name + "' in the truth's label table", {}, "ids");
    } else {
      out.push_back(checked_label(item.cast<int>(), "ids"));
    }
  }
  return out;
}

guideme::GuideMeInput make_input(const std::string& axis, std::int64_t index, std::vector<std::string> boundary,
                                 std::optional<std::vector<std::string>> attributes) {
  guideme::GuideMeInput in;
  in.axis = parse_axis(axis);
  in.index = index;
  in.boundary = std::move(boundary);
  if (attributes) in.attributes = std::move(*attributes);
  return in;
}

// Params.parent: a (z, y, x) array's nonzero voxels, copied; None drops it.
void set_parent(guideme::GuideMeParams& p, const py::object& v) {
  if (v.is_none()) {
    p.parent.reset();
    return;
  }
  const auto mask = nonzero_mask(v, "parent");
  const auto view = view_of(mask, "parent");
  p.parent = std::make_shared<const Volume<std::uint8_t>>(
      view.grid(), std::vector<std::uint8_t>(view.data(), view.data() + view.size()));
}

const guideme::GuideMeParams& params_or_default(const std::shared_ptr<guideme::GuideMeParams>& p) {
  static const guideme::GuideMeParams defaults;
  return p ? *p : defaults;
}

void bind_params(py::module_& m) {
  using guideme::GuideMeParams;
  py::class_<GuideMeParams, std::shared_ptr<GuideMeParams>>(
      m, "Params",
      "Every GuideME parameter: the default method (evidence tuning, leak control, hole filling) unless "
      "reference=True, which runs the dissertation's Alg. 5.1/5.2 and §5.3.2 exactly; the boundary and the "
      "reference's tuning default to the reference's values (§5.2, §5.3).")
      .def(py::init([](double K, int diffusion_iterations, double T_gm, double k_l, double w_r, double N_min_fraction,
                       int bins, bool f0_fill_gaps, bool full_scan, int tuning_depth, int connectivity, bool reference,
                       const py::object& parent) {
             if (!reference && (full_scan || tuning_depth > 0))
               throw ArgumentError("full_scan and tuning_depth change the reference's Alg. 5.2: add reference=True", {},
                                   full_scan ? "full_scan" : "tuning_depth");
             auto p = std::make_shared<GuideMeParams>();
             p->reference = reference;
             p->boundary.diffusion.K = K;
             p->boundary.diffusion.iterations = diffusion_iterations;
             p->boundary.canny.T_gm = T_gm;
             p->boundary.canny.k_l = k_l;
             p->tuning.response.w_r = w_r;
             p->tuning.response.N_min_fraction = N_min_fraction;
             p->tuning.bins = bins;
             p->tuning.f0_fill_gaps = f0_fill_gaps;
             p->tuning.full_scan = full_scan;
             p->tuning.depth = tuning_depth;
             p->connectivity = imgproc::parse_connectivity(connectivity);
             set_parent(*p, parent);
             return p;
           }),
           py::kw_only(), py::arg("K") = 30.0, py::arg("diffusion_iterations") = 5, py::arg("T_gm") = 0.7,
           py::arg("k_l") = 0.4, py::arg("w_r") = 0.7, py::arg("N_min_fraction") = 0.9, py::arg("bins") = kDefaultBins,
           py::arg("f0_fill_gaps") = true, py::arg("full_scan") = false, py::arg("tuning_depth") = 0,
           py::arg("connectivity") = 26, py::arg("reference") = false, py::arg("parent") = py::none())
      .def_property(
          "reference", [](const GuideMeParams& p) { return p.reference; },
          [](GuideMeParams& p, bool v) { p.reference = v; }, "run the dissertation's method exactly")
      .def_property(
          "K", [](const GuideMeParams& p) { return p.boundary.diffusion.K; },
          [](GuideMeParams& p, double v) { p.boundary.diffusion.K = v; }, "diffusion conduction constant (8-bit scale)")
      .def_property(
          "diffusion_iterations", [](const GuideMeParams& p) { return p.boundary.diffusion.iterations; },
          [](GuideMeParams& p, int v) { p.boundary.diffusion.iterations = v; })
      .def_property(
          "T_gm", [](const GuideMeParams& p) { return p.boundary.canny.T_gm; },
          [](GuideMeParams& p, double v) { p.boundary.canny.T_gm = v; })
      .def_property(
          "k_l", [](const GuideMeParams& p) { return p.boundary.canny.k_l; },
          [](GuideMeParams& p, double v) { p.boundary.canny.k_l = v; })
      .def_property(
          "w_r", [](const GuideMeParams& p) { return p.tuning.response.w_r; },
          [](GuideMeParams& p, double v) { p.tuning.response.w_r = v; })
      .def_property(
          "N_min_fraction", [](const GuideMeParams& p) { return p.tuning.response.N_min_fraction; },
          [](GuideMeParams& p, double v) { p.tuning.response.N_min_fraction = v; })
      .def_property(
          "bins", [](const GuideMeParams& p) { return p.tuning.bins; }, [](GuideMeParams& p, int v) { p.tuning.bins = v; })
      .def_property(
          "f0_fill_gaps", [](const GuideMeParams& p) { return p.tuning.f0_fill_gaps; },
          [](GuideMeParams& p, bool v) { p.tuning.f0_fill_gaps = v; })
      .def_property(
          "full_scan", [](const GuideMeParams& p) { return p.tuning.full_scan; },
          [](GuideMeParams& p, bool v) { p.tuning.full_scan = v; },
          "beyond the reference: scan each bin-dropping direction to its best point")
      .def_property(
          "tuning_depth", [](const GuideMeParams& p) { return p.tuning.depth; },
          [](GuideMeParams& p, int v) { p.tuning.depth = v; },
          "beyond the reference: slices either side of the lasso's whose 3D component the tuning judges")
      .def_property(
          "connectivity", [](const GuideMeParams& p) { return static_cast<int>(p.connectivity); },
          [](GuideMeParams& p, int v) { p.connectivity = imgproc::parse_connectivity(v); })
      .def_property(
          "parent",
          [](const GuideMeParams& p) -> py::object {
            if (!p.parent) return py::none();
            return adopt_volume(Volume<std::uint8_t>(*p.parent));
          },
          &set_parent,
          "a (z, y, x) mask the feature lies inside (a core inside its tumour), or None; its nonzero voxels");
}

void bind_result(py::module_& m) {
  using guideme::GuideMeResult;
  py::class_<GuideMeResult, std::shared_ptr<GuideMeResult>>(
      m, "Result", "What run_guideme produced; array properties are zero-copy views owned by the result.")
      .def_property_readonly("confidence",
                             [](py::object self) { return image_view(self.cast<const GuideMeResult&>().confidence, self); },
                             "I_b, (height, width) float32")
      .def_property_readonly("lasso_path", [](const GuideMeResult& r) { return pixels_array(r.lasso_path); },
                             "the closed live-wire path, (n, 2) int32 (x, y)")
      .def_property_readonly("lasso",
                             [](py::object self) { return image_view(self.cast<const GuideMeResult&>().lasso, self); },
                             "I_s, (height, width) uint8")
      .def_property_readonly("feature",
                             [](py::object self) {
                               auto& r = self.cast<GuideMeResult&>();
                               return volume_array(r.feature.data(), r.feature.grid(), 1, self);
                             },
                             "1 on the extracted component, (z, y, x) uint8")
      .def_property_readonly("tf", [](const GuideMeResult& r) { return binary_transfer_function(r.tuning.tf, "feature"); },
                             "the tuned binary TF (kind 'binary', group 1)")
      .def_property_readonly("tuning", [](const GuideMeResult& r) { return tuning_dict(r.tuning); })
      .def_property_readonly("extraction", [](const GuideMeResult& r) { return extraction_dict(r.extraction); })
      .def_property_readonly("warnings", [](const GuideMeResult& r) { return r.warnings; },
                             "what the user must be told before trusting the feature (empty: nothing)")
      .def_property_readonly("times",
                             [](const GuideMeResult& r) {
                               const auto& t = r.times;
                               py::dict d;
                               d["confidence"] = t.confidence;
                               d["livewire"] = t.livewire;
                               d["lasso"] = t.lasso;
                               d["tuning"] = t.tuning;
                               d["classify"] = t.classify;
                               d["components"] = t.components;
                               d["total"] = t.total;
                               return d;
                             },
                             "milliseconds per stage")
      .def("labels", [](const GuideMeResult& r, const std::string& name) { return feature_labels(r.feature, name); },
           py::arg("name") = "feature", "The feature as mvtf.Labels (label 1; a uint16 copy of the mask).");
}

}  // namespace

// A prompt session over a snapshot of the dataset's attributes, which it keeps alive.
struct PySession {
  MultiVolume mv;
  std::unique_ptr<guideme::PromptSession> session;
};

// A prompt dict (prompt_from_json's keys) through Python's json, so both front ends read one
// format with one set of messages.
guideme::Prompt prompt_of(const py::dict& d, const Grid& grid, bool first, const std::string& field) {
  const std::string text = py::module_::import("json").attr("dumps")(d).cast<std::string>();
  return guideme::prompt_from_json(nlohmann::json::parse(text, json_depth_limit("", field)), grid, first, field);
}

void bind_session(py::module_& m) {
  py::class_<PySession, std::shared_ptr<PySession>>(
      m, "Session",
      "Corrective prompts (docs/guideme.md): Session(dataset, boundary, first, attributes=None, params=None) runs "
      "GuideME on the first prompt, a dict {'kind': 'include', 'shape': 'lasso', 'axis', 'index', 'points': "
      "[[x, y], ...]}; add(prompt) refines the feature with an include or exclude lasso or stroke ('radius').")
      .def(py::init([](const PyDataset& d, std::vector<std::string> boundary, const py::dict& first,
                       std::optional<std::vector<std::string>> attributes,
                       std::shared_ptr<guideme::GuideMeParams> params) {
             auto s = std::make_shared<PySession>();
             s->mv = snapshot(d);
             const guideme::Prompt p = prompt_of(first, s->mv.grid(), true, "first");
             const auto& gp = params_or_default(params);
             py::gil_scoped_release nogil;
             s->session = std::make_unique<guideme::PromptSession>(
                 s->mv, std::move(boundary), attributes.value_or(std::vector<std::string>{}), p, gp);
             return s;
           }),
           py::arg("dataset"), py::arg("boundary"), py::arg("first"), py::kw_only(), py::arg("attributes") = py::none(),
           py::arg("params") = nullptr)
      .def(
          "add",
          [](PySession& s, const py::dict& prompt) {
            const guideme::Prompt p =
                prompt_of(prompt, s.mv.grid(), false, "prompts[" + std::to_string(s.session->prompts().size()) + "]");
            py::gil_scoped_release nogil;
            s.session->add(p);
          },
          py::arg("prompt"), "Refine the feature with one more prompt (releases the GIL).")
      .def_property_readonly(
          "result", [](const PySession& s) { return std::make_shared<guideme::GuideMeResult>(s.session->result()); },
          "the feature after the last prompt (a guideme.Result, copied)")
      .def_property_readonly("prompts", [](const PySession& s) { return s.session->prompts().size(); },
                             "how many prompts it has taken")
      .def_property_readonly("last_update_ms", [](const PySession& s) { return s.session->last_update_ms(); });
}

void bind_guideme(py::module_& m) {
  bind_params(m);
  bind_result(m);
  bind_session(m);

  m.def(
      "boundary_confidence",
      [](const PyDataset& d, const std::string& axis, std::int64_t index, std::vector<std::string> boundary,
         std::shared_ptr<guideme::GuideMeParams> params) {
        const auto& p = params_or_default(params);
        Image<float> conf;
        const MultiVolume mv = snapshot(d);
        {
          py::gil_scoped_release nogil;
          conf = guideme::boundary_confidence(mv, parse_axis(axis), index, boundary, p.boundary);
        }
        return adopt_image(std::move(conf));
      },
      py::arg("dataset"), py::arg("axis"), py::arg("index"), py::arg("boundary"), py::kw_only(),
      py::arg("params") = nullptr,
      "I_b of one slice (eq. 5.1): the MAX of each boundary attribute's edge confidence, (height, width) float32.");
  m.def(
      "attribute_boundary",
      [](const carray<float>& slice, std::pair<float, float> range, std::shared_ptr<guideme::GuideMeParams> params) {
        auto b = guideme::attribute_boundary(image_from<float>(slice, "slice"), {range.first, range.second},
                                             params_or_default(params).boundary);
        py::dict d;
        d["scaled"] = adopt_image(std::move(b.scaled));
        d["diffused"] = adopt_image(std::move(b.diffused));
        d["magnitude"] = adopt_image(std::move(b.canny.gradient.magnitude));
        d["edges"] = adopt_image(std::move(b.canny.edges));
        d["t_lo"] = b.canny.t_lo;
        d["t_up"] = b.canny.t_up;
        d["confidence"] = adopt_image(std::move(b.confidence));
        return d;
      },
      py::arg("slice"), py::arg("range"), py::kw_only(), py::arg("params") = nullptr,
      "Every stage of one attribute's boundary on a (height, width) slice with the attribute's value range.");

  py::class_<guideme::LiveWire>(m, "LiveWire",
                                "Interactive live-wire: set_anchor() grows the shortest-path tree once, path_to() "
                                "then follows the cursor.")
      .def(py::init([](const carray<float>& confidence) {
             return std::make_unique<guideme::LiveWire>(image_from<float>(confidence, "confidence"));
           }),
           py::arg("confidence"))
      .def_property_readonly("width", &guideme::LiveWire::width)
      .def_property_readonly("height", &guideme::LiveWire::height)
      .def(
          "set_anchor",
          [](guideme::LiveWire& w, std::pair<int, int> anchor, py::object avoid) {
            const auto a = avoid.is_none() ? std::vector<Pixel>{} : pixels_from(avoid, "avoid");
            py::gil_scoped_release nogil;
            w.set_anchor({anchor.first, anchor.second}, a);
          },
          py::arg("anchor"), py::arg("avoid") = py::none())
      .def(
          "path_to", [](const guideme::LiveWire& w, std::pair<int, int> t) { return pixels_array(w.path_to({t.first, t.second})); },
          py::arg("target"))
      .def(
          "cost_to", [](const guideme::LiveWire& w, std::pair<int, int> t) { return w.cost_to({t.first, t.second}); },
          py::arg("target"));
  m.def(
      "live_wire_path",
      [](const carray<float>& confidence, std::pair<int, int> u, std::pair<int, int> v) {
        const auto img = image_from<float>(confidence, "confidence");
        std::vector<Pixel> path;
        {
          py::gil_scoped_release nogil;
          path = guideme::live_wire_path(img, {u.first, u.second}, {v.first, v.second});
        }
        return pixels_array(path);
      },
      py::arg("confidence"), py::arg("u"), py::arg("v"),
      "The optimal path from pixel u to v (both (x, y), both included) over I_b, (n, 2) int32.");
  m.def(
      "closed_live_wire",
      [](const carray<float>& confidence, py::object anchors) {
        const auto img = image_from<float>(confidence, "confidence");
        const auto a = pixels_from(anchors, "anchors");
        std::vector<Pixel> path;
        {
          py::gil_scoped_release nogil;
          path = guideme::closed_live_wire(img, a);
        }
        return pixels_array(path);
      },
      py::arg("confidence"), py::arg("anchors"), "The closed lasso through the anchors (>= 3) in order, (n, 2) int32.");
  m.def(
      "lasso_image",
      [](py::object path, int width, int height) {
        return adopt_image(guideme::lasso_image(pixels_from(path, "path"), width, height));
      },
      py::arg("path"), py::arg("width"), py::arg("height"),
      "I_s: 1 on the pixels strictly inside the closed path, (height, width) uint8.");
  m.def(
      "response",
      [](const carray<std::uint8_t>& I_s, const carray<std::uint8_t>& I_c, double w_r, double N_min_fraction) {
        return response_dict(guideme::response(image_from<std::uint8_t>(I_s, "I_s"), image_from<std::uint8_t>(I_c, "I_c"),
                                               {w_r, N_min_fraction}));
      },
      py::arg("I_s"), py::arg("I_c"), py::kw_only(), py::arg("w_r") = 0.7, py::arg("N_min_fraction") = 0.9,
      "R = w_r r + (1 - w_r) s (eqs. 5.4–5.6): {'R', 'r', 's', 'N_c', 'N_min', 'feasible'}.");
  m.def(
      "dominant_component",
      [](const carray<std::uint8_t>& I_f, const carray<std::uint8_t>& I_s, int connectivity) {
        return adopt_image(guideme::dominant_component(image_from<std::uint8_t>(I_f, "I_f"),
                                                       image_from<std::uint8_t>(I_s, "I_s"),
                                                       imgproc::parse_connectivity(connectivity)));
      },
      py::arg("I_f"), py::arg("I_s"), py::kw_only(), py::arg("connectivity") = 8);
  m.def(
      "tune_binary_tf",
      [](const PyDataset& d, const std::string& axis, std::int64_t index, const carray<std::uint8_t>& lasso,
         std::optional<std::vector<std::string>> attributes, std::shared_ptr<guideme::GuideMeParams> params) {
        const auto I_s = image_from<std::uint8_t>(lasso, "lasso");
        const auto& p = params_or_default(params);
        guideme::TuningResult t;
        const MultiVolume mv = snapshot(d);
        {
          py::gil_scoped_release nogil;
          t = guideme::tune_binary_tf(mv, attributes.value_or(std::vector<std::string>{}), parse_axis(axis),
                                      index, I_s, p.tuning);
        }
        return tuning_dict(t);
      },
      py::arg("dataset"), py::arg("axis"), py::arg("index"), py::arg("lasso"), py::kw_only(),
      py::arg("attributes") = py::none(), py::arg("params") = nullptr,
      "Alg. 5.1/5.2 on one slice: {'tf' (tuned, a binary TransferFunction), 'f0', 'order', 'histograms', 'steps', "
      "'initial', 'final', 'iterations'}.");
  m.def(
      "extract_feature",
      [](const PyDataset& d, const TransferFunction& tf, const std::string& axis, std::int64_t index,
         const carray<std::uint8_t>& lasso, int connectivity) {
        const BinaryTF& masks = binary_masks(tf, "tf");
        const auto I_s = image_from<std::uint8_t>(lasso, "lasso");
        guideme::Extraction info;
        Volume<std::uint8_t> feature;
        const MultiVolume mv = snapshot(d);
        {
          py::gil_scoped_release nogil;
          feature = guideme::extract_feature(mv, masks, parse_axis(axis), index, I_s,
                                             imgproc::parse_connectivity(connectivity), &info);
        }
        return py::make_tuple(adopt_volume(std::move(feature)), extraction_dict(info));
      },
      py::arg("dataset"), py::arg("tf"), py::arg("axis"), py::arg("index"), py::arg("lasso"), py::kw_only(),
      py::arg("connectivity") = 26,
      "§5.3.2: classify with the binary TF, keep the 3D component most frequent inside the lasso: (feature "
      "(z, y, x) uint8, info dict).");
  m.def(
      "run",
      [](const PyDataset& d, const std::string& axis, std::int64_t index, std::vector<std::string> boundary,
         py::object anchors, std::optional<std::vector<std::string>> attributes,
         std::shared_ptr<guideme::GuideMeParams> params, py::object progress, std::shared_ptr<PyCancelToken> cancel) {
        auto in = make_input(axis, index, std::move(boundary), std::move(attributes));
        in.anchors = pixels_from(anchors, "anchors");
        const auto& p = params_or_default(params);
        CallProgress call(std::move(progress), std::move(cancel));
        const MultiVolume mv = snapshot(d);
        return std::make_shared<guideme::GuideMeResult>(
            call.run([&] { return guideme::run_guideme(mv, in, p, call.progress()); }));
      },
      py::arg("dataset"), py::arg("axis"), py::arg("index"), py::arg("boundary"), py::arg("anchors"), py::kw_only(),
      py::arg("attributes") = py::none(), py::arg("params") = nullptr, MVTF_PROGRESS_ARGS,
      "The whole pipeline from anchor clicks (x, y) on slice `index` along `axis` to the 3D feature: a "
      "guideme.Result. `boundary`: attributes whose edges guide the lasso; `attributes`: those of the TF "
      "(default all). Releases the GIL.");
  m.def(
      "evaluate",
      [](const PyDataset& d, py::object ids, const std::string& axis, std::optional<std::int64_t> index,
         std::vector<std::string> boundary, std::optional<std::vector<std::string>> attributes,
         std::shared_ptr<LabelVolume> truth, int clicks, std::uint64_t seed, int snap,
         std::shared_ptr<guideme::GuideMeParams> params, std::optional<std::array<double, 2>> refine,
         std::array<int, 2> viewport, std::optional<int> refine_clicks, const std::string& geometry,
         double exaggerate_z) {
        if (!truth) truth = d.labels;
        if (!truth) throw ArgumentError("dataset has no ground-truth labels", {}, "truth");
        const std::vector<Label> label_list = label_ids(ids, truth.get());
        auto in = make_input(axis, 0, std::move(boundary), std::move(attributes));
        in.index = index ? *index : guideme::largest_label_slice(*truth, label_list, in.axis);
        guideme::AnchorPlacement placement{clicks, seed, snap};
        const auto& p = params_or_default(params);
        if (refine) guideme::check_viewport(viewport[0], viewport[1], "viewport");
        guideme::AnchorPlacement refine_placement = placement;
        if (refine_clicks) refine_placement.count = *refine_clicks;
        std::optional<guideme::EvalResult> e;
        std::optional<guideme::ScreenRefinement> refined;
        const MultiVolume mv = snapshot(d);
        const Grid display = render::display_grid(mv.grid(), render::geometry_from_string(geometry), exaggerate_z);
        {
          py::gil_scoped_release nogil;
          e = guideme::evaluate_guideme(mv, *truth, label_list, in, placement, p);
          if (refine) {
            const auto camera =
                render::Camera::framing(display, (*refine)[0], (*refine)[1], render::ProjectionKind::orthographic)
                    .screen_projection(viewport[0], viewport[1], render::world_to_display(mv.grid(), display));
            refined = guideme::refine_against_truth(e->run.feature, *truth, label_list, camera, refine_placement);
          }
        }
        py::dict out;
        out["index"] = in.index;
        out["anchors"] = pixels_array(e->anchors);
        out["clicks"] = e->clicks();
        out["dice"] = e->dice();
        out["confusion"] = confusion_dict(e->confusion);
        if (refined) {
          py::dict r;
          r["dice"] = refined->dice();
          r["removed"] = refined->removed;
          r["confusion"] = confusion_dict(refined->confusion);
          py::array_t<double> poly({static_cast<py::ssize_t>(refined->polygon.size()), py::ssize_t{2}});
          auto pv = poly.mutable_unchecked<2>();
          for (std::size_t i = 0; i < refined->polygon.size(); ++i) {
            pv(i, 0) = refined->polygon[i].x;
            pv(i, 1) = refined->polygon[i].y;
          }
          r["polygon"] = poly;
          out["refined"] = r;
        }
        out["result"] = std::make_shared<guideme::GuideMeResult>(std::move(e->run));
        return out;
      },
      py::arg("dataset"), py::arg("ids"), py::kw_only(), py::arg("axis") = "z", py::arg("index") = py::none(),
      py::arg("boundary"), py::arg("attributes") = py::none(), py::arg("truth") = nullptr, py::arg("clicks") = 12,
      py::arg("seed") = 1, py::arg("snap") = 2, py::arg("params") = nullptr, py::arg("refine") = py::none(),
      py::arg("viewport") = std::array<int, 2>{512, 512}, py::arg("refine_clicks") = py::none(),
      py::arg("geometry") = "physical", py::arg("exaggerate_z") = 1.0,
      "GuideME against ground truth (§5.6): `clicks` anchors placed on the contour of the truth ids (ints or "
      "label names) by the seeded procedure of guideme/evaluate.hpp, on slice `index` (default: the one with the "
      "most truth voxels): {'index', 'anchors', 'clicks', 'dice', 'confusion', 'result'}. With refine=(azimuth, "
      "elevation), the §5.4 stand-in follows: a keep-mode screen lasso of `clicks` clicks on the truth's outline "
      "in that orthographic view (a `viewport` of width, height pixels; `refine_clicks` clicks if given; the grid laid "
      "out in `geometry` 'physical' or 'index', z stretched by `exaggerate_z`, as in `mvtf render`); 'refined' then "
      "holds its 'dice', 'confusion', 'removed' and 'polygon', and the result's feature is the refined one.");
  m.def(
      "largest_label_slice",
      [](const LabelVolume& truth, py::object ids, const std::string& axis) {
        return guideme::largest_label_slice(truth, label_ids(ids, &truth), parse_axis(axis));
      },
      py::arg("truth"), py::arg("ids"), py::arg("axis") = "z");
  m.def(
      "place_truth_anchors",
      [](const carray<Label>& truth_slice, std::vector<int> ids, const carray<float>& confidence, int count,
         std::uint64_t seed, int snap) {
        std::vector<Label> l;
        for (int id : ids) l.push_back(checked_label(id, "ids"));
        return pixels_array(guideme::place_truth_anchors(image_from<Label>(truth_slice, "truth_slice"), l,
                                                         image_from<float>(confidence, "confidence"),
                                                         {count, seed, snap}));
      },
      py::arg("truth_slice"), py::arg("ids"), py::arg("confidence"), py::kw_only(), py::arg("count") = 12,
      py::arg("seed") = 1, py::arg("snap") = 2, "The seeded stand-in for a user's clicks (guideme/evaluate.hpp).");
  m.def(
      "trace_outer_contour",
      [](const carray<std::uint8_t>& region) {
        return pixels_array(guideme::trace_outer_contour(image_from<std::uint8_t>(region, "region")));
      },
      py::arg("region"));
  m.def(
      "refine_with_screen_lasso",
      [](LabelVolume& labels, int label, const carray<double>& view_projection, const carray<double>& polygon,
         std::string mode, std::array<double, 4> viewport) {
        if (view_projection.ndim() != 2 || view_projection.shape(0) != 4 || view_projection.shape(1) != 4)
          throw ArgumentError("expected a 4x4 matrix", {}, "view_projection");
        if (polygon.ndim() != 2 || polygon.shape(1) != 2)
          throw ArgumentError("expected (n, 2) screen points", {}, "polygon");
        guideme::ScreenProjection cam;
        for (int r = 0; r < 4; ++r)
          for (int c = 0; c < 4; ++c) cam.view_projection(r, c) = view_projection.at(r, c);
        cam.x0 = viewport[0];
        cam.y0 = viewport[1];
        cam.width = viewport[2];
        cam.height = viewport[3];
        std::vector<imgproc::Point2> poly;
        for (py::ssize_t i = 0; i < polygon.shape(0); ++i) poly.push_back({polygon.at(i, 0), polygon.at(i, 1)});
        guideme::RefineMode m = guideme::RefineMode::keep;
        if (mode == "remove") m = guideme::RefineMode::remove;
        else if (mode != "keep") throw ArgumentError("mode must be 'keep' or 'remove', not '" + mode + "'", {}, "mode");
        return guideme::refine_with_screen_lasso(labels, checked_label(label, "label"), cam, poly, m);
      },
      py::arg("labels"), py::arg("label"), py::arg("view_projection"), py::arg("polygon"), py::kw_only(),
      py::arg("mode") = "keep", py::arg("viewport"),
      "§5.4: keep (or remove) the voxels of `label` whose centres project inside the screen polygon; "
      "view_projection = projection @ view (4x4), viewport = (x0, y0, width, height). Edits `labels` in place and "
      "returns the number of voxels set to 0.");
}

}  // namespace mvtf::python
