// Slice selections (§4.3.1): lasso by polygon fill (imgproc/polygon), brush stamping, and
// the magic wand — the seeded diffusion of eq. 4.3,
//
//   ∂S/∂t = div(g(|∇V|) ∇S),   g(s) = v exp(-s²/K²),
//   S(p) += h Σ_{q ∈ N8(p)} g(|V(q) - V(p)| / |q - p|) (S(q) - S(p)),   h = 1/(n+1) = 1/9,
//
// with the seed pixels held at 1 (sources), so S stays in [0, 1] (h Σ g <= 8/9 keeps the
// explicit step monotone) and the selection is the region S > threshold.
//
// The image is fixed, so the conductivities are computed once, prescaled by h: the 4 a
// pixel owns (its edges E, S, SE, SW; the others it needs are its neighbours': W = E of
// x-1, N = S of y-1, NW = SE of (x-1, y-1), NE = SW of (x+1, y-1)) and D = 1 - h Σ_8 g, so a
// step is S' = D S + Σ_q h g S(q), 9 multiply-adds per pixel. Arrays carry a 1-pixel
// border of zero conductivity (no flux off the slice), so the stencil runs without
// branches. The steps are blocked in time over bands of rows (each band runs 8 steps on a
// cached copy of itself plus a shrinking halo), the bands in parallel:
//
//          NW   N   NE
//           \   |   /
//        W -- (x,y) -- E          S can only be non-zero within Chebyshev distance t of
//           /   |   \             a seed after t steps, so step t updates only the seed
//          SW   S   SE            box grown by t + 1 (and the arrays cover box ± T).
#include "mvtf/sampling/selection.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#if defined(__x86_64__) || defined(__i386__)
#include <xmmintrin.h>
#endif

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

#include "mvtf/core/error.hpp"

namespace mvtf {

SelectionMode parse_selection_mode(std::string_view name) {
  std::string s(name);
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (s == "new" || s == "replace") return SelectionMode::replace;
  if (s == "add") return SelectionMode::add;
  if (s == "remove") return SelectionMode::remove;
  throw ArgumentError("unknown mode '" + std::string(name) + "' (new, add, remove)", {}, "mode");
}

std::string_view selection_mode_name(SelectionMode m) {
  switch (m) {
    case SelectionMode::replace: return "new";
    case SelectionMode::add: return "add";
    case SelectionMode::remove: return "remove";
  }
  return "new";
}

void combine_selection(Image<std::uint8_t>& target, const Image<std::uint8_t>& region, SelectionMode mode) {
  if (target.pixels.empty() && mode != SelectionMode::remove) target = Image<std::uint8_t>(region.width, region.height);
  if (target.width != region.width || target.height != region.height)
    throw ArgumentError("selection is " + std::to_string(target.width) + "x" + std::to_string(target.height) +
                            ", region " + std::to_string(region.width) + "x" + std::to_string(region.height),
                        {}, "region");
  for (std::size_t i = 0; i < target.pixels.size(); ++i) {
    const bool t = target.pixels[i] != 0, r = region.pixels[i] != 0;
    target.pixels[i] = mode == SelectionMode::replace ? r : mode == SelectionMode::add ? (t || r) : (t && !r);
  }
}

Image<std::uint8_t> lasso_selection(const std::vector<imgproc::Point2>& polygon, int width, int height) {
  if (polygon.size() < 3) throw ArgumentError("a lasso needs at least three points", {}, "lasso");
  if (width <= 0 || height <= 0) throw ArgumentError("slice has no pixels", {}, "lasso");
  Image<std::uint8_t> m = imgproc::fill_polygon(polygon, width, height);
  // Centres on the outline fall either way in the fill; the drawn outline is selected.
  std::vector<imgproc::Pixel> outline;
  for (const auto& p : polygon)
    outline.push_back({static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))});
  outline.push_back(outline.front());
  const Image<std::uint8_t> ring = brush_selection(outline, 0, width, height);
  for (std::size_t i = 0; i < m.pixels.size(); ++i) m.pixels[i] = m.pixels[i] || ring.pixels[i];
  return m;
}

namespace {

// Conductivities of the explicit step, prescaled by h: each pixel's own 4 edges (E, S,
// SE, SW; the other 4 are its neighbours') and D = 1 - h Σ_8 g, so that a step is
//   S'(p) = D(p) S(p) + Σ_q h g(p, q) S(q).
struct WandPlanes {
  int W = 0, H = 0;  // padded
  std::vector<float> e, so, se, sw, d;
};

// One row of the step, n pixels from s (rows W apart), planes at the same offset p. Built
// for AVX2 too (8 floats a vector instead of SSE's 4), chosen at load time where the CPU
// has it.
__attribute__((target_clones("arch=x86-64-v3", "default"))) void wand_row(const float* s, std::ptrdiff_t W, const WandPlanes& c, std::size_t p, float* __restrict out, int n) {
  const float* __restrict e = c.e.data() + p;
  const float* __restrict so = c.so.data() + p;
  const float* __restrict se = c.se.data() + p;
  const float* __restrict sw = c.sw.data() + p;
  const float* __restrict d = c.d.data() + p;
  const float* __restrict soa = so - W;
  const float* __restrict sea = se - W;
  const float* __restrict swa = sw - W;
  const float* sa = s - W;
  const float* sb = s + W;
  // Three independent partial sums (this row, the row below, the row above) instead of one
  // chain of 9 dependent multiply-adds, which would bound the loop by their latency.
  for (int x = 0; x < n; ++x) {
    const float mid = d[x] * s[x] + e[x] * s[x + 1] + e[x - 1] * s[x - 1];
    const float below = so[x] * sb[x] + se[x] * sb[x + 1] + sw[x] * sb[x - 1];
    const float above = soa[x] * sa[x] + sea[x - 1] * sa[x - 1] + swa[x + 1] * sa[x + 1];
    out[x] = mid + (below + above);
  }
}

// Steps are blocked in time: each band of kBand rows runs kSteps steps on a private copy
// of itself plus kSteps rows of halo on each side (the halo shrinks by one row per step),
// so the planes a band reads stay in the core's cache for kSteps steps instead of
// streaming the whole slice through memory every step. Bands run in parallel.
constexpr int kBand = 64, kSteps = 8;

// The diffusion front is a band of values that shrink by about h per step (e^-200 after
// 100 steps), far below any threshold but denormal for most of the run, and denormal
// arithmetic is two orders of magnitude slower on x86. The steps run with denormals
// flushed to zero (MXCSR FTZ | DAZ), restored afterwards.
class FlushDenormals {
 public:
#if defined(__x86_64__) || defined(__i386__)
  FlushDenormals() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | 0x8040); }
  ~FlushDenormals() { _mm_setcsr(saved_); }

 private:
  unsigned saved_;
#endif
};

}  // namespace

Image<float> magic_wand_density(const Image<float>& image, Range value_range,
                                const std::vector<imgproc::Pixel>& stroke, const MagicWandParams& params) {
  if (!(params.K > 0)) throw ArgumentError("must be positive", {}, "K");
  if (!(params.v > 0 && params.v <= 9.0 / 8)) throw ArgumentError("must be in (0, 9/8] (stability)", {}, "v");
  if (params.iterations < 0) throw ArgumentError("must not be negative", {}, "iterations");
  if (stroke.empty()) throw ArgumentError("the stroke has no points", {}, "stroke");
  const int w = image.width, h = image.height;
  const Image<std::uint8_t> seeds = brush_selection(stroke, params.brush_radius, w, h);
  int sx0 = w, sx1 = -1, sy0 = h, sy1 = -1;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (seeds(x, y)) sx0 = std::min(sx0, x), sx1 = std::max(sx1, x), sy0 = std::min(sy0, y), sy1 = std::max(sy1, y);
  if (sx1 < 0) throw ArgumentError("the stroke lies off the slice", {}, "stroke");

  // Working window: the seeds' box grown by T, with a 1-pixel zero border.
  const int T = params.iterations;
  const int wx0 = std::max(0, sx0 - T), wx1 = std::min(w - 1, sx1 + T);
  const int wy0 = std::max(0, sy0 - T), wy1 = std::min(h - 1, sy1 + T);
  WandPlanes c;
  c.W = wx1 - wx0 + 3;
  c.H = wy1 - wy0 + 3;
  const int W = c.W, H = c.H;
  const auto at = [W](int x, int y) { return static_cast<std::size_t>(y) * W + x; };  // padded coords
  const std::size_t n = static_cast<std::size_t>(W) * H;
  for (auto* plane : {&c.e, &c.so, &c.se, &c.sw, &c.d}) plane->assign(n, 0.0f);
  std::vector<float> S(n, 0.0f);
  std::vector<std::vector<int>> seed_x(static_cast<std::size_t>(H));  // padded x of the seeds, per padded row
  const double scale = value_range.width() > 0 ? 255.0 / value_range.width() : 0.0;
  const double inv_k2 = 1.0 / (params.K * params.K);
  const double hh = 1.0 / 9.0;  // h = 1/(n+1), n = 8
  // In float (expf): the conductivities are stored as floats anyway.
  const float hv = static_cast<float>(hh * params.v);
  auto g = [&](float a, float b, double dist) {
    const double s = (static_cast<double>(b) - a) * scale / dist;
    return hv * std::exp(static_cast<float>(-s * s * inv_k2));
  };
  const double diag = std::sqrt(2.0);
  // Rows in parallel (each writes its own row of every plane and its own seed list).
  tbb::parallel_for(wy0, wy1 + 1, [&](int y) {
    for (int x = wx0; x <= wx1; ++x) {
      const std::size_t p = at(x - wx0 + 1, y - wy0 + 1);
      const float vp = image(x, y);
      if (x < wx1) c.e[p] = g(vp, image(x + 1, y), 1);
      if (y < wy1) {
        c.so[p] = g(vp, image(x, y + 1), 1);
        if (x < wx1) c.se[p] = g(vp, image(x + 1, y + 1), diag);
        if (x > wx0) c.sw[p] = g(vp, image(x - 1, y + 1), diag);
      }
      if (seeds(x, y)) {
        S[p] = 1.0f;
        seed_x[static_cast<std::size_t>(y - wy0 + 1)].push_back(x - wx0 + 1);
      }
    }
  });
  tbb::parallel_for(1, H - 1, [&](int y) {
    for (int x = 1; x < W - 1; ++x) {
      const std::size_t p = at(x, y);
      const float sum = c.e[p] + c.e[p - 1] + c.so[p] + c.so[p - W] + c.se[p] + c.se[p - W - 1] + c.sw[p] +
                        c.sw[p - W + 1];
      c.d[p] = 1.0f - sum;
    }
  });

  // Padded coordinates of the seed box; step t (0-based) updates the box grown by t + 1.
  const int bx0 = sx0 - wx0 + 1, bx1 = sx1 - wx0 + 1, by0 = sy0 - wy0 + 1, by1 = sy1 - wy0 + 1;
  // Each block of steps reads S and writes every row of the bands it updates into next;
  // rows outside the blocks' boxes keep their initial values (0 or a held seed) in both.
  std::vector<float> next = S;
  const int bands = (H - 2 + kBand - 1) / kBand;
  std::vector<std::vector<float>> scratch(static_cast<std::size_t>(2 * bands));
  for (int t0 = 0; t0 < T; t0 += kSteps) {
    const int steps = std::min(kSteps, T - t0);
    auto band = [&](int b) {
      const FlushDenormals ftz;
      const int ya = 1 + b * kBand, yb = std::min(H - 1, ya + kBand);  // rows [ya, yb) of the result
      const int la = std::max(0, ya - steps), lb = std::min(H, yb + steps);  // the copy, halo included
      const std::size_t off = at(0, la), len = static_cast<std::size_t>(lb - la) * W;
      std::vector<float>& cur = scratch[static_cast<std::size_t>(2 * b)];
      std::vector<float>& nxt = scratch[static_cast<std::size_t>(2 * b + 1)];
      cur.assign(S.begin() + static_cast<std::ptrdiff_t>(off), S.begin() + static_cast<std::ptrdiff_t>(off + len));
      nxt = cur;
      for (int j = 0; j < steps; ++j) {
        const int t = t0 + j;
        // The halo rows still valid after j steps (all of them at the slice's border rows,
        // which are constant).
        const int va = la == 0 ? 1 : la + j + 1, vb = lb == H ? H - 2 : lb - j - 2;
        const int x0 = std::max(1, bx0 - t - 1), x1 = std::min(W - 2, bx1 + t + 1);
        const int y0 = std::max({1, by0 - t - 1, va}), y1 = std::min({H - 2, by1 + t + 1, vb});
        for (int y = y0; y <= y1; ++y) {
          const std::size_t q = at(x0, y) - off;
          wand_row(cur.data() + q, W, c, at(x0, y), nxt.data() + q, x1 - x0 + 1);
          for (int sx : seed_x[static_cast<std::size_t>(y)]) nxt[at(sx, y) - off] = 1.0f;
        }
        // Rows outside this step's box are still 0 (or held seeds) in both buffers: the
        // box only grows, and both started as copies of S.
        cur.swap(nxt);
      }
      std::copy(cur.begin() + static_cast<std::ptrdiff_t>(at(0, ya) - off),
                cur.begin() + static_cast<std::ptrdiff_t>(at(0, yb) - off),
                next.begin() + static_cast<std::ptrdiff_t>(at(0, ya)));
    };
    const int ay0 = std::max(1, by0 - t0 - steps), ay1 = std::min(H - 2, by1 + t0 + steps);
    const int ax0 = std::max(1, bx0 - t0 - steps), ax1 = std::min(W - 2, bx1 + t0 + steps);
    const int b0 = (ay0 - 1) / kBand, b1 = (ay1 - 1) / kBand;
    if (b1 > b0 && static_cast<long>(ax1 - ax0 + 1) * (ay1 - ay0 + 1) * steps >= (1L << 18))
      tbb::parallel_for(b0, b1 + 1, band);
    else
      for (int b = b0; b <= b1; ++b) band(b);
    S.swap(next);
  }
  Image<float> out(w, h, 0.0f);
  out.spacing_x = image.spacing_x;
  out.spacing_y = image.spacing_y;
  for (int y = wy0; y <= wy1; ++y)
    for (int x = wx0; x <= wx1; ++x) out(x, y) = S[at(x - wx0 + 1, y - wy0 + 1)];
  return out;
}

Image<std::uint8_t> magic_wand(const Image<float>& image, Range value_range, const std::vector<imgproc::Pixel>& stroke,
                               const MagicWandParams& params) {
  const Image<float> d = magic_wand_density(image, value_range, stroke, params);
  Image<std::uint8_t> m(d.width, d.height);
  const float thr = static_cast<float>(params.threshold);
  for (std::size_t i = 0; i < d.pixels.size(); ++i) m.pixels[i] = d.pixels[i] > thr;
  return m;
}

}  // namespace mvtf
