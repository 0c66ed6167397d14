// Corrective prompts (prompts.hpp): the first prompt is GuideME's run; each later one adds
// samples to the evidence and voxels to the spatial prompts, and the TF and the feature are
// made anew from all of them, so the order of the later prompts does not matter.
#include "mvtf/guideme/prompts.hpp"

#include <chrono>
#include <cstdlib>
#include <string>

#include "mvtf/core/error.hpp"
#include "mvtf/imgproc/polygon.hpp"

namespace mvtf::guideme {

namespace {

constexpr int kMaxRadius = 64;

std::vector<imgproc::Point2> polygon_of(const std::vector<Pixel>& points) {
  std::vector<imgproc::Point2> poly;
  for (const Pixel& p : points) poly.push_back({double(p.x), double(p.y)});
  return poly;
}

// The pixels a prompt covers on its slice.
Image<std::uint8_t> region_of(const Prompt& p, int w, int h) {
  return p.shape == PromptShape::lasso ? imgproc::fill_polygon(polygon_of(p.points), w, h)
                                       : imgproc::brush_selection(p.points, p.radius, w, h);
}

// The attributes' slices at (axis, index), with the views and ranges EvidenceSamples takes.
struct AttributeSlices {
  std::vector<Image<float>> images;
  std::vector<const Image<float>*> views;
  std::vector<Range> ranges;
  AttributeSlices(const MultiVolume& mv, const std::vector<std::string>& names, Axis axis, std::int64_t index) {
    for (const auto& name : names) {
      images.push_back(extract_slice<float>(mv[name].volume->view(), axis, index));
      ranges.push_back(mv[name].range);
    }
    for (const auto& i : images) views.push_back(&i);
  }
};

// The grid offsets of the pixels set in `mask` on slice `index` along `axis`, appended to `to`.
std::size_t append_voxels(const Grid& g, Axis axis, std::int64_t index, const Image<std::uint8_t>& mask,
                          std::vector<std::int64_t>& to) {
  std::size_t added = 0;
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x)
      if (mask(x, y)) {
        const Index3 v = slice_to_voxel(axis, index, x, y);
        to.push_back(g.offset(v[0], v[1], v[2]));
        ++added;
      }
  return added;
}

std::int64_t count_set(const Image<std::uint8_t>& m) {
  std::int64_t n = 0;
  for (const auto v : m.pixels) n += v != 0;
  return n;
}

}  // namespace

PromptKind parse_prompt_kind(const std::string& s, const std::string& field) {
  if (s == "include") return PromptKind::include;
  if (s == "exclude") return PromptKind::exclude;
  throw ArgumentError("a prompt's kind is \"include\" or \"exclude\", got \"" + s + "\"", {}, field);
}

PromptShape parse_prompt_shape(const std::string& s, const std::string& field) {
  if (s == "lasso") return PromptShape::lasso;
  if (s == "stroke") return PromptShape::stroke;
  throw ArgumentError("a prompt's shape is \"lasso\" or \"stroke\", got \"" + s + "\"", {}, field);
}

void check_prompt(const Grid& grid, const Prompt& p, bool first, const std::string& field) {
  if (first && (p.kind != PromptKind::include || p.shape != PromptShape::lasso))
    throw ArgumentError("the first prompt must be an include lasso (the feature's outline)", {}, field);
  if (p.index < 0 || p.index >= slice_count(grid, p.axis))
    throw ArgumentError("slice " + std::to_string(p.index) + " is not on the " + std::string(axis_name(p.axis)) +
                            " axis (0.." + std::to_string(slice_count(grid, p.axis) - 1) + ")",
                        {}, field);
  const auto [w, h] = slice_shape(grid, p.axis);
  for (const Pixel& q : p.points)
    if (q.x < 0 || q.y < 0 || q.x >= w || q.y >= h)
      throw ArgumentError("point (" + std::to_string(q.x) + "," + std::to_string(q.y) + ") is off the " +
                              std::to_string(w) + "x" + std::to_string(h) + " slice",
                          {}, field);
  if (p.shape == PromptShape::stroke) {
    if (p.points.empty()) throw ArgumentError("a stroke needs at least one point", {}, field);
    if (p.radius < 0 || p.radius > kMaxRadius)
      throw ArgumentError("a stroke's radius must be in [0, " + std::to_string(kMaxRadius) + "], got " +
                              std::to_string(p.radius),
                          {}, field);
    return;
  }
  if (p.points.size() < 3)
    throw ArgumentError("a lasso needs at least 3 points, got " + std::to_string(p.points.size()), {}, field);
  // The first lasso's points are anchors, which the live-wire joins (lasso_image checks what
  // it encloses); a later lasso is its polygon.
  if (first) return;
  if (imgproc::self_crosses(polygon_of(p.points))) throw ArgumentError("the lasso crosses itself", {}, field);
  if (count_set(region_of(p, w, h)) == 0) throw ArgumentError("the lasso encloses no pixel", {}, field);
}

Prompt prompt_from_json(const nlohmann::json& q, const Grid& grid, bool first, const std::string& field) {
  if (!q.is_object()) throw ArgumentError("a prompt is an object", {}, field);
  const auto text = [&](const char* key, const char* fallback) {
    if (!q.contains(key)) return std::string(fallback);
    if (!q[key].is_string()) throw ArgumentError(std::string("\"") + key + "\" must be a string", {}, field + "." + key);
    return q[key].get<std::string>();
  };
  const auto integer = [&](const char* key, std::int64_t fallback, bool required) {
    if (!q.contains(key)) {
      if (required) throw ArgumentError(std::string("missing \"") + key + "\"", {}, field + "." + key);
      return fallback;
    }
    if (!q[key].is_number_integer())
      throw ArgumentError(std::string("\"") + key + "\" must be an integer", {}, field + "." + key);
    return q[key].get<std::int64_t>();
  };
  Prompt p;
  p.kind = parse_prompt_kind(text("kind", "include"), field + ".kind");
  p.shape = parse_prompt_shape(text("shape", "lasso"), field + ".shape");
  try {
    p.axis = parse_axis(text("axis", "z"));
  } catch (const ArgumentError&) {
    throw ArgumentError("\"axis\" is x, y or z", {}, field + ".axis");
  }
  p.index = integer("index", 0, true);
  const std::int64_t radius = integer("radius", 2, false);
  if (radius < 0 || radius > kMaxRadius)
    throw ArgumentError("a stroke's radius must be in [0, " + std::to_string(kMaxRadius) + "], got " +
                            std::to_string(radius),
                        {}, field + ".radius");
  p.radius = static_cast<int>(radius);
  if (!q.contains("points") || !q["points"].is_array())
    throw ArgumentError("\"points\" must be a list of [x, y]", {}, field + ".points");
  for (const auto& pt : q["points"]) {
    if (!pt.is_array() || pt.size() != 2 || !pt[0].is_number_integer() || !pt[1].is_number_integer() ||
        std::abs(pt[0].get<std::int64_t>()) > (1 << 30) || std::abs(pt[1].get<std::int64_t>()) > (1 << 30))
      throw ArgumentError("\"points\" must be a list of [x, y] integer pairs", {}, field + ".points");
    p.points.push_back({pt[0].get<int>(), pt[1].get<int>()});
  }
  check_prompt(grid, p, first, field);
  return p;
}

PromptSession::PromptSession(const MultiVolume& mv, std::vector<std::string> boundary,
                             std::vector<std::string> attributes, const Prompt& first, const GuideMeParams& params,
                             const Progress& progress)
    : mv_(mv), attributes_(attributes.empty() ? mv.names() : attributes), params_(params) {
  if (params.reference)
    throw ArgumentError("corrective prompts refine the default method's evidence; the reference has none", {},
                        "reference");
  check_prompt(mv.grid(), first, true, "prompts[0]");
  GuideMeInput in;
  in.axis = first.axis;
  in.index = first.index;
  in.boundary = std::move(boundary);
  in.attributes = std::move(attributes);
  in.anchors = first.points;
  result_ = run_guideme(mv, in, params, progress);
  last_ms_ = result_.times.total;
  prompts_.push_back(first);
  // The first lasso's evidence, as tune_from_evidence took it.
  params_.evidence = result_.evidence;  // the retry's, when GuideME retuned
  spatial_.parent = params_.parent.get();
  const SliceEvidence ev = slice_evidence(result_.lasso, params_.evidence);
  const AttributeSlices slices(mv, attributes_, first.axis, first.index);
  const auto totals =
      add_lasso_evidence(samples_, slices.views, slices.ranges, params.tuning.bins, ev, params_.evidence);
  record(first.axis, first.index, &ev.inside, &ev.band, totals[0]);
  record(first.axis, first.index, nullptr, &ev.far, totals[1]);
}

void PromptSession::record(Axis axis, std::int64_t index, const Image<std::uint8_t>* in,
                           const Image<std::uint8_t>* out, double out_total) {
  if (in) append_voxels(mv_.grid(), axis, index, *in, in_voxels_);
  if (!out) return;
  const std::size_t added = append_voxels(mv_.grid(), axis, index, *out, out_voxels_);
  out_weights_.resize(out_voxels_.size(), out_total < 0 || added == 0 ? 1.0 : out_total / static_cast<double>(added));
}

double PromptSession::agreement(const Volume<std::uint8_t>& feature) const {
  double tp = 0, fp = 0;
  for (const std::int64_t v : in_voxels_) tp += feature[v] != 0;
  for (std::size_t i = 0; i < out_voxels_.size(); ++i) fp += feature[out_voxels_[i]] != 0 ? out_weights_[i] : 0;
  const double n = static_cast<double>(in_voxels_.size());
  return n + tp + fp > 0 ? 2 * tp / (n + tp + fp) : 0;
}

void PromptSession::add(const Prompt& p) {
  check_prompt(mv_.grid(), p, false, "prompts[" + std::to_string(prompts_.size()) + "]");
  const auto t0 = std::chrono::steady_clock::now();
  const auto [w, h] = slice_shape(mv_.grid(), p.axis);
  const AttributeSlices slices(mv_, attributes_, p.axis, p.index);
  const auto& views = slices.views;
  const auto& ranges = slices.ranges;
  const Image<std::uint8_t> region = region_of(p, w, h);
  const int bins = params_.tuning.bins;
  Image<std::uint8_t> joins = region;  // the pixels that join the feature (include) or leave it
  // A lasso outlines tissue, so it teaches the TF; a stroke is a brush that edits the
  // feature in space only (measured: exclude strokes along a partial-volume rim, taken as
  // evidence, moved the threshold and lost more than they removed).
  if (p.shape == PromptShape::lasso && p.kind == PromptKind::exclude) {
    samples_.add(views, ranges, bins, nullptr, &region, -1);
    record(p.axis, p.index, nullptr, &region, -1);
  } else if (p.shape == PromptShape::lasso) {
    const SliceEvidence ev = slice_evidence(region, params_.evidence);
    const auto totals = add_lasso_evidence(samples_, views, ranges, bins, ev, params_.evidence);
    record(p.axis, p.index, &ev.inside, &ev.band, totals[0]);
    record(p.axis, p.index, nullptr, &ev.far, totals[1]);
    joins = ev.inside;
  }
  append_voxels(mv_.grid(), p.axis, p.index, joins,
                p.kind == PromptKind::include ? spatial_.include : spatial_.exclude);
  prompts_.push_back(p);
  extract();
  last_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void PromptSession::extract() {
  const IntervalTuning t = tune_intervals(samples_, params_.tuning.bins, params_.evidence);
  auto& tuning = result_.tuning;
  const Prompt& first = prompts_.front();
  const auto run = [&](const BinaryTF& tf, Volume<std::uint8_t>& feature) {
    return extract_feature(mv_, tf, first.axis, first.index, result_.lasso, params_.connectivity, feature.view(), runs_,
                           params_.extraction, spatial_);
  };
  const BinaryTF retuned = interval_tf(tuning.f0, t);
  bool same = true;
  for (std::size_t j = 0; j < retuned.masks.size(); ++j) same = same && retuned.masks[j].bins == tuning.tf.masks[j].bins;
  if (!same) {
    // The last TF with the new spatial prompts, against the new TF.
    const Volume<std::uint8_t> before = result_.feature;
    Volume<std::uint8_t> kept(mv_.grid());
    const Extraction e = run(tuning.tf, kept);
    result_.extraction = run(retuned, result_.feature);
    const std::int64_t area = count_set(result_.lasso);
    const auto kept_warnings = extraction_warnings(mv_.grid(), first.axis, e, area);
    const auto new_warnings = extraction_warnings(mv_.grid(), first.axis, result_.extraction, area);
    // A prompt refines the feature, it does not replace it: after an include the new TF's
    // feature keeps 90 % of the last one, after an exclude it is no larger. (An include lasso
    // on a core's necrosis taught one interval the necrosis's values and lost the rim: one
    // AND of intervals cannot hold both.) Then fewer failed sanity checks, then agreement.
    std::int64_t old_n = 0, still = 0, new_n = 0;
    for (std::int64_t i = 0; i < before.size(); ++i) {
      old_n += before[i] != 0;
      new_n += result_.feature[i] != 0;
      still += before[i] && result_.feature[i];
    }
    const bool refines = prompts_.back().kind == PromptKind::include ? 10 * still >= 9 * old_n : new_n <= old_n;
    if (!refines || kept_warnings.size() < new_warnings.size() ||
        (kept_warnings.size() == new_warnings.size() && agreement(kept) > agreement(result_.feature))) {
      result_.feature = std::move(kept);
      result_.extraction = e;
      result_.warnings = kept_warnings;
      return;
    }
  } else {
    result_.extraction = run(tuning.tf, result_.feature);
  }
  tuning.tf = retuned;
  tuning.order.clear();
  for (const std::size_t j : t.order) tuning.order.push_back(attributes_[j]);
  tuning.steps.clear();
  for (const auto& [j, step] : t.steps) {
    tuning.steps.push_back(step);
    tuning.steps.back().attribute = attributes_[j];
  }
  result_.warnings = extraction_warnings(mv_.grid(), first.axis, result_.extraction, count_set(result_.lasso));
}

}  // namespace mvtf::guideme
