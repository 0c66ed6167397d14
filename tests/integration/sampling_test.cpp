// Sample-based TFs (§4.3) and refinement (§4.4) on the synthetic seismic and hurricane
// datasets, scored with Dice against their ground truth (docs/datasets.md).
//
// The user is replaced by a documented procedure, the same for every feature:
//   1. the slice: of all axis-aligned slices, the one holding the most voxels of the
//      feature (guideme::largest_label_slice per axis, the largest of the three);
//   2. the lasso: the feature's truth on that slice, eroded by one pixel (3 × 3; skipped
//      when nothing would remain), its largest 8-connected component's outer contour
//      (guideme::trace_outer_contour) as the lasso polygon — a user drawing just inside
//      the feature's boundary;
//   3. the TF: generated from the lasso's samples with the reference's defaults (KDE:
//      B = 256, threshold 0.15, eq. 4.5 bandwidth; GMM: FastMap to 2D, k = 3), over all
//      attributes of the dataset;
//   4. the seed: the lasso pixel nearest to the lasso's centroid that the TF classifies —
//      one click on the feature; region growing (26-connected) within the TF-classified
//      voxels, then the one-voxel closing of §4.4.3, as a new refinement group.
// Step 3 comes in two variants: the defaults (on the seismic data the context attribute,
// amplitude, locked as §4.7.2 does for every feature), and the same plus the lock rule
// (sampling/lock.hpp: every attribute whose histogram on the lasso overlaps that of the
// rest of the slice by more than 0.5 is locked; for the GMM, locked attributes are left
// out of the FastMap).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <map>

#include "mvtf/analysis/metrics.hpp"
#include "mvtf/guideme/evaluate.hpp"
#include "mvtf/guideme/extract.hpp"
#include "mvtf/imgproc/connected_components.hpp"
#include "mvtf/sampling/generate.hpp"
#include "mvtf/sampling/lock.hpp"
#include "mvtf/sampling/refine.hpp"
#include "mvtf/synth/synth.hpp"
#include "mvtf/tf/classify.hpp"

using namespace mvtf;

namespace {

const Dataset& dataset(const std::string& name) {
  static std::map<std::string, Dataset> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, synth::make_dataset(name, {})).first;
  return it->second;
}

struct Lasso {
  Axis axis = Axis::Z;
  std::int64_t index = 0;
  std::vector<imgproc::Point2> polygon;
  Image<std::uint8_t> region;
};

// Steps 1 and 2.
Lasso truth_lasso(const LabelVolume& truth, Label id) {
  Lasso best;
  std::int64_t best_count = -1;
  for (Axis a : {Axis::X, Axis::Y, Axis::Z}) {
    const std::int64_t idx = guideme::largest_label_slice(truth, {id}, a);
    const Image<Label> s = extract_slice<Label>(truth.voxels().view(), a, idx);
    const std::int64_t n = std::count(s.pixels.begin(), s.pixels.end(), id);
    if (n > best_count) best_count = n, best.axis = a, best.index = idx;
  }
  const Image<Label> s = extract_slice<Label>(truth.voxels().view(), best.axis, best.index);
  Image<std::uint8_t> m(s.width, s.height), eroded(s.width, s.height);
  for (std::size_t i = 0; i < s.pixels.size(); ++i) m.pixels[i] = s.pixels[i] == id;
  bool any = false;
  for (int y = 1; y + 1 < s.height; ++y)
    for (int x = 1; x + 1 < s.width; ++x) {
      bool all = true;
      for (int dy = -1; dy <= 1 && all; ++dy)
        for (int dx = -1; dx <= 1 && all; ++dx) all = m(x + dx, y + dy) != 0;
      eroded(x, y) = all;
      any |= all;
    }
  const Image<std::uint8_t>& src = any ? eroded : m;
  std::int32_t count = 0;
  const Image<std::int32_t> cc = imgproc::label_components(src, imgproc::Connectivity::c8, &count);
  std::vector<std::int64_t> sizes(static_cast<std::size_t>(count) + 1, 0);
  for (auto l : cc.pixels) ++sizes[static_cast<std::size_t>(l)];
  const auto largest = static_cast<std::int32_t>(std::max_element(sizes.begin() + 1, sizes.end()) - sizes.begin());
  Image<std::uint8_t> comp(s.width, s.height);
  for (std::size_t i = 0; i < cc.pixels.size(); ++i) comp.pixels[i] = cc.pixels[i] == largest;
  for (const auto& p : guideme::trace_outer_contour(comp)) best.polygon.push_back({double(p.x), double(p.y)});
  best.region = lasso_selection(best.polygon, s.width, s.height);
  return best;
}

struct Outcome {
  Axis axis = Axis::Z;
  std::int64_t index = 0;
  double dice = 0;
  std::int64_t lasso_pixels = 0, classified = 0, grown = 0;
  std::string locked;  // the locked attributes
};

// Steps 3 and 4 with a KDE HDTF or a GMM projected TF.
Outcome run(const Dataset& d, Label id, bool gmm, bool lock_context, bool lock_rule) {
  const LabelVolume& truth = *d.labels;
  const Lasso lasso = truth_lasso(truth, id);
  const MultiVolume& mv = d.attributes;
  std::vector<std::string> attrs = mv.names();
  const std::string context = mv.at(mv.context_index()).name;
  std::vector<AxisDiscriminability> locks;
  if (lock_rule) locks = suggest_locked_axes(mv, lasso.axis, lasso.index, lasso.region, attrs);
  if (lock_context) {
    auto it = std::find_if(locks.begin(), locks.end(), [&](const auto& l) { return l.attribute == context; });
    if (it == locks.end()) it = locks.insert(locks.end(), {context, 1.0, true});
    it->locked = true;
  }
  Outcome o;
  for (const auto& l : locks)
    if (l.locked) o.locked += (o.locked.empty() ? "" : ",") + l.attribute;
  if (gmm) {
    std::vector<std::string> kept;
    for (const auto& a : attrs)
      if (std::none_of(locks.begin(), locks.end(), [&](const auto& l) { return l.attribute == a && l.locked; }))
        kept.push_back(a);
    attrs = kept;
  }
  const SampleSet samples = query_samples(mv, lasso.axis, lasso.index, lasso.region, attrs);
  TransferFunction tf = gmm ? gmm_transfer_function(samples).tf
                            : kde_transfer_function({samples}, {TfGroup{1, "feature", {1, 0, 0}}});
  if (!gmm) apply_axis_locks(std::get<HighDimensionalTF>(tf.kind).axes, locks);
  const Classification c = classify(tf, mv);
  const Volume<std::uint8_t> allowed = classified_mask(c.labels);

  // The seed: the classified lasso pixel nearest to the lasso's centroid.
  double cx = 0, cy = 0, n = 0;
  for (int y = 0; y < lasso.region.height; ++y)
    for (int x = 0; x < lasso.region.width; ++x)
      if (lasso.region(x, y)) cx += x, cy += y, ++n;
  cx /= n;
  cy /= n;
  Index3 seed{-1, -1, -1};
  double best = 1e300;
  for (int y = 0; y < lasso.region.height; ++y)
    for (int x = 0; x < lasso.region.width; ++x) {
      if (!lasso.region(x, y)) continue;
      const Index3 v = guideme::slice_to_voxel(lasso.axis, lasso.index, x, y);
      const double dist = (x - cx) * (x - cx) + (y - cy) * (y - cy);
      if (allowed(v[0], v[1], v[2]) && dist < best) best = dist, seed = v;
    }
  o.axis = lasso.axis;
  o.index = lasso.index;
  o.lasso_pixels = static_cast<std::int64_t>(n);
  for (auto v : allowed.values()) o.classified += v;
  if (seed[0] < 0) return o;
  Refinement r(mv.grid());
  const Label g = r.add_group("feature");
  o.grown = r.apply(g, grow_region(allowed, {seed}), SelectionMode::replace);
  o.dice = compare_label_pair(r.voxels().view(), g, truth.voxels().view(), id).dice();
  return o;
}

void report(const char* data, const char* feature, const char* method, const Outcome& o) {
  std::printf("[ sampling ] %-9s %-11s %-9s dice %.3f  lasso %lld px on %s=%lld  classified %lld  grown %lld  locked %s\n",
              data, feature, method, o.dice, static_cast<long long>(o.lasso_pixels),
              std::string(axis_name(o.axis)).c_str(), static_cast<long long>(o.index),
              static_cast<long long>(o.classified), static_cast<long long>(o.grown),
              o.locked.empty() ? "-" : o.locked.c_str());
}

// §4.7.2: on the seismic data the amplitude is context only — locked in the HDTF (and so
// left out of the FastMap) for every feature. The hurricane has no context attribute.
bool locks_context(const std::string& data) { return data == "seismic"; }

Outcome run_feature(const std::string& data, Label id, bool gmm, bool lock_rule = false) {
  return run(dataset(data), id, gmm, locks_context(data), lock_rule);
}

TEST(SamplingIntegration, TruthLasso_InsideTheFeatureOnItsSlice) {
  for (const char* data : {"seismic", "hurricane"})
    for (Label id : {1, 2, 3}) {
      const LabelVolume& truth = *dataset(data).labels;
      const Lasso l = truth_lasso(truth, id);
      const Image<Label> s = extract_slice<Label>(truth.voxels().view(), l.axis, l.index);
      std::int64_t in = 0, out = 0;
      for (std::size_t i = 0; i < s.pixels.size(); ++i)
        if (l.region.pixels[i]) (s.pixels[i] == id ? in : out)++;
      EXPECT_GT(in, 100) << data << " " << id;
      EXPECT_EQ(out, 0) << data << " " << id;
    }
}

// The features the defaults extract (Dice >= 0.80), each with the method that does.
TEST(SamplingIntegration, SeismicChannel_GmmLassoAndSeed_DiceAtLeast080) {
  const Outcome o = run_feature("seismic", 1, true);
  report("seismic", "channel", "gmm", o);
  EXPECT_GE(o.dice, 0.80);
}

TEST(SamplingIntegration, SeismicSaltDome_KdeLassoAndSeed_DiceAtLeast080) {
  const Outcome o = run_feature("seismic", 2, false);
  report("seismic", "salt dome", "kde", o);
  EXPECT_GE(o.dice, 0.80);
}

TEST(SamplingIntegration, HurricaneEyewall_KdeLassoAndSeed_DiceAtLeast080) {
  const Outcome o = run_feature("hurricane", 2, false);
  report("hurricane", "eyewall", "kde", o);
  EXPECT_GE(o.dice, 0.80);
}

// The lock rule (sampling/lock.hpp) with the KDE HDTF: the channel joins the salt dome and
// the eyewall (the channel's lasso is distinctive in the instantaneous amplitude alone;
// the other attributes describe the layers around it as much as the fill).
TEST(SamplingIntegration, LockRule_ChannelSaltDomeEyewall_KdeDiceAtLeast080) {
  const struct {
    const char* data;
    const char* name;
    Label id;
  } features[] = {{"seismic", "channel", 1}, {"seismic", "salt dome", 2}, {"hurricane", "eyewall", 2}};
  for (const auto& f : features) {
    const Outcome o = run_feature(f.data, f.id, false, true);
    report(f.data, f.name, "kde+rule", o);
    EXPECT_GE(o.dice, 0.80) << f.data << " " << f.name;
  }
}

// The features no variant extracts with one lasso (see docs/sampling.md, "Results on the
// synthetic datasets", for why); run with --gtest_also_run_disabled_tests to see the
// numbers of every feature and variant (the table in docs/sampling.md).
TEST(SamplingIntegration, DISABLED_AllFeatures_BestVariant_DiceAtLeast080) {
  const struct {
    const char* data;
    const char* name;
    Label id;
  } all[] = {{"seismic", "channel", 1}, {"seismic", "salt dome", 2}, {"seismic", "fault", 3},
             {"hurricane", "eye", 1},   {"hurricane", "eyewall", 2}, {"hurricane", "rain bands", 3}};
  for (const auto& f : all) {
    double best = 0;
    for (bool rule : {false, true})
      for (bool gmm : {false, true}) {
        const Outcome o = run_feature(f.data, f.id, gmm, rule);
        report(f.data, f.name, gmm ? (rule ? "gmm+rule" : "gmm") : (rule ? "kde+rule" : "kde"), o);
        best = std::max(best, o.dice);
      }
    EXPECT_GE(best, 0.80) << f.data << " " << f.name;
  }
}

}  // namespace
