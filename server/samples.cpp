// Sample selection and sample-based TFs in the studio (samples.hpp): the selection tools
// of §4.3.1 (sampling/selection.hpp: lasso_selection, magic_wand — eq. 4.3 — and
// brush_selection, combined by combine_selection), the sample query of §4.2.1
// (sampling/query.hpp), the PCP of §4.2.2 (analysis/pcp.hpp: log-scaled quads of the joint
// histograms), KDE HDTFs (§4.3.2) and GMM Gaussian TFs on FastMap (§4.3.3) from
// sampling/generate.hpp, and refinement by 3D region growing, 3D lasso and 2D brush (§4.4,
// sampling/refine.hpp).
#include "server/samples.hpp"

#include <algorithm>
#include <map>
#include <mutex>

#include "mvtf/analysis/pcp.hpp"
#include "mvtf/io/image.hpp"
#include "mvtf/render/picking.hpp"
#include "mvtf/sampling/generate.hpp"
#include "mvtf/sampling/lock.hpp"
#include "mvtf/sampling/refine.hpp"
#include "mvtf/tf/tf_json.hpp"
#include "server/errors.hpp"
#include "server/features.hpp"
#include "server/http_util.hpp"

namespace mvtf::server {

namespace {

// One dataset's selection: a mask per slice (axis, index).
struct Selection {
  std::mutex mutex;
  std::map<std::pair<int, std::int64_t>, Image<std::uint8_t>> slices;
};

std::shared_ptr<Selection> selection_of(const DatasetState& d) {
  static std::mutex m;
  static std::map<std::string, std::shared_ptr<Selection>> all;
  std::lock_guard lock(m);
  auto& s = all[d.id];
  if (!s) s = std::make_shared<Selection>();
  return s;
}

std::vector<std::string> order_or_all(const MultiVolume& mv, const std::vector<std::string>& order) {
  return order.empty() ? mv.names() : order;
}

// The samples of every selected slice over `order`; count 0 when nothing is selected.
SampleSet collect(const DatasetState& d, const MultiVolume& mv, const std::vector<std::string>& order) {
  const auto sel = selection_of(d);
  std::lock_guard lock(sel->mutex);
  SampleSet all;
  bool first = true;
  for (const auto& [key, mask] : sel->slices) {
    if (std::none_of(mask.pixels.begin(), mask.pixels.end(), [](std::uint8_t v) { return v != 0; })) continue;
    SampleSet s = query_samples(mv, static_cast<Axis>(key.first), key.second, mask, order);
    if (first)
      all = std::move(s), first = false;
    else
      all.append(s);
  }
  if (first) {
    all.attributes = order;
    for (const auto& a : order) all.ranges.push_back(mv[a].range);
  }
  return all;
}

SampleSet require_samples(const DatasetState& d, const MultiVolume& mv, const std::vector<std::string>& order,
                          std::size_t at_least) {
  SampleSet s = collect(d, mv, order);
  if (s.count() < at_least)
    throw HttpError(422, "select at least " + std::to_string(at_least) + " samples first (" +
                             std::to_string(s.count()) + " selected)", "samples");
  return s;
}

std::vector<std::string> attributes_of(const json& body) {
  return string_list(body.value("attributes", json::array()), "attributes");
}

Color color_of(const json& j, Color fallback) {
  if (j.is_null()) return fallback;
  if (!j.is_array() || j.size() != 3 || !std::all_of(j.begin(), j.end(), [](const json& c) {
        return c.is_number() && c.get<double>() >= 0 && c.get<double>() <= 1;
      }))
    throw HttpError(400, "a colour is [r, g, b] in [0, 1]", "group.color");
  return {j[0].get<float>(), j[1].get<float>(), j[2].get<float>()};
}

}  // namespace

json select_samples(const Studio& studio, const DatasetState& d, const json& body) {
  const auto mv = d.attributes();
  const Axis axis = axis_param(body.value("axis", "z"));
  const auto index = field_of<std::int64_t>(body, "index");
  guideme::check_slice_index(mv->grid(), axis, index);
  const auto shape = slice_shape(mv->grid(), axis);
  const int w = static_cast<int>(shape[0]), h = static_cast<int>(shape[1]);
  const SelectionMode mode = parse_selection_mode(body.value("mode", "new"));
  const std::string tool = body.value("tool", "lasso");
  const std::size_t max = studio.limits().max_points;
  Image<std::uint8_t> region;
  if (tool == "lasso") {
    region = lasso_selection(points_from_json(body.value("polygon", json::array()), "polygon", max), w, h);
  } else if (tool == "wand") {
    MagicWandParams p;
    p.K = body.value("K", p.K);
    p.iterations = body.value("T", p.iterations);
    p.brush_radius = body.value("radius", p.brush_radius);
    p.threshold = body.value("threshold", p.threshold);
    if (p.iterations > 2000) throw HttpError(400, "T is at most 2000", "T");
    const std::string attribute = body.value("attribute", mv->at(mv->context_index()).name);
    region = magic_wand(studio.slice(d, attribute, axis, index), (*mv)[attribute].range,
                        pixels_from_json(body.value("stroke", json::array()), "stroke", max), p);
  } else if (tool == "brush") {
    const int radius = body.value("radius", 2);
    if (radius < 0 || radius > 256) throw HttpError(400, "radius is 0..256", "radius");
    region = brush_selection(pixels_from_json(body.value("stroke", json::array()), "stroke", max), radius, w, h);
  } else {
    throw HttpError(400, "tool is lasso, wand or brush", "tool");
  }
  {
    const auto sel = selection_of(d);
    std::lock_guard lock(sel->mutex);
    if (mode == SelectionMode::replace) sel->slices.clear();
    auto& target = sel->slices[{static_cast<int>(axis), index}];
    combine_selection(target, region, mode);
  }
  return samples_json(d, string_list(body.value("order", json::array()), "order"), body.value("bins", 64));
}

void clear_samples(const DatasetState& d) {
  const auto sel = selection_of(d);
  std::lock_guard lock(sel->mutex);
  sel->slices.clear();
}

json samples_json(const DatasetState& d, const std::vector<std::string>& order_in, int bins) {
  if (bins < 2 || bins > 512) throw HttpError(400, "bins is 2..512", "bins");
  const auto mv = d.attributes();
  const auto order = order_or_all(*mv, order_in);
  // A one-attribute dataset (a CT) still takes samples; it has no PCP to draw them on.
  if (order.size() < 2 && !order_in.empty()) throw HttpError(400, "a PCP needs at least two attributes", "order");
  json slices = json::array();
  {
    const auto sel = selection_of(d);
    std::lock_guard lock(sel->mutex);
    for (const auto& [key, mask] : sel->slices)
      slices.push_back({{"axis", std::string(axis_name(static_cast<Axis>(key.first)))},
                        {"index", key.second},
                        {"pixels", std::count_if(mask.pixels.begin(), mask.pixels.end(), [](auto v) { return v != 0; })}});
  }
  const SampleSet s = collect(d, *mv, order);
  json pcp = nullptr;
  if (s.count() > 0 && order.size() >= 2) {
    // The samples' adjacent joint histograms over the dataset ranges, as one PCP layer.
    std::vector<std::vector<double>> bin(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) bin[k] = s.bin_coordinates(k, bins);
    std::vector<Histogram2D> adjacent;
    for (std::size_t k = 0; k + 1 < order.size(); ++k) {
      Histogram2D hist{order[k], order[k + 1], s.ranges[k], s.ranges[k + 1], bins,
                       std::vector<std::uint64_t>(static_cast<std::size_t>(bins) * bins, 0)};
      for (std::size_t i = 0; i < s.count(); ++i) {
        const auto bx = static_cast<std::size_t>(std::clamp<long>(std::lround(bin[k][i]), 0, bins - 1));
        const auto by = static_cast<std::size_t>(std::clamp<long>(std::lround(bin[k + 1][i]), 0, bins - 1));
        ++hist.counts[bx + static_cast<std::size_t>(bins) * by];
      }
      adjacent.push_back(std::move(hist));
    }
    PcpGeometry g;
    g.bins = bins;
    for (std::size_t k = 0; k < order.size(); ++k) g.axes.push_back({order[k], s.ranges[k], {}});
    g.layers.push_back(pcp_layer(adjacent, "samples", {1.0f, 0.85f, 0.1f}));
    pcp = pcp_to_json(g);
  }
  return {{"count", s.count()}, {"slices", slices}, {"pcp", pcp}};
}

std::vector<std::uint8_t> samples_png(const DatasetState& d, Axis axis, std::int64_t index) {
  const auto mv = d.attributes();
  guideme::check_slice_index(mv->grid(), axis, index);
  const auto shape = slice_shape(mv->grid(), axis);
  io::Raster r{static_cast<int>(shape[0]), static_cast<int>(shape[1]), 4,
               std::vector<std::uint8_t>(static_cast<std::size_t>(shape[0] * shape[1]) * 4, 0)};
  const auto sel = selection_of(d);
  std::lock_guard lock(sel->mutex);
  const auto it = sel->slices.find({static_cast<int>(axis), index});
  if (it != sel->slices.end())
    for (std::size_t i = 0; i < it->second.pixels.size(); ++i)
      if (it->second.pixels[i]) {
        r.pixels[4 * i] = 255, r.pixels[4 * i + 1] = 217, r.pixels[4 * i + 2] = 26, r.pixels[4 * i + 3] = 255;
      }
  return io::encode_png(r);
}

json volume_pcp(const DatasetState& d, const std::vector<std::string>& order_in, int bins, const std::string& fid) {
  if (bins < 2 || bins > 512) throw HttpError(400, "bins is 2..512", "bins");
  const auto mv = d.attributes();
  const auto order = order_or_all(*mv, order_in);
  PcpOptions o;
  o.bins = bins;
  if (!fid.empty()) {
    json tf;
    {
      std::shared_lock lock(d.mutex);
      if (!d.features.contains(fid)) throw HttpError(404, "no feature '" + fid + "'", "feature");
      tf = d.features[fid]["tf"];
    }
    o.tf = compile_tf(tf_from_json(tf, "feature"), *mv);
  }
  return pcp_to_json(pcp_geometry(*mv, order, o));
}

json kde_tf(const DatasetState& d, const json& body) {
  const auto mv = d.attributes();
  const auto order = order_or_all(*mv, attributes_of(body));
  const SampleSet s = require_samples(d, *mv, order, 2);
  KdeTfParams p;
  p.threshold = body.value("threshold", p.threshold);
  p.bins = body.value("bins", p.bins);
  const json g = body.value("group", json::object());
  const TfGroup group{static_cast<Label>(g.value("id", 1)), g.value("name", std::string("kde")),
                      color_of(g.value("color", json(nullptr)), {0.95f, 0.3f, 0.2f})};
  const auto locked = string_list(body.value("locked", json::array()), "locked");
  if (body.contains("keep")) {  // instead of the threshold: the share of the samples to keep
    if (!body["keep"].is_number()) throw HttpError(400, "keep is a number in (0, 1]", "keep");
    std::vector<HdAxis> axes = hdtf_axes(s);
    lock_named_axes(axes, locked);
    p.threshold = kde_threshold_keeping(s, axes, body["keep"].get<double>(), p);
  }
  TransferFunction tf = kde_transfer_function({s}, {group}, p, body.value("name", std::string("kde")));
  lock_named_axes(std::get<HighDimensionalTF>(tf.kind).axes, locked);
  return {{"tf", tf_to_json(tf)},
          {"samples", s.count()},
          {"threshold", p.threshold},
          {"covered", selection_coverage(tf, s)}};
}

json gmm_tf(const DatasetState& d, const json& body) {
  const auto mv = d.attributes();
  const auto order = order_or_all(*mv, attributes_of(body));
  GmmTfParams p;
  p.gmm.k = body.value("k", p.gmm.k);
  if (p.gmm.k < 1 || p.gmm.k > 16) throw HttpError(400, "k is 1..16", "k");
  p.first_id = static_cast<Label>(body.value("first_id", 1));
  p.cutoff = body.value("cutoff", p.cutoff);
  p.opacity = body.value("opacity", p.opacity);
  const SampleSet s = require_samples(d, *mv, order, static_cast<std::size_t>(p.gmm.k));
  const GmmTf r = gmm_transfer_function(s, p, body.value("name", std::string("gmm")));
  json points = json::array();
  const std::size_t n = r.coordinates.size() / 2, step = std::max<std::size_t>(1, (n + 3999) / 4000);
  for (std::size_t i = 0; i < n; i += step) points.push_back({r.coordinates[2 * i], r.coordinates[2 * i + 1]});
  json comps = json::array();
  for (std::size_t j = 0; j < r.mixture.components.size(); ++j) {
    const auto& c = r.mixture.components[j];
    comps.push_back({{"group", p.first_id + j},
                     {"weight", c.weight},
                     {"mean", {c.mean(0), c.mean(1)}},
                     {"covariance", {{c.covariance(0, 0), c.covariance(0, 1)}, {c.covariance(1, 0), c.covariance(1, 1)}}}});
  }
  return {{"tf", tf_to_json(r.tf)},
          {"points", points},
          {"components", comps},
          {"samples", s.count()},
          {"covered", selection_coverage(r.tf, s)}};
}

json refine_region(Studio& studio, DatasetState& d, Scene3D& scene, const json& body) {
  const auto mv = d.attributes();
  const Grid& grid = mv->grid();
  const std::string tool = field_of<std::string>(body, "tool");
  const SelectionMode mode = parse_selection_mode(body.value("mode", "new"));
  const bool closing = body.value("closing", true);
  const std::size_t max = studio.limits().max_points;
  std::vector<Label> from;
  std::vector<Index3> seed_voxels;
  if (body.contains("from")) {
    for (const auto& g : body["from"]) {
      if (!g.is_number_integer() || g.get<int>() < 1 || g.get<int>() > 65535)
        throw HttpError(400, "from lists group ids 1..65535", "from");
      from.push_back(g.get<Label>());
    }
  } else {
    std::shared_lock lock(d.mutex);
    from = feature_groups(d);
  }
  if (from.empty()) throw HttpError(422, "no TF groups to refine (put a feature first)", "from");

  Volume<std::uint8_t> allowed;
  {
    std::shared_lock lock(d.mutex);
    allowed = classified_mask(d.labels, from);
  }
  Volume<std::uint8_t> region;
  if (tool == "pick" || tool == "lasso3d") {
    const ViewParams v = view_of_json(body.value("view", json::object()));
    check_view(v, studio.limits().max_image_side);
    if (tool == "pick") {
      const auto s = scene.pick(d, v, points_from_json(body.value("points", json::array()), "points", max),
                                body.value("opacity", 0.5f));
      seed_voxels = s;
      region = grow_region(allowed, s);
    } else {
      region = scene.lasso_region(allowed, points_from_json(body.value("polygon", json::array()), "polygon", max), v);
    }
  } else if (tool == "brush") {
    const Axis axis = axis_param(body.value("axis", "z"));
    const auto s = slice_brush_seeds(grid, axis, field_of<std::int64_t>(body, "index"),
                                     pixels_from_json(body.value("stroke", json::array()), "stroke", max),
                                     body.value("radius", 2));
    seed_voxels = s;
    region = grow_region(allowed, s);
  } else {
    throw HttpError(400, "tool is pick, lasso3d or brush", "tool");
  }
  if (closing && mode != SelectionMode::remove) close_one_voxel(region);

  Label target = static_cast<Label>(body.value("group", 0));
  std::int64_t count = 0;
  {
    std::unique_lock lock(d.mutex);
    LabelEdit e;
    e.what = std::string(tool == "pick" ? "3D brush" : tool == "brush" ? "2D brush" : "3D lasso") + " " +
             std::string(selection_mode_name(mode));
    e.infos_before = d.labels.infos();
    e.hidden_before = d.hidden;
    if (target == 0) {
      if (mode != SelectionMode::replace) throw HttpError(400, "name the group to add to or remove from", "group");
      Label top = 0;
      for (const auto& i : d.labels.infos()) top = std::max(top, i.id);
      if (top == 65535) throw HttpError(409, "all 65535 label ids are in use", "labels");
      target = static_cast<Label>(top + 1);
      const std::string name = body.value("name", "segment " + std::to_string(target));
      check_name(name, "name");
      d.labels.set_info({target, name, default_label_color(target)});
    } else {
      if (!d.labels.info(target)) throw HttpError(404, "no group " + std::to_string(target), "group");
      for (Label f : feature_groups(d))
        if (f == target) throw HttpError(409, "refine into a segment group, not a TF group", "group");
    }
    // A region voxel joins the target where it is a voxel of the refined TF groups or
    // unlabelled (what the closing adds); other groups keep theirs (refine.hpp's rule).
    std::vector<std::uint8_t> takes(65536, 0);
    takes[0] = 1;
    for (Label f : from) takes[f] = 1;
    auto& v = d.labels.voxels().values();
    for (std::size_t i = 0; i < v.size(); ++i) {
      const Label cur = v[i];
      Label now = cur;
      if (mode == SelectionMode::remove) {
        if (cur == target && region[static_cast<std::int64_t>(i)]) now = 0;
      } else if (region[static_cast<std::int64_t>(i)]) {
        if (takes[cur]) now = target;
      } else if (mode == SelectionMode::replace && cur == target) {
        now = 0;
      }
      count += now == target;
      if (now == cur) continue;
      e.offsets.push_back(static_cast<std::int64_t>(i));
      e.before.push_back(cur);
      e.after.push_back(now);
      v[i] = now;
    }
    e.infos_after = d.labels.infos();
    e.hidden_after = d.hidden;
    record_edit(d, std::move(e), studio.limits().max_undo);
  }
  json out = studio.groups_json(d);
  out["group"] = target;
  out["voxels"] = count;
  out["seeds"] = seed_voxels.size();
  json picked = json::array();  // the first seeds, for the client to show where it grew from
  for (std::size_t i = 0; i < std::min<std::size_t>(seed_voxels.size(), 64); ++i)
    picked.push_back({seed_voxels[i][0], seed_voxels[i][1], seed_voxels[i][2]});
  out["seed_voxels"] = picked;
  return out;
}

}  // namespace mvtf::server
