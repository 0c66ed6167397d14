// GuideME evaluation against ground truth (§5.6 reports Dice of extracted features). The
// user's clicks are simulated by the seeded procedure documented in evaluate.hpp; the
// contour comes from Moore-neighbour tracing (Gonzalez & Woods, "Digital Image
// Processing", §11.1.1), which walks the boundary by scanning the 8 neighbours clockwise,
// starting just after the background pixel it came from:
//
//   NW N NE       scan order from the backtrack b: the next clockwise neighbours of c,
//   W  c  E       first foreground one = next contour pixel; its backtrack is the
//   SW S SE       neighbour scanned just before it.
//
// Tracing stops when it is about to repeat its first move (from the start pixel to the
// second contour pixel), which also handles start pixels the contour passes twice.
#include "mvtf/guideme/evaluate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "mvtf/core/error.hpp"
#include "mvtf/imgproc/connected_components.hpp"
#include "mvtf/imgproc/polygon.hpp"

namespace mvtf::guideme {

namespace {
// Clockwise on screen (y down), starting west.
constexpr int kDx[8] = {-1, -1, 0, 1, 1, 1, 0, -1};
constexpr int kDy[8] = {0, -1, -1, -1, 0, 1, 1, 1};

int direction_of(int dx, int dy) {
  for (int d = 0; d < 8; ++d)
    if (kDx[d] == dx && kDy[d] == dy) return d;
  return 0;
}
}  // namespace

std::vector<Pixel> trace_outer_contour(const Image<std::uint8_t>& region) {
  const int w = region.width, h = region.height;
  auto fg = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && region(x, y) != 0; };
  Pixel start{-1, -1};
  for (int y = 0; y < h && start.x < 0; ++y)
    for (int x = 0; x < w; ++x)
      if (region(x, y)) {
        start = {x, y};
        break;
      }
  if (start.x < 0) return {};
  std::vector<Pixel> contour{start};
  Pixel c = start;
  int back = 0;  // the west neighbour of the top-left pixel is background
  const std::size_t limit = 4 * static_cast<std::size_t>(w) * static_cast<std::size_t>(h) + 8;
  while (contour.size() <= limit) {
    int found = -1;
    for (int k = 1; k <= 8; ++k) {
      const int d = (back + k) % 8;
      if (fg(c.x + kDx[d], c.y + kDy[d])) {
        found = d;
        break;
      }
    }
    if (found < 0) break;  // an isolated pixel
    const Pixel n{c.x + kDx[found], c.y + kDy[found]};
    if (c == start && contour.size() > 1 && n == contour[1]) {
      contour.pop_back();  // the start pixel, reached again
      break;
    }
    const int prev = (found + 7) % 8;  // scanned just before n, so background
    back = direction_of(c.x + kDx[prev] - n.x, c.y + kDy[prev] - n.y);
    c = n;
    contour.push_back(c);
  }
  return contour;
}

namespace {
bool is_one_of(Label v, const std::vector<Label>& ids) {
  return v != 0 && std::find(ids.begin(), ids.end(), v) != ids.end();
}

}  // namespace

Confusion score_feature(const Volume<std::uint8_t>& feature, const LabelVolume& truth, const std::vector<Label>& ids) {
  Confusion c;
  const auto& t = truth.voxels();
  for (std::int64_t i = 0; i < t.size(); ++i) {
    const bool p = feature[i] != 0, q = is_one_of(t[i], ids);
    c.tp += p && q;
    c.fp += p && !q;
    c.fn += !p && q;
    c.tn += !p && !q;
  }
  return c;
}

namespace {
std::string describe(const std::vector<Label>& ids) {
  std::string s;
  for (Label id : ids) s += (s.empty() ? "" : ",") + std::to_string(id);
  return ids.size() == 1 ? "label " + s : "labels " + s;
}

// The largest 8-connected component of a binary image, as 0/1 (ties: the first in scan
// order); empty when the image is.
Image<std::uint8_t> largest_component(const Image<std::uint8_t>& mask) {
  std::int32_t count = 0;
  const auto labels = imgproc::label_components(mask, imgproc::Connectivity::c8, &count);
  Image<std::uint8_t> out(mask.width, mask.height, 0);
  if (count == 0) return out;
  std::vector<std::int64_t> sizes(static_cast<std::size_t>(count) + 1, 0);
  for (auto l : labels.pixels) ++sizes[static_cast<std::size_t>(l)];
  std::int32_t largest = 1;
  for (std::int32_t l = 2; l <= count; ++l)
    if (sizes[static_cast<std::size_t>(l)] > sizes[static_cast<std::size_t>(largest)]) largest = l;
  for (std::size_t i = 0; i < out.pixels.size(); ++i) out.pixels[i] = labels.pixels[i] == largest;
  return out;
}

// Step 3: `count` contour pixels floor(o + i L / count), o uniform in [0, L / count).
std::vector<Pixel> evenly_spaced(const std::vector<Pixel>& contour, int count, std::uint64_t seed) {
  if (contour.size() < static_cast<std::size_t>(count))
    throw ArgumentError("the truth contour has only " + std::to_string(contour.size()) + " pixels for " +
                            std::to_string(count) + " clicks",
                        {}, "anchors");
  std::mt19937_64 rng(seed);
  const double spacing = static_cast<double>(contour.size()) / count;
  const double offset = std::uniform_real_distribution<double>(0.0, spacing)(rng);
  std::vector<Pixel> out;
  for (int i = 0; i < count; ++i)
    out.push_back(contour[std::min(contour.size() - 1, static_cast<std::size_t>(std::floor(offset + i * spacing)))]);
  return out;
}
}  // namespace

std::vector<Pixel> place_truth_anchors(const Image<Label>& truth_slice, const std::vector<Label>& ids,
                                       const Image<float>& confidence, const AnchorPlacement& placement) {
  if (placement.count < 3)
    throw ArgumentError("at least 3 anchors are needed, got " + std::to_string(placement.count), {}, "anchors");
  if (placement.snap_radius < 0) throw ArgumentError("snap radius must be >= 0", {}, "snap_radius");
  const int w = truth_slice.width, h = truth_slice.height;
  if (confidence.width != w || confidence.height != h)
    throw ArgumentError("confidence image differs from the truth slice in size", {}, "confidence");
  Image<std::uint8_t> mask(w, h, 0);
  for (std::size_t i = 0; i < mask.pixels.size(); ++i) mask.pixels[i] = is_one_of(truth_slice.pixels[i], ids);
  mask = largest_component(mask);
  const std::vector<Pixel> contour = trace_outer_contour(mask);
  if (contour.empty()) throw ArgumentError(describe(ids) + " does not occur on this slice", {}, "label");
  std::vector<Pixel> anchors;
  const int r = placement.snap_radius;
  for (const Pixel& p : evenly_spaced(contour, placement.count, placement.seed)) {
    Pixel best = p;
    float best_c = confidence(p.x, p.y);
    int best_d2 = 0;
    for (int y = std::max(0, p.y - r); y <= std::min(h - 1, p.y + r); ++y)
      for (int x = std::max(0, p.x - r); x <= std::min(w - 1, p.x + r); ++x) {
        const float c = confidence(x, y);
        const int d2 = (x - p.x) * (x - p.x) + (y - p.y) * (y - p.y);
        if (c > best_c || (c == best_c && d2 < best_d2)) {
          best = {x, y};
          best_c = c;
          best_d2 = d2;
        }
      }
    if (anchors.empty() || !(anchors.back() == best)) anchors.push_back(best);
  }
  while (anchors.size() > 1 && anchors.front() == anchors.back()) anchors.pop_back();
  return anchors;
}

Image<std::uint8_t> truth_silhouette(const LabelVolume& truth, const std::vector<Label>& ids,
                                     const ScreenProjection& camera) {
  const int w = static_cast<int>(std::ceil(camera.width)), h = static_cast<int>(std::ceil(camera.height));
  if (w <= 0 || h <= 0) throw ArgumentError("viewport has no area", {}, "viewport");
  const Grid& g = truth.grid();
  Image<std::uint8_t> sil(w, h, 0);
  const auto& v = truth.voxels();
  for (std::int64_t z = 0; z < g.dims[2]; ++z)
    for (std::int64_t y = 0; y < g.dims[1]; ++y)
      for (std::int64_t x = 0; x < g.dims[0]; ++x) {
        if (!is_one_of(v(x, y, z), ids)) continue;
        // The screen rectangle around the voxel's 8 corners (exact for axis-aligned views).
        double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
        bool seen = false;
        for (int c = 0; c < 8; ++c) {
          const double i = static_cast<double>(x) + ((c & 1) ? 0.5 : -0.5);
          const double j = static_cast<double>(y) + ((c & 2) ? 0.5 : -0.5);
          const double k = static_cast<double>(z) + ((c & 4) ? 0.5 : -0.5);
          imgproc::Point2 s;
          const Vec3 wp = g.world({i, j, k});
          if (!camera.project(Eigen::Vector3d(wp[0], wp[1], wp[2]), s)) continue;
          seen = true;
          x0 = std::min(x0, s.x);
          x1 = std::max(x1, s.x);
          y0 = std::min(y0, s.y);
          y1 = std::max(y1, s.y);
        }
        if (!seen) continue;
        // Pixels whose centre (px + 0.5, py + 0.5) the rectangle covers (clamped to the
        // viewport before the casts: corners near the eye project arbitrarily far).
        const int px0 = static_cast<int>(std::ceil(std::clamp(x0 - 0.5 - camera.x0, 0.0, double(w))));
        const int px1 = static_cast<int>(std::floor(std::clamp(x1 - 0.5 - camera.x0, -1.0, w - 1.0)));
        const int py0 = static_cast<int>(std::ceil(std::clamp(y0 - 0.5 - camera.y0, 0.0, double(h))));
        const int py1 = static_cast<int>(std::floor(std::clamp(y1 - 0.5 - camera.y0, -1.0, h - 1.0)));
        for (int py = py0; py <= py1; ++py)
          for (int px = px0; px <= px1; ++px) sil(px, py) = 1;
      }
  return sil;
}

void check_viewport(double width, double height, const std::string& field) {
  constexpr double kMaxSide = 8192;
  if (!(width >= 1 && height >= 1 && width <= kMaxSide && height <= kMaxSide)) {
    std::ostringstream got;
    got << width << "x" << height;
    throw ArgumentError("viewport sides must be in [1, 8192], got " + got.str(), {}, field);
  }
}

std::vector<imgproc::Point2> place_truth_screen_lasso(const LabelVolume& truth, const std::vector<Label>& ids,
                                                      const ScreenProjection& camera,
                                                      const AnchorPlacement& placement) {
  if (placement.count < 3)
    throw ArgumentError("a screen lasso needs at least 3 clicks, got " + std::to_string(placement.count), {},
                        "clicks");
  const std::vector<Pixel> contour = trace_outer_contour(largest_component(truth_silhouette(truth, ids, camera)));
  if (contour.empty()) throw ArgumentError(describe(ids) + " is not in view", {}, "label");
  std::vector<imgproc::Point2> polygon;
  for (const Pixel& p : evenly_spaced(contour, placement.count, placement.seed))
    polygon.push_back({camera.x0 + p.x + 0.5, camera.y0 + p.y + 0.5});
  return polygon;
}

ScreenRefinement refine_against_truth(Volume<std::uint8_t>& feature, const LabelVolume& truth,
                                      const std::vector<Label>& ids, const ScreenProjection& camera,
                                      const AnchorPlacement& placement) {
  if (truth.grid().dims != feature.grid().dims)
    throw ArgumentError("truth labels " + truth.grid().describe() + " do not match the feature " +
                            feature.grid().describe(),
                        {}, "labels");
  ScreenRefinement r;
  r.polygon = place_truth_screen_lasso(truth, ids, camera, placement);
  LabelVolume kept(truth.grid());
  for (std::int64_t i = 0; i < feature.size(); ++i) kept.voxels()[i] = feature[i] ? 1 : 0;
  r.removed = refine_with_screen_lasso(kept, 1, camera, r.polygon, RefineMode::keep);
  for (std::int64_t i = 0; i < feature.size(); ++i) feature[i] = static_cast<std::uint8_t>(kept.voxels()[i]);
  r.confusion = score_feature(feature, truth, ids);
  return r;
}

Image<std::uint8_t> agreement_slice(const Volume<std::uint8_t>& feature, const LabelVolume& truth,
                                    const std::vector<Label>& ids, Axis axis, std::int64_t index) {
  if (truth.grid().dims != feature.grid().dims)
    throw ArgumentError("truth labels " + truth.grid().describe() + " do not match the feature " +
                            feature.grid().describe(),
                        {}, "labels");
  const auto f = extract_slice<std::uint8_t>(feature.view(), axis, index);
  const auto t = extract_slice<Label>(truth.voxels().view(), axis, index);
  Image<std::uint8_t> out(f.width, f.height);
  for (std::size_t i = 0; i < out.pixels.size(); ++i) {
    const bool in_f = f.pixels[i] != 0, in_t = is_one_of(t.pixels[i], ids);
    out.pixels[i] = in_f ? (in_t ? 1 : 2) : (in_t ? 3 : 0);
  }
  return out;
}

std::int64_t largest_label_slice(const LabelVolume& truth, const std::vector<Label>& ids, Axis axis) {
  const Grid& g = truth.grid();
  const int a = static_cast<int>(axis);
  std::vector<std::int64_t> per_slice(static_cast<std::size_t>(g.dims[a]), 0);
  const auto& v = truth.voxels();
  for (std::int64_t z = 0; z < g.dims[2]; ++z)
    for (std::int64_t y = 0; y < g.dims[1]; ++y)
      for (std::int64_t x = 0; x < g.dims[0]; ++x)
        if (is_one_of(v(x, y, z), ids)) ++per_slice[static_cast<std::size_t>(a == 0 ? x : a == 1 ? y : z)];
  const auto it = std::max_element(per_slice.begin(), per_slice.end());
  if (it == per_slice.end() || *it == 0)
    throw ArgumentError(describe(ids) + " occurs nowhere in the truth", {}, "label");
  return it - per_slice.begin();
}

EvalResult evaluate_guideme(const MultiVolume& mv, const LabelVolume& truth, const std::vector<Label>& ids,
                            GuideMeInput input,
                            const AnchorPlacement& placement, const GuideMeParams& params) {
  if (truth.grid().dims != mv.grid().dims)
    throw ArgumentError("truth labels " + truth.grid().describe() + " do not match the volume " +
                            mv.grid().describe(),
                        {}, "labels");
  EvalResult e;
  const Image<float> confidence = boundary_confidence(mv, input.axis, input.index, input.boundary, params.boundary);
  const auto truth_slice = extract_slice<Label>(truth.voxels().view(), input.axis, input.index);
  e.anchors = place_truth_anchors(truth_slice, ids, confidence, placement);
  input.anchors = e.anchors;
  e.run = run_guideme(mv, input, params);
  e.confusion = score_feature(e.run.feature, truth, ids);
  return e;
}

std::optional<Prompt> correction_prompt(const Volume<std::uint8_t>& feature, const LabelVolume& truth,
                                        const std::vector<Label>& ids, Axis axis, const AnchorPlacement& placement) {
  if (truth.grid().dims != feature.grid().dims)
    throw ArgumentError("truth labels do not match the feature's grid", {}, "labels");
  const Grid& g = feature.grid();
  Volume<std::uint8_t> fp(g), fn(g);
  const auto& t = truth.voxels();
  for (std::int64_t i = 0; i < feature.size(); ++i) {
    const bool in_truth = is_one_of(t[i], ids), in_feature = feature[i] != 0;
    fp[i] = in_feature && !in_truth;
    fn[i] = in_truth && !in_feature;
  }
  // The largest 26-connected region of either kind.
  struct Region {
    std::int64_t voxels = 0;
    std::int32_t label = 0;
    bool missed = false;
  } best;
  std::array<Volume<std::int32_t>, 2> labels;
  for (int k = 0; k < 2; ++k) {
    std::int32_t count = 0;
    labels[static_cast<std::size_t>(k)] = imgproc::label_components(k ? fn.view() : fp.view(), imgproc::Connectivity::c26, &count);
    std::vector<std::int64_t> sizes(static_cast<std::size_t>(count) + 1, 0);
    for (const auto l : labels[static_cast<std::size_t>(k)].values()) ++sizes[static_cast<std::size_t>(l)];
    for (std::int32_t l = 1; l <= count; ++l)
      if (sizes[static_cast<std::size_t>(l)] > best.voxels) best = {sizes[static_cast<std::size_t>(l)], l, k == 1};
  }
  if (best.voxels == 0) return std::nullopt;
  const auto& lab = labels[best.missed ? 1 : 0];
  // Its largest slice along the axis, and on it the region's largest 8-connected part.
  std::vector<std::int64_t> per(static_cast<std::size_t>(slice_count(g, axis)), 0);
  for (std::int64_t z = 0; z < g.dims[2]; ++z)
    for (std::int64_t y = 0; y < g.dims[1]; ++y)
      for (std::int64_t x = 0; x < g.dims[0]; ++x)
        if (lab(x, y, z) == best.label) ++per[static_cast<std::size_t>(axis == Axis::X ? x : axis == Axis::Y ? y : z)];
  const auto index = static_cast<std::int64_t>(std::max_element(per.begin(), per.end()) - per.begin());
  const auto [w, h] = slice_shape(g, axis);
  Image<std::uint8_t> mask(w, h, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Index3 v = slice_to_voxel(axis, index, x, y);
      mask(x, y) = lab(v[0], v[1], v[2]) == best.label;
    }
  mask = largest_component(mask);
  const std::vector<Pixel> contour = trace_outer_contour(mask);
  Prompt p;
  p.kind = best.missed ? PromptKind::include : PromptKind::exclude;
  p.axis = axis;
  p.index = index;
  if (contour.size() >= static_cast<std::size_t>(std::max(placement.count, 3))) {
    p.points = evenly_spaced(contour, placement.count, placement.seed);
    try {
      check_prompt(g, p, false, "correction");
      // A lasso only where it holds (nearly) the region alone: around a ring of errors (the
      // layers a salt dome's component spreads into) it would enclose the feature too.
      std::vector<imgproc::Point2> poly;
      for (const Pixel& q : p.points) poly.push_back({double(q.x), double(q.y)});
      const Image<std::uint8_t> inside = imgproc::fill_polygon(poly, w, h);
      std::int64_t all = 0, error = 0;
      for (std::size_t i = 0; i < inside.pixels.size(); ++i) {
        all += inside.pixels[i] != 0;
        error += inside.pixels[i] && mask.pixels[i];
      }
      if (10 * error >= 9 * all) return p;
    } catch (const ArgumentError&) {
      // A region too thin for a lasso through its outline.
    }
  }
  // Otherwise the region is brushed along its outline (the contour's pixels are the
  // region's, and consecutive ones neighbours, so the stroke stays on it).
  p.shape = PromptShape::stroke;
  p.radius = 0;
  p.points = contour;
  return p;
}

}  // namespace mvtf::guideme
