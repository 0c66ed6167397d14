// Compiled TF evaluation for every kind of the TF model (§3.1 combined 2D+1D, §4.3.2
// HDTF ID maps, §4.3.3 projected Gaussian TFs, §5.3.1 binary AND, §6.1.2 visibility +
// appearance). Compiling rasterises every widget at bin centres into tables; evaluation
// is quantization plus lookups, so a voxel costs the same whatever the widget shapes.
//
// HDTF block loop (the classifier's hot path), per block of up to 1024 voxels:
//
//   q_k[i]   = bin of attribute k                 (one vectorised pass per attribute)
//   m[i]     = IDmap_0[q_0[i] + B q_1[i]]         (pair-major: one ID map hot at a time)
//   m[i]    &= IDmap_p[q_p[i] + B q_p+1[i]]       p = 1 .. N-2
//   label[i] = m[i] ? group_label[countr_zero(m[i])] : 0
//
// The ID map entry type is the narrowest unsigned integer holding one bit per group.
#include "mvtf/tf/compiled_tf.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <type_traits>

#include "mvtf/tf/tf_check.hpp"

namespace mvtf {

namespace {

using Q = const std::uint16_t* const*;  // q[k][i]: bin of input k, voxel i
using V = const float* const*;          // raw values, same layout

Rgba blend(double amax, double wr, double wg, double wb, double wsum) {
  if (!(wsum > 0)) return {};
  return {static_cast<float>(wr / wsum), static_cast<float>(wg / wsum), static_cast<float>(wb / wsum),
          static_cast<float>(std::min(amax, 1.0))};
}

// A table kernel: one entry per (combined) bin index.
struct Table {
  std::vector<Label> label;
  std::vector<Rgba> rgba;
  std::vector<Rgba8> rgba8;
  std::vector<std::uint8_t> visible;

  void resize(std::size_t n) {
    label.assign(n, 0);
    rgba.assign(n, Rgba{});
  }
  void finish() {
    rgba8.resize(rgba.size());
    visible.resize(rgba.size());
    for (std::size_t i = 0; i < rgba.size(); ++i) {
      rgba8[i] = to_rgba8(rgba[i]);
      visible[i] = rgba[i].a > 0 ? 1 : 0;
    }
  }
  TfSample at(std::size_t i) const { return {label[i], rgba[i]}; }
  template <class Index>
  void write(std::size_t n, Index index, Label* labels, Rgba8* out, std::uint8_t* vis) const {
    if (labels)
      for (std::size_t i = 0; i < n; ++i) labels[i] = label[index(i)];
    if (out)
      for (std::size_t i = 0; i < n; ++i) out[i] = rgba8[index(i)];
    if (vis)
      for (std::size_t i = 0; i < n; ++i) vis[i] = visible[index(i)];
  }
};

struct Kernel1D {
  int in = 0;
  Table t;
  TfSample sample(const std::uint16_t* q, const float*) const { return t.at(q[in]); }
  void run(Q q, V, std::size_t n, Label* l, Rgba8* c, std::uint8_t* v) const {
    const std::uint16_t* b = q[in];
    t.write(n, [b](std::size_t i) { return b[i]; }, l, c, v);
  }
};

struct Kernel2D {
  int x = 0, y = 1, bins = 0;
  Table t;
  TfSample sample(const std::uint16_t* q, const float*) const {
    return t.at(q[x] + static_cast<std::size_t>(bins) * q[y]);
  }
  void run(Q q, V, std::size_t n, Label* l, Rgba8* c, std::uint8_t* v) const {
    const std::uint16_t *bx = q[x], *by = q[y];
    const std::size_t B = static_cast<std::size_t>(bins);
    t.write(n, [=](std::size_t i) { return bx[i] + B * by[i]; }, l, c, v);
  }
};

struct KernelProjected {
  std::shared_ptr<const Projection> projection;
  Range u_range, v_range;
  int bins = 0;
  Table t;
  std::size_t index(float u, float v) const {
    return static_cast<std::size_t>(bin_of(u, u_range, bins)) +
           static_cast<std::size_t>(bins) * static_cast<std::size_t>(bin_of(v, v_range, bins));
  }
  TfSample sample(const std::uint16_t*, const float* raw) const {
    const auto p = projection->project(raw);
    return t.at(index(p[0], p[1]));
  }
  void run(Q, V raw, std::size_t n, Label* l, Rgba8* c, std::uint8_t* v) const {
    float u[CompiledTF::kBlock], w[CompiledTF::kBlock];
    std::uint16_t qu[CompiledTF::kBlock], qv[CompiledTF::kBlock];
    projection->project_block(raw, n, u, w);
    quantize_values(u, n, u_range, bins, qu);
    quantize_values(w, n, v_range, bins, qv);
    const std::size_t B = static_cast<std::size_t>(bins);
    t.write(n, [&](std::size_t i) { return qu[i] + B * qv[i]; }, l, c, v);
  }
};

struct KernelCombined {
  struct Entry {
    int tertiary = 0;         // input index of the entry's 1D TF attribute
    std::vector<float> a2d;   // bins², the 2D widget's opacity
    std::vector<Rgba> lut;    // bins: colour c2D ⊙ c1D, opacity α1D
    Label group = 0;
  };
  int p = 0, q = 1, bins = 0;
  std::vector<std::uint64_t> mask;  // bins²: bit j where entry j's widget is non-zero
  std::vector<Entry> entries;
  std::vector<int> used;            // the inputs read: p, q and the tertiaries

  TfSample eval(std::size_t idx, const std::uint16_t* qv) const {
    std::uint64_t m = mask[idx];
    double amax = 0, wr = 0, wg = 0, wb = 0, wsum = 0;
    int best = -1;
    while (m) {
      const int j = std::countr_zero(m);
      m &= m - 1;
      const Entry& e = entries[static_cast<std::size_t>(j)];
      const Rgba& c = e.lut[qv[e.tertiary]];
      const double a = static_cast<double>(e.a2d[idx]) * c.a;
      if (!(a > 0)) continue;
      if (a > amax) {
        amax = a;
        best = j;
      }
      wr += a * c.r;
      wg += a * c.g;
      wb += a * c.b;
      wsum += a;
    }
    return {best < 0 ? Label{0} : entries[static_cast<std::size_t>(best)].group, blend(amax, wr, wg, wb, wsum)};
  }
  TfSample sample(const std::uint16_t* qv, const float*) const {
    return eval(qv[p] + static_cast<std::size_t>(bins) * qv[q], qv);
  }
  void run(Q qb, V, std::size_t n, Label* l, Rgba8* c, std::uint8_t* v) const {
    std::uint16_t qv[kMaxTfInputs] = {};
    const std::size_t B = static_cast<std::size_t>(bins);
    for (std::size_t i = 0; i < n; ++i) {
      for (int k : used) qv[k] = qb[k][i];
      const TfSample s = eval(qv[p] + B * qv[q], qv);
      if (l) l[i] = s.group;
      if (c) c[i] = to_rgba8(s.rgba);
      if (v) v[i] = s.rgba.a > 0 ? 1 : 0;
    }
  }
};

template <class M>
struct KernelHd {
  int bins = 0;
  std::vector<int> axis_input;           // input index of each axis
  std::vector<std::vector<M>> id_maps;   // N-1 maps of bins²
  std::vector<Label> group_label;        // by bit
  std::vector<Rgba> group_rgba;          // colour + opacity_g
  std::vector<std::vector<float>> alpha; // [g * (N-1) + i]: α_g,i, bins² (empty: 1 where covered)
  // Visibility + appearance (§6.1.2): RGBA from a 1D LUT of one input.
  bool appearance = false;
  int appearance_input = 0;
  std::vector<Rgba> appearance_lut;
  // Shortcuts for outputs that need no colour. α_g,i > 0 wherever group g covers pair i, so
  // a member is visible exactly when its group's opacity (or its appearance) is positive.
  std::vector<std::uint8_t> group_visible;       // by bit
  std::vector<std::uint8_t> appearance_visible;  // by bin
  std::vector<Label> label_of_mask;              // 8-bit masks: label of the lowest set bit
  std::vector<std::uint8_t> visible_of_mask;     // 8-bit masks without appearance
  std::vector<std::uint8_t> group_constant;      // by bit: every α_g,i is 1 where covered
  std::vector<Rgba8> group_rgba8;                // by bit: the RGBA of such groups
  // Pairs whose ID map is the same in every bin ("all" and locked pairs, the PCP editor's
  // untouched ones) decide nothing per voxel: their common entry is ANDed into `fixed`
  // once, and the block loop reads the `active` pairs only (nor are the attributes that
  // only fixed pairs read quantized for labels, see label_inputs).
  std::vector<std::size_t> active;
  M fixed = static_cast<M>(~M{0});

  void finish() {
    for (std::size_t i = 0; i < id_maps.size(); ++i) {
      const auto& map = id_maps[i];
      if (std::all_of(map.begin(), map.end(), [&](M e) { return e == map[0]; }))
        fixed &= map[0];
      else
        active.push_back(i);
    }
    for (const auto& c : group_rgba) group_visible.push_back(c.a > 0 ? 1 : 0);
    for (std::size_t g = 0; g < group_rgba.size(); ++g) {
      bool constant = true;
      for (std::size_t i = 0; i < pairs(); ++i) constant = constant && alpha[g * pairs() + i].empty();
      group_constant.push_back(constant ? 1 : 0);
      group_rgba8.push_back(to_rgba8(group_rgba[g]));
    }
    for (const auto& c : appearance_lut) appearance_visible.push_back(c.a > 0 ? 1 : 0);
    if constexpr (sizeof(M) == 1) {
      label_of_mask.assign(256, 0);
      visible_of_mask.assign(256, 0);
      for (unsigned m = 1; m < 256; ++m) {
        const auto g = static_cast<std::size_t>(std::countr_zero(m));
        if (g < group_label.size()) {
          label_of_mask[m] = group_label[g];
          visible_of_mask[m] = group_visible[g];
        }
      }
    }
  }

  std::size_t pairs() const { return id_maps.size(); }
  std::size_t pair_index(const std::uint16_t* qv, std::size_t i) const {
    return qv[axis_input[i]] + static_cast<std::size_t>(bins) * qv[axis_input[i + 1]];
  }
  Rgba rgba_of(int g, const std::uint16_t* qv) const {
    if (appearance) return appearance_lut[qv[appearance_input]];
    Rgba c = group_rgba[static_cast<std::size_t>(g)];
    float a = 1;
    for (std::size_t i = 0; i < pairs(); ++i) {
      const std::vector<float>& m = alpha[static_cast<std::size_t>(g) * pairs() + i];
      if (!m.empty()) a = std::min(a, m[pair_index(qv, i)]);
    }
    c.a *= a;
    return c;
  }
  TfSample sample(const std::uint16_t* qv, const float*) const {
    M m = static_cast<M>(~M{0});
    for (std::size_t i = 0; i < pairs(); ++i) m &= id_maps[i][pair_index(qv, i)];
    if (!m) return {};
    const int g = std::countr_zero(m);
    return {group_label[static_cast<std::size_t>(g)], rgba_of(g, qv)};
  }
  void run(Q q, V, std::size_t n, Label* l, Rgba8* c, std::uint8_t* v) const {
    M m[CompiledTF::kBlock];
    const std::size_t B = static_cast<std::size_t>(bins);
    if (active.empty()) {
      std::fill(m, m + n, fixed);
    } else {
      const std::size_t p = active[0];
      const std::uint16_t *a = q[axis_input[p]], *b = q[axis_input[p + 1]];
      const M* map = id_maps[p].data();
      const M f = fixed;
      for (std::size_t i = 0; i < n; ++i) m[i] = map[a[i] + B * b[i]] & f;
    }
    for (std::size_t j = 1; j < active.size(); ++j) {
      const std::size_t p = active[j];
      const std::uint16_t *a = q[axis_input[p]], *b = q[axis_input[p + 1]];
      const M* map = id_maps[p].data();
      for (std::size_t i = 0; i < n; ++i) m[i] &= map[a[i] + B * b[i]];
    }
    if (l) {
      if constexpr (sizeof(M) == 1) {
        const Label* t = label_of_mask.data();
        for (std::size_t i = 0; i < n; ++i) l[i] = t[m[i]];
      } else {
        const Label* gl = group_label.data();
        for (std::size_t i = 0; i < n; ++i) l[i] = m[i] ? gl[std::countr_zero(m[i])] : Label{0};
      }
    }
    if (c) {
      std::uint16_t qv[kMaxTfInputs] = {};
      for (std::size_t i = 0; i < n; ++i) {
        if (!m[i]) {
          c[i] = Rgba8{};
          if (v) v[i] = 0;
          continue;
        }
        const auto g = static_cast<std::size_t>(std::countr_zero(m[i]));
        if (!appearance && group_constant[g]) {
          c[i] = group_rgba8[g];
          if (v) v[i] = group_visible[g];
          continue;
        }
        for (int k : axis_input) qv[k] = q[k][i];
        if (appearance) qv[appearance_input] = q[appearance_input][i];
        const Rgba s = rgba_of(static_cast<int>(g), qv);
        c[i] = to_rgba8(s);
        if (v) v[i] = s.a > 0 ? 1 : 0;
      }
    } else if (v) {
      if (appearance) {
        const std::uint16_t* qa = q[appearance_input];
        const std::uint8_t* av = appearance_visible.data();
        for (std::size_t i = 0; i < n; ++i) v[i] = m[i] ? av[qa[i]] : std::uint8_t{0};
      } else if constexpr (sizeof(M) == 1) {
        const std::uint8_t* t = visible_of_mask.data();
        for (std::size_t i = 0; i < n; ++i) v[i] = t[m[i]];
      } else {
        const std::uint8_t* gv = group_visible.data();
        for (std::size_t i = 0; i < n; ++i) v[i] = m[i] ? gv[std::countr_zero(m[i])] : std::uint8_t{0};
      }
    }
  }
};

struct KernelBinary {
  std::vector<int> input;                       // per mask
  std::vector<std::vector<std::uint8_t>> sel;   // per mask, per bin: 1 = selected
  Label label = 1;
  Rgba rgba;

  TfSample sample(const std::uint16_t* qv, const float*) const {
    for (std::size_t k = 0; k < sel.size(); ++k)
      if (!sel[k][qv[input[k]]]) return {};
    return {label, rgba};
  }
  void run(Q q, V, std::size_t n, Label* l, Rgba8* c, std::uint8_t* v) const {
    std::uint8_t keep[CompiledTF::kBlock];
    std::fill(keep, keep + n, std::uint8_t{1});
    for (std::size_t k = 0; k < sel.size(); ++k) {
      const std::uint16_t* b = q[input[k]];
      const std::uint8_t* s = sel[k].data();
      for (std::size_t i = 0; i < n; ++i) keep[i] &= s[b[i]];
    }
    const Rgba8 on = to_rgba8(rgba);
    const std::uint8_t vis_on = rgba.a > 0 ? 1 : 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (l) l[i] = keep[i] ? label : Label{0};
      if (c) c[i] = keep[i] ? on : Rgba8{};
      if (v) v[i] = keep[i] ? vis_on : 0;
    }
  }
};

struct KernelNone {
  TfSample sample(const std::uint16_t*, const float*) const { return {}; }
  void run(Q, V, std::size_t n, Label* l, Rgba8* c, std::uint8_t* v) const {
    if (l) std::fill(l, l + n, Label{0});
    if (c) std::fill(c, c + n, Rgba8{});
    if (v) std::fill(v, v + n, std::uint8_t{0});
  }
};

using AnyKernel = std::variant<KernelNone, Kernel1D, Kernel2D, KernelCombined, KernelHd<std::uint8_t>,
                               KernelHd<std::uint16_t>, KernelHd<std::uint32_t>, KernelHd<std::uint64_t>,
                               KernelBinary, KernelProjected>;

}  // namespace

struct CompiledTF::Impl {
  std::string kind = "none";
  std::vector<TfInput> inputs;
  std::vector<TfGroup> groups;
  AnyKernel kernel;
  // Per input: whether evaluate() must quantize it when no RGBA is wanted (empty: all).
  std::vector<std::uint8_t> label_inputs;
};

void lock_axes(std::vector<float>& a, int bins, bool x_locked, bool y_locked) {
  const std::size_t B = static_cast<std::size_t>(bins);
  if (x_locked && y_locked) {
    std::fill(a.begin(), a.end(), 1.0f);
  } else if (x_locked) {
    for (std::size_t by = 0; by < B; ++by) {
      float m = 0;
      for (std::size_t bx = 0; bx < B; ++bx) m = std::max(m, a[bx + B * by]);
      for (std::size_t bx = 0; bx < B; ++bx) a[bx + B * by] = m;
    }
  } else if (y_locked) {
    for (std::size_t bx = 0; bx < B; ++bx) {
      float m = 0;
      for (std::size_t by = 0; by < B; ++by) m = std::max(m, a[bx + B * by]);
      for (std::size_t by = 0; by < B; ++by) a[bx + B * by] = m;
    }
  }
}

namespace {

class Builder {
 public:
  Builder(const MultiVolume* mv, int bins) : mv_(mv), bins_(bins) {}
  std::vector<TfInput> inputs;

  Range range_of(const std::string& name, const std::optional<Range>& given, const std::string& field) const {
    if (mv_) check_exists(name, field);
    if (given) return *given;
    if (!mv_)
      throw ArgumentError("no range given, and no dataset to take the attribute's range from", {}, field + ".range");
    Range r = (*mv_)[name].range;
    if (!(r.max > r.min)) r.max = r.min + 1;
    return r;
  }
  void check_exists(const std::string& name, const std::string& field) const {
    if (mv_ && !mv_->find(name)) {
      std::string have;
      for (const auto& n : mv_->names()) have += (have.empty() ? "" : ", ") + n;
      throw ArgumentError("dataset has no attribute '" + name + "' (have: " + have + ")", {}, field);
    }
  }
  int input(const std::string& name, Range r, int bins, bool quantized) {
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      const TfInput& in = inputs[i];
      if (in.attribute == name && in.quantized == quantized &&
          (!quantized || (in.range.min == r.min && in.range.max == r.max && in.bins == bins)))
        return static_cast<int>(i);
    }
    if (inputs.size() >= static_cast<std::size_t>(kMaxTfInputs))
      throw ArgumentError("a TF reads at most " + std::to_string(kMaxTfInputs) + " inputs");
    inputs.push_back({name, r, bins, quantized});
    return static_cast<int>(inputs.size() - 1);
  }
  int axis(const AttributeAxis& a, const std::string& field, Range* out = nullptr) {
    const Range r = range_of(a.name, a.range, field);
    if (out) *out = r;
    return input(a.name, r, bins_, true);
  }
  int bins() const { return bins_; }

 private:
  const MultiVolume* mv_;
  int bins_;
};

// The 2D table of a set of group widgets (2D and projected kinds).
Table widget_table(const std::vector<GroupWidget>& widgets, Range xr, Range yr, int bins) {
  std::vector<const Widget2D*> ws;
  for (const auto& w : widgets) ws.push_back(&w.widget);
  std::vector<int> owner;
  Table t;
  t.rgba = rasterize_widgets(ws, xr, yr, bins, &owner);
  t.label.assign(t.rgba.size(), 0);
  for (std::size_t i = 0; i < owner.size(); ++i)
    if (owner[i] >= 0) t.label[i] = widgets[static_cast<std::size_t>(owner[i])].group;
  t.finish();
  return t;
}

// Max opacity of a pair map over its widgets and raster (bins²); 1 everywhere for `all`.
std::vector<float> pair_alpha(const PairMap& m, Range xr, Range yr, int bins) {
  const std::size_t n = static_cast<std::size_t>(bins) * bins;
  if (m.all) return std::vector<float>(n, 1.0f);
  std::vector<float> a = m.raster.empty() ? std::vector<float>(n, 0.0f) : m.raster;
  for (const auto& w : m.widgets) {
    const std::vector<float> wa = rasterize_opacity(w, xr, yr, bins);
    for (std::size_t i = 0; i < n; ++i) a[i] = std::max(a[i], wa[i]);
  }
  return a;
}

template <class M>
AnyKernel build_hd(const HighDimensionalTF& hd, Builder& b, const std::string& prefix, const Tf1D* appearance) {
  KernelHd<M> k;
  k.bins = b.bins();
  const std::size_t n = hd.axes.size(), pairs = n - 1, B2 = static_cast<std::size_t>(k.bins) * k.bins;
  std::vector<Range> ranges(n);
  for (std::size_t i = 0; i < n; ++i)
    k.axis_input.push_back(
        b.axis(hd.axes[i].attribute, prefix + "axes[" + std::to_string(i) + "]", &ranges[i]));
  k.id_maps.assign(pairs, std::vector<M>(B2, M{0}));
  for (std::size_t g = 0; g < hd.groups.size(); ++g) {
    const HdGroup& grp = hd.groups[g];
    const M bit = static_cast<M>(M{1} << g);
    k.group_label.push_back(grp.info.id);
    k.group_rgba.push_back({grp.info.color.r, grp.info.color.g, grp.info.color.b, grp.opacity});
    for (std::size_t i = 0; i < pairs; ++i) {
      std::vector<float> a = pair_alpha(grp.pairs[i], ranges[i], ranges[i + 1], k.bins);
      lock_axes(a, k.bins, hd.axes[i].locked, hd.axes[i + 1].locked);
      bool binary = true;
      for (std::size_t j = 0; j < B2; ++j) {
        if (a[j] > 0) k.id_maps[i][j] |= bit;
        binary = binary && (a[j] == 0 || a[j] == 1);
      }
      // Maps that are 1 wherever they cover (rectangles without fall-off, "all", locked
      // pairs) need no opacity table: the ID map says it all.
      k.alpha.push_back(binary ? std::vector<float>{} : std::move(a));
    }
  }
  if (appearance) {
    Range r;
    k.appearance = true;
    k.appearance_input = b.axis(appearance->attribute, "appearance.attribute", &r);
    k.appearance_lut = appearance->rasterize(r, k.bins);
  }
  k.finish();
  return k;
}

AnyKernel build_hd_any(const HighDimensionalTF& hd, Builder& b, const Tf1D* appearance) {
  const std::size_t g = hd.groups.size();
  if (g <= 8) return build_hd<std::uint8_t>(hd, b, "", appearance);
  if (g <= 16) return build_hd<std::uint16_t>(hd, b, "", appearance);
  if (g <= 32) return build_hd<std::uint32_t>(hd, b, "", appearance);
  return build_hd<std::uint64_t>(hd, b, "", appearance);
}

}  // namespace

CompiledTF::CompiledTF() : impl_(std::make_shared<Impl>()) {}

const std::vector<TfInput>& CompiledTF::inputs() const { return impl_->inputs; }
const std::vector<TfGroup>& CompiledTF::groups() const { return impl_->groups; }
const std::string& CompiledTF::kind() const { return impl_->kind; }
bool CompiledTF::label_input(std::size_t k) const {
  return impl_->label_inputs.empty() ? k < impl_->inputs.size() : k < impl_->label_inputs.size() && impl_->label_inputs[k];
}

std::vector<std::size_t> CompiledTF::input_indices(const MultiVolume& mv) const {
  std::vector<std::size_t> out;
  for (const auto& in : impl_->inputs) {
    const auto i = mv.find(in.attribute);
    if (!i) {
      std::string have;
      for (const auto& n : mv.names()) have += (have.empty() ? "" : ", ") + n;
      throw ArgumentError("dataset has no attribute '" + in.attribute + "' (have: " + have + ")", {}, "attribute");
    }
    out.push_back(*i);
  }
  return out;
}

std::vector<std::uint64_t> CompiledTF::id_map(std::size_t pair) const {
  return std::visit(
      [pair](const auto& k) -> std::vector<std::uint64_t> {
        using K = std::decay_t<decltype(k)>;
        if constexpr (std::is_same_v<K, KernelHd<std::uint8_t>> || std::is_same_v<K, KernelHd<std::uint16_t>> ||
                      std::is_same_v<K, KernelHd<std::uint32_t>> || std::is_same_v<K, KernelHd<std::uint64_t>>) {
          if (pair >= k.id_maps.size()) return {};
          return {k.id_maps[pair].begin(), k.id_maps[pair].end()};
        } else {
          return {};
        }
      },
      impl_->kernel);
}

TfSample CompiledTF::sample(const float* values) const {
  std::uint16_t q[kMaxTfInputs];
  const auto& in = impl_->inputs;
  for (std::size_t k = 0; k < in.size(); ++k)
    q[k] = in[k].quantized ? static_cast<std::uint16_t>(bin_of(values[k], in[k].range, in[k].bins)) : 0;
  return std::visit([&](const auto& kern) { return kern.sample(q, values); }, impl_->kernel);
}

void CompiledTF::evaluate(const float* const* values, const std::uint16_t* const* bins, std::size_t n, Label* labels,
                          Rgba8* rgba, std::uint8_t* visible) const {
  const auto& in = impl_->inputs;
  thread_local std::vector<std::uint16_t> scratch;
  if (scratch.size() < in.size() * kBlock) scratch.resize(in.size() * kBlock);
  const std::uint16_t* q[kMaxTfInputs];
  const float* raw[kMaxTfInputs];
  for (std::size_t off = 0; off < n; off += kBlock) {
    const std::size_t m = std::min(kBlock, n - off);
    for (std::size_t k = 0; k < in.size(); ++k) {
      raw[k] = values[k] + off;
      q[k] = nullptr;
      if (bins && bins[k]) {
        q[k] = bins[k] + off;
      } else if (in[k].quantized && (rgba || label_input(k))) {
        std::uint16_t* dst = scratch.data() + k * kBlock;
        quantize_values(raw[k], m, in[k].range, in[k].bins, dst);
        q[k] = dst;
      }
    }
    std::visit(
        [&](const auto& kern) {
          kern.run(q, raw, m, labels ? labels + off : nullptr, rgba ? rgba + off : nullptr,
                   visible ? visible + off : nullptr);
        },
        impl_->kernel);
  }
}

CompiledTF compile_tf(const TransferFunction& tf, const MultiVolume* mv) {
  validate(tf);
  auto impl = std::make_shared<CompiledTF::Impl>();
  impl->kind = kind_name(tf.kind);
  impl->groups = tf_groups(tf);
  Builder b(mv, tf.bins);
  const int B = tf.bins;
  impl->kernel = std::visit(
      [&](const auto& k) -> AnyKernel {
        using K = std::decay_t<decltype(k)>;
        if constexpr (std::is_same_v<K, OneDimensionalTF>) {
          Kernel1D out;
          Range r;
          out.in = b.axis(k.tf.attribute, "tf.attribute", &r);
          out.t.rgba = k.tf.rasterize(r, B);
          out.t.label.resize(out.t.rgba.size());
          for (std::size_t i = 0; i < out.t.rgba.size(); ++i) out.t.label[i] = out.t.rgba[i].a > 0 ? k.group.id : 0;
          out.t.finish();
          return out;
        } else if constexpr (std::is_same_v<K, TwoDimensionalTF>) {
          Kernel2D out;
          Range xr, yr;
          out.x = b.axis(k.x, "x", &xr);
          out.y = b.axis(k.y, "y", &yr);
          out.bins = B;
          out.t = widget_table(k.widgets, xr, yr, B);
          return out;
        } else if constexpr (std::is_same_v<K, CombinedTF>) {
          KernelCombined out;
          Range pr, qr;
          out.p = b.axis(k.primary, "primary", &pr);
          out.q = b.axis(k.secondary, "secondary", &qr);
          out.bins = B;
          out.mask.assign(static_cast<std::size_t>(B) * B, 0);
          for (std::size_t j = 0; j < k.entries.size(); ++j) {
            const CombinedEntry& e = k.entries[j];
            KernelCombined::Entry ce;
            Range rr;
            ce.tertiary = b.axis(e.tertiary.attribute, "entries[" + std::to_string(j) + "].tertiary.attribute", &rr);
            ce.a2d = rasterize_opacity(e.widget, pr, qr, B);
            for (std::size_t i = 0; i < ce.a2d.size(); ++i)
              if (ce.a2d[i] > 0) out.mask[i] |= std::uint64_t{1} << j;
            ce.lut = e.tertiary.rasterize(rr, B);
            for (auto& c : ce.lut) {
              c.r *= e.widget.color.r;
              c.g *= e.widget.color.g;
              c.b *= e.widget.color.b;
            }
            ce.group = e.group;
            out.entries.push_back(std::move(ce));
          }
          out.used = {out.p, out.q};
          for (const auto& e : out.entries) out.used.push_back(e.tertiary);
          return out;
        } else if constexpr (std::is_same_v<K, HighDimensionalTF>) {
          return build_hd_any(k, b, nullptr);
        } else if constexpr (std::is_same_v<K, BinaryAndTF>) {
          KernelBinary out;
          for (std::size_t i = 0; i < k.masks.masks.size(); ++i) {
            const BinMask& m = k.masks.masks[i];
            b.check_exists(m.attribute, "masks[" + std::to_string(i) + "].attribute");
            out.input.push_back(b.input(m.attribute, m.range, m.bin_count(), true));
            std::vector<std::uint8_t> s(m.bins.size());
            for (std::size_t j = 0; j < s.size(); ++j) s[j] = m.bins[j] ? 1 : 0;
            out.sel.push_back(std::move(s));
          }
          out.label = k.group.id;
          out.rgba = {k.group.color.r, k.group.color.g, k.group.color.b, k.opacity};
          return out;
        } else if constexpr (std::is_same_v<K, VisibilityAppearanceTF>) {
          return build_hd_any(k.visibility, b, &k.appearance);
        } else {
          KernelProjected out;
          for (std::size_t i = 0; i < k.attributes.size(); ++i) {
            b.check_exists(k.attributes[i], "attributes[" + std::to_string(i) + "]");
            // Raw inputs in projection order: each attribute once per position.
            b.inputs.push_back({k.attributes[i], Range{}, 0, false});
          }
          out.projection = k.projection;
          out.u_range = k.u_range;
          out.v_range = k.v_range;
          out.bins = B;
          out.t = widget_table(k.widgets, k.u_range, k.v_range, B);
          return out;
        }
      },
      tf.kind);
  impl->inputs = std::move(b.inputs);
  std::visit(
      [&](const auto& k) {
        using K = std::decay_t<decltype(k)>;
        if constexpr (std::is_same_v<K, KernelHd<std::uint8_t>> || std::is_same_v<K, KernelHd<std::uint16_t>> ||
                      std::is_same_v<K, KernelHd<std::uint32_t>> || std::is_same_v<K, KernelHd<std::uint64_t>>) {
          impl->label_inputs.assign(impl->inputs.size(), 0);
          for (std::size_t p : k.active) {
            impl->label_inputs[static_cast<std::size_t>(k.axis_input[p])] = 1;
            impl->label_inputs[static_cast<std::size_t>(k.axis_input[p + 1])] = 1;
          }
          if (k.appearance) impl->label_inputs[static_cast<std::size_t>(k.appearance_input)] = 1;
        }
      },
      impl->kernel);
  CompiledTF c;
  c.impl_ = std::move(impl);
  return c;
}

}  // namespace mvtf
