// The studio's operations over the library: slices (core/slice.hpp) through colour maps
// (render/colormap.hpp) into PNG (io/image.hpp); boundary confidence, live-wire and the
// GuideME pipeline (ch. 5, guideme/); the image-space lasso (§5.4, guideme/refine.hpp);
// label maps (io/dataset_io.hpp). Undo keeps, per edit, only the voxels that changed
// (offset, before, after), so the history costs memory in proportion to the edits, not to
// the volume.
#include "server/studio.hpp"

#include "mvtf/core/json_limit.hpp"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <cstdio>
#include <fstream>
#include <optional>
#include <random>
#include <span>

#include "mvtf/analysis/metrics.hpp"
#include "mvtf/core/orientation.hpp"
#include "mvtf/core/quantize.hpp"
#include "mvtf/guideme/evaluate.hpp"
#include "mvtf/io/dataset_io.hpp"
#include "mvtf/io/image.hpp"
#include "mvtf/io/read_guard.hpp"
#include "mvtf/store/store.hpp"
#include "server/errors.hpp"

namespace fs = std::filesystem;

namespace mvtf::server {

struct Studio::Wire {
  std::string dataset;
  guideme::LiveWire live;
  explicit Wire(std::string ds, const Image<float>& c) : dataset(std::move(ds)), live(c) {}
};

void replace_infos(LabelVolume& labels, const std::vector<LabelInfo>& infos) {
  Volume<Label> v = std::move(labels.voxels());
  labels = LabelVolume(std::move(v));
  for (const auto& i : infos) labels.set_info(i);
}

namespace {

std::string hex_color(const std::array<std::uint8_t, 3>& c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c[0], c[1], c[2]);
  return buf;
}

std::array<std::uint8_t, 3> parse_color(const json& j) {
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (s.size() == 7 && s[0] == '#' && s.find_first_not_of("0123456789abcdefABCDEF", 1) == std::string::npos) {
      const unsigned long v = std::stoul(s.substr(1), nullptr, 16);
      return {static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 8), static_cast<std::uint8_t>(v)};
    }
  } else if (j.is_array() && j.size() == 3) {
    std::array<std::uint8_t, 3> c{};
    for (int k = 0; k < 3; ++k) {
      if (!j[k].is_number_integer() || j[k].get<int>() < 0 || j[k].get<int>() > 255) break;
      c[k] = static_cast<std::uint8_t>(j[k].get<int>());
      if (k == 2) return c;
    }
  }
  throw HttpError(400, "a colour is \"#rrggbb\" or [r, g, b] with 0..255", "color");
}

bool contains_id(const std::vector<Label>& v, Label id) { return std::find(v.begin(), v.end(), id) != v.end(); }

// May a feature take a voxel now labelled `cur` (0: unlabelled) under `rule`?
bool may_take(Label cur, Overwrite rule, const std::vector<Label>& hidden) {
  return cur == 0 || rule == Overwrite::all || (rule == Overwrite::visible && !contains_id(hidden, cur));
}

// The session of `f` from its first prompt: Extract's lasso, or a replay after an undo.
void start_session(PromptedFeature& f, const guideme::Prompt& first) {
  f.session = std::make_unique<guideme::PromptSession>(*f.attributes, f.boundary, f.tf_attributes, first, f.params);
}

// Per label id, in parallel slabs (every edit answers with the groups' counts).
std::vector<std::int64_t> voxel_counts(const LabelVolume& labels) {
  const auto& v = labels.voxels().values();
  tbb::combinable<std::vector<std::int64_t>> partial([] { return std::vector<std::int64_t>(65536, 0); });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, v.size(), 1 << 20), [&](const auto& r) {
    auto& n = partial.local();
    for (std::size_t i = r.begin(); i < r.end(); ++i) ++n[v[i]];
  });
  std::vector<std::int64_t> n(65536, 0);
  partial.combine_each([&](const std::vector<std::int64_t>& p) {
    for (std::size_t i = 0; i < n.size(); ++i) n[i] += p[i];
  });
  return n;
}

std::string safe_id(const std::string& name) {
  std::string s;
  for (char c : name) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return s.empty() ? std::string("dataset") : s.substr(0, 48);
}

}  // namespace

void check_name(const std::string& name, const char* field) {
  const bool ok = !name.empty() && name.size() <= 64 && name[0] != '.' &&
                  std::all_of(name.begin(), name.end(), [](char c) {
                    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' ||
                           c == ' ';
                  });
  if (!ok) throw HttpError(400, "a name is 1-64 letters, digits, '.', '_', '-' or spaces, not starting with '.'", field);
}

std::vector<Pixel> pixels_from_json(const json& j, const char* field, std::size_t max) {
  if (!j.is_array()) throw HttpError(400, "expected an array of [x, y] pixels", field);
  if (j.size() > max) throw HttpError(413, "more than " + std::to_string(max) + " points", field);
  std::vector<Pixel> out;
  out.reserve(j.size());
  for (const auto& p : j) {
    if (!p.is_array() || p.size() != 2 || !p[0].is_number_integer() || !p[1].is_number_integer())
      throw HttpError(400, "expected an array of [x, y] integer pixels", field);
    const auto x = p[0].get<std::int64_t>(), y = p[1].get<std::int64_t>();
    if (x < -(1 << 20) || y < -(1 << 20) || x > (1 << 20) || y > (1 << 20))
      throw HttpError(400, "pixel coordinate out of range", field);
    out.push_back({static_cast<int>(x), static_cast<int>(y)});
  }
  return out;
}

std::vector<imgproc::Point2> points_from_json(const json& j, const char* field, std::size_t max) {
  if (!j.is_array()) throw HttpError(400, "expected an array of [x, y] points", field);
  if (j.size() > max) throw HttpError(413, "more than " + std::to_string(max) + " points", field);
  std::vector<imgproc::Point2> out;
  out.reserve(j.size());
  for (const auto& p : j) {
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
      throw HttpError(400, "expected an array of [x, y] numbers", field);
    const double x = p[0].get<double>(), y = p[1].get<double>();
    if (!std::isfinite(x) || !std::isfinite(y)) throw HttpError(400, "point is not finite", field);
    out.push_back({x, y});
  }
  return out;
}

json pixels_to_json(const std::vector<Pixel>& p) {
  json a = json::array();
  for (const auto& q : p) a.push_back({q.x, q.y});
  return a;
}

Studio::Studio(Roots roots, std::string session_dir, StudioLimits limits)
    : roots_(std::move(roots)), session_dir_(std::move(session_dir)), limits_(limits) {}

std::string Studio::open_dataset(const std::string& path, bool confine) {
  const std::string resolved = confine ? roots_.existing(path).string() : path;
  // Every file the readers open on the way is confined too, not just the one named.
  std::optional<io::ReadGuard> guard;
  if (confine) guard.emplace([this](const std::string& p) { roots_.check_read(p); });
  // A bricked store opens at the finest level that fits the memory budget: every tool of
  // the studio needs its voxels at hand (docs/store.md; `mvtf render` draws it out of core).
  if (store::is_store(resolved)) return add_dataset(store::open_store_dataset(resolved, limits_.store_memory), resolved);
  return add_dataset(io::open_dataset(resolved), resolved);
}

std::shared_ptr<const MultiVolume> DatasetState::attributes() const {
  std::lock_guard lock(attributes_mutex_);
  return attributes_;
}

void DatasetState::add_attribute(std::string name, Volume<float> volume) {
  std::lock_guard lock(attributes_mutex_);
  auto next = std::make_shared<MultiVolume>(*attributes_);
  next->add(std::move(name), std::move(volume));
  attributes_ = std::move(next);
}

std::string Studio::add_dataset(Dataset d, std::string source) {
  auto st = std::make_shared<DatasetState>();
  st->source = std::move(source);
  st->labels = LabelVolume(d.attributes.grid());
  st->attributes_ = std::make_shared<const MultiVolume>(std::move(d.attributes));
  d.attributes = MultiVolume();
  st->data = std::move(d);
  std::lock_guard lock(datasets_mutex_);
  std::string id = safe_id(st->data.name);
  for (int k = 2; datasets_.count(id); ++k) id = safe_id(st->data.name) + "-" + std::to_string(k);
  st->id = id;
  datasets_[id] = std::move(st);
  return id;
}

std::shared_ptr<DatasetState> Studio::dataset(const std::string& id) const {
  std::lock_guard lock(datasets_mutex_);
  const auto it = datasets_.find(id);
  if (it == datasets_.end()) throw HttpError(404, "no dataset '" + id + "'", "dataset");
  return it->second;
}

json Studio::dataset_json(const DatasetState& d) const {
  const auto snapshot = d.attributes();
  const MultiVolume& mv = *snapshot;
  const Grid& g = mv.grid();
  json attrs = json::array();
  for (const auto& a : mv.attributes())
    attrs.push_back({{"name", a.name}, {"min", a.range.min}, {"max", a.range.max}, {"nonfinite", a.nonfinite}});
  // The screen layout of each slice axis (core/orientation.hpp), radiological and neurological.
  json orientation = json::object();
  for (const Axis a : {Axis::X, Axis::Y, Axis::Z})
    for (const bool radiological : {true, false}) {
      const SliceOrientation o = slice_orientation(g, d.data.display, a, radiological);
      orientation[radiological ? "radiological" : "neurological"][std::string(axis_name(a))] = {
          {"transpose", o.transpose}, {"flip_x", o.flip_x}, {"flip_y", o.flip_y}, {"plane", o.plane},
          {"letters", {{"left", o.left}, {"right", o.right}, {"top", o.top}, {"bottom", o.bottom}}}};
    }
  json truth = nullptr;
  if (d.data.labels) {
    truth = json::array();
    for (Label id : d.data.labels->present_ids()) {
      const LabelInfo* info = d.data.labels->info(id);
      const auto c = info ? info->color : default_label_color(id);
      char hex[8];
      std::snprintf(hex, sizeof hex, "#%02x%02x%02x", c[0], c[1], c[2]);
      truth.push_back({{"id", id}, {"name", info ? info->name : ""}, {"color", hex}});
    }
  }
  return {{"id", d.id},
          {"name", d.data.name},
          {"description", d.data.description},
          {"dims", g.dims},
          {"spacing", g.spacing},
          {"frame", g.frame == WorldFrame::lps ? json("LPS") : g.frame == WorldFrame::ras ? json("RAS") : json(nullptr)},
          {"orientation", orientation},
          {"attributes", attrs},
          {"context", mv.at(mv.context_index()).name},
          {"display",
           {{"geometry", d.data.display.index_geometry ? "index" : "physical"},
            {"z_down", d.data.display.z_down},
            {"axes", io::display_axes_json(d.data.display)}}},
          {"truth", truth}};
}

json Studio::datasets_json() const {
  json out = json::array();
  std::lock_guard lock(datasets_mutex_);
  for (const auto& [id, d] : datasets_) out.push_back(dataset_json(*d));
  return out;
}

Image<float> Studio::slice(const DatasetState& d, const std::string& attribute, Axis axis, std::int64_t index) const {
  const auto mv = d.attributes();
  const Attribute& a = (*mv)[attribute];
  guideme::check_slice_index(mv->grid(), axis, index);
  return extract_slice<float>(a.volume->view(), axis, index);
}

std::vector<std::uint8_t> Studio::slice_png(const DatasetState& d, const std::string& attribute, Axis axis,
                                            std::int64_t index, const std::string& colormap,
                                            std::optional<Range> window) const {
  const Colormap map = Colormap::named(colormap);
  const Range w = window ? *window : (*d.attributes())[attribute].range;
  io::Raster rgb = colorize(slice(d, attribute, axis, index), map, w);
  if (colormap == "gray") {  // one channel: a third of the bytes to compress
    io::Raster gray{rgb.width, rgb.height, 1, std::vector<std::uint8_t>(rgb.pixels.size() / 3)};
    for (std::size_t i = 0; i < gray.pixels.size(); ++i) gray.pixels[i] = rgb.pixels[3 * i];
    return io::encode_png(gray);
  }
  return io::encode_png(rgb);
}

std::vector<std::uint8_t> Studio::labels_png(const DatasetState& d, Axis axis, std::int64_t index, bool truth) const {
  guideme::check_slice_index(d.attributes()->grid(), axis, index);
  if (truth && !d.data.labels) throw HttpError(404, "this dataset has no ground truth", "truth");
  std::shared_lock lock(d.mutex);
  const LabelVolume& table = truth ? *d.data.labels : d.labels;
  const Image<Label> s = extract_slice<Label>(table.voxels().view(), axis, index);
  io::Raster r{s.width, s.height, 4, std::vector<std::uint8_t>(s.pixels.size() * 4, 0)};
  std::map<Label, std::array<std::uint8_t, 4>> colours;
  for (std::size_t i = 0; i < s.pixels.size(); ++i) {
    const Label v = s.pixels[i];
    if (!v) continue;
    auto it = colours.find(v);
    if (it == colours.end()) {
      const LabelInfo* info = table.info(v);
      const auto c = info ? info->color : default_label_color(v);
      const bool shown = truth || !contains_id(d.hidden, v);
      it = colours.emplace(v, std::array<std::uint8_t, 4>{c[0], c[1], c[2], static_cast<std::uint8_t>(shown ? 255 : 0)})
               .first;
    }
    std::copy(it->second.begin(), it->second.end(), r.pixels.begin() + static_cast<std::ptrdiff_t>(4 * i));
  }
  return io::encode_png(r);
}

std::shared_ptr<const Image<float>> Studio::confidence(const DatasetState& d, Axis axis, std::int64_t index,
                                                       const std::vector<std::string>& attributes) const {
  std::string key = d.id + "|" + std::string(axis_name(axis)) + "|" + std::to_string(index);
  for (const auto& a : attributes) key += "|" + a;
  {
    std::lock_guard lock(confidence_mutex_);
    for (auto it = confidence_cache_.begin(); it != confidence_cache_.end(); ++it)
      if (it->key == key) {
        confidence_cache_.splice(confidence_cache_.begin(), confidence_cache_, it);
        return it->image;
      }
  }
  auto image = std::make_shared<const Image<float>>(
      guideme::boundary_confidence(*d.attributes(), axis, index, attributes));
  std::lock_guard lock(confidence_mutex_);
  confidence_cache_.push_front({key, image});
  while (confidence_cache_.size() > limits_.max_confidence_cache) confidence_cache_.pop_back();
  return image;
}

std::vector<std::uint8_t> Studio::confidence_png(const Image<float>& c, float lo, float hi,
                                                 const std::string& colormap) const {
  if (!(lo >= 0 && lo <= 1 && hi >= 0 && hi <= 1 && lo < hi))
    throw HttpError(400, "the confidence range needs 0 <= lo < hi <= 1", "lo");
  const Colormap map = Colormap::named(colormap);
  io::Raster r{c.width, c.height, 4, std::vector<std::uint8_t>(c.pixels.size() * 4, 0)};
  for (std::size_t i = 0; i < c.pixels.size(); ++i) {
    const float v = c.pixels[i];
    if (!(v >= lo) || v <= 0) continue;
    const Rgb rgb = map.at((v - lo) / (hi - lo));
    std::copy(rgb.begin(), rgb.end(), r.pixels.begin() + static_cast<std::ptrdiff_t>(4 * i));
    r.pixels[4 * i + 3] = 255;
  }
  return io::encode_png(r);
}

std::string Studio::start_wire(const DatasetState& d, Axis axis, std::int64_t index,
                               const std::vector<std::string>& boundary, Pixel anchor,
                               const std::vector<Pixel>& avoid) {
  const auto c = confidence(d, axis, index, boundary);
  auto wire = std::make_shared<Wire>(d.id, *c);
  wire->live.set_anchor(anchor, avoid);
  std::lock_guard lock(wires_mutex_);
  const std::string id = "w" + std::to_string(next_wire_++);
  wires_[id] = std::move(wire);
  wire_order_.push_back(id);
  while (wire_order_.size() > limits_.max_wires) {
    wires_.erase(wire_order_.front());
    wire_order_.pop_front();
  }
  return id;
}

std::vector<Pixel> Studio::wire_path(const std::string& wire, Pixel target, double* cost) const {
  std::shared_ptr<const Wire> w;
  {
    std::lock_guard lock(wires_mutex_);
    const auto it = wires_.find(wire);
    if (it == wires_.end()) throw HttpError(404, "no live-wire '" + wire + "' (expired or never started)", "wire");
    w = it->second;
  }
  if (cost) *cost = w->live.cost_to(target);
  return w->live.path_to(target);
}

void Studio::drop_wire(const std::string& wire) {
  std::lock_guard lock(wires_mutex_);
  if (!wires_.erase(wire)) throw HttpError(404, "no live-wire '" + wire + "'", "wire");
  wire_order_.remove(wire);
}

std::vector<Pixel> Studio::segment(const DatasetState& d, Axis axis, std::int64_t index,
                                   const std::vector<std::string>& boundary, Pixel from, Pixel to) const {
  return guideme::live_wire_path(*confidence(d, axis, index, boundary), from, to);
}

template <class F>
void Studio::edit(DatasetState& d, const std::string& what, bool voxels, F&& change, const LabelEdit* prompt) {
  std::unique_lock lock(d.mutex);
  LabelEdit e;
  e.what = what;
  if (prompt) {
    e.prompted = prompt->prompted;
    e.prompts_before = prompt->prompts_before;
    e.prompts_after = prompt->prompts_after;
  }
  e.infos_before = d.labels.infos();
  e.hidden_before = d.hidden;
  std::vector<Label> snapshot;
  if (voxels) snapshot = d.labels.voxels().values();
  const json features = d.features;  // no cost without features
  try {
    change();
  } catch (...) {
    if (voxels) d.labels.voxels().values() = std::move(snapshot);
    replace_infos(d.labels, e.infos_before);
    d.hidden = e.hidden_before;
    d.features = features;
    throw;
  }
  if (d.features != features) {
    e.features_before = e.features_after = json::object();
    for (const json* side : std::array<const json*, 2>{&features, &d.features})
      for (const auto& [fid, entry] : side->items()) {
        e.features_before[fid] = features.value(fid, json(nullptr));
        e.features_after[fid] = d.features.value(fid, json(nullptr));
      }
  }
  if (voxels) {
    const auto& now = d.labels.voxels().values();
    for (std::size_t i = 0; i < now.size(); ++i)
      if (now[i] != snapshot[i]) {
        e.offsets.push_back(static_cast<std::int64_t>(i));
        e.before.push_back(snapshot[i]);
        e.after.push_back(now[i]);
      }
  }
  e.infos_after = d.labels.infos();
  e.hidden_after = d.hidden;
  d.undo.push_back(std::move(e));
  if (d.undo.size() > limits_.max_undo) d.undo.erase(d.undo.begin());
  d.redo.clear();
  ++d.version;
}

Overwrite overwrite_of(const json& body) {
  if (!body.contains("overwrite")) return Overwrite::none;
  const json& v = body["overwrite"];
  if (v == "none") return Overwrite::none;
  if (v == "visible") return Overwrite::visible;
  if (v == "all") return Overwrite::all;
  throw HttpError(400, "overwrite is \"none\", \"visible\" or \"all\"", "overwrite");
}

json Studio::extract(DatasetState& d, const guideme::GuideMeInput& input, const std::string& name,
                     const guideme::GuideMeParams& params, Overwrite overwrite) {
  if (!name.empty()) check_name(name, "name");
  if (input.anchors.size() > limits_.max_points) throw HttpError(413, "too many anchors", "anchors");
  // The default method runs as the first prompt of a session that later prompts refine.
  std::shared_ptr<PromptedFeature> prompted;
  guideme::GuideMeResult reference;
  if (params.reference) {
    reference = guideme::run_guideme(*d.attributes(), input, params);
  } else {
    prompted = std::make_shared<PromptedFeature>();
    prompted->attributes = d.attributes();
    prompted->boundary = input.boundary;
    prompted->tf_attributes = input.attributes;
    prompted->params = params;
    guideme::check_guideme_input(*prompted->attributes, input);
    start_session(*prompted, {guideme::PromptKind::include, guideme::PromptShape::lasso, input.axis, input.index,
                              input.anchors});
  }
  const guideme::GuideMeResult& r = prompted ? prompted->session->result() : reference;
  if (r.extraction.component == 0 || r.extraction.voxels == 0)
    throw HttpError(422, "the tuned transfer function selects nothing inside the lasso", "anchors");
  Label id = 0;
  std::int64_t written = 0, kept_by_others = 0;
  edit(d, "extract", true, [&] {
    Label top = 0;
    for (const auto& i : d.labels.infos()) top = std::max(top, i.id);
    if (top == 65535) throw HttpError(409, "all 65535 label ids are in use", "labels");
    id = static_cast<Label>(top + 1);
    auto& v = d.labels.voxels().values();
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!r.feature[static_cast<std::int64_t>(i)]) continue;
      if (may_take(v[i], overwrite, d.hidden))
        v[i] = id, ++written;
      else
        ++kept_by_others;
    }
    d.labels.set_info({id, name.empty() ? "feature " + std::to_string(id) : name, default_label_color(id)});
    d.prompted.erase(id);  // an id used before (its group undone) starts anew
    if (prompted) {
      prompted->used = d.version + 1;  // the version this edit makes
      if (d.prompted.size() >= limits_.max_prompted) {
        auto oldest = d.prompted.begin();
        for (auto it = d.prompted.begin(); it != d.prompted.end(); ++it)
          if (it->second->used < oldest->second->used) oldest = it;
        d.prompted.erase(oldest);
      }
      d.prompted[id] = prompted;
    }
  });
  const auto& t = r.times;
  json lasso = pixels_to_json(r.lasso_path);
  return {{"label", id},
          {"name", name.empty() ? "feature " + std::to_string(id) : name},
          {"voxels", written},
          {"kept_by_others", kept_by_others},
          {"components", r.extraction.component_count},
          {"iterations", r.tuning.iterations()},
          {"R", r.tuning.final.R},
          {"lasso", lasso},
          {"method", params.reference ? "reference" : "evidence"},
          {"warnings", r.warnings},
          {"times_ms",
           {{"confidence", t.confidence}, {"livewire", t.livewire}, {"lasso", t.lasso}, {"tuning", t.tuning},
            {"classify", t.classify}, {"components", t.components}, {"total", t.total}}}};
}

std::shared_ptr<const Volume<std::uint8_t>> Studio::group_mask(const DatasetState& d, Label id,
                                                               const char* field) const {
  std::shared_lock lock(d.mutex);
  if (!d.labels.info(id)) throw HttpError(404, "no group " + std::to_string(id) + " to nest the feature in", field);
  return guideme::parent_from_labels(d.labels.voxels(), {id}, field);
}

json Studio::prompt(DatasetState& d, Label id, const json& body) {
  std::shared_ptr<PromptedFeature> f;
  {
    std::shared_lock lock(d.mutex);
    if (!d.labels.info(id)) throw HttpError(404, "no group " + std::to_string(id), "label");
    const auto it = d.prompted.find(id);
    if (it == d.prompted.end())
      throw HttpError(409,
                      "group " + std::to_string(id) +
                          " has no GuideME session to refine (prompts refine a group extracted with the default "
                          "method in this server run, the last " +
                          std::to_string(limits_.max_prompted) + " of them): extract it again",
                      "label");
    f = it->second;
  }
  std::lock_guard one(f->mutex);
  const guideme::Prompt p = guideme::prompt_from_json(body, f->attributes->grid(), false, "prompt");
  const Overwrite overwrite = overwrite_of(body);
  if (p.points.size() > limits_.max_points) throw HttpError(413, "too many points", "prompt.points");
  const std::size_t applied = f->applied;
  if (f->session->prompts().size() != applied) {  // prompts undone since: replay the rest
    const std::vector<guideme::Prompt> kept(f->session->prompts().begin(),
                                            f->session->prompts().begin() + static_cast<std::ptrdiff_t>(applied));
    start_session(*f, kept[0]);
    for (std::size_t k = 1; k < kept.size(); ++k) f->session->add(kept[k]);
  }
  f->session->add(p);
  const guideme::GuideMeResult& r = f->session->result();
  std::int64_t voxels = 0;
  LabelEdit step;
  step.prompted = id;
  step.prompts_before = applied;
  step.prompts_after = applied + 1;
  edit(
      d, p.kind == guideme::PromptKind::include ? "include" : "exclude", true,
      [&] {
        if (!d.labels.info(id)) throw HttpError(404, "no group " + std::to_string(id), "label");
        auto& v = d.labels.voxels().values();
        for (std::size_t i = 0; i < v.size(); ++i) {
          const bool in = r.feature[static_cast<std::int64_t>(i)] != 0;
          if (in && (v[i] == id || may_take(v[i], overwrite, d.hidden)))
            v[i] = id, ++voxels;
          else if (!in && v[i] == id)
            v[i] = 0;
        }
        f->applied = applied + 1;
        f->used = d.version + 1;
      },
      &step);
  json g = groups_json(d);
  g["label"] = id;
  g["voxels"] = voxels;
  g["prompts"] = f->session->prompts().size();
  g["warnings"] = r.warnings;
  g["elapsed_ms"] = f->session->last_update_ms();
  return g;
}

json Studio::groups_json(const DatasetState& d, const std::vector<std::int64_t>* given,
                         std::uint64_t counted_at) const {
  std::shared_lock lock(d.mutex);
  const auto counts = given && counted_at == d.version ? *given : voxel_counts(d.labels);
  std::map<Label, std::string> owner;  // TF groups: their feature; segment groups: none
  for (const auto& [fid, f] : d.features.items())
    for (const auto& g : f["groups"]) owner[g.get<Label>()] = fid;
  json out = json::array();
  for (const auto& i : d.labels.infos())
    out.push_back({{"id", i.id},
                   {"name", i.name},
                   {"color", hex_color(i.color)},
                   {"visible", !contains_id(d.hidden, i.id)},
                   {"voxels", counts[i.id]},
                   {"feature", owner.count(i.id) ? json(owner[i.id]) : json(nullptr)},
                   {"prompts", d.prompted.count(i.id) > 0}});
  return {{"groups", out}, {"version", d.version}, {"can_undo", !d.undo.empty()}, {"can_redo", !d.redo.empty()},
          {"undo", d.undo.empty() ? "" : d.undo.back().what}, {"redo", d.redo.empty() ? "" : d.redo.back().what}};
}

json Studio::update_group(DatasetState& d, Label id, const json& changes) {
  if (!changes.is_object()) throw HttpError(400, "expected an object with name, color or visible", "body");
  for (const auto& [k, v] : changes.items())
    if (k != "name" && k != "color" && k != "visible") throw HttpError(400, "unknown field '" + k + "'", k);
  std::optional<std::string> name;
  std::optional<std::array<std::uint8_t, 3>> color;
  std::optional<bool> visible;
  if (changes.contains("name")) {
    if (!changes["name"].is_string()) throw HttpError(400, "name is a string", "name");
    name = changes["name"].get<std::string>();
    check_name(*name, "name");
  }
  if (changes.contains("color")) color = parse_color(changes["color"]);
  if (changes.contains("visible")) {
    if (!changes["visible"].is_boolean()) throw HttpError(400, "visible is true or false", "visible");
    visible = changes["visible"].get<bool>();
  }
  edit(d, name ? "rename" : color ? "recolour" : "visibility", false, [&] {
    const LabelInfo* old = d.labels.info(id);
    if (!old) throw HttpError(404, "no group " + std::to_string(id), "label");
    LabelInfo info = *old;
    if (name) info.name = *name;
    if (color) info.color = *color;
    d.labels.set_info(info);
    if (visible) {
      std::erase(d.hidden, id);
      if (!*visible) d.hidden.push_back(id);
    }
  });
  return groups_json(d);
}

void Studio::delete_group(DatasetState& d, Label id) {
  edit(d, "delete", true, [&] {
    if (!d.labels.info(id)) throw HttpError(404, "no group " + std::to_string(id), "label");
    for (auto& v : d.labels.voxels().values())
      if (v == id) v = 0;
    auto infos = d.labels.infos();
    std::erase_if(infos, [&](const LabelInfo& i) { return i.id == id; });
    replace_infos(d.labels, infos);
    std::erase(d.hidden, id);
  });
}

std::int64_t Studio::refine(DatasetState& d, Label id, const guideme::ScreenProjection& camera,
                            const std::vector<imgproc::Point2>& polygon, guideme::RefineMode mode) {
  if (polygon.size() > limits_.max_points) throw HttpError(413, "polygon has too many points", "polygon");
  std::int64_t removed = 0;
  edit(d, mode == guideme::RefineMode::keep ? "keep" : "remove", true, [&] {
    if (!d.labels.info(id)) throw HttpError(404, "no group " + std::to_string(id), "label");
    removed = guideme::refine_with_screen_lasso(d.labels, id, camera, polygon, mode);
  });
  return removed;
}

namespace {
void apply(DatasetState& d, const LabelEdit& e, bool forward) {
  auto& v = d.labels.voxels().values();
  const auto& values = forward ? e.after : e.before;
  for (std::size_t k = 0; k < e.offsets.size(); ++k) v[static_cast<std::size_t>(e.offsets[k])] = values[k];
  replace_infos(d.labels, forward ? e.infos_after : e.infos_before);
  d.hidden = forward ? e.hidden_after : e.hidden_before;
  for (const auto& [fid, entry] : (forward ? e.features_after : e.features_before).items())
    if (entry.is_null())
      d.features.erase(fid);
    else
      d.features[fid] = entry;
  if (const auto f = d.prompted.find(e.prompted); e.prompted && f != d.prompted.end())
    f->second->applied = forward ? e.prompts_after : e.prompts_before;
  ++d.version;
}
}  // namespace

json Studio::undo(DatasetState& d) {
  {
    std::unique_lock lock(d.mutex);
    if (d.undo.empty()) throw HttpError(409, "nothing to undo", "undo");
    apply(d, d.undo.back(), false);
    d.redo.push_back(std::move(d.undo.back()));
    d.undo.pop_back();
  }
  return groups_json(d);
}

json Studio::redo(DatasetState& d) {
  {
    std::unique_lock lock(d.mutex);
    if (d.redo.empty()) throw HttpError(409, "nothing to redo", "redo");
    apply(d, d.redo.back(), true);
    d.undo.push_back(std::move(d.redo.back()));
    d.redo.pop_back();
  }
  return groups_json(d);
}

json Studio::dice(const DatasetState& d, Label id, const std::vector<Label>& truth_ids) const {
  if (!d.data.labels) throw HttpError(404, "this dataset has no ground truth", "truth");
  if (truth_ids.empty()) throw HttpError(400, "name at least one truth id", "truth");
  std::shared_lock lock(d.mutex);
  if (!d.labels.info(id)) throw HttpError(404, "no group " + std::to_string(id), "label");
  const std::array<Label, 1> mine{id};
  const Confusion c =
      compare_label_sets(d.labels.voxels().view(), mine, d.data.labels->voxels().view(), truth_ids);
  return {{"label", id}, {"truth", truth_ids}, {"dice", c.dice()}, {"jaccard", c.jaccard()},
          {"tp", c.tp},  {"fp", c.fp},         {"fn", c.fn}};
}

json Studio::auto_window(const DatasetState& d, const std::string& attribute, double lo_percent,
                         double hi_percent) const {
  if (!(lo_percent >= 0 && lo_percent < hi_percent && hi_percent <= 100))
    throw HttpError(400, "the percentiles must satisfy 0 <= lo < hi <= 100", "lo");
  const auto mv = d.attributes();
  const Range r = robust_range((*mv)[attribute].volume->view(), lo_percent, hi_percent);
  return {{"attribute", attribute}, {"lo", r.min}, {"hi", r.max}};
}

json Studio::probe(const DatasetState& d, const Index3& v) const {
  const auto mv = d.attributes();
  const Grid& g = mv->grid();
  if (!g.contains(v[0], v[1], v[2]))
    throw HttpError(400,
                    "voxel (" + std::to_string(v[0]) + ", " + std::to_string(v[1]) + ", " + std::to_string(v[2]) +
                        ") is off the " + g.describe() + " grid",
                    "voxel");
  const std::int64_t i = g.offset(v[0], v[1], v[2]);
  json values = json::array();
  for (std::size_t k = 0; k < mv->size(); ++k) {
    const float x = (*mv->at(k).volume)[i];
    values.push_back({{"name", mv->at(k).name}, {"value", std::isfinite(x) ? json(x) : json(nullptr)}});
  }
  const Vec3 w = g.world({double(v[0]), double(v[1]), double(v[2])});
  std::shared_lock lock(d.mutex);
  return {{"voxel", {v[0], v[1], v[2]}},
          {"world", {w[0], w[1], w[2]}},
          {"values", values},
          {"group", d.labels.voxels()[i]},
          {"truth", d.data.labels ? json(d.data.labels->voxels()[i]) : json(nullptr)}};
}

json Studio::group_stats(const DatasetState& d, Label id) const {
  const auto mv = d.attributes();
  std::vector<std::int64_t> voxels;
  {
    std::shared_lock lock(d.mutex);
    if (!d.labels.info(id)) throw HttpError(404, "no group " + std::to_string(id), "label");
    const auto& v = d.labels.voxels().values();
    for (std::size_t i = 0; i < v.size(); ++i)
      if (v[i] == id) voxels.push_back(static_cast<std::int64_t>(i));
  }
  const Vec3& s = mv->grid().spacing;
  json out = {{"label", id}, {"voxels", voxels.size()},
              {"ml", static_cast<double>(voxels.size()) * s[0] * s[1] * s[2] / 1000}};
  json attrs = json::array();
  for (std::size_t k = 0; k < mv->size(); ++k) {
    const Attribute& a = mv->at(k);
    double mean = 0, m2 = 0, lo = std::numeric_limits<double>::infinity(), hi = -lo;  // Welford
    std::int64_t n = 0;
    for (const std::int64_t i : voxels) {
      const double x = (*a.volume)[i];
      if (!std::isfinite(x)) continue;  // NaN/Inf voxels are no value (Attribute::nonfinite)
      ++n;
      const double step = x - mean;
      mean += step / static_cast<double>(n);
      m2 += step * (x - mean);
      lo = std::min(lo, x), hi = std::max(hi, x);
    }
    const double var = n > 1 ? m2 / static_cast<double>(n - 1) : 0;
    attrs.push_back({{"name", a.name}, {"count", n}, {"mean", n ? json(mean) : json(nullptr)},
                     {"sd", n ? json(std::sqrt(var)) : json(nullptr)}, {"min", n ? json(lo) : json(nullptr)},
                     {"max", n ? json(hi) : json(nullptr)}});
  }
  out["attributes"] = attrs;
  return out;
}

json Studio::truth_anchors(const DatasetState& d, Axis axis, std::optional<std::int64_t> index,
                           const std::vector<Label>& ids, const std::vector<std::string>& boundary,
                           const guideme::AnchorPlacement& placement) const {
  if (!d.data.labels) throw HttpError(404, "this dataset has no ground truth", "truth");
  if (ids.empty()) throw HttpError(400, "name at least one truth id", "ids");
  const std::int64_t i = index ? *index : guideme::largest_label_slice(*d.data.labels, ids, axis);
  guideme::check_slice_index(d.attributes()->grid(), axis, i);
  const auto c = confidence(d, axis, i, boundary);
  const auto truth = extract_slice<Label>(d.data.labels->voxels().view(), axis, i);
  const auto anchors = guideme::place_truth_anchors(truth, ids, *c, placement);
  return {{"axis", std::string(axis_name(axis))}, {"index", i}, {"anchors", pixels_to_json(anchors)}};
}

fs::path Studio::session_path(const std::string& name) const {
  if (session_dir_.empty()) throw HttpError(403, "the server was started without a session folder", "session");
  check_name(name, "name");
  return fs::path(session_dir_) / name;
}

json Studio::save_session(const DatasetState& d, const std::string& name, const json& view) const {
  const fs::path dir = session_path(name);
  if (view.dump().size() > 256 * 1024) throw HttpError(413, "the view state exceeds 256 KiB", "view");
  json groups = json::array();
  LabelVolume copy;
  {
    std::shared_lock lock(d.mutex);
    copy = d.labels;
    for (const auto& i : d.labels.infos())
      groups.push_back({{"id", i.id}, {"name", i.name}, {"color", hex_color(i.color)},
                        {"visible", !contains_id(d.hidden, i.id)}});
  }
  json features;
  {
    std::shared_lock lock(d.mutex);
    features = d.features;
  }
  const json session = {{"mvtf_session", 1}, {"dataset", d.id}, {"source", d.source}, {"name", name},
                        {"groups", groups},  {"view", view}, {"features", features}};
  // Write beside the target, then swap: a reader sees the old session or the new one, never
  // a half-written folder.
  std::random_device rd;
  const fs::path tmp = fs::path(session_dir_) / ("." + name + ".tmp" + std::to_string(rd()));
  fs::create_directories(tmp);
  try {
    io::write_labels((tmp / "labels.nrrd").string(), copy);
    {
      std::ofstream f(tmp / "session.json");
      f << session.dump(2) << "\n";
      if (!f.flush()) throw IoError("cannot write the session", (tmp / "session.json").string());
    }
    std::error_code ec;
    const fs::path old = fs::path(session_dir_) / ("." + name + ".old" + std::to_string(rd()));
    if (fs::exists(dir)) fs::rename(dir, old);
    fs::rename(tmp, dir);
    fs::remove_all(old, ec);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    throw;
  }
  return {{"name", name}, {"path", dir.string()}, {"groups", groups.size()}};
}

json Studio::load_session(const std::string& name) {
  const fs::path dir = session_path(name);
  if (!fs::is_regular_file(dir / "session.json")) throw HttpError(404, "no session '" + name + "'", "name");
  json s;
  {
    std::ifstream f(dir / "session.json");
    try {
      s = json::parse(f, json_depth_limit((dir / "session.json").string(), "json"));
    } catch (const json::exception& e) {
      throw FormatError(e.what(), (dir / "session.json").string(), "json");
    }
  }
  if (!s.is_object() || s.value("mvtf_session", 0) != 1 || !s.contains("dataset") || !s["dataset"].is_string())
    throw FormatError("not an mvtf session (version 1)", (dir / "session.json").string(), "mvtf_session");
  auto d = dataset(s["dataset"].get<std::string>());
  LabelVolume labels = io::read_labels((dir / "labels.nrrd").string());
  if (labels.grid().dims != d->attributes()->grid().dims)
    throw FormatError("the session's labels do not match the dataset's grid", (dir / "labels.nrrd").string(), "sizes");
  std::vector<LabelInfo> infos;
  std::vector<Label> hidden;
  for (const auto& g : s.value("groups", json::array())) {
    const int id = g.value("id", 0);
    if (id < 1 || id > 65535) throw FormatError("group id out of range", (dir / "session.json").string(), "groups");
    infos.push_back({static_cast<Label>(id), g.value("name", std::string()), parse_color(g.value("color", json("#ffffff")))});
    if (!g.value("visible", true)) hidden.push_back(static_cast<Label>(id));
  }
  json features = s.value("features", json::object());
  if (!features.is_object())
    throw FormatError("features is an object", (dir / "session.json").string(), "features");
  edit(*d, "load session", true, [&] {
    d->labels.voxels().values() = labels.voxels().values();
    replace_infos(d->labels, infos);
    d->hidden = hidden;
    d->features = features;
    d->prompted.clear();  // the loaded groups are not this run's extractions
  });
  return {{"name", name}, {"dataset", d->id}, {"view", s.value("view", json::object())}, {"groups", groups_json(*d)}};
}

json Studio::list_sessions() const {
  json out = json::array();
  if (session_dir_.empty() || !fs::is_directory(session_dir_)) return out;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(session_dir_)) {
    const std::string n = e.path().filename().string();
    if (n.empty() || n[0] == '.' || !fs::is_regular_file(e.path() / "session.json")) continue;
    names.push_back(n);
  }
  std::sort(names.begin(), names.end());
  for (const auto& n : names) out.push_back(n);
  return out;
}

json Studio::import_labels(DatasetState& d, const std::string& path) {
  const fs::path in = roots_.existing(path);
  LabelVolume labels;
  {
    io::ReadGuard guard([this](const std::string& p) { roots_.check_read(p); });
    labels = io::read_labels(in.string());
  }
  const Grid& grid = d.attributes()->grid();
  if (labels.grid().dims != grid.dims)
    throw HttpError(400, "the label map is " + labels.grid().describe() + ", the dataset " + grid.describe(), "path");
  std::vector<LabelInfo> infos;
  for (Label id : labels.present_ids()) {
    const LabelInfo* info = labels.info(id);
    infos.push_back({id, info && !info->name.empty() ? info->name : default_label_name(id),
                     info ? info->color : default_label_color(id)});
  }
  edit(d, "import labels", true, [&] {
    d.labels.voxels().values() = labels.voxels().values();
    replace_infos(d.labels, infos);
    d.hidden.clear();
    d.features = json::object();  // the imported groups come from no TF of this studio
    d.prompted.clear();           // nor from its GuideME sessions
  });
  return {{"path", in.string()}, {"groups", groups_json(d)}};
}

json Studio::export_labels(const DatasetState& d, const std::string& path) const {
  const fs::path out = roots_.writable(path);
  LabelVolume copy;
  {
    std::shared_lock lock(d.mutex);
    copy = d.labels;
  }
  if (copy.infos().empty()) throw HttpError(409, "there is no group to export", "groups");
  const auto counts = voxel_counts(copy);
  for (const auto& i : copy.infos())
    if (counts[i.id] == 0)
      throw HttpError(409,
                      "group " + std::to_string(i.id) + " (\"" + i.name +
                          "\") is empty: delete it or extract it again before exporting",
                      "groups");
  copy.voxels().grid() = d.attributes()->grid();
  // The side files too (a NIfTI's .label.txt): each one by the rule the main file passed.
  io::WriteGuard guard([this](const std::string& p) { (void)roots_.writable(p); });
  io::write_labels(out.string(), copy);
  return {{"path", out.string()}, {"groups", copy.infos().size()}};
}

}  // namespace mvtf::server
