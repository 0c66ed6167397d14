// TF JSON, version 1 (docs/tf-json.md), for every kind of the TF model: 1D, 2D widgets,
// combined 2D+1D (§3.1), HDTF (§4.3.2), binary AND (§5.3.1), visibility + appearance
// (§6.1.2) and projected Gaussian TFs (§4.3.3). nlohmann-json does the parsing; this file
// maps members to the model and reports every problem with the member's path.
#include "mvtf/tf/tf_json.hpp"
#include "mvtf/core/json_limit.hpp"

#include <cfloat>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>

#include "mvtf/tf/json_detail.hpp"
#include "mvtf/io/read_guard.hpp"

namespace mvtf {

using nlohmann::json;
using json_detail::exact_float;

namespace {

// ---------------------------------------------------------------------------- writing

json jf(float f) { return exact_float(f); }
json jcolor(const Color& c) { return json::array({jf(c.r), jf(c.g), jf(c.b)}); }
json jpoint(const Point2& p) { return json::array({jf(p[0]), jf(p[1])}); }
json jrange(const Range& r) { return json::array({jf(r.min), jf(r.max)}); }
json jaxis(const AttributeAxis& a) {
  json j = {{"name", a.name}};
  if (a.range) j["range"] = jrange(*a.range);
  return j;
}
json jgroup(const TfGroup& g) { return {{"id", g.id}, {"name", g.name}, {"color", jcolor(g.color)}}; }
json jgroups(const std::vector<TfGroup>& gs) {
  json a = json::array();
  for (const auto& g : gs) a.push_back(jgroup(g));
  return a;
}

json jwidget1d(const Widget1D& w) {
  json j = std::visit(
      [](const auto& s) -> json {
        using S = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<S, BoxShape>) return {{"shape", "box"}, {"lo", jf(s.lo)}, {"hi", jf(s.hi)}};
        else if constexpr (std::is_same_v<S, TentShape>)
          return {{"shape", "tent"}, {"lo", jf(s.lo)}, {"peak", jf(s.peak)}, {"hi", jf(s.hi)}};
        else
          return {{"shape", "gaussian"}, {"mean", jf(s.mean)}, {"sigma", jf(s.sigma)}, {"cutoff", jf(s.cutoff)}};
      },
      w.shape);
  j["color"] = jcolor(w.color);
  j["opacity"] = jf(w.opacity);
  return j;
}

json jwidget2d(const Widget2D& w) {
  json j = std::visit(
      [](const auto& s) -> json {
        using S = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<S, RectangleShape>) {
          return {{"shape", "rectangle"}, {"min", jpoint(s.min)}, {"max", jpoint(s.max)}};
        } else if constexpr (std::is_same_v<S, EllipseShape>) {
          return {{"shape", "ellipse"}, {"center", jpoint(s.center)}, {"radii", jpoint(s.radii)}, {"angle", jf(s.angle_deg)}};
        } else if constexpr (std::is_same_v<S, TriangleShape>) {
          json v = json::array();
          for (const auto& p : s.vertices) v.push_back(jpoint(p));
          return {{"shape", "triangle"}, {"vertices", v}};
        } else if constexpr (std::is_same_v<S, PolygonShape>) {
          json v = json::array();
          for (const auto& p : s.vertices) v.push_back(jpoint(p));
          return {{"shape", "polygon"}, {"vertices", v}};
        } else {
          return {{"shape", "gaussian"},
                  {"mean", jpoint(s.mean)},
                  {"covariance", json::array({json::array({jf(s.sxx), jf(s.sxy)}), json::array({jf(s.sxy), jf(s.syy)})})},
                  {"cutoff", jf(s.cutoff)}};
        }
      },
      w.shape);
  j["color"] = jcolor(w.color);
  j["opacity"] = jf(w.opacity);
  if (!std::holds_alternative<GaussianShape>(w.shape)) j["falloff"] = jf(w.falloff);
  return j;
}

json jgroup_widgets(const std::vector<GroupWidget>& ws) {
  json a = json::array();
  for (const auto& w : ws) {
    json j = {{"group", w.group}};
    j.update(jwidget2d(w.widget));
    a.push_back(j);
  }
  return a;
}

json jhd(const HighDimensionalTF& hd, int bins) {
  json axes = json::array();
  for (const auto& a : hd.axes) {
    json j = jaxis(a.attribute);
    j["locked"] = a.locked;
    axes.push_back(j);
  }
  // Moved, not copied, into their parents: a KDE map is thousands of raster entries, and
  // each copy of the tree (five levels deep) was a deep copy of all of them.
  json groups = json::array();
  for (const auto& g : hd.groups) {
    json pairs = json::array();
    for (const auto& p : g.pairs) {
      if (p.all) {
        pairs.push_back({{"all", true}});
        continue;
      }
      json pj = json::object();
      json ws = json::array();
      for (const auto& w : p.widgets) ws.push_back(jwidget2d(w));
      pj["widgets"] = std::move(ws);
      if (!p.raster.empty()) {
        json r = json::array();
        auto& entries = r.get_ref<json::array_t&>();
        const auto B = static_cast<std::size_t>(bins);
        for (std::size_t i = 0; i < p.raster.size(); ++i)
          if (p.raster[i] > 0)
            entries.emplace_back(json::array_t{json(static_cast<int>(i % B)), json(static_cast<int>(i / B)),
                                               jf(p.raster[i])});
        pj["raster"] = std::move(r);
      }
      pairs.push_back(std::move(pj));
    }
    json j = jgroup(g.info);
    j["opacity"] = jf(g.opacity);
    j["pairs"] = std::move(pairs);
    groups.push_back(std::move(j));
  }
  json out = json::object();
  out["axes"] = std::move(axes);
  out["groups"] = std::move(groups);
  return out;
}

// ---------------------------------------------------------------------------- reading

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& msg, const std::string& field) const { throw FormatError(msg, file_, field); }

  static std::string at(const std::string& f, const std::string& key) { return f.empty() ? key : f + "." + key; }
  static std::string at(const std::string& f, std::size_t i) { return f + "[" + std::to_string(i) + "]"; }

  const json& object(const json& j, const std::string& f) const {
    if (!j.is_object()) fail("must be an object", f);
    return j;
  }
  void keys(const json& j, std::initializer_list<const char*> allowed, const std::string& f) const {
    check_keys(j, std::vector<const char*>(allowed), f);
  }
  const json& member(const json& j, const char* key, const std::string& f) const {
    if (!j.contains(key)) fail("missing", at(f, key));
    return j[key];
  }
  const json& array(const json& j, const std::string& f) const {
    if (!j.is_array()) fail("must be an array", f);
    return j;
  }
  double number(const json& j, const std::string& f) const {
    if (!j.is_number()) fail("must be a number", f);
    const double d = j.get<double>();
    if (!std::isfinite(d)) fail("must be a finite number", f);
    return d;
  }
  float flt(const json& j, const std::string& f) const {
    const double d = number(j, f);
    if (std::abs(d) > FLT_MAX) fail("is out of the float range", f);
    return static_cast<float>(d);
  }
  float flt(const json& j, const char* key, const std::string& f, float dflt) const {
    return j.contains(key) ? flt(j[key], at(f, key)) : dflt;
  }
  long long integer(const json& j, const std::string& f, long long lo, long long hi) const {
    if (!j.is_number_integer()) fail("must be an integer", f);
    const long long v = j.get<long long>();
    if (j.is_number_unsigned() && j.get<unsigned long long>() > static_cast<unsigned long long>(hi))
      fail("must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", f);
    if (v < lo || v > hi) fail("must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", f);
    return v;
  }
  std::string string(const json& j, const std::string& f) const {
    if (!j.is_string()) fail("must be a string", f);
    return j.get<std::string>();
  }
  bool boolean(const json& j, const std::string& f) const {
    if (!j.is_boolean()) fail("must be true or false", f);
    return j.get<bool>();
  }
  const json& fixed_array(const json& j, std::size_t n, const std::string& f) const {
    if (!j.is_array() || j.size() != n) fail("must be an array of " + std::to_string(n) + " numbers", f);
    return j;
  }
  Color color(const json& j, const std::string& f) const {
    fixed_array(j, 3, f);
    return {flt(j[0], at(f, 0)), flt(j[1], at(f, 1)), flt(j[2], at(f, 2))};
  }
  Point2 point(const json& j, const std::string& f) const {
    fixed_array(j, 2, f);
    return {flt(j[0], at(f, 0)), flt(j[1], at(f, 1))};
  }
  Range range(const json& j, const std::string& f) const {
    fixed_array(j, 2, f);
    return {flt(j[0], at(f, 0)), flt(j[1], at(f, 1))};
  }
  AttributeAxis axis(const json& j, const std::string& f, std::initializer_list<const char*> extra = {}) const {
    object(j, f);
    std::vector<const char*> allowed = {"name", "range"};
    allowed.insert(allowed.end(), extra.begin(), extra.end());
    check_keys(j, allowed, f);
    AttributeAxis a;
    a.name = string(member(j, "name", f), at(f, "name"));
    if (j.contains("range")) a.range = range(j["range"], at(f, "range"));
    return a;
  }
  void check_keys(const json& j, const std::vector<const char*>& allowed, const std::string& f) const {
    for (auto it = j.begin(); it != j.end(); ++it) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || it.key() == a;
      if (!ok) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail("unknown key '" + it.key() + "' (expected: " + list + ")", f);
      }
    }
  }
  TfGroup group(const json& j, const std::string& f, std::initializer_list<const char*> extra = {}) const {
    object(j, f);
    std::vector<const char*> allowed = {"id", "name", "color"};
    allowed.insert(allowed.end(), extra.begin(), extra.end());
    check_keys(j, allowed, f);
    TfGroup g;
    g.id = static_cast<Label>(integer(member(j, "id", f), at(f, "id"), 1, 65535));
    if (j.contains("name")) g.name = string(j["name"], at(f, "name"));
    if (j.contains("color")) {
      g.color = color(j["color"], at(f, "color"));
    } else {
      const auto c = default_label_color(g.id);
      g.color = {c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f};
    }
    return g;
  }
  std::vector<TfGroup> groups(const json& j, const std::string& f) const {
    std::vector<TfGroup> out;
    for (std::size_t i = 0; i < array(j, f).size(); ++i) out.push_back(group(j[i], at(f, i)));
    return out;
  }

  Widget1D widget1d(const json& j, const std::string& f) const {
    object(j, f);
    const std::string shape = string(member(j, "shape", f), at(f, "shape"));
    Widget1D w;
    if (shape == "box") {
      keys(j, {"shape", "lo", "hi", "color", "opacity"}, f);
      w.shape = BoxShape{flt(member(j, "lo", f), at(f, "lo")), flt(member(j, "hi", f), at(f, "hi"))};
    } else if (shape == "tent") {
      keys(j, {"shape", "lo", "peak", "hi", "color", "opacity"}, f);
      w.shape = TentShape{flt(member(j, "lo", f), at(f, "lo")), flt(member(j, "peak", f), at(f, "peak")),
                          flt(member(j, "hi", f), at(f, "hi"))};
    } else if (shape == "gaussian") {
      keys(j, {"shape", "mean", "sigma", "cutoff", "color", "opacity"}, f);
      w.shape = Gaussian1DShape{flt(member(j, "mean", f), at(f, "mean")), flt(member(j, "sigma", f), at(f, "sigma")),
                                flt(j, "cutoff", f, 3.0f)};
    } else {
      fail("unknown 1D widget shape '" + shape + "' (expected: box, tent, gaussian)", at(f, "shape"));
    }
    if (j.contains("color")) w.color = color(j["color"], at(f, "color"));
    w.opacity = flt(j, "opacity", f, 1.0f);
    return w;
  }

  Tf1D tf1d(const json& j, const std::string& f) const {
    object(j, f);
    keys(j, {"attribute", "points", "widgets"}, f);
    Tf1D t;
    t.attribute = axis(member(j, "attribute", f), at(f, "attribute"));
    if (j.contains("points")) {
      const std::string pf = at(f, "points");
      for (std::size_t i = 0; i < array(j["points"], pf).size(); ++i) {
        const json& p = object(j["points"][i], at(pf, i));
        keys(p, {"value", "color", "opacity"}, at(pf, i));
        ControlPoint c;
        c.value = flt(member(p, "value", at(pf, i)), at(at(pf, i), "value"));
        if (p.contains("color")) c.color = color(p["color"], at(at(pf, i), "color"));
        c.opacity = flt(p, "opacity", at(pf, i), 1.0f);
        t.points.push_back(c);
      }
    }
    if (j.contains("widgets")) {
      const std::string wf = at(f, "widgets");
      for (std::size_t i = 0; i < array(j["widgets"], wf).size(); ++i) t.widgets.push_back(widget1d(j["widgets"][i], at(wf, i)));
    }
    return t;
  }

  // A 2D widget; `extra` lists keys the caller reads itself (e.g. "group").
  Widget2D widget2d(const json& j, const std::string& f, std::initializer_list<const char*> extra = {}) const {
    object(j, f);
    const std::string shape = string(member(j, "shape", f), at(f, "shape"));
    std::vector<const char*> allowed = {"shape", "color", "opacity", "falloff"};
    allowed.insert(allowed.end(), extra.begin(), extra.end());
    Widget2D w;
    auto vertices = [&](std::size_t min_count) {
      const std::string vf = at(f, "vertices");
      const json& v = array(member(j, "vertices", f), vf);
      if (v.size() < min_count) fail("needs at least " + std::to_string(min_count) + " vertices", vf);
      std::vector<Point2> pts;
      for (std::size_t i = 0; i < v.size(); ++i) pts.push_back(point(v[i], at(vf, i)));
      return pts;
    };
    if (shape == "rectangle") {
      allowed.insert(allowed.end(), {"min", "max"});
      check_keys(j, allowed, f);
      w.shape = RectangleShape{point(member(j, "min", f), at(f, "min")), point(member(j, "max", f), at(f, "max"))};
    } else if (shape == "ellipse") {
      allowed.insert(allowed.end(), {"center", "radii", "angle"});
      check_keys(j, allowed, f);
      w.shape = EllipseShape{point(member(j, "center", f), at(f, "center")), point(member(j, "radii", f), at(f, "radii")),
                             flt(j, "angle", f, 0.0f)};
    } else if (shape == "triangle") {
      allowed.push_back("vertices");
      check_keys(j, allowed, f);
      const auto pts = vertices(3);
      if (pts.size() != 3) fail("a triangle has exactly 3 vertices", at(f, "vertices"));
      w.shape = TriangleShape{{pts[0], pts[1], pts[2]}};
    } else if (shape == "polygon") {
      allowed.push_back("vertices");
      check_keys(j, allowed, f);
      w.shape = PolygonShape{vertices(3)};
    } else if (shape == "gaussian") {
      allowed.insert(allowed.end(), {"mean", "covariance", "cutoff"});
      check_keys(j, allowed, f);
      GaussianShape g;
      g.mean = point(member(j, "mean", f), at(f, "mean"));
      const std::string cf = at(f, "covariance");
      const json& c = member(j, "covariance", f);
      if (!c.is_array() || c.size() != 2) fail("must be a 2x2 array [[sxx, sxy], [sxy, syy]]", cf);
      const Point2 r0 = point(c[0], at(cf, 0)), r1 = point(c[1], at(cf, 1));
      if (r0[1] != r1[0]) fail("must be symmetric (sxy appears twice)", cf);
      g.sxx = r0[0];
      g.sxy = r0[1];
      g.syy = r1[1];
      g.cutoff = flt(j, "cutoff", f, 3.0f);
      w.shape = g;
    } else {
      fail("unknown 2D widget shape '" + shape + "' (expected: rectangle, ellipse, triangle, polygon, gaussian)",
           at(f, "shape"));
    }
    if (j.contains("color")) w.color = color(j["color"], at(f, "color"));
    w.opacity = flt(j, "opacity", f, 1.0f);
    w.falloff = flt(j, "falloff", f, 0.0f);
    return w;
  }

  std::vector<GroupWidget> group_widgets(const json& j, const std::string& f) const {
    std::vector<GroupWidget> out;
    for (std::size_t i = 0; i < array(j, f).size(); ++i) {
      GroupWidget w;
      w.widget = widget2d(j[i], at(f, i), {"group"});
      w.group = static_cast<Label>(integer(member(j[i], "group", at(f, i)), at(at(f, i), "group"), 1, 65535));
      out.push_back(std::move(w));
    }
    return out;
  }

  HighDimensionalTF hd(const json& j, int bins) const {
    HighDimensionalTF t;
    const json& axes = array(member(j, "axes", ""), "axes");
    for (std::size_t i = 0; i < axes.size(); ++i) {
      HdAxis a;
      a.attribute = axis(axes[i], at("axes", i), {"locked"});
      if (axes[i].contains("locked")) a.locked = boolean(axes[i]["locked"], at(at("axes", i), "locked"));
      t.axes.push_back(a);
    }
    const json& groups = array(member(j, "groups", ""), "groups");
    for (std::size_t g = 0; g < groups.size(); ++g) {
      const std::string gf = at("groups", g);
      HdGroup hg;
      hg.info = group(groups[g], gf, {"opacity", "pairs"});
      hg.opacity = flt(groups[g], "opacity", gf, 1.0f);
      const std::string pf = at(gf, "pairs");
      const json& pairs = array(member(groups[g], "pairs", gf), pf);
      for (std::size_t p = 0; p < pairs.size(); ++p) hg.pairs.push_back(pair_map(pairs[p], at(pf, p), bins));
      t.groups.push_back(std::move(hg));
    }
    return t;
  }

  PairMap pair_map(const json& j, const std::string& f, int bins) const {
    object(j, f);
    keys(j, {"all", "widgets", "raster"}, f);
    PairMap m;
    if (j.contains("all")) m.all = boolean(j["all"], at(f, "all"));
    if (j.contains("widgets")) {
      const std::string wf = at(f, "widgets");
      for (std::size_t i = 0; i < array(j["widgets"], wf).size(); ++i) m.widgets.push_back(widget2d(j["widgets"][i], at(wf, i)));
    }
    if (j.contains("raster")) {
      const std::string rf = at(f, "raster");
      if (bins < 1 || bins > kMaxTfBins) fail("bins out of range", "bins");
      m.raster.assign(static_cast<std::size_t>(bins) * bins, 0.0f);
      const json& r = array(j["raster"], rf);
      for (std::size_t i = 0; i < r.size(); ++i) {
        const std::string ef = at(rf, i);
        if (!r[i].is_array() || r[i].size() != 3) fail("must be [bx, by, opacity]", ef);
        const auto bx = integer(r[i][0], at(ef, 0), 0, bins - 1), by = integer(r[i][1], at(ef, 1), 0, bins - 1);
        const float a = flt(r[i][2], at(ef, 2));
        if (!(a > 0 && a <= 1)) fail("opacity must be in (0, 1]", at(ef, 2));
        float& cell = m.raster[static_cast<std::size_t>(bx) + static_cast<std::size_t>(bins) * static_cast<std::size_t>(by)];
        if (cell != 0) fail("bin (" + std::to_string(bx) + ", " + std::to_string(by) + ") is listed twice", ef);
        cell = a;
      }
    }
    return m;
  }

  BinMask mask(const json& j, const std::string& f) const {
    object(j, f);
    keys(j, {"attribute", "range", "bins", "selected"}, f);
    BinMask m;
    m.attribute = string(member(j, "attribute", f), at(f, "attribute"));
    m.range = range(member(j, "range", f), at(f, "range"));
    const auto bins = integer(member(j, "bins", f), at(f, "bins"), 1, 65536);
    m.bins.assign(static_cast<std::size_t>(bins), 0);
    const std::string sf = at(f, "selected");
    const json& s = array(member(j, "selected", f), sf);
    long long prev_end = -1;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const std::string ef = at(sf, i);
      if (!s[i].is_array() || s[i].size() != 2) fail("must be a run [first, last] of selected bins", ef);
      const auto a = integer(s[i][0], at(ef, 0), 0, bins - 1), b = integer(s[i][1], at(ef, 1), 0, bins - 1);
      if (a > b) fail("run must have first <= last", ef);
      if (a <= prev_end) fail("runs must be ascending and not overlap", ef);
      prev_end = b;
      for (long long k = a; k <= b; ++k) m.bins[static_cast<std::size_t>(k)] = 1;
    }
    return m;
  }

 private:
  std::string file_;
};

}  // namespace

nlohmann::json tf1d_to_json(const Tf1D& tf) {
  json points = json::array(), widgets = json::array();
  for (const auto& p : tf.points)
    points.push_back({{"value", jf(p.value)}, {"color", jcolor(p.color)}, {"opacity", jf(p.opacity)}});
  for (const auto& w : tf.widgets) widgets.push_back(jwidget1d(w));
  return {{"attribute", jaxis(tf.attribute)}, {"points", points}, {"widgets", widgets}};
}

nlohmann::json widget2d_to_json(const Widget2D& w) { return jwidget2d(w); }

nlohmann::json binary_tf_to_json(const BinaryTF& tf) {
  json masks = json::array();
  for (const auto& m : tf.masks) {
    json runs = json::array();
    for (int b = 0; b < m.bin_count();) {
      if (!m.bins[static_cast<std::size_t>(b)]) {
        ++b;
        continue;
      }
      int e = b;
      while (e + 1 < m.bin_count() && m.bins[static_cast<std::size_t>(e + 1)]) ++e;
      runs.push_back(json::array({b, e}));
      b = e + 1;
    }
    masks.push_back({{"attribute", m.attribute}, {"range", jrange(m.range)}, {"bins", m.bin_count()}, {"selected", runs}});
  }
  return masks;
}

namespace {
// j.update(h) copies every member; this moves them (h's rasters can be large).
void move_members(json& j, json h) {
  for (auto it = h.begin(); it != h.end(); ++it) j[it.key()] = std::move(it.value());
}
}  // namespace

nlohmann::json tf_to_json(const TransferFunction& tf) {
  json j = {{"mvtf_tf", kTfJsonVersion}, {"kind", kind_name(tf.kind)}, {"name", tf.name}, {"bins", tf.bins}};
  std::visit(
      [&](const auto& k) {
        using K = std::decay_t<decltype(k)>;
        if constexpr (std::is_same_v<K, OneDimensionalTF>) {
          j["group"] = jgroup(k.group);
          j["tf"] = tf1d_to_json(k.tf);
        } else if constexpr (std::is_same_v<K, TwoDimensionalTF>) {
          j["x"] = jaxis(k.x);
          j["y"] = jaxis(k.y);
          j["groups"] = jgroups(k.groups);
          j["widgets"] = jgroup_widgets(k.widgets);
        } else if constexpr (std::is_same_v<K, CombinedTF>) {
          j["primary"] = jaxis(k.primary);
          j["secondary"] = jaxis(k.secondary);
          j["groups"] = jgroups(k.groups);
          json entries = json::array();
          for (const auto& e : k.entries)
            entries.push_back({{"group", e.group}, {"widget", jwidget2d(e.widget)}, {"tertiary", tf1d_to_json(e.tertiary)}});
          j["entries"] = entries;
        } else if constexpr (std::is_same_v<K, HighDimensionalTF>) {
          move_members(j, jhd(k, tf.bins));
        } else if constexpr (std::is_same_v<K, BinaryAndTF>) {
          j["group"] = jgroup(k.group);
          j["opacity"] = jf(k.opacity);
          j["masks"] = binary_tf_to_json(k.masks);
        } else if constexpr (std::is_same_v<K, VisibilityAppearanceTF>) {
          move_members(j, jhd(k.visibility, tf.bins));
          j["appearance"] = tf1d_to_json(k.appearance);
        } else {
          j["attributes"] = k.attributes;
          j["projection"] = k.projection ? projection_to_json(*k.projection) : json();
          j["space"] = {{"u", jrange(k.u_range)}, {"v", jrange(k.v_range)}};
          j["groups"] = jgroups(k.groups);
          j["widgets"] = jgroup_widgets(k.widgets);
        }
      },
      tf.kind);
  return j;
}

TransferFunction tf_from_json(const nlohmann::json& j, const std::string& file) {
  const Reader r(file);
  if (!j.is_object()) r.fail("a TF file must hold a JSON object", "");
  if (!j.contains("mvtf_tf")) r.fail("not an mvtf TF file (no \"mvtf_tf\" version member)", "mvtf_tf");
  if (!j["mvtf_tf"].is_number_integer() || j["mvtf_tf"].get<long long>() != kTfJsonVersion)
    r.fail("unsupported TF file version " + j["mvtf_tf"].dump() + " (this build reads version " +
               std::to_string(kTfJsonVersion) + ")",
           "mvtf_tf");
  const std::string kind = r.string(r.member(j, "kind", ""), "kind");
  TransferFunction tf;
  if (j.contains("name")) tf.name = r.string(j["name"], "name");
  if (j.contains("bins")) tf.bins = static_cast<int>(r.integer(j["bins"], "bins", 1, kMaxTfBins));
  auto common = [](std::initializer_list<const char*> own) {
    std::vector<const char*> k = {"mvtf_tf", "kind", "name", "bins"};
    k.insert(k.end(), own.begin(), own.end());
    return k;
  };
  if (kind == "1d") {
    r.check_keys(j, common({"group", "tf"}), "");
    OneDimensionalTF k;
    k.group = r.group(r.member(j, "group", ""), "group");
    k.tf = r.tf1d(r.member(j, "tf", ""), "tf");
    tf.kind = std::move(k);
  } else if (kind == "2d") {
    r.check_keys(j, common({"x", "y", "groups", "widgets"}), "");
    TwoDimensionalTF k;
    k.x = r.axis(r.member(j, "x", ""), "x");
    k.y = r.axis(r.member(j, "y", ""), "y");
    k.groups = r.groups(r.member(j, "groups", ""), "groups");
    k.widgets = r.group_widgets(r.member(j, "widgets", ""), "widgets");
    tf.kind = std::move(k);
  } else if (kind == "combined") {
    r.check_keys(j, common({"primary", "secondary", "groups", "entries"}), "");
    CombinedTF k;
    k.primary = r.axis(r.member(j, "primary", ""), "primary");
    k.secondary = r.axis(r.member(j, "secondary", ""), "secondary");
    k.groups = r.groups(r.member(j, "groups", ""), "groups");
    const json& entries = r.array(r.member(j, "entries", ""), "entries");
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const std::string f = Reader::at("entries", i);
      r.object(entries[i], f);
      r.keys(entries[i], {"group", "widget", "tertiary"}, f);
      CombinedEntry e;
      e.group = static_cast<Label>(r.integer(r.member(entries[i], "group", f), Reader::at(f, "group"), 1, 65535));
      e.widget = r.widget2d(r.member(entries[i], "widget", f), Reader::at(f, "widget"));
      e.tertiary = r.tf1d(r.member(entries[i], "tertiary", f), Reader::at(f, "tertiary"));
      k.entries.push_back(std::move(e));
    }
    tf.kind = std::move(k);
  } else if (kind == "hdtf") {
    r.check_keys(j, common({"axes", "groups"}), "");
    tf.kind = r.hd(j, tf.bins);
  } else if (kind == "binary") {
    r.check_keys(j, common({"group", "opacity", "masks"}), "");
    BinaryAndTF k;
    k.group = r.group(r.member(j, "group", ""), "group");
    k.opacity = r.flt(j, "opacity", "", 1.0f);
    const json& masks = r.array(r.member(j, "masks", ""), "masks");
    for (std::size_t i = 0; i < masks.size(); ++i) k.masks.masks.push_back(r.mask(masks[i], Reader::at("masks", i)));
    tf.kind = std::move(k);
  } else if (kind == "visibility_appearance") {
    r.check_keys(j, common({"axes", "groups", "appearance"}), "");
    VisibilityAppearanceTF k;
    k.visibility = r.hd(j, tf.bins);
    k.appearance = r.tf1d(r.member(j, "appearance", ""), "appearance");
    tf.kind = std::move(k);
  } else if (kind == "projected") {
    r.check_keys(j, common({"attributes", "projection", "space", "groups", "widgets"}), "");
    ProjectedTF k;
    const json& attrs = r.array(r.member(j, "attributes", ""), "attributes");
    for (std::size_t i = 0; i < attrs.size(); ++i) k.attributes.push_back(r.string(attrs[i], Reader::at("attributes", i)));
    try {
      k.projection = projection_from_json(r.member(j, "projection", ""));
    } catch (const ArgumentError& e) {
      r.fail(e.message(), Reader::at("projection", e.field()));
    }
    const json& space = r.object(r.member(j, "space", ""), "space");
    r.keys(space, {"u", "v"}, "space");
    k.u_range = r.range(r.member(space, "u", "space"), "space.u");
    k.v_range = r.range(r.member(space, "v", "space"), "space.v");
    k.groups = r.groups(r.member(j, "groups", ""), "groups");
    k.widgets = r.group_widgets(r.member(j, "widgets", ""), "widgets");
    tf.kind = std::move(k);
  } else {
    r.fail("unknown TF kind '" + kind + "' (expected: 1d, 2d, combined, hdtf, binary, visibility_appearance, projected)",
           "kind");
  }
  try {
    validate(tf);
  } catch (const ArgumentError& e) {
    r.fail(e.message(), e.field());
  }
  return tf;
}

std::string tf_to_string(const TransferFunction& tf, int indent) { return tf_to_json(tf).dump(indent) + "\n"; }

TransferFunction tf_from_string(const std::string& text, const std::string& file) {
  json j;
  try {
    j = json::parse(text, json_depth_limit(file, "json"));
  } catch (const json::exception& e) {  // a syntax error, or a number out of range (406)
    throw FormatError(std::string("invalid JSON (") + e.what() + ")", file);
  }
  return tf_from_json(j, file);
}

TransferFunction read_tf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open TF file", path);
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw IoError("cannot read TF file", path);
  return tf_from_string(ss.str(), path);
}

void write_tf(const std::string& path, const TransferFunction& tf) {
  const std::string text = tf_to_string(tf);
  io::WriteGuard::check(path);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError("cannot create TF file", path);
  out << text;
  out.close();
  if (!out) throw IoError("cannot write TF file", path);
}

}  // namespace mvtf
