// Sample-based TFs (§4.3): the KDE HDTF of 5 adjacent pairs at 256² from 50 000 samples
// (6 attributes), FastMap + k-means + EM (k = 3) on the same 50 000 samples, and the magic
// wand on a 512² slice with T = 100 — the speed targets (10 ms, 50 ms, 30 ms on 2
// cores). The samples are three correlated 6-D clusters plus 5 % uniform outliers, like a
// lasso over a feature and some of its surroundings.
//
// MVTF_BENCH_DUMP=DIR writes, for bench/peers/sampling_sklearn.py and
// sampling_scipy_kde.py: DIR/samples.f64 (50 000 × 6, row-major, attribute units in
// [0, 1]), DIR/projected.f64 (the FastMap coordinates, 50 000 × 2), DIR/init.json (the
// k-means initialisation of the EM: weights, means, covariances) and DIR/fit.json (mvtf's
// EM result: iterations, mean log-likelihood), DIR/kde_pair0.f32 (mvtf's binned KDE of
// pair 0 on the 256² bin grid) and DIR/kde.json (its bandwidth).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include <tbb/global_control.h>

#include "mvtf/learn/fastmap.hpp"
#include "mvtf/learn/gmm.hpp"
#include "mvtf/learn/kde.hpp"
#include "mvtf/sampling/generate.hpp"
#include "mvtf/sampling/selection.hpp"

namespace {

using namespace mvtf;

constexpr std::size_t kSamples = 50000, kAttributes = 6;

SampleSet make_samples() {
  std::mt19937_64 rng(2024);
  auto uniform = [&] { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  auto normal = [&] { return std::sqrt(-2 * std::log(uniform())) * std::cos(2 * 3.14159265358979 * uniform()); };
  SampleSet s;
  for (std::size_t k = 0; k < kAttributes; ++k) {
    s.attributes.push_back("a" + std::to_string(k));
    s.ranges.push_back({0, 1});
  }
  const double centres[3][kAttributes] = {{0.30, 0.55, 0.40, 0.62, 0.35, 0.50},
                                          {0.45, 0.40, 0.52, 0.48, 0.58, 0.42},
                                          {0.38, 0.62, 0.30, 0.55, 0.47, 0.66}};
  for (std::size_t i = 0; i < kSamples; ++i) {
    const bool outlier = i % 20 == 19;
    const std::size_t c = i % 3;
    const double shared = normal();  // correlates the attributes within a cluster
    for (std::size_t k = 0; k < kAttributes; ++k) {
      const double v = outlier ? uniform() : centres[c][k] + 0.03 * (0.6 * shared + 0.8 * normal());
      s.values.push_back(static_cast<float>(std::clamp(v, 0.0, 1.0)));
    }
    s.voxels.push_back({static_cast<std::int64_t>(i), 0, 0});
  }
  return s;
}

const SampleSet& samples() {
  static const SampleSet s = make_samples();
  return s;
}

const char* dump_dir() { return std::getenv("MVTF_BENCH_DUMP"); }

// Arg 0 of every benchmark: the threads oneTBB may use. With 1, the CPU time Google
// Benchmark reports (the benchmark thread's) is all the work, which stays meaningful when
// other jobs load the machine.
tbb::global_control threads(const benchmark::State& state) {
  return tbb::global_control(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(state.range(0)));
}

void BM_KdeHdtf5Pairs(benchmark::State& state) {
  const auto limit = threads(state);
  const SampleSet& s = samples();
  const auto axes = hdtf_axes(s);
  for (auto _ : state) {
    HdGroup g = kde_hdtf_group(s, axes, TfGroup{1, "f", {}});
    benchmark::DoNotOptimize(g.pairs.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kSamples));
  if (const char* d = dump_dir()) {
    const auto x = s.bin_coordinates(0, 256), y = s.bin_coordinates(1, 256);
    const Kde2D k = kde_2d_binned(x, y, {}, 256);
    std::ofstream(std::string(d) + "/kde_pair0.f32", std::ios::binary)
        .write(reinterpret_cast<const char*>(k.density.data()), static_cast<std::streamsize>(k.density.size() * 4));
    std::ofstream(std::string(d) + "/kde.json") << nlohmann::json{{"bandwidth", k.bandwidth}}.dump();
  }
}
BENCHMARK(BM_KdeHdtf5Pairs)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// One pair, binned KDE only (no normalisation), for the per-pair cost.
void BM_KdeBinnedPair(benchmark::State& state) {
  const auto limit = threads(state);
  const SampleSet& s = samples();
  const auto x = s.bin_coordinates(0, 256), y = s.bin_coordinates(1, 256);
  for (auto _ : state) {
    Kde2D k = kde_2d_binned(x, y, {}, 256);
    benchmark::DoNotOptimize(k.density.data());
  }
}
BENCHMARK(BM_KdeBinnedPair)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FastMapEm(benchmark::State& state) {
  const auto limit = threads(state);
  const SampleSet& s = samples();
  const std::vector<double> pts = s.as_doubles();
  int iterations = 0;
  for (auto _ : state) {
    const FastMapResult fm = fastmap(PointsView{pts.data(), kSamples, kAttributes}, s.ranges);
    const GaussianMixture g = fit_gmm(PointsView{fm.coordinates.data(), kSamples, 2}, {}, GmmOptions{});
    iterations = g.iterations;
    benchmark::DoNotOptimize(g.log_likelihood);
  }
  state.counters["em_iterations"] = iterations;
  if (const char* d = dump_dir()) {
    const FastMapResult fm = fastmap(PointsView{pts.data(), kSamples, kAttributes}, s.ranges);
    const PointsView pv{fm.coordinates.data(), kSamples, 2};
    const KMeansResult km = kmeans(pv, {}, KMeansOptions{});
    const GaussianMixture init = gmm_from_labels(pv, {}, km.labels, 3);
    const GaussianMixture fit = fit_gmm(pv, {}, init, GmmOptions{});
    std::ofstream(std::string(d) + "/samples.f64", std::ios::binary)
        .write(reinterpret_cast<const char*>(pts.data()), static_cast<std::streamsize>(pts.size() * 8));
    std::ofstream(std::string(d) + "/projected.f64", std::ios::binary)
        .write(reinterpret_cast<const char*>(fm.coordinates.data()),
               static_cast<std::streamsize>(fm.coordinates.size() * 8));
    nlohmann::json j;
    for (const auto& c : init.components) {
      j["weights"].push_back(c.weight);
      j["means"].push_back({c.mean(0), c.mean(1)});
      j["covariances"].push_back({{c.covariance(0, 0), c.covariance(0, 1)}, {c.covariance(1, 0), c.covariance(1, 1)}});
    }
    std::ofstream(std::string(d) + "/init.json") << j.dump();
    std::ofstream(std::string(d) + "/fit.json")
        << nlohmann::json{{"iterations", fit.iterations}, {"mean_log_likelihood", fit.mean_log_likelihood},
                          {"kmeans_iterations", km.iterations}}
               .dump();
  }
}
BENCHMARK(BM_FastMapEm)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The parts: FastMap alone, and EM alone from the k-means initialisation (what the
// scikit-learn peer times).
void BM_FastMap(benchmark::State& state) {
  const auto limit = threads(state);
  const SampleSet& s = samples();
  const std::vector<double> pts = s.as_doubles();
  for (auto _ : state) {
    FastMapResult fm = fastmap(PointsView{pts.data(), kSamples, kAttributes}, s.ranges);
    benchmark::DoNotOptimize(fm.coordinates.data());
  }
}
BENCHMARK(BM_FastMap)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EmFromKMeansInit(benchmark::State& state) {
  const auto limit = threads(state);
  const SampleSet& s = samples();
  const std::vector<double> pts = s.as_doubles();
  const FastMapResult fm = fastmap(PointsView{pts.data(), kSamples, kAttributes}, s.ranges);
  const PointsView pv{fm.coordinates.data(), kSamples, 2};
  const GaussianMixture init = gmm_from_labels(pv, {}, kmeans(pv, {}, KMeansOptions{}).labels, 3);
  for (auto _ : state) {
    GaussianMixture g = fit_gmm(pv, {}, init, GmmOptions{});
    benchmark::DoNotOptimize(g.log_likelihood);
  }
}
BENCHMARK(BM_EmFromKMeansInit)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// A 512² slice: smooth background with noise and a bright disc of radius 120; arg 1 = 0: a
// short stroke inside the disc (the box the diffusion can reach grows from the stroke),
// 1: a stroke across the whole slice (every pixel in play from the first step).
void BM_MagicWand512(benchmark::State& state) {
  const auto limit = threads(state);
  Image<float> im(512, 512);
  std::mt19937_64 rng(7);
  std::normal_distribution<float> noise(0, 6);
  for (int y = 0; y < 512; ++y)
    for (int x = 0; x < 512; ++x) {
      const bool in = (x - 256) * (x - 256) + (y - 256) * (y - 256) < 120 * 120;
      im(x, y) = (in ? 190.0f : 60.0f + 0.1f * static_cast<float>(x)) + noise(rng);
    }
  const std::vector<imgproc::Pixel> stroke =
      state.range(1) == 0 ? std::vector<imgproc::Pixel>{{236, 256}, {276, 256}}
                          : std::vector<imgproc::Pixel>{{0, 0}, {511, 511}, {0, 511}, {511, 0}};
  MagicWandParams p;  // T = 100
  for (auto _ : state) {
    Image<std::uint8_t> m = magic_wand(im, Range{0, 255}, stroke, p);
    benchmark::DoNotOptimize(m.pixels.data());
  }
  state.SetItemsProcessed(state.iterations() * 512 * 512 * p.iterations);
}
BENCHMARK(BM_MagicWand512)->Args({1, 0})->Args({2, 0})->Args({1, 1})->Args({2, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
