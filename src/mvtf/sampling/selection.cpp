// Slice selections (§4.3.1): lasso by polygon fill (imgproc/polygon), brush stamping, and
// the magic wand — the seeded diffusion of eq. 4.3,
//
//   ∂S/∂t = div(g(|∇V|) ∇S),   g(s) = v exp(-s²/K²),
//   S(p) += h Σ_{q ∈ N8(p)} g(|V(q) - V(p)| / |q - p|) (S(q) - S(p)),   h = 1/(n+1) = 1/9,
//
// with the seed pixels held at 1 (sources), so S stays in [0, 1] (h Σ g <= 8/9 keeps the
// explicit step monotone) and the selection is the region S > threshold.
//
// The 4 conductivities a pixel owns (its edges E, S, SE, SW) are computed once; the
// others it needs are its neighbours' (W = E of x-1, N = S of y-1, NW = SE of (x-1, y-1),
// NE = SW of (x+1, y-1)). Arrays carry a 1-pixel border of zero conductivity (no flux off
// the slice), so the stencil runs without branches:
//
//          NW   N   NE
//           \   |   /
//        W -- (x,y) -- E          S can only be non-zero within Chebyshev distance t of
//           /   |   \             a seed after t steps, so step t updates only the seed
//          SW   S   SE            box grown by t + 1 (and the arrays cover box ± T).
#include "mvtf/sampling/selection.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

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

Image<std::uint8_t> brush_selection(const std::vector<imgproc::Pixel>& stroke, int radius, int width, int height) {
  if (radius < 0) throw ArgumentError("must not be negative", {}, "brush_radius");
  Image<std::uint8_t> m(width, height);
  const long r2 = static_cast<long>(radius) * radius;
  auto stamp = [&](double cx, double cy) {
    const long x0 = std::lround(cx), y0 = std::lround(cy);
    for (long y = std::max(0L, y0 - radius); y <= std::min<long>(height - 1, y0 + radius); ++y)
      for (long x = std::max(0L, x0 - radius); x <= std::min<long>(width - 1, x0 + radius); ++x)
        if ((x - x0) * (x - x0) + (y - y0) * (y - y0) <= r2) m(static_cast<int>(x), static_cast<int>(y)) = 1;
  };
  for (std::size_t i = 0; i < stroke.size(); ++i) {
    const imgproc::Pixel a = stroke[i], b = i + 1 < stroke.size() ? stroke[i + 1] : stroke[i];
    const int steps = std::max(1, 2 * std::max(std::abs(b.x - a.x), std::abs(b.y - a.y)));
    for (int s = 0; s <= steps; ++s) {
      const double t = static_cast<double>(s) / steps;
      stamp(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
    }
  }
  return m;
}

namespace {

// One row of the explicit step, n pixels from s (the current field, rows W apart); the
// conductivities e, so, se, sw are the pixels' own E, S, SE, SW edges (see the diagram).
void wand_row(const float* s, std::ptrdiff_t W, const float* e, const float* so, const float* se, const float* sw,
              float* __restrict out, int n, float hh) {
  const float* sa = s - W;
  const float* sb = s + W;
  const float* soa = so - W;
  const float* sea = se - W;
  const float* swa = sw - W;
  for (int x = 0; x < n; ++x) {
    const float c = s[x];
    const float flux = e[x] * (s[x + 1] - c) + e[x - 1] * (s[x - 1] - c) + so[x] * (sb[x] - c) + soa[x] * (sa[x] - c) +
                       se[x] * (sb[x + 1] - c) + sea[x - 1] * (sa[x - 1] - c) + sw[x] * (sb[x - 1] - c) +
                       swa[x + 1] * (sa[x + 1] - c);
    out[x] = c + hh * flux;
  }
}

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
  const int W = wx1 - wx0 + 3, H = wy1 - wy0 + 3;  // padded
  const auto at = [W](int x, int y) { return static_cast<std::size_t>(y) * W + x; };  // padded coords
  const std::size_t n = static_cast<std::size_t>(W) * H;
  std::vector<float> cE(n, 0.0f), cS(n, 0.0f), cSE(n, 0.0f), cSW(n, 0.0f);
  std::vector<float> S(n, 0.0f), next(n, 0.0f);
  std::vector<std::size_t> seed_at;  // padded offsets of the seeds, held at 1 after each step
  const double scale = value_range.width() > 0 ? 255.0 / value_range.width() : 0.0;
  const double inv_k2 = 1.0 / (params.K * params.K);
  auto g = [&](float a, float b, double dist) {
    const double s = (static_cast<double>(b) - a) * scale / dist;
    return static_cast<float>(params.v * std::exp(-s * s * inv_k2));
  };
  const double diag = std::sqrt(2.0);
  for (int y = wy0; y <= wy1; ++y)
    for (int x = wx0; x <= wx1; ++x) {
      const std::size_t p = at(x - wx0 + 1, y - wy0 + 1);
      const float vp = image(x, y);
      if (x < wx1) cE[p] = g(vp, image(x + 1, y), 1);
      if (y < wy1) {
        cS[p] = g(vp, image(x, y + 1), 1);
        if (x < wx1) cSE[p] = g(vp, image(x + 1, y + 1), diag);
        if (x > wx0) cSW[p] = g(vp, image(x - 1, y + 1), diag);
      }
      if (seeds(x, y)) {
        S[p] = next[p] = 1.0f;
        seed_at.push_back(p);
      }
    }

  const float hh = 1.0f / 9.0f;  // h = 1/(n+1), n = 8
  // Padded coordinates of the seed box.
  const int bx0 = sx0 - wx0 + 1, bx1 = sx1 - wx0 + 1, by0 = sy0 - wy0 + 1, by1 = sy1 - wy0 + 1;
  for (int t = 0; t < T; ++t) {
    const int x0 = std::max(1, bx0 - t - 1), x1 = std::min(W - 2, bx1 + t + 1);
    const int y0 = std::max(1, by0 - t - 1), y1 = std::min(H - 2, by1 + t + 1);
    auto rows = [&](const tbb::blocked_range<int>& r) {
      for (int y = r.begin(); y != r.end(); ++y) {
        const std::size_t p = at(x0, y);
        wand_row(&S[p], W, &cE[p], &cS[p], &cSE[p], &cSW[p], &next[p], x1 - x0 + 1, hh);
      }
    };
    if (static_cast<long>(x1 - x0 + 1) * (y1 - y0 + 1) >= 65536)
      tbb::parallel_for(tbb::blocked_range<int>(y0, y1 + 1, 16), rows);
    else
      rows(tbb::blocked_range<int>(y0, y1 + 1));
    for (std::size_t p : seed_at) next[p] = 1.0f;
    // The boxes only grow, so each buffer is rewritten over the whole box it is read
    // in next time, and is still 0 (or a held seed) outside it.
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
