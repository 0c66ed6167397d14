// GuideME 3D connected-component extraction (§5.3.2). The transfer function has no
// spatial information, so the classified volume usually holds false positives elsewhere;
// of its components, the one whose tag is most frequent among the lasso's pixels on the
// slice is what the user meant. Labelling works on runs (imgproc::ComponentRuns), so the
// lasso vote costs a binary search per lasso pixel and only the kept component is written.
#include "mvtf/guideme/extract.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <tuple>
#include <string>
#include <unordered_map>

#include "mvtf/core/error.hpp"
#include "mvtf/guideme/confidence.hpp"
#include "mvtf/imgproc/morphology.hpp"

namespace mvtf::guideme {

namespace {
double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

Index3 slice_to_voxel(Axis axis, std::int64_t index, int x, int y) {
  switch (axis) {
    case Axis::X: return {index, x, y};
    case Axis::Y: return {x, index, y};
    case Axis::Z: return {x, y, index};
  }
  return {0, 0, 0};
}

namespace {

// The component of `runs` whose label is most frequent among the lasso's pixels (ties: the
// lower label) and how many it covers; {0, 0} when none. Voxels in `forced` (sorted
// offsets: the include prompts') do not vote: an include lasso inside the first lasso would
// otherwise make its own blob the lasso's component and drop the rest.
std::pair<std::int32_t, std::int64_t> lasso_vote(const imgproc::ComponentRuns& runs, Axis axis, std::int64_t index,
                                                 const Image<std::uint8_t>& I_s,
                                                 const std::vector<std::int64_t>& forced = {}) {
  std::unordered_map<std::int32_t, std::int64_t> votes;
  const Index3& d = runs.dims();
  for (int y = 0; y < I_s.height; ++y)
    for (int x = 0; x < I_s.width; ++x) {
      if (!I_s(x, y)) continue;
      const Index3 v = slice_to_voxel(axis, index, x, y);
      if (!forced.empty() && std::binary_search(forced.begin(), forced.end(), v[0] + d[0] * (v[1] + d[1] * v[2])))
        continue;
      if (const std::int32_t l = runs.label_at(v[0], v[1], v[2])) ++votes[l];
    }
  std::pair<std::int32_t, std::int64_t> best{0, 0};
  for (const auto& [label, n] : votes)
    if (n > best.second || (n == best.second && label < best.first)) best = {label, n};
  return best;
}

struct SliceMatch {
  std::int64_t pixels = 0;
  double dice = 0;
};

// A cross-section on the lasso's slice against the lasso.
SliceMatch match_of(const Image<std::uint8_t>& s, const Image<std::uint8_t>& I_s) {
  std::int64_t a = 0, b = 0, both = 0;
  for (std::size_t p = 0; p < s.pixels.size(); ++p) {
    const bool f = s.pixels[p] != 0, l = I_s.pixels[p] != 0;
    a += f;
    b += l;
    both += f && l;
  }
  return {a, a + b > 0 ? 2.0 * static_cast<double>(both) / static_cast<double>(a + b) : 0.0};
}

SliceMatch slice_match(VolumeView<const std::uint8_t> mask, Axis axis, std::int64_t index,
                       const Image<std::uint8_t>& I_s) {
  return match_of(extract_slice<std::uint8_t>(mask, axis, index), I_s);
}

// `first` (when > 0) and the labels of `runs` at the voxels `seeds` (offsets), once each.
std::vector<std::int32_t> seeded(const imgproc::ComponentRuns& runs, std::int32_t first,
                                 const std::vector<std::int64_t>& seeds) {
  std::vector<std::int32_t> out;
  if (first > 0) out.push_back(first);
  const Index3& d = runs.dims();
  for (const std::int64_t v : seeds) {
    const std::int32_t l = runs.label_at(v % d[0], (v / d[0]) % d[1], v / (d[0] * d[1]));
    if (l > 0 && std::find(out.begin(), out.end(), l) == out.end()) out.push_back(l);
  }
  return out;
}

// 1 on the voxels of the components `labels` of `runs`, 0 elsewhere; `scratch` is work space
// (allocated on the grid when more than one component is painted).
void paint_components(const imgproc::ComponentRuns& runs, const std::vector<std::int32_t>& labels,
                      VolumeView<std::uint8_t> out, Volume<std::uint8_t>& scratch) {
  runs.paint_component<std::uint8_t>(labels.empty() ? 0 : labels.front(), out, 1);
  if (labels.size() < 2) return;
  if (scratch.size() != out.size()) scratch = Volume<std::uint8_t>(out.grid());
  for (std::size_t k = 1; k < labels.size(); ++k) {
    runs.paint_component<std::uint8_t>(labels[k], scratch.view(), 1);
    for (std::int64_t i = 0; i < out.size(); ++i) out[i] = out[i] | scratch[i];
  }
}

std::int64_t count_set(VolumeView<const std::uint8_t> m) {
  std::int64_t n = 0;
  for (std::int64_t i = 0; i < m.size(); ++i) n += m[i] != 0;
  return n;
}

}  // namespace

Extraction extract_feature(const MultiVolume& mv, const BinaryTF& tf, Axis axis, std::int64_t index,
                           const Image<std::uint8_t>& I_s, imgproc::Connectivity connectivity,
                           VolumeView<std::uint8_t> out, imgproc::ComponentRuns& runs,
                           const ExtractionControls& controls, const SpatialPrompts& spatial) {
  const Grid& g = mv.grid();
  check_slice_index(g, axis, index);
  const auto [w, h] = slice_shape(g, axis);
  if (I_s.width != w || I_s.height != h)
    throw ArgumentError("lasso image is " + std::to_string(I_s.width) + "x" + std::to_string(I_s.height) +
                            ", the slice " + std::to_string(w) + "x" + std::to_string(h),
                        {}, "lasso");
  if (out.dims() != g.dims) throw ArgumentError("feature output differs from the volume in size", {}, "out");

  Extraction e;
  auto t0 = std::chrono::steady_clock::now();
  tf.classify(mv, out);
  for (const std::int64_t v : spatial.exclude) out[v] = 0;
  for (const std::int64_t v : spatial.include) out[v] = 1;
  if (spatial.parent) {
    if (spatial.parent->grid().dims != g.dims)
      throw ArgumentError("the parent feature differs from the volume in size", {}, "parent");
    for (std::int64_t i = 0; i < out.size(); ++i) {
      out[i] = out[i] && (*spatial.parent)[i];
      e.parent_voxels += (*spatial.parent)[i] != 0;
    }
  }
  e.classify_ms = ms_since(t0);

  t0 = std::chrono::steady_clock::now();
  // The opening's core is taken from the classification before the component overwrites it.
  Volume<std::uint8_t> core;
  if (controls.opening > 0) {
    core = Volume<std::uint8_t>(g, std::vector<std::uint8_t>(out.data(), out.data() + out.size()));
    imgproc::erode_cube(core.view(), controls.opening);
  }
  runs.build(VolumeView<const std::uint8_t>(out), connectivity);
  e.component_count = runs.count();
  std::vector<std::int64_t> forced = spatial.include;
  std::sort(forced.begin(), forced.end());
  std::tie(e.component, e.lasso_votes) = lasso_vote(runs, axis, index, I_s, forced);
  for (std::int32_t l = 1; l <= runs.count(); ++l) e.classified_voxels += runs.size_of(l);
  // The feature's components: the lasso's, and those later include prompts touch.
  const std::vector<std::int32_t> kept_labels = seeded(runs, e.component, spatial.include);
  if (e.component == 0 && !kept_labels.empty()) e.component = kept_labels.front();
  for (const std::int32_t l : kept_labels) e.voxels += runs.size_of(l);
  Volume<std::uint8_t> scratch;
  paint_components(runs, kept_labels, out, scratch);
  SliceMatch match = slice_match(out, axis, index, I_s);

  if (controls.opening > 0 && e.component > 0) {
    imgproc::ComponentRuns core_runs;
    core_runs.build(core.view(), connectivity);
    const std::vector<std::int32_t> cores =
        seeded(core_runs, lasso_vote(core_runs, axis, index, I_s, forced).first, spatial.include);
    if (!cores.empty()) {
      paint_components(core_runs, cores, core.view(), scratch);
      imgproc::dilate_cube(core.view(), controls.opening);
      for (std::int64_t i = 0; i < core.size(); ++i) core[i] = core[i] && out[i];
      for (const std::int64_t v : spatial.include) core[v] = !spatial.parent || (*spatial.parent)[v];
      const std::int64_t kept = count_set(core.view());
      const SliceMatch opened = slice_match(core.view(), axis, index, I_s);
      if (static_cast<double>(kept) <= (1 - controls.min_cut) * static_cast<double>(e.voxels) &&
          opened.dice >= match.dice - controls.max_slice_loss) {
        std::copy(core.values().begin(), core.values().end(), out.data());
        e.cut_voxels = e.voxels - kept;
        e.voxels = kept;
        match = opened;
      }
    }
  }
  if (controls.fill_holes && e.component > 0) {
    // The lasso's slice decides before the other slices are filled (filling only adds).
    Image<std::uint8_t> section = extract_slice<std::uint8_t>(VolumeView<const std::uint8_t>(out), axis, index);
    if (imgproc::fill_holes(section) > 0 && match_of(section, I_s).dice >= match.dice + controls.min_fill_gain) {
      e.filled_voxels = imgproc::fill_slice_holes(out, axis);
      if (spatial.parent)
        for (std::int64_t i = 0; i < out.size(); ++i)
          if (out[i] && !(*spatial.parent)[i]) out[i] = 0, --e.filled_voxels;
      e.voxels += e.filled_voxels;
      match = slice_match(out, axis, index, I_s);
    }
  }
  e.slice_voxels = match.pixels;
  e.slice_dice = match.dice;
  e.label_ms = ms_since(t0);
  return e;
}

Volume<std::uint8_t> extract_feature(const MultiVolume& mv, const BinaryTF& tf, Axis axis, std::int64_t index,
                                     const Image<std::uint8_t>& I_s, imgproc::Connectivity connectivity,
                                     Extraction* info, const ExtractionControls& controls,
                                     const SpatialPrompts& spatial) {
  Volume<std::uint8_t> out(mv.grid());
  imgproc::ComponentRuns runs;
  const Extraction e = extract_feature(mv, tf, axis, index, I_s, connectivity, out.view(), runs, controls, spatial);
  if (info) *info = e;
  return out;
}

std::vector<std::string> extraction_warnings(const Grid& grid, Axis axis, const Extraction& e,
                                             std::int64_t lasso_area) {
  std::vector<std::string> w;
  if (e.component == 0 || e.voxels == 0) {
    w.push_back("the transfer function selects nothing inside the lasso: the feature is empty");
    return w;
  }
  const auto percent = [](double x) { return std::to_string(static_cast<int>(std::lround(100 * x))); };
  const double share = static_cast<double>(e.voxels) / static_cast<double>(grid.voxel_count());
  if (share > 0.5)
    w.push_back("the feature takes " + percent(share) + " % of the volume: it has likely run into the tissue around it");
  const auto s = grid.spacing;
  const int a = static_cast<int>(axis);
  const double pixel = s[static_cast<std::size_t>((a + 1) % 3)] * s[static_cast<std::size_t>((a + 2) % 3)];
  const double area = static_cast<double>(lasso_area) * pixel;
  const double ball = 4.0 / 3.0 * std::numbers::pi * std::pow(area / std::numbers::pi, 1.5);
  const double volume = static_cast<double>(e.voxels) * s[0] * s[1] * s[2];
  if (ball > 0 && volume > 8 * ball)
    w.push_back("the feature is " + std::to_string(static_cast<int>(volume / ball)) +
                " times the volume its lasso suggests (a ball of the lasso's cross-section): check it in 3D");
  if (lasso_area > 0 && static_cast<double>(e.slice_voxels) > 1.5 * static_cast<double>(lasso_area)) {
    char times[32];
    std::snprintf(times, sizeof times, "%.1f", static_cast<double>(e.slice_voxels) / static_cast<double>(lasso_area));
    w.push_back(std::string("on the lasso's slice the feature covers ") + times +
                " times the lasso's area: it spreads beyond the lasso");
  }
  if (e.parent_voxels > 0 && static_cast<double>(e.voxels) > 0.9 * static_cast<double>(e.parent_voxels))
    w.push_back("the feature fills " + percent(static_cast<double>(e.voxels) / static_cast<double>(e.parent_voxels)) +
                " % of its parent: the transfer function does not tell it from the rest of the parent");
  return w;
}

}  // namespace mvtf::guideme
