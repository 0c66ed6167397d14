// GuideME (§5) speed: the boundary confidence of a 256^2 slice, a live-wire cursor update
// (a walk up the shortest-path tree), TF tuning + 3D connected components for one feature
// of the 6-million-voxel, 4-attribute synthetic tumour, and 3D connected-component
// labelling throughput (MVx/s) on random and smooth 256^3 masks for 6/18/26-connectivity.
// The masks are the ones bench/peers/cc.py and bench/peers/itk_cc label:
//   random: voxel i (memory order) is set when splitmix64(i) has its lowest bit set;
//   smooth: sin(2 pi x/37) + sin(2 pi y/29 + 1) + sin(2 pi z/23 + 2) + 0.5 sin(2 pi (x+y+z)/53) > 0.3.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <random>

#include "mvtf/guideme/evaluate.hpp"
#include "mvtf/guideme/guideme.hpp"
#include "mvtf/guideme/prompts.hpp"
#include "mvtf/imgproc/connected_components.hpp"
#include "mvtf/synth/synth.hpp"

using namespace mvtf;

namespace {

// A 256^2 slice: a smooth background with two discs and a ring, plus uniform noise, on an
// attribute range of [0, 1].
Image<float> test_slice(int n) {
  Image<float> img(n, n);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> noise(-0.03f, 0.03f);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      float v = 0.3f + 0.1f * std::sin(x * 0.05f) * std::cos(y * 0.04f);
      if (std::hypot(x - 0.35 * n, y - 0.4 * n) < 0.15 * n) v = 0.8f;
      if (std::hypot(x - 0.7 * n, y - 0.6 * n) < 0.1 * n) v = 0.6f;
      const double r = std::hypot(x - 0.6 * n, y - 0.3 * n);
      if (r > 0.06 * n && r < 0.09 * n) v = 0.9f;
      img(x, y) = v + noise(rng);
    }
  return img;
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

Volume<std::uint8_t> cc_mask(int n, bool smooth) {
  Grid g;
  g.dims = {n, n, n};
  Volume<std::uint8_t> m(g);
  constexpr double tau = 2 * std::numbers::pi;
  for (std::int64_t z = 0; z < n; ++z)
    for (std::int64_t y = 0; y < n; ++y)
      for (std::int64_t x = 0; x < n; ++x) {
        const std::int64_t i = g.offset(x, y, z);
        if (smooth) {
          const double f = std::sin(tau * x / 37) + std::sin(tau * y / 29 + 1) + std::sin(tau * z / 23 + 2) +
                           0.5 * std::sin(tau * (x + y + z) / 53);
          m[i] = f > 0.3 ? 1 : 0;
        } else {
          m[i] = splitmix64(static_cast<std::uint64_t>(i)) & 1;
        }
      }
  return m;
}

}  // namespace

static void BM_BoundaryConfidence(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Image<float> slice = test_slice(n);
  for (auto _ : state) {
    auto b = guideme::attribute_boundary(slice, {0, 1});
    benchmark::DoNotOptimize(b.confidence.pixels.data());
  }
  state.SetItemsProcessed(state.iterations() * n * n);
}
BENCHMARK(BM_BoundaryConfidence)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond);

// Growing the shortest-path tree from a new anchor (once per click).
static void BM_LiveWireSetAnchor(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto conf = guideme::attribute_boundary(test_slice(n), {0, 1}).confidence;
  guideme::LiveWire lw(conf);
  for (auto _ : state) lw.set_anchor({n / 4, n / 4});
  state.SetItemsProcessed(state.iterations() * n * n);
}
BENCHMARK(BM_LiveWireSetAnchor)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond);

// Following the cursor: the path from the anchor to a cursor position that moves around
// the slice, one update per iteration.
static void BM_LiveWireCursorUpdate(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto conf = guideme::attribute_boundary(test_slice(n), {0, 1}).confidence;
  guideme::LiveWire lw(conf);
  lw.set_anchor({n / 4, n / 4});
  int k = 0;
  std::size_t pixels = 0;
  for (auto _ : state) {
    const double t = 0.05 * k++;
    const guideme::Pixel cursor{static_cast<int>(n / 2 + 0.45 * n * std::cos(t)),
                                static_cast<int>(n / 2 + 0.45 * n * std::sin(t))};
    auto path = lw.path_to(cursor);
    pixels += path.size();
    benchmark::DoNotOptimize(path.data());
  }
  state.counters["path_pixels"] = static_cast<double>(pixels) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_LiveWireCursorUpdate)->Arg(256)->Arg(512)->Unit(benchmark::kMicrosecond);

namespace {
// The tumour core of the synthetic tumour (160x216x176 = 6.08 M voxels, 4 attributes) with
// its lasso on the slice of largest truth area, from 12 truth-contour anchors.
struct TumorCase {
  Dataset d;
  Axis axis = Axis::Z;
  std::int64_t index = 0;
  Image<std::uint8_t> lasso;
  TumorCase() {
    d = synth::make_dataset("tumor", {});
    const std::vector<Label> core{8, 9};
    index = guideme::largest_label_slice(*d.labels, core, axis);
    const auto conf = guideme::boundary_confidence(d.attributes, axis, index, {"T1c"});
    const auto truth = extract_slice<Label>(d.labels->voxels().view(), axis, index);
    const auto anchors = guideme::place_truth_anchors(truth, core, conf, {});
    const auto [w, h] = slice_shape(d.attributes.grid(), axis);
    lasso = guideme::lasso_image(guideme::closed_live_wire(conf, anchors), w, h);
  }
};
const TumorCase& tumor_case() {
  static const TumorCase c;
  return c;
}
}  // namespace

// What follows the lasso: Alg. 5.1/5.2 on the slice, then classification of the volume and
// the 3D components (26-connectivity), into a reused output buffer. Arguments: full scan
// (0/1) and tuning depth (TuningParams; 0, 0 is the reference's tuning).
static void BM_TuneAndExtract_Tumor6M(benchmark::State& state) {
  const TumorCase& c = tumor_case();
  Volume<std::uint8_t> out(c.d.attributes.grid());
  imgproc::ComponentRuns runs;
  guideme::TuningParams params;
  params.full_scan = state.range(0) != 0;
  params.depth = static_cast<int>(state.range(1));
  double tune_ms = 0, classify_ms = 0, label_ms = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto t = guideme::tune_binary_tf(c.d.attributes, {}, c.axis, c.index, c.lasso, params);
    tune_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const auto e = guideme::extract_feature(c.d.attributes, t.tf, c.axis, c.index, c.lasso,
                                            imgproc::Connectivity::c26, out.view(), runs);
    classify_ms += e.classify_ms;
    label_ms += e.label_ms;
    benchmark::DoNotOptimize(e.voxels);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["tune_ms"] = tune_ms / n;
  state.counters["classify_ms"] = classify_ms / n;
  state.counters["components_ms"] = label_ms / n;
  state.SetItemsProcessed(state.iterations() * c.d.attributes.grid().voxel_count());
}
BENCHMARK(BM_TuneAndExtract_Tumor6M)
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({1, 8})
    ->Args({1, 16})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Full labelling (a label per voxel) of a 256^3 mask into a reused buffer.
namespace {
// The speed lines: a BraTS-sized volume (240 x 240 x 155 = 8.93 M voxels) with the
// judge's two channels (FLAIR, T1c of the tumour phantom at that size), the whole tumour's
// lasso from 12 anchors on the truth's outline (no snapping), and a corrective prompt.
struct BratsCase {
  MultiVolume mv;
  Dataset d;
  guideme::Prompt first;
  BratsCase() {
    synth::SynthOptions o;
    o.size = {240, 240, 155};
    d = synth::make_dataset("tumor", o);
    for (const char* name : {"FLAIR", "T1c"}) mv.add(name, d.attributes[name].volume);
    const std::vector<Label> whole{7, 8, 9};
    first.index = guideme::largest_label_slice(*d.labels, whole, Axis::Z);
    const auto truth = extract_slice<Label>(d.labels->voxels().view(), Axis::Z, first.index);
    guideme::AnchorPlacement a;
    a.snap_radius = 0;
    first.points = guideme::place_truth_anchors(truth, whole, Image<float>(truth.width, truth.height, 0), a);
  }
};
const BratsCase& brats_case() {
  static const BratsCase c;
  return c;
}
}  // namespace

// The first extraction with the defaults (confidence, live-wire, evidence tuning,
// classification, components, leak control, holes): the issue asks <= 250 ms on 2 cores.
static void BM_GuideMe_First_Brats2x9M(benchmark::State& state) {
  const BratsCase& c = brats_case();
  guideme::GuideMeInput in;
  in.index = c.first.index;
  in.boundary = {"FLAIR"};
  in.anchors = c.first.points;
  for (auto _ : state) benchmark::DoNotOptimize(guideme::run_guideme(c.mv, in).extraction.voxels);
}
BENCHMARK(BM_GuideMe_First_Brats2x9M)->Unit(benchmark::kMillisecond)->UseRealTime();

// One corrective prompt (an exclude stroke on another slice; the issue asks <= 100 ms).
static void BM_GuideMe_Prompt_Brats2x9M(benchmark::State& state) {
  const BratsCase& c = brats_case();
  guideme::PromptSession session(c.mv, {"FLAIR"}, {}, c.first);
  guideme::Prompt p;
  p.kind = guideme::PromptKind::exclude;
  p.shape = guideme::PromptShape::stroke;
  p.axis = Axis::Y;
  p.index = 120;
  p.points = {{10, 10}, {20, 10}};
  for (auto _ : state) {
    session.add(p);
    benchmark::DoNotOptimize(session.result().extraction.voxels);
  }
}
BENCHMARK(BM_GuideMe_Prompt_Brats2x9M)->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_ConnectedComponents3D(benchmark::State& state) {
  const bool smooth = state.range(0) != 0;
  const auto conn = imgproc::parse_connectivity(static_cast<int>(state.range(1)));
  const int n = 256;
  const auto mask = cc_mask(n, smooth);
  Volume<std::int32_t> labels(mask.grid());
  std::int32_t count = 0;
  for (auto _ : state) count = imgproc::label_components(mask.view(), conn, labels.view());
  state.counters["components"] = count;
  state.SetItemsProcessed(state.iterations() * mask.size());
  state.SetLabel(smooth ? "smooth" : "random");
}
BENCHMARK(BM_ConnectedComponents3D)
    ->ArgsProduct({{0, 1}, {6, 18, 26}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Runs and union-find only, what 3D extraction does (no label per voxel is written).
static void BM_ComponentRuns3D(benchmark::State& state) {
  const bool smooth = state.range(0) != 0;
  const auto mask = cc_mask(256, smooth);
  imgproc::ComponentRuns runs;
  for (auto _ : state) {
    runs.build(mask.view(), imgproc::Connectivity::c26);
    benchmark::DoNotOptimize(runs.count());
  }
  state.SetItemsProcessed(state.iterations() * mask.size());
  state.SetLabel(smooth ? "smooth" : "random");
}
BENCHMARK(BM_ComponentRuns3D)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
