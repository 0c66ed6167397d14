// TF generation from samples (§4.3.2 KDE HDTFs, §4.3.3 FastMap + GMM Gaussian TFs). The
// KDE runs on each adjacent pair's B × B bin grid (learn/kde.hpp), the pairs in parallel;
// its normalised density above the threshold becomes the raster of the group's pair map,
// which the TF model's ID map combines with the other groups (tf/transfer_function.hpp).
// The Gaussian TF is a ProjectedTF whose projection is the FastMap fitted to the samples
// and whose widgets are the EM components (eq. 4.10), drawn as GaussianShape.
#include "mvtf/sampling/generate.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>

#include "mvtf/core/error.hpp"
#include "mvtf/core/quantize.hpp"
#include "mvtf/learn/kde.hpp"
#include "mvtf/tf/compiled_tf.hpp"

namespace mvtf {

std::vector<HdAxis> hdtf_axes(const SampleSet& samples) {
  std::vector<HdAxis> axes;
  for (std::size_t k = 0; k < samples.dim(); ++k) axes.push_back({AttributeAxis{samples.attributes[k], samples.ranges[k]}, false});
  return axes;
}

namespace {

// The checks of kde_hdtf_group, then each adjacent pair's KDE normalised to a peak of 1
// (all zero where it has no mass), as the pair maps take them before the threshold.
std::vector<std::vector<float>> pair_densities(const SampleSet& samples, const std::vector<HdAxis>& axes,
                                               const KdeTfParams& params) {
  if (axes.size() < 2) throw ArgumentError("an HDTF needs at least 2 axes", {}, "axes");
  if (params.bins < 1 || params.bins > kMaxTfBins)
    throw ArgumentError("must be in [1, " + std::to_string(kMaxTfBins) + "]", {}, "bins");
  if (samples.count() == 0) throw ArgumentError("no samples", {}, "samples");
  if (samples.dim() != axes.size()) throw ArgumentError("samples and TF read different attributes", {}, "axes");
  // Bin coordinates over the TF's quantization ranges (the samples' own where the axis
  // gives none).
  std::vector<std::vector<double>> coords(axes.size());
  for (std::size_t k = 0; k < axes.size(); ++k) {
    if (axes[k].attribute.name != samples.attributes[k])
      throw ArgumentError("axis " + std::to_string(k) + " is '" + axes[k].attribute.name + "', the samples read '" +
                              samples.attributes[k] + "'",
                          {}, "axes");
    const Range r = axes[k].attribute.range.value_or(samples.ranges[k]);
    const double w = r.width(), B = params.bins, scale = w > 0 ? B / w : 0.0;
    const double offset = w > 0 ? -r.min * scale - 0.5 : 0.0;
    coords[k].resize(samples.count());
    const float* v = samples.values.data() + k;
    const std::size_t stride = samples.dim();
    for (std::size_t i = 0; i < samples.count(); ++i)
      coords[k][i] = std::clamp(static_cast<double>(v[i * stride]) * scale + offset, -0.5, B - 0.5);
  }
  std::vector<std::vector<float>> density(axes.size() - 1);
  KdeOptions ko;
  ko.factor = params.factor;
  tbb::parallel_for(std::size_t{0}, axes.size() - 1, [&](std::size_t i) {
    Kde2D kde = kde_2d_binned(coords[i], coords[i + 1], {}, params.bins, ko);
    const float peak = *std::max_element(kde.density.begin(), kde.density.end());
    const float inv = peak > 0 ? 1.0f / peak : 0.0f;
    for (float& d : kde.density) d *= inv;
    density[i] = std::move(kde.density);
  });
  return density;
}

}  // namespace

HdGroup kde_hdtf_group(const SampleSet& samples, const std::vector<HdAxis>& axes, const TfGroup& info,
                       const KdeTfParams& params) {
  if (!(params.threshold >= 0 && params.threshold < 1)) throw ArgumentError("must be in [0, 1)", {}, "threshold");
  std::vector<std::vector<float>> density = pair_densities(samples, axes, params);
  HdGroup g;
  g.info = info;
  g.opacity = params.opacity;
  g.pairs.resize(density.size());
  const float thr = static_cast<float>(params.threshold);
  for (std::size_t i = 0; i < density.size(); ++i) {
    for (float& d : density[i]) d = d > thr ? d : 0.0f;
    g.pairs[i].raster = std::move(density[i]);
  }
  return g;
}

double kde_threshold_keeping(const SampleSet& samples, const std::vector<HdAxis>& axes, double keep,
                             const KdeTfParams& params) {
  if (!(keep > 0 && keep <= 1)) throw ArgumentError("must be in (0, 1]", {}, "keep");
  std::vector<std::vector<float>> density = pair_densities(samples, axes, params);
  const int B = params.bins;
  // What the classifier sees of each pair: locked axes project the map (compiled_tf).
  for (std::size_t i = 0; i < density.size(); ++i) lock_axes(density[i], B, axes[i].locked, axes[i + 1].locked);
  std::vector<int> bins(axes.size());
  std::vector<float> weakest(samples.count(), 1.0f);  // per sample, the least pair density
  for (std::size_t s = 0; s < samples.count(); ++s) {
    for (std::size_t k = 0; k < axes.size(); ++k)
      bins[k] = bin_of(samples.row(s)[k], axes[k].attribute.range.value_or(samples.ranges[k]), B);
    for (std::size_t i = 0; i < density.size(); ++i)
      weakest[s] = std::min(weakest[s], density[i][static_cast<std::size_t>(bins[i] + B * bins[i + 1])]);
  }
  // Just below the ceil(keep n)-th largest: that many samples (and their ties) stay above.
  const auto k = static_cast<std::size_t>(std::ceil(keep * static_cast<double>(samples.count())));
  std::nth_element(weakest.begin(), weakest.begin() + static_cast<std::ptrdiff_t>(k - 1), weakest.end(),
                   std::greater<float>());
  const float t = std::nextafter(weakest[k - 1], -1.0f);
  return std::clamp(static_cast<double>(t), 0.0, std::nextafter(1.0, 0.0));
}

TransferFunction kde_transfer_function(const std::vector<SampleSet>& samples, const std::vector<TfGroup>& groups,
                                       const KdeTfParams& params, const std::string& name) {
  if (samples.empty()) throw ArgumentError("no sample sets", {}, "samples");
  if (samples.size() != groups.size())
    throw ArgumentError(std::to_string(samples.size()) + " sample sets for " + std::to_string(groups.size()) + " groups",
                        {}, "groups");
  TransferFunction tf;
  tf.name = name;
  tf.bins = params.bins;
  HighDimensionalTF hd;
  hd.axes = hdtf_axes(samples[0]);
  tf.kind = hd;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j)
      if (groups[j].id == groups[i].id)
        throw ArgumentError("group id " + std::to_string(groups[i].id) + " repeats", {}, "groups");
    add_kde_group(tf, samples[i], groups[i], params);
  }
  return tf;
}

void add_kde_group(TransferFunction& tf, const SampleSet& samples, const TfGroup& info, const KdeTfParams& params) {
  auto* hd = std::get_if<HighDimensionalTF>(&tf.kind);
  if (!hd) throw ArgumentError("KDE groups go into an HDTF, not a '" + std::string(kind_name(tf.kind)) + "' TF", {}, "kind");
  if (info.id == 0) throw ArgumentError("group id 0 is reserved for unclassified voxels", {}, "id");
  if (tf.bins != params.bins)
    throw ArgumentError("the TF has " + std::to_string(tf.bins) + " bins, the KDE " + std::to_string(params.bins), {},
                        "bins");
  HdGroup g = kde_hdtf_group(samples, hd->axes, info, params);
  auto same = std::find_if(hd->groups.begin(), hd->groups.end(), [&](const HdGroup& x) { return x.info.id == info.id; });
  if (same != hd->groups.end()) {
    *same = std::move(g);
    return;
  }
  if (hd->groups.size() >= static_cast<std::size_t>(kMaxHdGroups))
    throw ArgumentError("an HDTF holds at most " + std::to_string(kMaxHdGroups) + " groups", {}, "groups");
  hd->groups.push_back(std::move(g));
}

namespace {

Range padded(double lo, double hi) {
  const double pad = hi > lo ? 0.05 * (hi - lo) : 1.0;
  return {static_cast<float>(lo - pad), static_cast<float>(hi + pad)};
}

}  // namespace

GmmTf gmm_transfer_function(const SampleSet& samples, const GmmTfParams& params, const std::string& name) {
  if (samples.count() == 0) throw ArgumentError("no samples", {}, "samples");
  if (params.first_id == 0) throw ArgumentError("group id 0 is reserved for unclassified voxels", {}, "first_id");
  if (params.fastmap.dimensions != 2) throw ArgumentError("the projection view is 2D", {}, "fastmap.dimensions");
  if (static_cast<long>(params.first_id) + params.gmm.k - 1 > 65535)
    throw ArgumentError("group ids beyond 65535", {}, "first_id");
  const std::vector<double> pts = samples.as_doubles();
  GmmTf out;
  FastMapResult fm = fastmap(PointsView{pts.data(), samples.count(), samples.dim()}, samples.ranges, params.fastmap);
  out.projection = fm.projection;
  out.coordinates = std::move(fm.coordinates);
  out.mixture = fit_gmm(PointsView{out.coordinates.data(), samples.count(), 2}, {}, params.gmm);

  ProjectedTF p;
  p.attributes = samples.attributes;
  p.projection = out.projection;
  double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
  for (std::size_t j = 0; j < out.mixture.components.size(); ++j) {
    const GaussianComponent& c = out.mixture.components[j];
    GaussianShape s;
    s.mean = {static_cast<float>(c.mean(0)), static_cast<float>(c.mean(1))};
    s.sxx = static_cast<float>(c.covariance(0, 0));
    s.sxy = static_cast<float>(c.covariance(0, 1));
    s.syy = static_cast<float>(c.covariance(1, 1));
    s.cutoff = params.cutoff;
    const Label id = static_cast<Label>(params.first_id + j);
    TfGroup info{id, params.group_name + " " + std::to_string(j + 1), {}};
    const auto rgb = default_label_color(id);
    info.color = {rgb[0] / 255.0f, rgb[1] / 255.0f, rgb[2] / 255.0f};
    Widget2D w{s, info.color, params.opacity, 0};
    const auto b = w.bounds();
    u0 = std::min(u0, b[0]);
    v0 = std::min(v0, b[1]);
    u1 = std::max(u1, b[2]);
    v1 = std::max(v1, b[3]);
    p.groups.push_back(info);
    p.widgets.push_back({id, w});
  }
  p.u_range = padded(u0, u1);
  p.v_range = padded(v0, v1);
  out.tf.name = name;
  out.tf.bins = params.bins;
  out.tf.kind = std::move(p);
  validate(out.tf);
  return out;
}

double selection_coverage(const TransferFunction& tf, const SampleSet& samples) {
  const CompiledTF ctf = compile_tf(tf);
  std::vector<std::size_t> column;
  for (const TfInput& in : ctf.inputs()) {
    const auto it = std::find(samples.attributes.begin(), samples.attributes.end(), in.attribute);
    if (it == samples.attributes.end())
      throw ArgumentError("the TF reads '" + in.attribute + "', which the samples do not hold", {}, "attributes");
    column.push_back(static_cast<std::size_t>(it - samples.attributes.begin()));
  }
  if (samples.count() == 0) return 0;
  std::vector<float> values(column.size());
  std::size_t covered = 0;
  for (std::size_t i = 0; i < samples.count(); ++i) {
    const float* row = samples.row(i);
    for (std::size_t k = 0; k < column.size(); ++k) values[k] = row[column[k]];
    covered += ctf.sample(values.data()).group != 0;
  }
  return static_cast<double>(covered) / static_cast<double>(samples.count());
}

}  // namespace mvtf
