// mvtf.analysis: histograms (whole volume, a slice region or a voxel mask; conditional on
// a TF, §4.2.1), PCP geometry (§4.2.2), combination scores (§3.1.2), TF-space specificity,
// Dice/Jaccard, and histogram plots. Counts come back as NumPy arrays that own the
// library's buffers (no copy); joint counts are indexed [bx, by] like numpy.histogram2d
// (a transposed view of the library's x-fastest buffer).
#include <Eigen/Core>

#include "bind_tf.hpp"
#include "mvtf/analysis/histogram.hpp"
#include "mvtf/analysis/metrics.hpp"
#include "mvtf/analysis/pcp.hpp"
#include "mvtf/analysis/plots.hpp"
#include "mvtf/analysis/scoring.hpp"
#include "mvtf/analysis/tfspaces.hpp"

namespace mvtf::python {

namespace {

// Which voxels a histogram counts, from keyword arguments; holds the mask it views.
struct Selection {
  VoxelSelection selection;
  carray<std::uint8_t> mask;
};

void make_selection(const PyDataset& d, const py::object& axis, const py::object& index, const py::object& region,
                    const py::object& mask, const py::object& mask_label, Selection& out) {
  if (!axis.is_none() && !mask.is_none()) throw ArgumentError("give either axis/index or mask", {}, "mask");
  if (!index.is_none() && axis.is_none()) throw ArgumentError("needs axis", {}, "index");
  if (!region.is_none() && axis.is_none()) throw ArgumentError("needs axis", {}, "region");
  if (!mask_label.is_none() && mask.is_none()) throw ArgumentError("needs mask", {}, "mask_label");
  if (!axis.is_none()) {
    const Axis ax = parse_axis(axis.cast<std::string>());
    const std::int64_t i = index.is_none() ? slice_count(d.attributes.grid(), ax) / 2 : index.cast<std::int64_t>();
    Image<std::uint8_t> r;
    if (!region.is_none()) {
      r = image_from<std::uint8_t>(nonzero_mask(region, "region"), "region");
    }
    out.selection = VoxelSelection::slice_region(ax, i, std::move(r));
    return;
  }
  if (!mask.is_none()) {
    py::object m = mask;
    if (py::isinstance<LabelVolume>(mask)) m = mask.attr("array");
    py::array a = py::array::ensure(m);
    if (!a) throw ArgumentError("expected a (z, y, x) array or mvtf.Labels", {}, "mask");
    out.mask = mask_label.is_none() ? nonzero_mask(a, "mask") : nonzero_mask(a.attr("__eq__")(mask_label), "mask");
    out.selection = VoxelSelection::voxel_mask(view_of<std::uint8_t>(out.mask, "mask", &d.attributes.grid()));
    return;
  }
  out.selection = VoxelSelection::whole();
}

HistogramCondition make_condition(const PyDataset& d, const std::shared_ptr<TransferFunction>& tf,
                                  const py::object& group, bool any_group) {
  if (!tf) {
    if (!group.is_none() || any_group) throw ArgumentError("needs tf", {}, group.is_none() ? "any_group" : "group");
    return HistogramCondition::always();
  }
  CompiledTF c = compile_tf(*tf, d.attributes);
  if (!group.is_none()) {
    const Label g = checked_label(group.cast<int>(), "group");
    bool known = false;
    for (const auto& info : c.groups()) known = known || info.id == g;
    if (!known) throw ArgumentError("the TF has no group " + std::to_string(g), {}, "group");
    return HistogramCondition::in_group(std::move(c), g);
  }
  if (any_group) return HistogramCondition::in_any_group(std::move(c));
  return HistogramCondition::visible(std::move(c));
}

std::map<std::string, Range> ranges_of(const py::dict& ranges) {
  std::map<std::string, Range> out;
  for (auto [k, v] : ranges) {
    const auto r = v.cast<std::pair<float, float>>();
    out[k.cast<std::string>()] = {r.first, r.second};
  }
  return out;
}

py::array edges(Range r, int bins) {
  std::vector<double> e(static_cast<std::size_t>(bins) + 1);
  for (int b = 0; b <= bins; ++b)
    e[static_cast<std::size_t>(b)] = static_cast<double>(r.min) + (static_cast<double>(r.max) - r.min) * b / bins;
  return adopt(std::move(e), {bins + 1});
}

py::tuple single_tuple(Histogram1D&& h) {
  const int bins = h.bins;
  return py::make_tuple(adopt(std::move(h.counts), {bins}), edges(h.range, bins));
}


HistogramSet run_histograms(const PyDataset& d, HistogramRequest& r, py::object progress,
                            std::shared_ptr<PyCancelToken> cancel) {
  CallProgress call(std::move(progress), std::move(cancel));
  r.progress = call.progress();
  const MultiVolume mv = snapshot(d);
  return call.run([&] { return compute_histograms(mv, r); });
}

py::list pcp_axes(const PcpGeometry& p) {
  py::list out;
  for (const auto& a : p.axes) {
    py::dict d;
    d["attribute"] = a.attribute;
    d["range"] = py::make_tuple(a.range.min, a.range.max);
    d["histogram"] = adopt(std::vector<std::uint64_t>(a.histogram), {static_cast<py::ssize_t>(a.histogram.size())});
    out.append(d);
  }
  return out;
}

py::list pcp_layers(const PcpGeometry& p) {
  py::list out;
  for (const auto& l : p.layers) {
    const auto n = static_cast<py::ssize_t>(l.quads.size());
    std::vector<std::uint16_t> pair, from, to;
    std::vector<std::uint64_t> count;
    std::vector<float> intensity;
    for (const auto& q : l.quads) {
      pair.push_back(q.pair);
      from.push_back(q.from);
      to.push_back(q.to);
      count.push_back(q.count);
      intensity.push_back(q.intensity);
    }
    py::dict d;
    d["name"] = l.name;
    d["color"] = py::make_tuple(l.color.r, l.color.g, l.color.b);
    d["group"] = l.group;
    d["pair"] = adopt(std::move(pair), {n});
    d["from"] = adopt(std::move(from), {n});
    d["to"] = adopt(std::move(to), {n});
    d["count"] = adopt(std::move(count), {n});
    d["intensity"] = adopt(std::move(intensity), {n});
    out.append(d);
  }
  return out;
}

py::array matrix_array(const Eigen::MatrixXd& m) {
  std::vector<double> v(static_cast<std::size_t>(m.size()));
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) v[static_cast<std::size_t>(r * m.cols() + c)] = m(r, c);
  return adopt(std::move(v), {m.rows(), m.cols()});
}

py::list scores_list(const std::vector<TertiaryScore>& s) {
  py::list out;
  for (const auto& t : s) {
    py::dict d;
    d["index"] = t.index;
    d["name"] = t.name;
    d["correlation"] = t.correlation;
    d["normalized_entropy"] = t.normalized_entropy;
    d["score"] = t.score;
    out.append(d);
  }
  return out;
}

std::size_t index_of(const MultiVolume& mv, const std::string& name) {
  if (auto i = mv.find(name)) return *i;
  return mv.find(mv[name].name).value();  // mv[name] throws, listing the names there are
}

// The selection keywords every histogram function takes.
#define MVTF_SELECTION_ARGS                                                                              \
  py::arg("axis") = py::none(), py::arg("index") = py::none(), py::arg("region") = py::none(),           \
      py::arg("mask") = py::none(), py::arg("mask_label") = py::none(), py::arg("tf") = nullptr,         \
      py::arg("group") = py::none(), py::arg("any_group") = false

constexpr const char* kSelectionDoc =
    " Voxels: all, or the slice `index` along `axis` ('x', 'y', 'z'; default the middle one) within "
    "`region` (a (height, width) array, non-zero = selected), or the non-zero voxels of `mask` (a (z, y, x) "
    "array or mvtf.Labels; == mask_label if given). With `tf`, only voxels it makes visible (opacity > 0), of "
    "its `group`, or of any group (any_group=True). Values outside the range clamp to the end bins.";

}  // namespace

// counts[bx, by]: the library's counts[bx + bins*by] is a C-ordered (by, bx) array.
py::tuple joint_histogram_tuple(Histogram2D&& h) {
  const int bins = h.bins;
  py::array yx = adopt(std::move(h.counts), {bins, bins});
  return py::make_tuple(yx.attr("T"), edges(h.x_range, bins), edges(h.y_range, bins));
}

void bind_analysis(py::module_& m) {
  m.def(
      "histogram",
      [](const PyDataset& d, const std::string& attribute, int bins, std::optional<std::pair<float, float>> range,
         py::object axis, py::object index, py::object region, py::object mask, py::object mask_label,
         std::shared_ptr<TransferFunction> tf, py::object group, bool any_group, py::object progress,
         std::shared_ptr<PyCancelToken> cancel) {
        Selection s;
        make_selection(d, axis, index, region, mask, mask_label, s);
        HistogramRequest r;
        r.attributes = {attribute};
        r.bins = bins;
        if (range) r.ranges[attribute] = {range->first, range->second};
        r.selection = s.selection;
        r.condition = make_condition(d, tf, group, any_group);
        HistogramSet set = run_histograms(d, r, std::move(progress), std::move(cancel));
        return single_tuple(std::move(set.singles[0]));
      },
      py::arg("dataset"), py::arg("attribute"), py::kw_only(), py::arg("bins") = kDefaultBins,
      py::arg("range") = py::none(), MVTF_SELECTION_ARGS, MVTF_PROGRESS_ARGS,
      (std::string("(counts uint64[bins], edges float64[bins + 1]) like numpy.histogram, over the attribute's value "
                   "range unless `range` is given.") +
       kSelectionDoc)
          .c_str());
  m.def(
      "joint_histogram",
      [](const PyDataset& d, const std::string& x, const std::string& y, int bins, py::dict ranges, py::object axis,
         py::object index, py::object region, py::object mask, py::object mask_label,
         std::shared_ptr<TransferFunction> tf, py::object group, bool any_group, py::object progress,
         std::shared_ptr<PyCancelToken> cancel) {
        Selection s;
        make_selection(d, axis, index, region, mask, mask_label, s);
        HistogramRequest r;
        r.pairs = {{x, y}};
        r.bins = bins;
        r.ranges = ranges_of(ranges);
        r.selection = s.selection;
        r.condition = make_condition(d, tf, group, any_group);
        HistogramSet set = run_histograms(d, r, std::move(progress), std::move(cancel));
        return joint_histogram_tuple(std::move(set.joints[0]));
      },
      py::arg("dataset"), py::arg("x"), py::arg("y"), py::kw_only(), py::arg("bins") = kDefaultBins,
      py::arg("ranges") = py::dict(), MVTF_SELECTION_ARGS, MVTF_PROGRESS_ARGS,
      (std::string("(counts uint64[bins, bins] indexed [bx, by], xedges, yedges) like numpy.histogram2d(x, y). "
                   "ranges: {attribute: (lo, hi)}.") +
       kSelectionDoc)
          .c_str());
  m.def(
      "histograms",
      [](const PyDataset& d, std::vector<std::string> attributes, std::vector<std::pair<std::string, std::string>> pairs,
         int bins, py::dict ranges, py::object axis, py::object index, py::object region, py::object mask,
         py::object mask_label, std::shared_ptr<TransferFunction> tf, py::object group, bool any_group,
         py::object progress, std::shared_ptr<PyCancelToken> cancel) {
        Selection s;
        make_selection(d, axis, index, region, mask, mask_label, s);
        HistogramRequest r;
        r.attributes = std::move(attributes);
        r.pairs = std::move(pairs);
        r.bins = bins;
        r.ranges = ranges_of(ranges);
        r.selection = s.selection;
        r.condition = make_condition(d, tf, group, any_group);
        HistogramSet set = run_histograms(d, r, std::move(progress), std::move(cancel));
        py::dict out;
        py::list singles, joints;
        for (auto& h : set.singles) singles.append(single_tuple(std::move(h)));
        for (auto& h : set.joints) joints.append(joint_histogram_tuple(std::move(h)));
        out["singles"] = singles;
        out["joints"] = joints;
        out["counted"] = set.counted;
        return out;
      },
      py::arg("dataset"), py::kw_only(), py::arg("attributes") = std::vector<std::string>{},
      py::arg("pairs") = std::vector<std::pair<std::string, std::string>>{}, py::arg("bins") = kDefaultBins,
      py::arg("ranges") = py::dict(), MVTF_SELECTION_ARGS, MVTF_PROGRESS_ARGS,
      (std::string("Every requested histogram in one pass: {'singles': [(counts, edges)], 'joints': [(counts, "
                   "xedges, yedges)], 'counted': voxels counted}. Releases the GIL.") +
       kSelectionDoc)
          .c_str());

  py::class_<PcpGeometry, std::shared_ptr<PcpGeometry>>(
      m, "PcpGeometry", "A histogram-based parallel coordinate plot (§4.2.2): axes and layers of quads.")
      .def_readonly("bins", &PcpGeometry::bins)
      .def_property_readonly("axes", &pcp_axes, "[{'attribute', 'range', 'histogram'}]")
      .def_property_readonly("layers", &pcp_layers,
                             "[{'name', 'color', 'group', 'pair', 'from', 'to', 'count', 'intensity'}] (quads as "
                             "parallel arrays; intensity = log(1 + count) / log(1 + total), eq. 4.2)")
      .def("to_json", [](const PcpGeometry& p) { return pcp_to_json(p).dump(); })
      .def("to_binary",
           [](const PcpGeometry& p) {
             const auto b = pcp_to_binary(p);
             return py::bytes(reinterpret_cast<const char*>(b.data()), b.size());
           })
      .def(
          "render",
          [](const PcpGeometry& p, int width, int height, std::string colormap, bool histograms, bool labels) {
            PcpRasterOptions o;
            o.width = width;
            o.height = height;
            o.colormap = std::move(colormap);
            o.histograms = histograms;
            o.labels = labels;
            return raster_array(render_pcp(p, o));
          },
          py::kw_only(), py::arg("width") = 1024, py::arg("height") = 560, py::arg("colormap") = "viridis",
          py::arg("histograms") = true, py::arg("labels") = true, "The plot as a (height, width, 3) uint8 image.");
  m.def(
      "pcp_geometry",
      [](const PyDataset& d, std::vector<std::string> order, int bins, std::shared_ptr<TransferFunction> tf,
         py::object axis, py::object index, py::object region, py::object mask, py::object mask_label,
         py::object progress, std::shared_ptr<PyCancelToken> cancel) {
        Selection s;
        make_selection(d, axis, index, region, mask, mask_label, s);
        PcpOptions o;
        o.bins = bins;
        o.selection = s.selection;
        if (tf) o.tf = compile_tf(*tf, d.attributes);
        CallProgress call(std::move(progress), std::move(cancel));
        o.progress = call.progress();
        const MultiVolume mv = snapshot(d);
        return std::make_shared<PcpGeometry>(call.run([&] { return pcp_geometry(mv, order, o); }));
      },
      py::arg("dataset"), py::arg("order"), py::kw_only(), py::arg("bins") = kDefaultBins, py::arg("tf") = nullptr,
      py::arg("axis") = py::none(), py::arg("index") = py::none(), py::arg("region") = py::none(),
      py::arg("mask") = py::none(), py::arg("mask_label") = py::none(), MVTF_PROGRESS_ARGS,
      "The PCP of the attributes `order` (>= 2): the selection as context layer and, with `tf`, one layer per "
      "group. Releases the GIL.");

  m.def(
      "correlation_matrix",
      [](const PyDataset& d, py::object progress, std::shared_ptr<PyCancelToken> cancel) {
        CallProgress call(std::move(progress), std::move(cancel));
        const MultiVolume mv = snapshot(d);
        return matrix_array(call.run([&] { return correlation_matrix(mv, call.progress()); }));
      },
      py::arg("dataset"), py::kw_only(), MVTF_PROGRESS_ARGS,
      "Pearson correlation of every attribute pair (eq. 3.4, as numpy.corrcoef) over the voxels where all are "
      "finite.");
  m.def(
      "property_statistics",
      [](const PyDataset& d, std::optional<int> bins, py::object progress, std::shared_ptr<PyCancelToken> cancel) {
        CallProgress call(std::move(progress), std::move(cancel));
        const MultiVolume mv = snapshot(d);
        const PropertyStatistics s = call.run([&] { return property_statistics(mv, bins, call.progress()); });
        py::dict out;
        out["names"] = s.names;
        out["correlation"] = matrix_array(s.correlation);
        out["entropy"] = s.entropy;
        py::list b;
        for (const auto& e : s.bins) b.append(py::make_tuple(e.bins, py::make_tuple(e.range.min, e.range.max), e.integer));
        out["bins"] = b;
        return out;
      },
      py::arg("dataset"), py::kw_only(), py::arg("bins") = py::none(), MVTF_PROGRESS_ARGS,
      "{'names', 'correlation', 'entropy' (bits, eq. 3.5), 'bins': [(bins, range, integer)]}.");
  m.def(
      "score_tertiary",
      [](const PyDataset& d, const std::string& primary, const std::string& secondary, double a,
         std::optional<int> bins, py::object progress, std::shared_ptr<PyCancelToken> cancel) {
        const std::size_t p = index_of(d.attributes, primary), q = index_of(d.attributes, secondary);
        CallProgress call(std::move(progress), std::move(cancel));
        const MultiVolume mv = snapshot(d);
        const PropertyStatistics s = call.run([&] { return property_statistics(mv, bins, call.progress()); });
        return scores_list(score_tertiary(s, p, q, a));
      },
      py::arg("dataset"), py::arg("primary"), py::arg("secondary"), py::kw_only(), py::arg("a") = 0.4,
      py::arg("bins") = py::none(), MVTF_PROGRESS_ARGS,
      "Tertiary candidates ranked by s_i = -a|R_pi| + (1 - a) E_i / max E (eq. 3.3), best first: "
      "[{'index', 'name', 'correlation', 'normalized_entropy', 'score'}].");
  m.def(
      "entropy",
      [](const PyDataset& d, const std::string& attribute, std::optional<int> bins) {
        const auto view = d.attributes[attribute].volume->view();
        return histogram_entropy(view, entropy_bins(view, bins));
      },
      py::arg("dataset"), py::arg("attribute"), py::kw_only(), py::arg("bins") = py::none(),
      "Entropy in bits of the attribute's histogram (one bin per level for integer data, else 256, or `bins`).");

  m.def(
      "compare_labels",
      [](py::object result, py::object truth) {
        carray<Label> rs, ts;
        const auto r = label_view(result, rs, "result");
        const auto t = label_view(truth, ts, "truth");
        Agreement a = compare_labels(r, t);
        py::dict per;
        for (const auto& l : a.per_label) per[py::int_(l.id)] = confusion_dict(l.counts);
        py::dict matrix;
        for (const auto& [k, n] : a.matrix) matrix[py::make_tuple(k.first, k.second)] = n;
        py::dict out;
        out["per_label"] = per;
        out["foreground"] = confusion_dict(a.foreground);
        out["mean_dice"] = a.mean_dice;
        out["matrix"] = matrix;
        return out;
      },
      py::arg("result"), py::arg("truth"),
      "Agreement of two label volumes (mvtf.Labels or integer (z, y, x) arrays): {'per_label': {id: {'dice', "
      "'jaccard', 'tp', 'fp', 'fn', 'tn'}}, 'foreground', 'mean_dice' (over the truth's ids), 'matrix': "
      "{(result id, truth id): voxels}}.");
  m.def(
      "dice",
      [](py::object result, py::object truth, std::optional<int> result_id, std::optional<int> truth_id) {
        if (result_id.has_value() != truth_id.has_value())
          throw ArgumentError("give both result_id and truth_id, or neither", {}, "result_id");
        carray<Label> rs, ts;
        const auto r = label_view(result, rs, "result");
        const auto t = label_view(truth, ts, "truth");
        if (result_id)
          return compare_label_pair(r, checked_label(*result_id, "result_id"), t, checked_label(*truth_id, "truth_id"))
              .dice();
        return compare_labels(r, t).foreground.dice();
      },
      py::arg("result"), py::arg("truth"), py::kw_only(), py::arg("result_id") = py::none(),
      py::arg("truth_id") = py::none(),
      "Dice of result == result_id against truth == truth_id, or of the foregrounds (any id vs any id).");
  m.def(
      "confusion",
      [](py::object result, py::object result_ids, py::object truth, py::object truth_ids) {
        carray<Label> rs, ts;
        const auto r = label_view(result, rs, "result");
        const auto t = label_view(truth, ts, "truth");
        auto ids = [](const py::object& o, const char* what) {
          std::vector<Label> out;
          if (py::isinstance<py::int_>(o)) return std::vector<Label>{checked_label(o.cast<int>(), what)};
          for (auto id : o) out.push_back(checked_label(id.cast<int>(), what));
          return out;
        };
        const auto ri = ids(result_ids, "result_ids"), ti = ids(truth_ids, "truth_ids");
        return confusion_dict(compare_label_sets(r, ri, t, ti));
      },
      py::arg("result"), py::arg("result_ids"), py::arg("truth"), py::arg("truth_ids"),
      "Confusion counts (and Dice, Jaccard) of `result` in result_ids against `truth` in truth_ids (an id or a "
      "list: several ids count as one region, e.g. tumour core = enhancing + necrotic).");
  m.def("standard_tf_spaces", [] {
    py::list out;
    for (const auto& s : standard_tf_spaces()) {
      py::dict d;
      d["name"] = s.name;
      d["axes"] = s.axes;
      d["tertiary"] = s.tertiary;
      out.append(d);
    }
    return out;
  }, "The TF spaces §3.3.1 compares, over the attributes value, gradmag, mean, stddev, occlusion, size.");
  m.def(
      "score_tf_space",
      [](const PyDataset& d, py::object truth, std::vector<std::string> axes, std::vector<std::string> tertiary,
         std::string name, int bins, bool holdout, py::object progress, std::shared_ptr<PyCancelToken> cancel) {
        std::shared_ptr<LabelVolume> labels = truth.is_none() ? d.labels : truth.cast<std::shared_ptr<LabelVolume>>();
        if (!labels) throw ArgumentError("no truth labels (the dataset has none)", {}, "truth");
        TfSpace space{std::move(name), std::move(axes), std::move(tertiary)};
        CallProgress call(std::move(progress), std::move(cancel));
        TfSpaceOptions o;
        o.bins = bins;
        o.holdout = holdout;
        o.progress = call.progress();
        const MultiVolume mv = snapshot(d);
        const TfSpaceScore s = call.run([&] { return score_tf_space(mv, *labels, space, o); });
        py::dict out;
        out["accuracy"] = s.accuracy;
        out["mean_dice"] = s.mean_dice;
        py::dict materials;
        for (const auto& mat : s.materials) materials[py::int_(mat.id)] = py::make_tuple(mat.name, mat.dice);
        out["materials"] = materials;
        out["scored_voxels"] = s.scored_voxels;
        out["occupied_cells"] = s.occupied_cells;
        return out;
      },
      py::arg("dataset"), py::arg("truth") = py::none(), py::kw_only(), py::arg("axes"),
      py::arg("tertiary") = std::vector<std::string>{}, py::arg("name") = "", py::arg("bins") = 256,
      py::arg("holdout") = false, MVTF_PROGRESS_ARGS,
      "How well the TF space over `axes` (+ tertiary 1D TFs) can separate the truth's materials: {'accuracy', "
      "'mean_dice', 'materials': {id: (name, dice)}, 'scored_voxels', 'occupied_cells'}.");

  m.def(
      "plot_histogram",
      [](const carray<std::uint64_t>& counts, std::pair<float, float> range, int width, int height) {
        Histogram1D h;
        h.range = {range.first, range.second};
        h.bins = static_cast<int>(counts.size());
        h.counts.assign(counts.data(), counts.data() + counts.size());
        return raster_array(plot_histogram(h, width, height));
      },
      py::arg("counts"), py::arg("range"), py::kw_only(), py::arg("width") = 512, py::arg("height") = 280,
      "Bars of log(1 + count) as a (height, width, 3) uint8 image.");
  m.def(
      "plot_joint_histogram",
      [](py::array counts, int scale, const std::string& colormap) {
        // counts[bx, by] as returned by joint_histogram; the library wants bx fastest.
        auto yx = to_carray<std::uint64_t>(counts.attr("T"), "counts");
        if (yx.ndim() != 2 || yx.shape(0) != yx.shape(1))
          throw ArgumentError("expected square (bins, bins) counts", {}, "counts");
        Histogram2D h;
        h.bins = static_cast<int>(yx.shape(0));
        h.x_range = h.y_range = {0, 1};
        h.counts.assign(yx.data(), yx.data() + yx.size());
        return raster_array(plot_joint_histogram(h, scale, colormap));
      },
      py::arg("counts"), py::kw_only(), py::arg("scale") = 2, py::arg("colormap") = "magma",
      "A joint histogram (counts[bx, by]) as a colour-mapped image, x to the right, y up.");
}

}  // namespace mvtf::python
