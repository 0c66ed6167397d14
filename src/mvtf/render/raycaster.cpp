// CPU ray casting of multivariate volumes (§4.5, §5.4, §6.1; front-to-back emission-
// absorption compositing after Levoy 1988 / Engel et al., "Real-Time Volume Graphics").
//
// Per pixel: the ray is moved into continuous index space once (p = W2I · world), clipped
// to the box [-0.5, dims - 0.5]³ and cut into segments: a first one of length jΔ, where
// j in (0, 1] is a hash of the pixel (jittered ray starts: the sample lattice no longer
// lies on the same shells in every pixel, which drew wood-grain rings on opaque
// surfaces; a hash, not a random draw, so a frame does not depend on the thread count),
// then segments of Δ, the last one partial. Each is sampled at its midpoint with its own
// length, so a constant medium composites to exactly 1 - (1 - α)^(length / voxel). Each
// sample is classified (tags, TF, context; see the header), its opacity corrected for the
// segment, α' = 1 - (1 - α)^(Δ / Δ0), shaded and composited: C += (1 - A) α' c,
// A += (1 - A) α'; the ray stops at A >= termination.
//
// The inner loop is specialised per frame (templates over classifier and shader): a
// single-input table TF over in-core data (the common 1D TF, and a context alone) reads
// one trilinear value and one table that already holds the frame's corrected opacity;
// everything else goes through the layer precedence. Sample positions come from one
// multiply-add per axis, trilinear clamping is branch-free with the grid's constants
// hoisted (TrilinearGrid), and the shading volumes are interleaved (Phong: the world-
// space gradient as four floats per half voxel, interpolated four channels wide).
//
// Footprint levels (multiresolution sources, e.g. a bricked store; in-core sources have one
// level): a pixel of an h-row frame covers t · k world units at distance t from the eye
// (perspective, k = 2 tan(fov/2) / h) or k everywhere (orthographic, k = ortho_height / h).
// Level l's voxels are 2^l · s_max wide (s_max the largest spacing, so that every axis is
// resolved), and a ray reads the finest level that is not finer than its pixel,
// l = floor(log2(footprint / s_max)), clamped to [max(coarse level, the source's finest
// level), coarsest level]; there it steps 2^l times the level-0 step, with that step's
// opacity correction. A perspective ray coarsens with distance: it is cut at
// t_l = 2^l s_max / k into stretches, each with its own lattice (jittered like a whole
// ray). The source answers each read from the level asked for once its bricks are resident
// (and requests them otherwise), meanwhile from the finest resident coarser level; the frame
// counts those reads (Frame::coarser_reads), so its caller knows to render again.
//
// Empty-space skipping: a grid of 8³-voxel macro cells. For every attribute a TF reads,
// the min/max over each cell's footprint (its voxels, one more on each side: all that
// trilinear samples in the cell can read) is computed once per source. When a layer
// changes, each cell is tested conservatively against the TF's visible set in bin space:
// the TF is written as an OR of terms, each an AND of 1D/2D clauses over bins (1D and 2D
// TFs exactly; HDTF and visibility+appearance from the ID maps, one term per group;
// combined TFs one term per entry; binary TFs one clause per mask), and a clause asks a
// prefix sum (1D) or summed-area table (2D) whether any visible bin lies in the cell's bin
// rectangle. TFs of 3+ inputs over in-core data also need a visible voxel in the
// footprint (noise spreads every cell's min/max over most bins; the approximation this
// makes is stated in docs/rendering.md). Rays are clipped to the box of the visible cells
// and walk the cells with a 3D DDA (Amanatides & Woo 1987), jumping over invisible ones
// on the same sample lattice, so skipping never changes a frame it does not approximate.
//
// Occlusion shading: Schott et al.'s directional occlusion shading (DOS, 2009) places the
// light at the eye and propagates occlusion slice by slice towards the viewer, blurring
// the occlusion buffer of the previous slice over a cone's disc. A per-pixel ray caster has
// no slices, so we run DOS's propagation as a volumetric precomputation: the scene's
// opacity at half resolution (computed once per layer change), swept along the volume
// axis closest to the viewing direction from the eye's side,
//
//   O_0 = 0,   O_{n+1} = blur_w( O_n + (1 - O_n) α_n ),   blur_w = separable [w, 1-2w, w]
//
// (w = occlusion_spread / 2: the cone's opening; α_n corrected for the slab thickness).
// The renderer then reads O trilinearly per sample and darkens by 1 - strength · O. The
// sweep is cached per axis and direction (six at most), so orbiting within the same
// principal axis costs nothing; it is gradient-free, as §4.5 wants, and approximates the
// view-aligned cone of DOS by an axis-aligned one (at most 54.7° off-axis).
//
// Phong (optional): Blinn-Phong headlight with normals from central differences of the
// same half-resolution opacity volume (gradients of opacity, valid for any TF kind),
// precomputed in world space, the specular power tabulated over n·l per frame.
#include "mvtf/render/raycaster.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <type_traits>

#include "mvtf/core/parallel.hpp"
#include "mvtf/render/trilinear.hpp"
#include "mvtf/tf/classify.hpp"
#include "mvtf/tf/widget2d.hpp"

namespace mvtf::render {

namespace {

constexpr int kCell = 8;
constexpr int kTile = 16;

// ---- conservative visibility of a TF over bin boxes ----

struct Clause1D {
  int input = 0;
  std::vector<std::int32_t> prefix;  // prefix[b + 1] = visible bins in [0, b]
  bool any(int lo, int hi) const {
    return prefix[static_cast<std::size_t>(hi) + 1] - prefix[static_cast<std::size_t>(lo)] > 0;
  }
};

struct Clause2D {
  int x = 0, y = 0, bins = 0;
  std::vector<std::int32_t> sat;  // (bins+1)², sat[y (bins+1) + x] = visible bins in [0,x) × [0,y)
  std::int32_t at(int ix, int iy) const {
    return sat[static_cast<std::size_t>(iy) * static_cast<std::size_t>(bins + 1) + static_cast<std::size_t>(ix)];
  }
  bool any(int x0, int x1, int y0, int y1) const {
    return at(x1 + 1, y1 + 1) - at(x0, y1 + 1) - at(x1 + 1, y0) + at(x0, y0) > 0;
  }
};

struct Term {
  std::vector<Clause1D> c1;
  std::vector<Clause2D> c2;
};

template <class Visible>
Clause1D clause_1d(int input, int bins, Visible visible) {
  Clause1D c;
  c.input = input;
  c.prefix.assign(static_cast<std::size_t>(bins) + 1, 0);
  for (int b = 0; b < bins; ++b)
    c.prefix[static_cast<std::size_t>(b) + 1] = c.prefix[static_cast<std::size_t>(b)] + (visible(b) ? 1 : 0);
  return c;
}

// visible(bx, by) over bins_x × bins_y; both axes must have the same bin count here (the
// TF's), which the kinds using 2D clauses guarantee.
template <class Visible>
Clause2D clause_2d(int x, int y, int bins, Visible visible) {
  Clause2D c;
  c.x = x;
  c.y = y;
  c.bins = bins;
  const std::size_t W = static_cast<std::size_t>(bins) + 1;
  c.sat.assign(W * W, 0);
  for (int by = 0; by < bins; ++by) {
    std::int32_t row = 0;
    for (int bx = 0; bx < bins; ++bx) {
      row += visible(bx, by) ? 1 : 0;
      c.sat[(static_cast<std::size_t>(by) + 1) * W + static_cast<std::size_t>(bx) + 1] =
          c.sat[static_cast<std::size_t>(by) * W + static_cast<std::size_t>(bx) + 1] + row;
    }
  }
  return c;
}

int find_input(const std::vector<TfInput>& in, const std::string& name, int bins, const Range* range = nullptr) {
  int found = -1;
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i].attribute != name || !in[i].quantized || in[i].bins != bins) continue;
    if (range && (in[i].range.min != range->min || in[i].range.max != range->max)) continue;
    if (found >= 0) return -2;  // ambiguous
    found = static_cast<int>(i);
  }
  return found;
}

// The TF as an OR of terms; `always` when no conservative test is known (never skip).
struct VisibilityTest {
  bool always = false;
  std::vector<Term> terms;
};

void hd_terms(const HighDimensionalTF& h, const CompiledTF& c, int bins, const Tf1D* appearance, VisibilityTest& out) {
  const auto& in = c.inputs();
  std::vector<int> axis_input;
  for (const auto& a : h.axes) {
    axis_input.push_back(find_input(in, a.attribute.name, bins));
    if (axis_input.back() < 0) {
      out.always = true;
      return;
    }
  }
  std::optional<Clause1D> app;
  if (appearance) {
    const int k = find_input(in, appearance->attribute.name, bins);
    if (k >= 0) {
      const auto lut = appearance->rasterize(in[static_cast<std::size_t>(k)].range, bins);
      app = clause_1d(k, bins, [&](int b) { return lut[static_cast<std::size_t>(b)].a > 0; });
      if (app->prefix.back() == 0) return;  // nothing visible at all
    }
  }
  std::vector<std::vector<std::uint64_t>> maps;
  for (std::size_t i = 0; i + 1 < h.axes.size(); ++i) maps.push_back(c.id_map(i));
  for (std::size_t g = 0; g < h.groups.size() && g < static_cast<std::size_t>(kMaxHdGroups); ++g) {
    if (!appearance && !(h.groups[g].opacity > 0)) continue;
    Term t;
    for (std::size_t i = 0; i < maps.size(); ++i) {
      const auto& m = maps[i];
      const std::uint64_t bit = std::uint64_t{1} << g;
      t.c2.push_back(clause_2d(axis_input[i], axis_input[i + 1], bins, [&](int bx, int by) {
        return (m[static_cast<std::size_t>(bx) + static_cast<std::size_t>(bins) * static_cast<std::size_t>(by)] &
                bit) != 0;
      }));
    }
    if (app) t.c1.push_back(*app);
    out.terms.push_back(std::move(t));
  }
}

VisibilityTest visibility_test(const TransferFunction& tf, const CompiledTF& c) {
  VisibilityTest out;
  const auto& in = c.inputs();
  const int B = tf.bins;
  for (const auto& i : in)
    if (!i.quantized) {
      out.always = true;
      return out;
    }
  // One or two inputs: the exact visible set by evaluating every bin centre.
  if (in.size() == 1) {
    float v[1];
    Term t;
    t.c1.push_back(clause_1d(0, in[0].bins, [&](int b) {
      v[0] = static_cast<float>(bin_center(in[0].range, in[0].bins, b));
      return c.sample(v).rgba.a > 0;
    }));
    out.terms.push_back(std::move(t));
    return out;
  }
  if (in.size() == 2 && in[0].bins == in[1].bins) {
    float v[2];
    Term t;
    t.c2.push_back(clause_2d(0, 1, in[0].bins, [&](int bx, int by) {
      v[0] = static_cast<float>(bin_center(in[0].range, in[0].bins, bx));
      v[1] = static_cast<float>(bin_center(in[1].range, in[1].bins, by));
      return c.sample(v).rgba.a > 0;
    }));
    out.terms.push_back(std::move(t));
    return out;
  }
  std::visit(
      [&](const auto& k) {
        using K = std::decay_t<decltype(k)>;
        if constexpr (std::is_same_v<K, HighDimensionalTF>) {
          hd_terms(k, c, B, nullptr, out);
        } else if constexpr (std::is_same_v<K, VisibilityAppearanceTF>) {
          hd_terms(k.visibility, c, B, &k.appearance, out);
        } else if constexpr (std::is_same_v<K, CombinedTF>) {
          const int p = find_input(in, k.primary.name, B), q = find_input(in, k.secondary.name, B);
          if (p < 0 || q < 0) {
            out.always = true;
            return;
          }
          for (const auto& e : k.entries) {
            Term t;
            const auto a2d = rasterize_opacity(e.widget, in[static_cast<std::size_t>(p)].range,
                                               in[static_cast<std::size_t>(q)].range, B);
            t.c2.push_back(clause_2d(p, q, B, [&](int bx, int by) {
              return a2d[static_cast<std::size_t>(bx) + static_cast<std::size_t>(B) * static_cast<std::size_t>(by)] > 0;
            }));
            const int r = find_input(in, e.tertiary.attribute.name, B);
            if (r >= 0) {
              const auto lut = e.tertiary.rasterize(in[static_cast<std::size_t>(r)].range, B);
              t.c1.push_back(clause_1d(r, B, [&](int b) { return lut[static_cast<std::size_t>(b)].a > 0; }));
            }
            out.terms.push_back(std::move(t));
          }
        } else if constexpr (std::is_same_v<K, BinaryAndTF>) {
          if (!(k.opacity > 0)) return;
          Term t;
          for (const auto& m : k.masks.masks) {
            const int i = find_input(in, m.attribute, m.bin_count(), &m.range);
            if (i < 0) {
              out.always = true;
              return;
            }
            t.c1.push_back(
                clause_1d(i, m.bin_count(), [&](int b) { return m.bins[static_cast<std::size_t>(b)] != 0; }));
          }
          out.terms.push_back(std::move(t));
        } else {
          out.always = true;
        }
      },
      tf.kind);
  return out;
}

// Ranges of axes without one, from the source (compile_tf can then run without a
// MultiVolume, for any SampleSource).
void fill_ranges(TransferFunction& tf, const SampleSource& src) {
  auto fill = [&](AttributeAxis& a, const std::string& field) {
    const auto i = src.find(a.name);
    if (!i) throw ArgumentError("the render source has no attribute '" + a.name + "'", {}, field);
    if (a.range) return;
    Range r = src.attribute_range(*i);
    if (!(r.max > r.min)) r.max = r.min + 1;
    a.range = r;
  };
  std::visit(
      [&](auto& k) {
        using K = std::decay_t<decltype(k)>;
        if constexpr (std::is_same_v<K, OneDimensionalTF>) {
          fill(k.tf.attribute, "tf.attribute");
        } else if constexpr (std::is_same_v<K, TwoDimensionalTF>) {
          fill(k.x, "x");
          fill(k.y, "y");
        } else if constexpr (std::is_same_v<K, CombinedTF>) {
          fill(k.primary, "primary");
          fill(k.secondary, "secondary");
          for (auto& e : k.entries) fill(e.tertiary.attribute, "entries.tertiary.attribute");
        } else if constexpr (std::is_same_v<K, HighDimensionalTF>) {
          for (auto& a : k.axes) fill(a.attribute, "axes");
        } else if constexpr (std::is_same_v<K, VisibilityAppearanceTF>) {
          for (auto& a : k.visibility.axes) fill(a.attribute, "visibility.axes");
          fill(k.appearance.attribute, "appearance.attribute");
        } else if constexpr (std::is_same_v<K, BinaryAndTF>) {
          for (const auto& m : k.masks.masks)
            if (!src.find(m.attribute))
              throw ArgumentError("the render source has no attribute '" + m.attribute + "'", {}, "masks");
        }
      },
      tf.kind);
}

// 1 - (1 - α)^e for α in [0, 1], tabulated (linear interpolation) for the frame's fixed e.
class OpacityCorrection {
 public:
  explicit OpacityCorrection(double e) : e_(e) {
    for (int i = 0; i <= kN; ++i)
      lut_[static_cast<std::size_t>(i)] = static_cast<float>(1 - std::pow(1 - static_cast<double>(i) / kN, e));
  }
  float operator()(float a) const {
    if (a >= 1) return 1;
    const float x = a * kN;
    const int i = static_cast<int>(x);
    const float f = x - static_cast<float>(i);
    return lut_[static_cast<std::size_t>(i)] +
           f * (lut_[static_cast<std::size_t>(i) + 1] - lut_[static_cast<std::size_t>(i)]);
  }
  double exponent() const { return e_; }

 private:
  static constexpr int kN = 4096;
  double e_;
  std::array<float, kN + 1> lut_{};
};

float exact_correction(float a, double e) {
  if (a >= 1) return 1;
  return static_cast<float>(1 - std::pow(1 - static_cast<double>(a), e));
}

// bin_of (core/quantize.hpp) with the division by the range width folded into one
// factor: the same bin but for values within a rounding error of a bin edge. What the
// per-sample table lookups use (a division per sample was a fifth of a 1D-TF frame).
struct TableBins {
  float min = 0, k = 0;
  int bins = 1;
  TableBins() = default;
  TableBins(Range r, int n) : min(r.min), k(r.width() > 0 ? static_cast<float>(n) / r.width() : 0), bins(n) {}
  [[gnu::always_inline]] int operator()(float v) const {
    const float t = (v - min) * k;
    if (!(t > 0)) return 0;  // also NaN
    return t < static_cast<float>(bins) ? static_cast<int>(t) : bins - 1;
  }
};

struct Layer {
  TransferFunction source_tf;
  CompiledTF tf;
  std::vector<std::size_t> attrs;  // source attribute of each input
  float scale = 1;                 // opacity multiplier
  VisibilityTest test;
  // TFs of 3+ inputs over an in-core volume: a cell must also hold a visible voxel.
  bool voxel_test = false;
  // Single-input TFs: CompiledTF::sample at every bin centre, read back per sample
  // through `bin` (one table lookup instead of a dispatch per sample; the same as
  // calling sample() but for values within rounding of a bin edge).
  std::vector<Rgba> table;
  TableBins bin;
  std::shared_ptr<const Volume<Rgba8>> rgba;  // precomputed classification (projected TFs)
};

struct Tags {
  std::shared_ptr<const LabelVolume> labels;
  float opacity = 1;
  std::vector<Rgba> color;          // per id: colour and opacity (0 = hidden)
  std::vector<std::uint8_t> shown;  // per id: color[id].a > 0 (a cache-sized table for scans)
};

// Every id gets its colour, present in the voxels or not (an absent id is never sampled), so
// the table needs no scan of the volume and stays valid when an edit adds an id.
Tags make_tags(std::shared_ptr<const LabelVolume> labels, float opacity, const std::vector<Label>& hidden) {
  Tags t;
  t.opacity = opacity;
  t.color.assign(65536, Rgba{});
  auto set = [&](Label id, const std::array<std::uint8_t, 3>& rgb) {
    t.color[id] = {rgb[0] / 255.0f, rgb[1] / 255.0f, rgb[2] / 255.0f, opacity};
  };
  for (std::size_t id = 1; id < t.color.size(); ++id) set(static_cast<Label>(id), default_label_color(static_cast<Label>(id)));
  for (const LabelInfo& info : labels->infos())
    if (info.id != 0) set(info.id, info.color);
  for (Label id : hidden) t.color[id].a = 0;
  t.color[0] = Rgba{};
  t.shown.resize(t.color.size());
  for (std::size_t id = 0; id < t.color.size(); ++id) t.shown[id] = t.color[id].a > 0 ? 1 : 0;
  t.labels = std::move(labels);
  return t;
}

// Premultiplied trilinear interpolation of an RGBA8 volume, back to straight alpha.
Rgba interpolate_rgba(const TrilinearCell& cell, const Rgba8* d) {
  const auto off = cell.corners();
  const auto w = cell.weights();
  float r = 0, g = 0, b = 0, a = 0;
  for (int i = 0; i < 8; ++i) {
    const Rgba8& c = d[off[static_cast<std::size_t>(i)]];
    const float wa = w[static_cast<std::size_t>(i)] * static_cast<float>(c.a);
    r += wa * c.r;
    g += wa * c.g;
    b += wa * c.b;
    a += wa;
  }
  if (!(a > 0)) return {};
  return {r / (255 * a), g / (255 * a), b / (255 * a), a / 255};
}

}  // namespace

Shading shading_from_string(const std::string& name) {
  if (name == "none") return Shading::none;
  if (name == "occlusion") return Shading::occlusion;
  if (name == "phong") return Shading::phong;
  throw ArgumentError("unknown shading '" + name + "' (have: none, occlusion, phong)", {}, "shading");
}

// What a tile's samples read: the coarsest level, and how many reads the source answered
// from a coarser level than asked (bricks not resident yet).
struct ReadTally {
  int used = 0;
  std::uint64_t coarser = 0;
  [[gnu::always_inline]] void add(int asked, int got) {
    used = std::max(used, got);
    coarser += got > asked ? 1 : 0;
  }
};

struct Renderer::Impl {
  const SampleSource* src = nullptr;
  const MultiVolumeSource* incore = nullptr;
  std::vector<const float*> data;  // in-core attribute voxels
  Grid grid;
  Eigen::Matrix3d w2i = Eigen::Matrix3d::Identity();  // world -> index (linear part)
  Eigen::Vector3d w2i_offset = Eigen::Vector3d::Zero();
  double min_spacing = 1;
  Index3 cells{0, 0, 0};

  std::vector<std::vector<Range>> bounds;  // per source attribute, per cell (empty: not built)
  std::optional<Layer> tf, ctx;
  std::optional<Tags> tags;
  std::vector<std::uint8_t> cell_visible;           // layer_cell | tag_cell
  std::vector<std::uint8_t> layer_cell, tag_cell;  // per cell: the TF or context / a tag is visible
  // Index-space box of the visible cells' sample regions (empty: lo > hi).
  std::array<double, 3> visible_lo{0, 0, 0}, visible_hi{-1, -1, -1};

  // Shading caches, built lazily by render() (const) under the mutex.
  mutable std::mutex mutex;
  mutable std::shared_ptr<Volume<float>> alpha_half;  // patched in place by update_tag_cells
  // Phong: central differences of alpha_half per half voxel, turned into world space.
  struct Normals {
    Index3 dims{0, 0, 0};
    std::vector<Float4> g;  // world-space gradient (x, y, z, 0) per half voxel
  };
  mutable std::shared_ptr<const Normals> normals_half;
  struct Sweep {
    int key = 0;  // axis * 2 + forward
    float spread = 0;
    std::optional<std::array<double, 4>> clip;
    std::shared_ptr<Volume<float>> occlusion;
    std::int64_t done = 0;  // sweep steps whose occlusion is valid (a tag update lowers it)
  };
  mutable std::vector<Sweep> sweeps;

  std::int64_t cell_index(std::int64_t cx, std::int64_t cy, std::int64_t cz) const {
    return cx + cells[0] * (cy + cells[1] * cz);
  }
  std::int64_t cell_of(float p, int axis) const {
    const auto c = static_cast<std::int64_t>(std::max(p, 0.0f)) / kCell;
    return std::min<std::int64_t>(c, cells[static_cast<std::size_t>(axis)] - 1);
  }
  // Voxels a sample in cell c can read along one axis, [8c, 8c + 8], widened by one voxel
  // below so that a sample rounded across the cell's lower face is still covered.
  void footprint(std::int64_t c, int axis, std::int64_t& lo, std::int64_t& hi) const {
    lo = std::max<std::int64_t>(c * kCell - 1, 0);
    hi = std::min<std::int64_t>(c * kCell + kCell, grid.dims[static_cast<std::size_t>(axis)] - 1);
  }

  // The coarse pyramid depends on the layers' attributes only, not on the tags.
  void invalidate_shading(bool pyramid) {
    std::lock_guard lock(mutex);
    alpha_half.reset();
    normals_half.reset();
    if (pyramid) levels.clear();
    sweeps.clear();
  }

  void ensure_bounds(std::size_t attr) {
    if (!bounds[attr].empty()) return;
    const auto n = static_cast<std::size_t>(cells[0] * cells[1] * cells[2]);
    // A store has the table at hand: a 1152² × 1024 survey's 2.7 M cells are a copy, not
    // a virtual call each.
    std::vector<Range> b = src->cell_bounds(attr, kCell);
    if (b.size() == n) {
      bounds[attr] = std::move(b);
      return;
    }
    b.assign(n, Range{});
    tbb::parallel_for(std::int64_t{0}, cells[2], [&](std::int64_t cz) {
      for (std::int64_t cy = 0; cy < cells[1]; ++cy)
        for (std::int64_t cx = 0; cx < cells[0]; ++cx) {
          Index3 lo, hi;
          footprint(cx, 0, lo[0], hi[0]);
          footprint(cy, 1, lo[1], hi[1]);
          footprint(cz, 2, lo[2], hi[2]);
          b[static_cast<std::size_t>(cell_index(cx, cy, cz))] = src->bounds(attr, lo, hi);
        }
    });
    bounds[attr] = std::move(b);
  }

  Layer make_layer(const TransferFunction& tf_in, float scale) {
    Layer l;
    l.source_tf = tf_in;
    fill_ranges(l.source_tf, *src);
    l.scale = scale;
    if (std::holds_alternative<ProjectedTF>(l.source_tf.kind)) {
      if (!incore)
        throw ArgumentError(
            "a projected TF is rendered from a precomputed classification, which needs an in-core volume", {}, "tf");
      auto rgba = std::make_shared<Volume<Rgba8>>(incore->volumes().grid());
      Volume<Label> labels(incore->volumes().grid());
      const CompiledTF c = compile_tf(l.source_tf, incore->volumes());
      mvtf::classify(c, incore->volumes(), labels.view(), rgba->view());
      l.rgba = std::move(rgba);
      l.tf = c;
      return l;
    }
    l.tf = compile_tf(l.source_tf);
    for (const auto& in : l.tf.inputs()) l.attrs.push_back(*src->find(in.attribute));
    l.test = visibility_test(l.source_tf, l.tf);
    l.voxel_test = incore && l.tf.inputs().size() >= 3;
    if (l.tf.inputs().size() == 1 && l.tf.inputs()[0].quantized) {
      const TfInput& in = l.tf.inputs()[0];
      l.bin = TableBins(in.range, in.bins);
      for (int b = 0; b < in.bins; ++b) {
        const float v = static_cast<float>(bin_center(in.range, in.bins, b));
        if (bin_of(v, in.range, in.bins) != b || l.bin(v) != b) {  // a bin too narrow for float: no table
          l.table.clear();
          break;
        }
        l.table.push_back(l.tf.sample(&v).rgba);
      }
    }
    if (!l.test.always)
      for (std::size_t a : l.attrs) ensure_bounds(a);
    return l;
  }

  bool layer_visible_in_cell(const Layer& l, std::int64_t cell, std::int64_t cx, std::int64_t cy,
                             std::int64_t cz) const {
    if (!(l.scale > 0)) return false;
    if (l.rgba) {
      Index3 lo, hi;
      footprint(cx, 0, lo[0], hi[0]);
      footprint(cy, 1, lo[1], hi[1]);
      footprint(cz, 2, lo[2], hi[2]);
      for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
        for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
          for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
            if ((*l.rgba)(x, y, z).a > 0) return true;
      return false;
    }
    if (l.test.always) return !l.voxel_test || voxel_visible_in_cell(l, cx, cy, cz);
    const auto& in = l.tf.inputs();
    int lo[kMaxTfInputs], hi[kMaxTfInputs];
    for (std::size_t k = 0; k < in.size(); ++k) {
      const Range r = bounds[l.attrs[k]][static_cast<std::size_t>(cell)];
      if (!(r.max >= r.min)) return false;  // no finite value in the footprint
      lo[k] = bin_of(r.min, in[k].range, in[k].bins);
      hi[k] = bin_of(r.max, in[k].range, in[k].bins);
    }
    bool any = false;
    for (const Term& t : l.test.terms) {
      bool ok = true;
      for (const auto& c : t.c1) ok = ok && c.any(lo[c.input], hi[c.input]);
      for (const auto& c : t.c2) ok = ok && c.any(lo[c.x], hi[c.x], lo[c.y], hi[c.y]);
      if (ok) {
        any = true;
        break;
      }
    }
    return any && (!l.voxel_test || voxel_visible_in_cell(l, cx, cy, cz));
  }

  // Whether any voxel of the cell's footprint is visible under the layer's TF (the
  // classifier's block path over the gathered footprint).
  bool voxel_visible_in_cell(const Layer& l, std::int64_t cx, std::int64_t cy, std::int64_t cz) const {
    Index3 lo, hi;
    footprint(cx, 0, lo[0], hi[0]);
    footprint(cy, 1, lo[1], hi[1]);
    footprint(cz, 2, lo[2], hi[2]);
    constexpr std::size_t kMax = (kCell + 2) * (kCell + 2) * (kCell + 2);  // the widest footprint
    const std::size_t n_in = l.attrs.size();
    thread_local std::vector<float> buf;
    buf.resize(n_in * kMax);
    std::size_t n = 0;
    for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
      for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
        for (std::int64_t x = lo[0]; x <= hi[0]; ++x, ++n) {
          const std::int64_t o = grid.offset(x, y, z);
          for (std::size_t k = 0; k < n_in; ++k) buf[k * kMax + n] = data[l.attrs[k]][o];
        }
    const float* values[kMaxTfInputs];
    for (std::size_t k = 0; k < n_in; ++k) values[k] = buf.data() + k * kMax;
    std::uint8_t visible[kMax];
    l.tf.evaluate(values, n, nullptr, nullptr, visible);
    for (std::size_t i = 0; i < n; ++i)
      if (visible[i]) return true;
    return false;
  }

  bool tags_visible_in_cell(std::int64_t cx, std::int64_t cy, std::int64_t cz) const {
    Index3 lo, hi;
    footprint(cx, 0, lo[0], hi[0]);
    footprint(cy, 1, lo[1], hi[1]);
    footprint(cz, 2, lo[2], hi[2]);
    const Label* d = tags->labels->voxels().data();
    const std::uint8_t* shown = tags->shown.data();
    const std::int64_t n = hi[0] - lo[0] + 1;
    for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
      for (std::int64_t y = lo[1]; y <= hi[1]; ++y) {
        const Label* row = d + grid.offset(lo[0], y, z);
        // Most rows are unlabelled: a vectorised OR rules them out before the table lookups.
        unsigned any = 0;
        for (std::int64_t x = 0; x < n; ++x) any |= row[x];
        if (!any) continue;
        for (std::int64_t x = 0; x < n; ++x)
          if (shown[row[x]]) return true;
      }
    return false;
  }

  Index3 all_cells_hi() const { return {cells[0] - 1, cells[1] - 1, cells[2] - 1}; }

  // Cells clo..chi (inclusive): fn(cx, cy, cz, c), parallel over z.
  template <class Fn>
  void for_cells(const Index3& clo, const Index3& chi, Fn fn) const {
    tbb::parallel_for(clo[2], chi[2] + 1, [&](std::int64_t cz) {
      for (std::int64_t cy = clo[1]; cy <= chi[1]; ++cy)
        for (std::int64_t cx = clo[0]; cx <= chi[0]; ++cx) fn(cx, cy, cz, cell_index(cx, cy, cz));
    });
  }

  // The cells marked in `only` (all if null).
  void scan_tag_cells(const Index3& clo, const Index3& chi, const std::uint8_t* only = nullptr) {
    for_cells(clo, chi, [&](std::int64_t cx, std::int64_t cy, std::int64_t cz, std::int64_t c) {
      const auto uc = static_cast<std::size_t>(c);
      if (only && !only[uc]) return;
      tag_cell[uc] = tags && tags_visible_in_cell(cx, cy, cz) ? 1 : 0;
      cell_visible[uc] = layer_cell[uc] | tag_cell[uc];
    });
  }

  // After set_tf / set_context (and at construction): every cell, every cache.
  void rebuild_cells() {
    invalidate_shading(true);
    const auto n = static_cast<std::size_t>(cells[0] * cells[1] * cells[2]);
    layer_cell.assign(n, 0);
    tag_cell.assign(n, 0);
    cell_visible.assign(n, 0);
    for_cells({0, 0, 0}, all_cells_hi(), [&](std::int64_t cx, std::int64_t cy, std::int64_t cz, std::int64_t c) {
      const bool vis = (tf && layer_visible_in_cell(*tf, c, cx, cy, cz)) ||
                       (ctx && layer_visible_in_cell(*ctx, c, cx, cy, cz));
      layer_cell[static_cast<std::size_t>(c)] = vis ? 1 : 0;
    });
    scan_tag_cells({0, 0, 0}, all_cells_hi());
    update_visible_box();
  }

  // After set_tags / clear_tags: the tag half of every cell; the pyramid stays.
  void rebuild_tag_cells() {
    invalidate_shading(false);
    scan_tag_cells({0, 0, 0}, all_cells_hi());
    update_visible_box();
  }

  // After update_tags with unchanged visibility per id: the cells marked in `dirty`, whose
  // footprints hold every changed voxel, and the shading caches' voxels in them.
  void update_tag_cells(const std::vector<std::uint8_t>& dirty) {
    scan_tag_cells({0, 0, 0}, all_cells_hi(), dirty.data());
    update_visible_box();
    std::lock_guard lock(mutex);
    if (!alpha_half) return;
    // Half voxel i samples level-0 voxels 2i and 2i + 1, which lie in cell i / 4 (as does
    // the sample, so its cell's visibility), and nothing else: the dirty cells' half voxels
    // are all that a changed voxel or cell can alter.
    // Patched in place: render() never runs concurrently with update_tags (the threading
    // rule), so no frame reads it meanwhile, and a copy of the whole half-resolution
    // volume per edit would cost more than the patch.
    Volume<float>& alpha = *alpha_half;
    const Grid& h = alpha.grid();
    for_half_cells(h, dirty, [&](const Index3& lo, const Index3& hi) { fill_alpha(alpha, lo, hi); });
    if (normals_half) {  // central differences: the dirty cells and their neighbours
      std::vector<std::uint8_t> grown(dirty.size(), 0);
      for_cells({0, 0, 0}, all_cells_hi(), [&](std::int64_t cx, std::int64_t cy, std::int64_t cz, std::int64_t c) {
        for (std::int64_t z = std::max<std::int64_t>(cz - 1, 0); z <= std::min(cz + 1, cells[2] - 1); ++z)
          for (std::int64_t y = std::max<std::int64_t>(cy - 1, 0); y <= std::min(cy + 1, cells[1] - 1); ++y)
            for (std::int64_t x = std::max<std::int64_t>(cx - 1, 0); x <= std::min(cx + 1, cells[0] - 1); ++x)
              if (dirty[static_cast<std::size_t>(cell_index(x, y, z))]) {
                grown[static_cast<std::size_t>(c)] = 1;
                return;
              }
      });
      auto n = std::make_shared<Normals>(*normals_half);
      for_half_cells(h, grown, [&](const Index3& lo, const Index3& hi) { fill_normals(*n, alpha, lo, hi); });
      normals_half = n;
    }
    // A sweep's slices before the first changed one (in its order) are unchanged.
    Index3 first{h.dims[0], h.dims[1], h.dims[2]}, last{-1, -1, -1};
    for (std::int64_t cz = 0; cz < cells[2]; ++cz)
      for (std::int64_t cy = 0; cy < cells[1]; ++cy)
        for (std::int64_t cx = 0; cx < cells[0]; ++cx)
          if (dirty[static_cast<std::size_t>(cell_index(cx, cy, cz))]) {
            const std::int64_t c3[3] = {cx, cy, cz};
            for (std::size_t a = 0; a < 3; ++a) {
              first[a] = std::min(first[a], c3[a] * (kCell / 2));
              last[a] = std::max(last[a], std::min(c3[a] * (kCell / 2) + kCell / 2 - 1, h.dims[a] - 1));
            }
          }
    for (Sweep& sw : sweeps) {
      const auto axis = static_cast<std::size_t>(sw.key / 2);
      sw.done = std::min(sw.done, sw.key % 2 ? first[axis] : h.dims[axis] - 1 - last[axis]);
    }
  }

  // fn(lo, hi) over the half voxels of each cell marked in `mask`, cells of one z in turn
  // and different z in parallel (the boxes never overlap).
  template <class Fn>
  void for_half_cells(const Grid& h, const std::vector<std::uint8_t>& mask, Fn fn) const {
    for_cells({0, 0, 0}, all_cells_hi(), [&](std::int64_t cx, std::int64_t cy, std::int64_t cz, std::int64_t c) {
      if (!mask[static_cast<std::size_t>(c)]) return;
      const std::int64_t c3[3] = {cx, cy, cz};
      Index3 lo, hi;
      for (std::size_t a = 0; a < 3; ++a) {
        lo[a] = c3[a] * (kCell / 2);
        hi[a] = std::min(lo[a] + kCell / 2 - 1, h.dims[a] - 1);
      }
      fn(lo, hi);
    });
  }

  void update_visible_box() {
    std::int64_t lo[3] = {cells[0], cells[1], cells[2]}, hi[3] = {-1, -1, -1};
    for (std::int64_t cz = 0; cz < cells[2]; ++cz)
      for (std::int64_t cy = 0; cy < cells[1]; ++cy)
        for (std::int64_t cx = 0; cx < cells[0]; ++cx)
          if (cell_visible[static_cast<std::size_t>(cell_index(cx, cy, cz))]) {
            const std::int64_t c3[3] = {cx, cy, cz};
            for (int a = 0; a < 3; ++a) {
              lo[a] = std::min(lo[a], c3[a]);
              hi[a] = std::max(hi[a], c3[a]);
            }
          }
    for (int a = 0; a < 3; ++a) {
      const auto ua = static_cast<std::size_t>(a);
      if (hi[a] < 0) {
        visible_lo = {0, 0, 0};
        visible_hi = {-1, -1, -1};
        return;
      }
      // Cell c holds the samples in [8c, 8c + 8); the outer cells reach the box faces.
      visible_lo[ua] = lo[a] == 0 ? -0.5 : static_cast<double>(lo[a] * kCell);
      visible_hi[ua] =
          hi[a] == cells[ua] - 1 ? static_cast<double>(grid.dims[ua]) - 0.5 : static_cast<double>((hi[a] + 1) * kCell);
    }
  }

  // ---- per-sample classification ----

  // Fetch(attrs, n, out): attribute values at the current sample.
  template <class Fetch>
  Rgba layer_rgba(const Layer& l, const TrilinearCell& cell, Fetch& fetch) const {
    Rgba c;
    if (l.rgba) {
      c = interpolate_rgba(cell, l.rgba->data());
    } else {
      float v[kMaxTfInputs];
      fetch(l.attrs.data(), l.attrs.size(), v);
      if (!l.table.empty()) {
        c = l.table[static_cast<std::size_t>(l.bin(v[0]))];
      } else {
        c = l.tf.sample(v).rgba;
      }
    }
    c.a = std::min(c.a * l.scale, 1.0f);
    return c;
  }

  Rgba tag_rgba(const TrilinearCell& cell) const {
    // §4.5: the largest visible tag of the 8 neighbours -> 1, others -> 0, trilinear, > 0.5.
    const Label* d = tags->labels->voxels().data();
    const auto off = cell.corners();
    Label lab[8];
    Label top = 0;
    for (int i = 0; i < 8; ++i) {
      const Label t = d[off[static_cast<std::size_t>(i)]];
      lab[i] = tags->color[t].a > 0 ? t : Label{0};
      top = std::max(top, lab[i]);
    }
    if (top == 0) return {};
    const auto w = cell.weights();
    float s = 0;
    for (int i = 0; i < 8; ++i)
      if (lab[i] == top) s += w[static_cast<std::size_t>(i)];
    return s > 0.5f ? tags->color[top] : Rgba{};
  }

  template <class Fetch>
  Rgba classify(const TrilinearCell& cell, Fetch& fetch) const {
    // The sample's 8 voxels lie in the footprint of its base voxel's cell: where that cell
    // holds no shown tag (tag_cell), tag_rgba would find none, and the level-0 label
    // reads (cache misses over the whole label volume) are skipped.
    if (tags && tag_cell[static_cast<std::size_t>(cell_index(cell.ix / kCell, cell.iy / kCell, cell.iz / kCell))]) {
      const Rgba t = tag_rgba(cell);
      if (t.a > 0) return t;
    }
    if (tf) {
      const Rgba c = layer_rgba(*tf, cell, fetch);
      if (c.a > 0 || !ctx) return c;
    }
    if (ctx) return layer_rgba(*ctx, cell, fetch);
    return {};
  }

  // Fetchers: in-core reads the volumes directly (inlined, no virtual call); any other
  // source goes through SampleSource::sample and records the level it answered from.
  struct InCoreFetch {
    const float* const* data;  // per source attribute, at the cell's level
    const TrilinearCell* cell;
    void operator()(const std::size_t* attrs, std::size_t n, float* out) const {
      for (std::size_t k = 0; k < n; ++k) out[k] = cell->interpolate(data[attrs[k]]);
    }
  };

  // In-core pyramid for coarse progressive frames: level l averages 2^l-voxel blocks, its
  // voxel i centred at 2^l i + (2^l - 1) / 2 in level-0 index coordinates. Built lazily
  // per level (under `mutex`), for the attributes the TF and context read.
  struct Level {
    Grid grid;
    std::vector<std::shared_ptr<Volume<float>>> volumes;  // per source attribute (null: unused)
    std::vector<const float*> data;
  };
  mutable std::vector<std::shared_ptr<const Level>> levels;

  std::shared_ptr<const Level> level(int l) const {
    if (levels.size() < static_cast<std::size_t>(l) + 1) levels.resize(static_cast<std::size_t>(l) + 1);
    auto& slot = levels[static_cast<std::size_t>(l)];
    if (slot) return slot;
    auto lv = std::make_shared<Level>();
    const std::int64_t f = std::int64_t{1} << l;
    for (int a = 0; a < 3; ++a)
      lv->grid.dims[static_cast<std::size_t>(a)] = (grid.dims[static_cast<std::size_t>(a)] + f - 1) / f;
    lv->volumes.resize(data.size());
    lv->data.assign(data.size(), nullptr);
    std::vector<std::size_t> used;
    for (const auto* layer : {tf ? &*tf : nullptr, ctx ? &*ctx : nullptr})
      if (layer)
        for (std::size_t a : layer->attrs) used.push_back(a);
    for (std::size_t a : used) {
      if (lv->volumes[a]) continue;
      auto v = std::make_shared<Volume<float>>(lv->grid);
      const Grid& g = grid;
      const float* src0 = data[a];
      tbb::parallel_for(std::int64_t{0}, lv->grid.dims[2], [&](std::int64_t k) {
        for (std::int64_t j = 0; j < lv->grid.dims[1]; ++j)
          for (std::int64_t i = 0; i < lv->grid.dims[0]; ++i) {
            double sum = 0;
            std::int64_t n = 0;
            for (std::int64_t z = k * f; z < std::min((k + 1) * f, g.dims[2]); ++z)
              for (std::int64_t y = j * f; y < std::min((j + 1) * f, g.dims[1]); ++y)
                for (std::int64_t x = i * f; x < std::min((i + 1) * f, g.dims[0]); ++x, ++n)
                  sum += src0[g.offset(x, y, z)];
            (*v)(i, j, k) = static_cast<float>(sum / static_cast<double>(n));
          }
      });
      lv->data[a] = v->data();
      lv->volumes[a] = std::move(v);
    }
    slot = lv;
    return lv;
  }
  struct SourceFetch {
    const SampleSource* src;
    Point3f p;
    int level = 0;
    ReadTally* tally;
    void operator()(const std::size_t* attrs, std::size_t n, float* out) const {
      tally->add(level, src->sample(p, level, attrs, n, out));
    }
  };

  Rgba sample_at(const Point3f& p, int level) const {
    const TrilinearCell cell(p, grid.dims);
    if (incore) {
      InCoreFetch f{data.data(), &cell};
      return classify(cell, f);
    }
    ReadTally unused;
    SourceFetch f{src, p, level, &unused};
    return classify(cell, f);
  }

  // ---- shading volumes ----

  // Half voxels lo..hi of `vol` (inclusive).
  void fill_alpha(Volume<float>& vol, const Index3& lo, const Index3& hi) const {
    tbb::parallel_for(lo[2], hi[2] + 1, [&](std::int64_t k) {
      for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
        for (std::int64_t i = lo[0]; i <= hi[0]; ++i) {
          const Point3f p{std::min(2 * i + 0.5f, static_cast<float>(grid.dims[0] - 1)),
                          std::min(2 * j + 0.5f, static_cast<float>(grid.dims[1] - 1)),
                          std::min(2 * k + 0.5f, static_cast<float>(grid.dims[2] - 1))};
          const bool vis =
              cell_visible[static_cast<std::size_t>(cell_index(cell_of(p[0], 0), cell_of(p[1], 1), cell_of(p[2], 2)))];
          vol(i, j, k) = vis ? sample_at(p, 0).a : 0.0f;
        }
    });
  }

  std::shared_ptr<const Volume<float>> opacity_half() const {
    if (alpha_half) return alpha_half;
    Grid h;
    for (int a = 0; a < 3; ++a) h.dims[static_cast<std::size_t>(a)] = (grid.dims[static_cast<std::size_t>(a)] + 1) / 2;
    auto vol = std::make_shared<Volume<float>>(h, 0.0f);
    fill_alpha(*vol, {0, 0, 0}, {h.dims[0] - 1, h.dims[1] - 1, h.dims[2] - 1});
    alpha_half = vol;
    return vol;
  }

  // Half voxels lo..hi of `n` from `alpha`.
  void fill_normals(Normals& n, const Volume<float>& alpha, const Index3& lo, const Index3& hi) const {
    const Grid& h = alpha.grid();
    const Eigen::Matrix3d to_world = w2i.transpose();  // gradients transform by W2I^T
    tbb::parallel_for(lo[2], hi[2] + 1, [&](std::int64_t k) {
      for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
        for (std::int64_t i = lo[0]; i <= hi[0]; ++i) {
          auto at = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
            return alpha(std::clamp<std::int64_t>(x, 0, h.dims[0] - 1), std::clamp<std::int64_t>(y, 0, h.dims[1] - 1),
                         std::clamp<std::int64_t>(z, 0, h.dims[2] - 1));
          };
          const Eigen::Vector3d g(at(i + 1, j, k) - at(i - 1, j, k), at(i, j + 1, k) - at(i, j - 1, k),
                                  at(i, j, k + 1) - at(i, j, k - 1));
          const Eigen::Vector3d gw = to_world * g;
          n.g[static_cast<std::size_t>(h.offset(i, j, k))] =
              Float4{static_cast<float>(gw.x()), static_cast<float>(gw.y()), static_cast<float>(gw.z()), 0.0f};
        }
    });
  }

  std::shared_ptr<const Normals> normals() const {
    if (normals_half) return normals_half;
    const auto alpha = opacity_half();
    const Grid& h = alpha->grid();
    auto n = std::make_shared<Normals>();
    n->dims = h.dims;
    n->g.resize(static_cast<std::size_t>(h.voxel_count()));
    fill_normals(*n, *alpha, {0, 0, 0}, {h.dims[0] - 1, h.dims[1] - 1, h.dims[2] - 1});
    normals_half = n;
    return n;
  }

  // DOS propagation along `axis`, from the eye's side (`forward`: the view ray runs
  // towards +axis, so the eye is at the low end and the sweep starts there).
  // Clipped-away material casts no occlusion, so cut faces are lit like surfaces.
  std::shared_ptr<const Volume<float>> occlusion(int axis, bool forward, float spread,
                                                 const std::optional<std::array<double, 4>>& clip) const {
    const int key = axis * 2 + (forward ? 1 : 0);
    for (auto& s : sweeps)
      if (s.key == key && s.spread == spread && s.clip == clip) {
        sweep(s, *opacity_half());
        return s.occlusion;
      }
    const auto alpha = opacity_half();
    Sweep s{key, spread, clip, std::make_shared<Volume<float>>(alpha->grid(), 0.0f), 0};
    sweep(s, *alpha);
    if (sweeps.size() >= 6) sweeps.erase(sweeps.begin());
    sweeps.push_back(s);
    return s.occlusion;
  }

  // Runs sweep `sw` from step sw.done on: the occlusion entering that slice is already in
  // sw.occlusion (all zeros for a new sweep), so a resumed sweep equals a fresh one.
  void sweep(Sweep& sw, const Volume<float>& alpha) const {
    const int axis = sw.key / 2;
    const bool forward = sw.key % 2 != 0;
    const auto& clip = sw.clip;
    const Grid& h = alpha.grid();
    Volume<float>& occ = *sw.occlusion;
    const int u_axis = (axis + 1) % 3, v_axis = (axis + 2) % 3;
    const std::int64_t nu = h.dims[static_cast<std::size_t>(u_axis)], nv = h.dims[static_cast<std::size_t>(v_axis)],
                       n = h.dims[static_cast<std::size_t>(axis)];
    const double thickness = 2 * grid.spacing[static_cast<std::size_t>(axis)] / min_spacing;
    if (sw.done >= n) return;
    const float w = std::clamp(sw.spread / 2, 0.0f, 0.49f);
    auto at = [&](std::int64_t s, std::int64_t u, std::int64_t v) {
      Index3 ijk;
      ijk[static_cast<std::size_t>(axis)] = s;
      ijk[static_cast<std::size_t>(u_axis)] = u;
      ijk[static_cast<std::size_t>(v_axis)] = v;
      return h.offset(ijk[0], ijk[1], ijk[2]);
    };
    std::vector<float> buf(static_cast<std::size_t>(nu * nv), 0.0f), tmp(buf.size());
    // The slab correction tabulated, as the frames' full segments use it: a pow per half
    // voxel was most of the sweep that every tag edit resumes.
    const OpacityCorrection correct(thickness);
    {
      const std::int64_t s = forward ? sw.done : n - 1 - sw.done;
      for (std::int64_t v = 0; v < nv; ++v)
        for (std::int64_t u = 0; u < nu; ++u) buf[static_cast<std::size_t>(u + nu * v)] = occ[at(s, u, v)];
    }
    for (std::int64_t step = sw.done; step < n; ++step) {
      const std::int64_t s = forward ? step : n - 1 - step;
      // O reaching slice s from the slices in front of it.
      for (std::int64_t v = 0; v < nv; ++v)
        for (std::int64_t u = 0; u < nu; ++u) occ[at(s, u, v)] = buf[static_cast<std::size_t>(u + nu * v)];
      for (std::int64_t v = 0; v < nv; ++v)
        for (std::int64_t u = 0; u < nu; ++u) {
          float& o = buf[static_cast<std::size_t>(u + nu * v)];
          float a = correct(alpha[at(s, u, v)]);
          if (clip && a > 0) {
            Vec3 ijk{};
            ijk[static_cast<std::size_t>(axis)] = 2.0 * static_cast<double>(s) + 0.5;
            ijk[static_cast<std::size_t>(u_axis)] = 2.0 * static_cast<double>(u) + 0.5;
            ijk[static_cast<std::size_t>(v_axis)] = 2.0 * static_cast<double>(v) + 0.5;
            const Vec3 w = grid.world(ijk);
            const auto& c = *clip;
            if (c[0] * w[0] + c[1] * w[1] + c[2] * w[2] + c[3] < 0) a = 0;
          }
          o = o + (1 - o) * a;
        }
      // Separable blur [w, 1-2w, w] with clamped edges: the cone's spread per slab.
      for (std::int64_t v = 0; v < nv; ++v)
        for (std::int64_t u = 0; u < nu; ++u) {
          const float* row = &buf[static_cast<std::size_t>(nu * v)];
          tmp[static_cast<std::size_t>(u + nu * v)] =
              (1 - 2 * w) * row[u] + w * (row[std::max<std::int64_t>(u - 1, 0)] + row[std::min(u + 1, nu - 1)]);
        }
      for (std::int64_t v = 0; v < nv; ++v)
        for (std::int64_t u = 0; u < nu; ++u) {
          auto T = [&](std::int64_t vv) { return tmp[static_cast<std::size_t>(u + nu * vv)]; };
          buf[static_cast<std::size_t>(u + nu * v)] =
              (1 - 2 * w) * T(v) + w * (T(std::max<std::int64_t>(v - 1, 0)) + T(std::min(v + 1, nv - 1)));
        }
    }
    sw.done = n;
  }
};

Renderer::Renderer(std::shared_ptr<const SampleSource> source)
    : source_(std::move(source)), impl_(std::make_unique<Impl>()) {
  if (!source_) throw ArgumentError("no render source", {}, "source");
  Impl& m = *impl_;
  m.src = source_.get();
  m.incore = dynamic_cast<const MultiVolumeSource*>(source_.get());
  if (m.incore)
    for (const auto& a : m.incore->volumes().attributes()) m.data.push_back(a.volume->data());
  m.grid = source_->grid();
  for (int a = 0; a < 3; ++a)
    if (m.grid.dims[static_cast<std::size_t>(a)] < 1) throw ArgumentError("render source grid is empty", {}, "grid");
  Eigen::Matrix3d i2w;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      i2w(r, c) = m.grid.direction[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)] *
                  m.grid.spacing[static_cast<std::size_t>(c)];
  m.w2i = i2w.inverse();
  m.w2i_offset = -m.w2i * Eigen::Vector3d(m.grid.origin[0], m.grid.origin[1], m.grid.origin[2]);
  m.min_spacing = std::min({m.grid.spacing[0], m.grid.spacing[1], m.grid.spacing[2]});
  for (int a = 0; a < 3; ++a)
    m.cells[static_cast<std::size_t>(a)] = (m.grid.dims[static_cast<std::size_t>(a)] + kCell - 1) / kCell;
  m.bounds.resize(source_->attribute_count());
  m.rebuild_cells();
}

Renderer::Renderer(std::shared_ptr<const MultiVolume> volumes)
    : Renderer(std::static_pointer_cast<const SampleSource>(std::make_shared<MultiVolumeSource>(std::move(volumes)))) {}

Renderer::~Renderer() = default;

void Renderer::set_tf(const TransferFunction& tf) {
  impl_->tf = impl_->make_layer(tf, 1.0f);
  impl_->rebuild_cells();
}
void Renderer::clear_tf() {
  impl_->tf.reset();
  impl_->rebuild_cells();
}

void Renderer::set_tags(std::shared_ptr<const LabelVolume> tags, float opacity, std::vector<Label> hidden) {
  if (!tags) throw ArgumentError("no tag volume", {}, "tags");
  if (tags->grid().dims != impl_->grid.dims)
    throw ArgumentError(
        "tag volume " + tags->grid().describe() + " does not match the volume " + impl_->grid.describe(), {}, "tags");
  if (!(opacity >= 0) || opacity > 1) throw ArgumentError("tag opacity must be in [0, 1]", {}, "opacity");
  impl_->tags = make_tags(std::move(tags), opacity, hidden);
  impl_->rebuild_tag_cells();
}
void Renderer::update_tags(const VoxelBox& changed, std::vector<Label> hidden) {
  update_tags(std::vector<VoxelBox>{changed}, std::move(hidden));
}
void Renderer::update_tags(const std::vector<VoxelBox>& changed, std::vector<Label> hidden) {
  Impl& m = *impl_;
  if (!m.tags) throw ArgumentError("no tags to update (set_tags first)", {}, "tags");
  Tags t = make_tags(m.tags->labels, m.tags->opacity, hidden);
  const bool same_visibility = t.shown == m.tags->shown;
  m.tags = std::move(t);
  if (!same_visibility) {  // a hidden id may be anywhere: rescan every cell
    m.rebuild_tag_cells();
    return;
  }
  // Cell c's footprint is voxels 8c - 1 .. 8c + 8 (Impl::footprint).
  std::vector<std::uint8_t> dirty(m.cell_visible.size(), 0);
  bool any = false;
  for (const VoxelBox& b : changed) {
    Index3 clo, chi;
    bool empty = false;
    for (std::size_t a = 0; a < 3; ++a) {
      const std::int64_t lo = std::max<std::int64_t>(b.lo[a], 0), hi = std::min(b.hi[a], m.grid.dims[a] - 1);
      empty = empty || lo > hi;
      clo[a] = std::max<std::int64_t>((lo - 1) / kCell, 0);
      chi[a] = std::min<std::int64_t>((hi + 1) / kCell, m.cells[a] - 1);
    }
    if (empty) continue;
    any = true;
    for (std::int64_t cz = clo[2]; cz <= chi[2]; ++cz)
      for (std::int64_t cy = clo[1]; cy <= chi[1]; ++cy)
        std::fill_n(dirty.begin() + m.cell_index(clo[0], cy, cz), chi[0] - clo[0] + 1, std::uint8_t{1});
  }
  if (any) m.update_tag_cells(dirty);
}
void Renderer::clear_tags() {
  impl_->tags.reset();
  impl_->rebuild_tag_cells();
}

void Renderer::set_context(const TransferFunction& tf, float opacity_scale) {
  if (!(opacity_scale >= 0)) throw ArgumentError("context opacity scale must be >= 0", {}, "opacity_scale");
  impl_->ctx = impl_->make_layer(tf, opacity_scale);
  impl_->rebuild_cells();
}
void Renderer::clear_context() {
  impl_->ctx.reset();
  impl_->rebuild_cells();
}

bool Renderer::has_tf() const { return impl_->tf.has_value(); }
bool Renderer::has_tags() const { return impl_->tags.has_value(); }
bool Renderer::has_context() const { return impl_->ctx.has_value(); }

Rgba Renderer::sample_rgba(const Point3f& p) const { return impl_->sample_at(p, 0); }

Rgba Renderer::voxel_rgba(const Index3& v) const {
  const Impl& m = *impl_;
  if (!m.grid.contains(v[0], v[1], v[2])) return {};
  if (m.tags) {
    const Rgba t = m.tags->color[m.tags->labels->voxels()(v[0], v[1], v[2])];
    if (t.a > 0) return t;
  }
  // At an integer point every trilinear weight but one is 0: the voxel's own values.
  // Tags are handled above, so classify with them off.
  const Point3f p{static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
  const TrilinearCell cell(p, m.grid.dims);
  auto fetch = [&](const std::size_t* attrs, std::size_t n, float* out) {
    if (m.incore) {
      const std::int64_t o = m.grid.offset(v[0], v[1], v[2]);
      for (std::size_t k = 0; k < n; ++k) out[k] = m.data[attrs[k]][o];
    } else {
      m.src->sample(p, 0, attrs, n, out);
    }
  };
  Rgba c;
  if (m.tf) {
    if (m.tf->rgba) {
      const Rgba8 q = (*m.tf->rgba)(v[0], v[1], v[2]);
      c = {q.r / 255.0f, q.g / 255.0f, q.b / 255.0f, std::min(q.a / 255.0f * m.tf->scale, 1.0f)};
    } else {
      c = m.layer_rgba(*m.tf, cell, fetch);
    }
    if (c.a > 0) return c;
  }
  if (m.ctx) return m.layer_rgba(*m.ctx, cell, fetch);
  return c;
}

namespace {

// How one stretch of a ray is sampled: the data level read, the step Δ there, its opacity
// correction and (table classifiers over a source) the layer's table with it applied.
struct LevelSampling {
  int level = 0;
  double step_world = 0;
  const OpacityCorrection* correct = nullptr;
  const Rgba* corrected = nullptr;
};

struct FrameContext {
  const Renderer::Impl* m;
  RayGenerator rays;
  double step_world;  // Δ
  OpacityCorrection correct;
  int level;
  float termination;
  bool skipping;
  const Renderer::Impl::Level* coarse = nullptr;  // in-core pyramid level for coarse frames
  // Footprint levels (see the file comment): stretch levels first_level + i, i < size.
  // One entry (level `level`, Δ, `correct`) for in-core and single-level sources.
  std::vector<LevelSampling> levels{};
  std::vector<std::unique_ptr<OpacityCorrection>> corrections{};  // the levels' other than `correct`
  int first_level = 0;
  bool perspective = false;
  double footprint_k = 0;  // pixel footprint per unit distance (perspective) or absolute
  double s_max = 1;        // the largest spacing
  // The footprint level at distance t (perspective) or of every ray (orthographic).
  int level_at(double t) const {
    const double fp = (perspective ? t * footprint_k : footprint_k) / s_max;
    const int last = first_level + static_cast<int>(levels.size()) - 1;
    if (!(fp >= 2)) return first_level;  // also NaN
    return static_cast<int>(std::clamp(std::floor(std::log2(fp)), static_cast<double>(first_level),
                                       static_cast<double>(last)));
  }
  // Perspective: where a ray's footprint reaches level l.
  double level_start(int l) const { return std::ldexp(s_max, l) / footprint_k; }
};

// The ray's start offset (see the file comment): a hash of the pixel (lowbias32), so a
// frame does not depend on the thread count or the tile order. In (0, 1].
inline double jitter(int x, int y) {
  std::uint32_t h = static_cast<std::uint32_t>(x) * 0x9E3779B1u ^ (static_cast<std::uint32_t>(y) + 0x632BE5ABu) * 0x85EBCA77u;
  h ^= h >> 16;
  h *= 0x7FEB352Du;
  h ^= h >> 15;
  h *= 0x846CA68Bu;
  h ^= h >> 16;
  return static_cast<double>((h >> 8) + 1) * (1.0 / 16777216.0);
}

// The samples of one ray over [t0, t1] (ray parameter, world units): segment 0 is
// [t0, t0 + h0] with h0 = jΔ (j the pixel's jitter), then `nfull` segments of length Δ,
// then the rest (length `rem`) if any; each sample sits at its segment's midpoint.
struct Lattice {
  double t0, t1, D, invD, h0, rem;
  std::int64_t nfull, total;
  Lattice(double t0_, double t1_, double D_, double j) : t0(t0_), t1(t1_), D(D_), invD(1 / D_) {
    const double L = t1 - t0;
    h0 = std::min(j * D, L);
    const double after = L - h0;
    nfull = static_cast<std::int64_t>(std::floor(after / D));
    rem = after - static_cast<double>(nfull) * D;
    total = 1 + nfull + (rem > 1e-9 * D ? 1 : 0);
  }
  [[gnu::always_inline]] double t_of(std::int64_t i) const {
    if (i == 0) return t0 + h0 / 2;
    if (i <= nfull) return t0 + h0 + (static_cast<double>(i) - 0.5) * D;
    return t1 - rem / 2;
  }
  bool partial(std::int64_t i) const { return i == 0 || i > nfull; }
  double length(std::int64_t i) const { return i == 0 ? h0 : i <= nfull ? D : rem; }
  // The first sample at or after t (up to rounding at t itself: the DDA asks this at
  // every cell face, where a sample exactly on the face may go to either cell; the cell
  // footprints are one voxel wider than the cells for this).
  [[gnu::always_inline]] std::int64_t first_at(double t) const {
    if (!(t > t0 + h0 / 2)) return 0;
    const double x = (t - t0 - h0) * invD + 0.5;  // t_of(i) >= t <=> i >= x, for 1 <= i <= nfull
    if (x <= static_cast<double>(nfull)) {
      const auto i = static_cast<std::int64_t>(x);
      return std::max<std::int64_t>(1, i + (static_cast<double>(i) < x ? 1 : 0));
    }
    return total > nfull + 1 && t <= t1 - rem / 2 ? nfull + 1 : total;  // the last, partial sample
  }
};

// Sample positions in continuous index space: the full segments from one base point and
// step in float (one multiply-add per axis), the two partial ones from t in double.
struct RayPoints {
  const Eigen::Vector3d* o;
  const Eigen::Vector3d* d;
  const Lattice* lat;
  float base[3], step[3];  // p_i = base + (i - ½) step for 1 <= i <= nfull
  RayPoints(const Eigen::Vector3d& o_, const Eigen::Vector3d& d_, const Lattice& l) : o(&o_), d(&d_), lat(&l) {
    for (int a = 0; a < 3; ++a) {
      base[a] = static_cast<float>(o_[a] + (l.t0 + l.h0) * d_[a]);
      step[a] = static_cast<float>(l.D * d_[a]);
    }
  }
  [[gnu::always_inline]] Point3f operator()(std::int64_t i) const {
    if (lat->partial(i)) {
      const Eigen::Vector3d p = *o + lat->t_of(i) * *d;
      return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
    }
    const float k = static_cast<float>(i) - 0.5f;
    return {base[0] + k * step[0], base[1] + k * step[1], base[2] + k * step[2]};
  }
};

// Classifiers: the straight colour and step-corrected opacity of the sample at p (false:
// invisible). `e` is the segment length in voxels of the smallest spacing, used for the
// partial segments (exact correction); full segments use the frame's correction.

// Any scene and source: the layers in precedence order (Impl::classify).
struct GenericClassifier {
  const Renderer::Impl* m;
  const FrameContext* f;
  [[gnu::always_inline]] bool operator()(const Point3f& p, const LevelSampling& ls, bool partial, double e, Rgba& c,
                                        ReadTally& tally) const {
    const TrilinearCell cell(p, m->grid.dims);
    if (f->coarse) {
      const float sc = static_cast<float>(1 << f->level), off = (sc - 1) / 2;
      const TrilinearCell lc({(p[0] - off) / sc, (p[1] - off) / sc, (p[2] - off) / sc}, f->coarse->grid.dims);
      Renderer::Impl::InCoreFetch fetch{f->coarse->data.data(), &lc};
      c = m->classify(cell, fetch);
    } else if (m->incore) {
      Renderer::Impl::InCoreFetch fetch{m->data.data(), &cell};
      c = m->classify(cell, fetch);
    } else {
      Renderer::Impl::SourceFetch fetch{m->src, p, ls.level, &tally};
      c = m->classify(cell, fetch);
    }
    if (!(c.a > 0)) return false;
    c.a = partial ? exact_correction(c.a, e) : (*ls.correct)(c.a);
    return true;
  }
};

// One in-core single-input layer with a bin table (the usual 1D TF, also a context
// alone): one trilinear fetch and one lookup in a table that already holds the frame's
// corrected opacity, the same values GenericClassifier computes. Coarse: reads the
// in-core pyramid's level.
template <bool Coarse>
struct TableClassifier {
  const float* data;
  TrilinearGrid grid;
  float inv, off;  // level l: p -> (p - off) / 2^l (inv = 2^-l, exact)
  TableBins bin;
  const Rgba* straight;   // the layer's colour and scaled opacity per bin
  const Rgba* corrected;  // the same with the frame's corrected opacity
  [[gnu::always_inline]] bool operator()(const Point3f& p, const LevelSampling&, bool partial, double e, Rgba& c,
                                        ReadTally&) const {
    const float v = Coarse ? grid(data, Point3f{(p[0] - off) * inv, (p[1] - off) * inv, (p[2] - off) * inv})
                           : grid(data, p);
    const auto b = static_cast<std::size_t>(bin(v));
    if (!partial) {
      c = corrected[b];
      return c.a > 0;
    }
    c = straight[b];
    if (!(c.a > 0)) return false;
    c.a = exact_correction(c.a, e);
    return true;
  }
};

// The same table path over any other source (a store), batched: the values of up to kRun
// samples of a stretch in one SampleSource::sample_run (one virtual call, and the store
// looks up each brick once), then per sample the table holding the stretch level's
// corrected opacity; the values GenericClassifier computes. A ray that turns opaque has
// read at most kRun - 1 samples too many.
struct SourceTableClassifier {
  static constexpr bool batched = true;
  static constexpr std::int64_t kRun = 16;
  const SampleSource* src;
  std::size_t attr;
  TableBins bin;
  const Rgba* straight;
  void fetch(const Point3f* p, std::int64_t n, const LevelSampling& ls, float* v, ReadTally& tally) const {
    tally.used = std::max(tally.used,
                          src->sample_run(p, static_cast<std::size_t>(n), ls.level, attr, v, tally.coarser));
  }
  [[gnu::always_inline]] bool color(float v, const LevelSampling& ls, bool partial, double e, Rgba& c) const {
    const auto b = static_cast<std::size_t>(bin(v));
    if (!partial) {
      c = ls.corrected[b];
      return c.a > 0;
    }
    c = straight[b];
    if (!(c.a > 0)) return false;
    c.a = exact_correction(c.a, e);
    return true;
  }
};

template <class Classifier>
constexpr bool batched_v = requires { Classifier::batched; };

// Shaders: darken or light the sample's straight colour.
struct NoShade {
  void operator()(const Point3f&, Rgba&) const {}
};

// Half-resolution volumes: voxel i of the half grid is centred at 2i + ½.
[[gnu::always_inline]] inline Point3f to_half(const Point3f& p) {
  return {(p[0] - 0.5f) * 0.5f, (p[1] - 0.5f) * 0.5f, (p[2] - 0.5f) * 0.5f};
}

struct OcclusionShade {
  const float* occ;
  TrilinearGrid grid;
  float strength;
  [[gnu::always_inline]] void operator()(const Point3f& p, Rgba& c) const {
    const float shade = 1 - strength * grid(occ, to_half(p));
    c.r *= shade;
    c.g *= shade;
    c.b *= shade;
  }
};

// Blinn-Phong headlight (the half vector is the view direction): the world-space opacity
// gradient interpolated from the interleaved half-resolution normals, the specular power
// from a table over n·l.
struct PhongShade {
  static constexpr int kSpec = 1024;
  const Float4* n;
  TrilinearGrid grid;
  PhongParams phong;
  const float* spec;  // specular · x^shininess at x = i / kSpec, i <= kSpec (+ a copy of the last)
  float dir[3] = {0, 0, 0};  // the ray's world direction (unit)
  [[gnu::always_inline]] void operator()(const Point3f& p, Rgba& c) const {
    const auto g = grid.interpolate4(n, to_half(p));
    const float gn2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
    float shade = phong.ambient + phong.diffuse, s = 0;
    if (gn2 > 1e-12f) {
      const float ndl = std::min(1.0f, std::abs(g[0] * dir[0] + g[1] * dir[1] + g[2] * dir[2]) / std::sqrt(gn2));
      shade = phong.ambient + phong.diffuse * ndl;
      const float x = ndl * kSpec;
      const auto i = static_cast<std::size_t>(static_cast<std::int32_t>(x));  // <= kSpec: the table has kSpec + 2
      s = spec[i] + (x - static_cast<float>(i)) * (spec[i + 1] - spec[i]);
    }
    c.r = std::min(1.0f, c.r * shade + s);
    c.g = std::min(1.0f, c.g * shade + s);
    c.b = std::min(1.0f, c.b * shade + s);
  }
};

}  // namespace

Frame Renderer::render(const Camera& camera, const RenderSettings& s, const Progress& progress) const {
  Frame f;
  render_into(camera, s, f, progress);
  return f;
}

namespace {
inline std::uint8_t to_u8(float v) {
  if (!(v > 0)) return 0;
  return v >= 1 ? 255 : static_cast<std::uint8_t>(v * 255.0f + 0.5f);
}
}  // namespace

void Renderer::render_into(const Camera& camera, const RenderSettings& s, Frame& out, const Progress& progress) const {
  if (s.width < 1 || s.height < 1 || s.width > 16384 || s.height > 16384)
    throw ArgumentError("image size must be 1..16384 per side", {}, "size");
  if (!(s.step > 0) || !std::isfinite(s.step)) throw ArgumentError("step must be positive", {}, "step");
  if (s.coarse_level < 0 || s.coarse_level > 8) throw ArgumentError("coarse level must be 0..8", {}, "coarse_level");
  if (!(s.termination > 0 && s.termination <= 1))
    throw ArgumentError("termination must be in (0, 1]", {}, "termination");
  const Impl& m = *impl_;
  const int lw = std::max(1, s.width >> s.coarse_level), lh = std::max(1, s.height >> s.coarse_level);
  const double step_vox = s.step * static_cast<double>(1 << s.coarse_level);
  FrameContext f{&m,
                 RayGenerator(camera, lw, lh),
                 step_vox * m.min_spacing,
                 OpacityCorrection(step_vox),
                 m.incore ? s.coarse_level : std::min(s.coarse_level, m.src->level_count() - 1),
                 s.termination,
                 s.empty_space_skipping,
                 nullptr};
  f.levels.push_back({f.level, f.step_world, &f.correct, nullptr});
  if (!m.incore && m.src->level_count() > 1) {
    // Footprint levels from first_level (no finer than the frame's coarse level or than
    // the source serves) to the coarsest; Δ and its correction per level.
    const int last = m.src->level_count() - 1;
    f.first_level = f.level = std::clamp(std::max(s.coarse_level, m.src->finest_level()), 0, last);
    f.levels.clear();
    for (int l = f.first_level; l <= last; ++l) {
      const double vox = s.step * std::ldexp(1.0, l);
      const OpacityCorrection* c = &f.correct;
      if (vox != step_vox) {
        f.corrections.push_back(std::make_unique<OpacityCorrection>(vox));
        c = f.corrections.back().get();
      }
      f.levels.push_back({l, vox * m.min_spacing, c, nullptr});
    }
    f.perspective = camera.projection_kind == ProjectionKind::perspective;
    f.footprint_k = f.perspective ? 2 * std::tan(camera.fov_y * std::numbers::pi / 360) / lh : camera.ortho_height / lh;
    f.s_max = std::max({m.grid.spacing[0], m.grid.spacing[1], m.grid.spacing[2]});
  }

  std::shared_ptr<const Volume<float>> occ;
  std::shared_ptr<const Renderer::Impl::Normals> normals;
  std::shared_ptr<const Renderer::Impl::Level> coarse;
  if (m.incore && f.level > 0 && (m.tf || m.ctx)) {
    std::lock_guard lock(m.mutex);
    coarse = m.level(f.level);
    f.coarse = coarse.get();
  }
  const bool shaded = s.shading != Shading::none && (m.tf || m.ctx || m.tags);
  if (shaded) {
    std::lock_guard lock(m.mutex);
    if (s.shading == Shading::occlusion) {
      const Eigen::Vector3d d = m.w2i * camera.view_direction();
      int axis = 0;
      for (int a = 1; a < 3; ++a)
        if (std::abs(d[a]) > std::abs(d[axis])) axis = a;
      occ = m.occlusion(axis, d[axis] > 0, s.occlusion_spread, s.clip);
    } else {
      normals = m.normals();
    }
  }

  const bool direct = lw == s.width && lh == s.height;
  out.image.width = s.width;
  out.image.height = s.height;
  out.image.channels = 4;
  out.image.pixels.resize(static_cast<std::size_t>(s.width) * static_cast<std::size_t>(s.height) * 4);
  // Coarse frames: premultiplied colour and opacity of each low-resolution pixel, upsampled
  // at the end; full frames are written straight into the image.
  std::vector<std::array<float, 4>> img(direct ? 0 : static_cast<std::size_t>(lw) * static_cast<std::size_t>(lh));
  const int tiles_x = (lw + kTile - 1) / kTile, tiles_y = (lh + kTile - 1) / kTile;
  std::atomic<std::uint64_t> samples{0}, coarser{0};
  std::atomic<int> level_used{f.level};
  const Rgba bg = s.background;
  const float ba = std::clamp(bg.a, 0.0f, 1.0f);
  auto emit = [&](std::size_t o, const std::array<float, 4>& p) {
    const float a = p[3] + (1 - p[3]) * ba;
    std::uint8_t* px = &out.image.pixels[o * 4];
    if (!(a > 0)) {
      px[0] = px[1] = px[2] = px[3] = 0;
      return;
    }
    const float inv = 1 / a, w = (1 - p[3]) * ba;
    px[0] = to_u8((p[0] + w * bg.r) * inv);
    px[1] = to_u8((p[1] + w * bg.g) * inv);
    px[2] = to_u8((p[2] + w * bg.b) * inv);
    px[3] = to_u8(a);
  };

  // Traces the ray of pixel (x, y) with a classifier and a shader (see above).
  auto trace = [&](int x, int y, const auto& classify, auto shade, std::array<float, 4>& out, std::uint64_t& count,
                   ReadTally& tally) {
    out = {0, 0, 0, 0};
    const Ray wray = f.rays.pixel(x, y);
    const Eigen::Vector3d o = m.w2i * wray.origin + m.w2i_offset;
    const Eigen::Vector3d d = m.w2i * wray.direction;  // index units per world unit
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      const double lo = -0.5, hi = static_cast<double>(m.grid.dims[static_cast<std::size_t>(a)]) - 0.5;
      if (std::abs(d[a]) < 1e-300) {
        if (o[a] < lo || o[a] > hi) return;
        continue;
      }
      double ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    if (s.clip) {
      const auto& c = *s.clip;
      const Eigen::Vector3d n(c[0], c[1], c[2]);
      const double num = n.dot(wray.origin) + c[3], den = n.dot(wray.direction);
      if (std::abs(den) < 1e-300) {
        if (num < 0) return;
      } else if (den > 0) {
        t0 = std::max(t0, -num / den);
      } else {
        t1 = std::min(t1, -num / den);
      }
    }
    if (!(t1 > t0)) return;
    if constexpr (std::is_same_v<decltype(shade), PhongShade>) {
      const Eigen::Vector3d u = wray.direction.normalized();
      for (int a = 0; a < 3; ++a) shade.dir[a] = static_cast<float>(u[a]);
    }
    float C[3] = {0, 0, 0}, A = 0;
    // Samples [from, to] on a lattice of the stretch's Δ at its level; true when the ray is
    // opaque enough.
    auto march = [&](double from, double to, const LevelSampling& ls) {
      const Lattice lat(from, to, ls.step_world, jitter(x, y));
      const RayPoints at(o, d, lat);
      // Shades and composites a classified sample; true when the ray is opaque enough.
      auto blend = [&](const Point3f& p, Rgba& c) __attribute__((always_inline)) {
        shade(p, c);
        const float wgt = (1 - A) * c.a;
        C[0] += wgt * c.r;
        C[1] += wgt * c.g;
        C[2] += wgt * c.b;
        A += wgt;
        return A >= f.termination;
      };
      // Classifies and blends samples i .. iend - 1; true when the ray is opaque enough.
      auto composite_range = [&](std::int64_t i, std::int64_t iend) __attribute__((always_inline)) {
        using Classifier = std::decay_t<decltype(classify)>;
        if constexpr (batched_v<Classifier>) {
          Point3f p[Classifier::kRun];
          float v[Classifier::kRun];
          while (i < iend) {
            const std::int64_t n = std::min(iend - i, Classifier::kRun);
            for (std::int64_t k = 0; k < n; ++k) p[k] = at(i + k);
            classify.fetch(p, n, ls, v, tally);
            for (std::int64_t k = 0; k < n; ++k) {
              ++count;
              const bool partial = lat.partial(i + k);
              Rgba c;
              if (classify.color(v[k], ls, partial, partial ? lat.length(i + k) / m.min_spacing : 0.0, c) &&
                  blend(p[k], c))
                return true;
            }
            i += n;
          }
        } else {
          for (; i < iend; ++i) {
            const Point3f p = at(i);
            ++count;
            const bool partial = lat.partial(i);
            Rgba c;
            if (classify(p, ls, partial, partial ? lat.length(i) / m.min_spacing : 0.0, c, tally) && blend(p, c))
              return true;
          }
        }
        return false;
      };
      if (!f.skipping) {
        if (composite_range(0, lat.total)) return true;
      } else {
        // Only the box around the visible cells matters; then a 3D DDA (Amanatides & Woo)
        // walks the macro cells, sampling the visible ones and jumping over the others.
        double ts = from, te = to;
        for (int a = 0; a < 3; ++a) {
          if (std::abs(d[a]) < 1e-300) {
            if (o[a] < m.visible_lo[a] || o[a] > m.visible_hi[a]) ts = te;
            continue;
          }
          double ta = (m.visible_lo[a] - o[a]) / d[a], tb = (m.visible_hi[a] - o[a]) / d[a];
          if (ta > tb) std::swap(ta, tb);
          ts = std::max(ts, ta);
          te = std::min(te, tb);
        }
        if (te > ts) {
          std::int64_t cell[3], step[3];
          double tmax[3], tdelta[3];
          const Eigen::Vector3d ps = o + ts * d;
          for (int a = 0; a < 3; ++a) {
            const std::int64_t last_cell = m.cells[static_cast<std::size_t>(a)] - 1;
            cell[a] = m.cell_of(static_cast<float>(ps[a]), a);
            step[a] = d[a] > 0 ? 1 : -1;
            tmax[a] = tdelta[a] = std::numeric_limits<double>::infinity();
            if (d[a] > 0 && cell[a] < last_cell) {
              tmax[a] = (static_cast<double>((cell[a] + 1) * kCell) - o[a]) / d[a];
              tdelta[a] = kCell / d[a];
            } else if (d[a] < 0 && cell[a] > 0) {
              tmax[a] = (static_cast<double>(cell[a] * kCell) - o[a]) / d[a];
              tdelta[a] = -kCell / d[a];
            }
          }
          std::int64_t i = lat.first_at(ts);
          while (i < lat.total) {
            int axis = 0;
            if (tmax[1] < tmax[axis]) axis = 1;
            if (tmax[2] < tmax[axis]) axis = 2;
            const double texit = std::min(tmax[axis], te);
            const std::int64_t iend = lat.first_at(texit);
            const bool visible = m.cell_visible[static_cast<std::size_t>(m.cell_index(cell[0], cell[1], cell[2]))];
            if (visible && composite_range(i, iend)) return true;
            i = iend;
            if (texit >= te) break;
            cell[axis] += step[axis];
            const std::int64_t last_cell = m.cells[static_cast<std::size_t>(axis)] - 1;
            if (cell[axis] < 0 || cell[axis] > last_cell) break;
            const bool edge = step[axis] > 0 ? cell[axis] == last_cell : cell[axis] == 0;
            tmax[axis] = edge ? std::numeric_limits<double>::infinity() : tmax[axis] + tdelta[axis];
          }
        }
      }
      return false;
    };
    if (f.levels.size() == 1 || !f.perspective) {
      march(t0, t1, f.levels[static_cast<std::size_t>(f.level_at(0) - f.first_level)]);
    } else {
      // Stretch by stretch, finer to coarser with distance.
      const int last = f.first_level + static_cast<int>(f.levels.size()) - 1;
      double ta = t0;
      for (int l = f.level_at(t0); ta < t1; ++l) {
        const double tb = l < last ? std::min(t1, f.level_start(l + 1)) : t1;
        if (tb > ta && march(ta, tb, f.levels[static_cast<std::size_t>(l - f.first_level)])) break;
        ta = std::max(ta, tb);
      }
    }
    out = {C[0], C[1], C[2], A};
  };

  auto run = [&](const auto& classify, const auto& shade) {
    parallel_for_slices(static_cast<std::int64_t>(tiles_x) * tiles_y, progress, "render", [&](std::int64_t tile) {
      if (progress.cancelled()) return;
      const int tx = static_cast<int>(tile % tiles_x), ty = static_cast<int>(tile / tiles_x);
      std::uint64_t count = 0;
      ReadTally tally;
      tally.used = f.level;
      std::array<float, 4> px;
      for (int y = ty * kTile; y < std::min(lh, (ty + 1) * kTile); ++y)
        for (int x = tx * kTile; x < std::min(lw, (tx + 1) * kTile); ++x) {
          trace(x, y, classify, shade, px, count, tally);
          const std::size_t o =
              static_cast<std::size_t>(y) * static_cast<std::size_t>(lw) + static_cast<std::size_t>(x);
          if (direct)
            emit(o, px);
          else
            img[o] = px;
        }
      samples += count;
      coarser += tally.coarser;
      int prev = level_used.load();
      while (tally.used > prev && !level_used.compare_exchange_weak(prev, tally.used)) {
      }
    });
  };
  std::vector<float> spec;
  auto with_shader = [&](const auto& classify) {
    if (occ) {
      run(classify, OcclusionShade{occ->data(), TrilinearGrid(occ->grid().dims),
                                   std::clamp(s.occlusion_strength, 0.0f, 1.0f)});
    } else if (normals) {
      spec.resize(PhongShade::kSpec + 2);
      for (int i = 0; i <= PhongShade::kSpec; ++i)
        spec[static_cast<std::size_t>(i)] =
            s.phong.specular * static_cast<float>(std::pow(static_cast<double>(i) / PhongShade::kSpec,
                                                           static_cast<double>(s.phong.shininess)));
      spec.back() = spec[PhongShade::kSpec];
      run(classify, PhongShade{normals->g.data(), TrilinearGrid(normals->dims), s.phong, spec.data()});
    } else {
      run(classify, NoShade{});
    }
  };
  // The table path: one in-core single-input layer with a bin table and nothing else.
  const Layer* only = m.tags ? nullptr : m.tf && !m.ctx ? &*m.tf : !m.tf && m.ctx ? &*m.ctx : nullptr;
  if (only && !only->rgba && !only->table.empty() && (m.incore || f.coarse)) {
    std::vector<Rgba> straight(only->table), corrected(only->table.size());
    for (std::size_t b = 0; b < straight.size(); ++b) {
      straight[b].a = std::min(straight[b].a * only->scale, 1.0f);
      corrected[b] = straight[b];
      if (corrected[b].a > 0) corrected[b].a = f.correct(corrected[b].a);
    }
    const std::size_t a = only->attrs[0];
    const float sc = static_cast<float>(1 << f.level);
    if (f.coarse)
      with_shader(TableClassifier<true>{f.coarse->data[a], TrilinearGrid(f.coarse->grid.dims), 1 / sc, (sc - 1) / 2,
                                        only->bin, straight.data(), corrected.data()});
    else
      with_shader(TableClassifier<false>{m.data[a], TrilinearGrid(m.grid.dims), 1, 0, only->bin, straight.data(),
                                         corrected.data()});
  } else if (only && !only->rgba && !only->table.empty()) {
    std::vector<Rgba> straight(only->table);
    for (Rgba& c : straight) c.a = std::min(c.a * only->scale, 1.0f);
    std::vector<std::vector<Rgba>> corrected(f.levels.size(), straight);
    for (std::size_t l = 0; l < f.levels.size(); ++l) {
      for (Rgba& c : corrected[l])
        if (c.a > 0) c.a = (*f.levels[l].correct)(c.a);
      f.levels[l].corrected = corrected[l].data();
    }
    with_shader(SourceTableClassifier{m.src, only->attrs[0], only->bin, straight.data()});
  } else {
    with_shader(GenericClassifier{&m, &f});
  }

  out.samples = samples.load();
  out.coarser_reads = coarser.load();
  out.level_used = level_used.load();
  if (!direct) {
    // Bilinear upsampling of the coarse frame (pixel centres aligned); the column
    // weights are the same for every row.
    const float sx = static_cast<float>(lw) / static_cast<float>(s.width),
                sy = static_cast<float>(lh) / static_cast<float>(s.height);
    std::vector<int> col0(static_cast<std::size_t>(s.width)), col1(col0.size());
    std::vector<float> colw(col0.size());
    for (int x = 0; x < s.width; ++x) {
      const float fx = std::clamp((static_cast<float>(x) + 0.5f) * sx - 0.5f, 0.0f, static_cast<float>(lw - 1));
      col0[static_cast<std::size_t>(x)] = static_cast<int>(fx);
      col1[static_cast<std::size_t>(x)] = std::min(col0[static_cast<std::size_t>(x)] + 1, lw - 1);
      colw[static_cast<std::size_t>(x)] = fx - static_cast<float>(col0[static_cast<std::size_t>(x)]);
    }
    tbb::parallel_for(0, s.height, [&](int y) {
      const float fy = std::clamp((static_cast<float>(y) + 0.5f) * sy - 0.5f, 0.0f, static_cast<float>(lh - 1));
      const int y0 = static_cast<int>(fy), y1 = std::min(y0 + 1, lh - 1);
      const float wy = fy - static_cast<float>(y0);
      const std::array<float, 4>* r0 = &img[static_cast<std::size_t>(y0) * static_cast<std::size_t>(lw)];
      const std::array<float, 4>* r1 = &img[static_cast<std::size_t>(y1) * static_cast<std::size_t>(lw)];
      for (int x = 0; x < s.width; ++x) {
        const auto ux = static_cast<std::size_t>(x);
        const auto x0 = static_cast<std::size_t>(col0[ux]), x1 = static_cast<std::size_t>(col1[ux]);
        const float wx = colw[ux];
        std::array<float, 4> v;
        for (std::size_t c = 0; c < 4; ++c) {
          const float top = r0[x0][c] + wx * (r0[x1][c] - r0[x0][c]);
          const float bottom = r1[x0][c] + wx * (r1[x1][c] - r1[x0][c]);
          v[c] = top + wy * (bottom - top);
        }
        emit(static_cast<std::size_t>(y) * static_cast<std::size_t>(s.width) + static_cast<std::size_t>(x), v);
      }
    });
  }
}

Frame render_frame(const Renderer& renderer, const Camera& camera, const RenderSettings& settings,
                   const Progress& progress) {
  return renderer.render(camera, settings, progress);
}

std::shared_ptr<CancelToken> LatestFrame::next(std::uint64_t seq) {
  std::lock_guard lock(mutex_);
  if (seq != 0 && seq < newest_) return std::make_shared<CancelToken>(true);
  auto token = std::make_shared<CancelToken>(false);
  if (current_) current_->store(true);
  current_ = token;
  newest_ = std::max(newest_, seq);
  return token;
}

}  // namespace mvtf::render
