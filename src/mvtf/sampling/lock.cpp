// Axis-lock suggestion from the overlap coefficient of the selection's and its
// surroundings' per-attribute histograms (Inman & Bradley, "The overlapping coefficient
// as a measure of agreement between probability distributions", 1989). See lock.hpp for
// the rule and why it is the reference's context locking (§4.6.2, §4.7.2) made
// data-driven.
#include "mvtf/sampling/lock.hpp"

#include <algorithm>
#include <cmath>

#include "mvtf/core/error.hpp"

namespace mvtf {

namespace {

// The normalised histogram of column k over `range` (a constant attribute: all in bin 0).
std::vector<double> column_histogram(const SampleSet& s, std::size_t k, Range range, int bins) {
  std::vector<double> h(static_cast<std::size_t>(bins), 0.0);
  const double w = range.width();
  for (std::size_t i = 0; i < s.count(); ++i) {
    const double t = w > 0 ? (static_cast<double>(s.row(i)[k]) - range.min) / w * bins : 0.0;
    const int b = std::clamp(static_cast<int>(std::floor(t)), 0, bins - 1);
    h[static_cast<std::size_t>(b)] += 1.0;
  }
  for (double& v : h) v /= static_cast<double>(s.count());
  return h;
}

}  // namespace

std::vector<AxisDiscriminability> suggest_locked_axes(const SampleSet& selected, const SampleSet& rest,
                                                      const AxisLockParams& params) {
  if (params.bins < 1) throw ArgumentError("must be at least 1", {}, "bins");
  if (!(params.max_overlap >= 0 && params.max_overlap <= 1)) throw ArgumentError("must be in [0, 1]", {}, "max_overlap");
  if (selected.count() == 0) throw ArgumentError("no selected samples", {}, "selected");
  if (rest.count() == 0) throw ArgumentError("no samples around the selection", {}, "rest");
  if (rest.attributes != selected.attributes)
    throw ArgumentError("the selection and the rest read different attributes", {}, "rest");
  std::vector<AxisDiscriminability> out;
  std::size_t keep = 0;
  for (std::size_t k = 0; k < selected.dim(); ++k) {
    const Range r = selected.ranges[k];
    const std::vector<double> a = column_histogram(selected, k, r, params.bins);
    const std::vector<double> b = column_histogram(rest, k, r, params.bins);
    double ovl = 0;
    for (std::size_t i = 0; i < a.size(); ++i) ovl += std::min(a[i], b[i]);
    out.push_back({selected.attributes[k], ovl, ovl > params.max_overlap});
    if (ovl < out[keep].overlap) keep = k;
  }
  out[keep].locked = false;
  return out;
}

std::vector<AxisDiscriminability> suggest_locked_axes(const MultiVolume& mv, Axis axis, std::int64_t index,
                                                      const Image<std::uint8_t>& selection,
                                                      const std::vector<std::string>& attributes,
                                                      const AxisLockParams& params) {
  Image<std::uint8_t> outside(selection.width, selection.height);
  bool any = false;
  for (std::size_t i = 0; i < selection.pixels.size(); ++i) {
    outside.pixels[i] = selection.pixels[i] == 0;
    any |= outside.pixels[i] != 0;
  }
  const SampleSet sel = query_samples(mv, axis, index, selection, attributes);
  if (!any) throw ArgumentError("the selection covers the whole slice", {}, "selection");
  return suggest_locked_axes(sel, query_samples(mv, axis, index, outside, attributes), params);
}

void apply_axis_locks(std::vector<HdAxis>& axes, const std::vector<AxisDiscriminability>& suggestion) {
  for (HdAxis& a : axes)
    for (const AxisDiscriminability& s : suggestion)
      if (s.attribute == a.attribute.name) a.locked = s.locked;
}

void lock_named_axes(std::vector<HdAxis>& axes, const std::vector<std::string>& names) {
  for (HdAxis& a : axes) a.locked = std::find(names.begin(), names.end(), a.attribute.name) != names.end();
}

}  // namespace mvtf
