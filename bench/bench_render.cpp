// Ray caster timings (issue 7): an 800x800 frame of the synth tumour phantom at 256³ with
// 4 attributes (FLAIR, T1, T1c, T2) and the HDTF of docs/examples/tumor-hdtf.json, with
// directional occlusion shading; the coarse progressive frame; what empty-space skipping
// saves; the cost of a TF change (macro-cell visibility) and of the occlusion sweep; and
// the VTK-equivalent scene (one attribute, a 1D TF, the same sample distance) that
// bench/peers/vtk_render.py renders with vtkFixedPointVolumeRayCastMapper.
//
// The VTK peer reads the T1c volume this benchmark writes to $MVTF_BENCH_RENDER_NRRD
// (default /tmp/mvtf_bench_t1c.nrrd), so both sides ray cast the same voxels.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <memory>

#include "mvtf/io/nrrd.hpp"
#include "mvtf/render/raycaster.hpp"
#include "mvtf/synth/synth.hpp"
#include "mvtf/tf/tf_json.hpp"

namespace {

using namespace mvtf;
using namespace mvtf::render;

// Unit voxels (the phantom's own spacing is FOV / size, anisotropic at 256³), so that
// "0.5 voxel" means the same sample count on both sides.
Grid unit_grid(Grid g) {
  g.spacing = {1, 1, 1};
  g.origin = {0, 0, 0};
  g.direction = kIdentity3;
  return g;
}

std::shared_ptr<const MultiVolume> tumor256() {
  static const std::shared_ptr<const MultiVolume> mv = [] {
    synth::SynthOptions o;
    o.size = {256, 256, 256};
    auto d = std::make_shared<MultiVolume>(synth::make_tumor(o).attributes);
    AnyVolume t1c = to_any(*(*d)["T1c"].volume);
    t1c.grid = unit_grid(t1c.grid);
    io::NrrdWriteOptions raw;
    raw.gzip = false;  // the peer script reads the raw payload with NumPy
    const char* path = std::getenv("MVTF_BENCH_RENDER_NRRD");
    io::write_nrrd(path ? path : "/tmp/mvtf_bench_t1c.nrrd", t1c, raw);
    return d;
  }();
  return mv;
}

std::shared_ptr<const SampleSource> source() {
  return std::make_shared<MultiVolumeSource>(tumor256(), unit_grid(tumor256()->grid()));
}

TransferFunction hdtf() {
  const auto repo = std::filesystem::path(__FILE__).parent_path().parent_path();
  return read_tf((repo / "docs/examples/tumor-hdtf.json").string());
}

// The scene both sides render: T1c, piecewise-linear opacity per unit voxel
// (0 below 0.5, 0.05 at 0.7, 0.8 at 1.0; the same points in vtk_render.py), gray colour.
TransferFunction peer_tf() {
  OneDimensionalTF k;
  k.tf.attribute = {"T1c", Range{0, 1}};
  k.tf.points = {{0.5f, {0.5f, 0.5f, 0.5f}, 0}, {0.7f, {0.8f, 0.8f, 0.8f}, 0.05f}, {1.0f, {1, 1, 1}, 0.8f}};
  TransferFunction tf;
  tf.kind = k;
  return tf;
}

RenderSettings settings(Shading shading, int coarse = 0) {
  RenderSettings s;
  s.width = s.height = 800;
  s.step = 0.5;
  s.shading = shading;
  s.coarse_level = coarse;
  return s;
}

void frame_loop(benchmark::State& state, const Renderer& r, const RenderSettings& s) {
  const Camera cam = Camera::framing(r.source().grid(), 30, 20);
  Frame f = r.render(cam, s);  // warm: shading volumes, page faults of the image
  for (auto _ : state) {
    r.render_into(cam, s, f);
    benchmark::DoNotOptimize(f.image.pixels.data());
  }
  state.counters["samples"] = static_cast<double>(f.samples);
  state.counters["Mpix/s"] =
      benchmark::Counter(static_cast<double>(s.width) * s.height / 1e6, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_RenderHdtf(benchmark::State& state) {
  Renderer r(source());
  r.set_tf(hdtf());
  RenderSettings s = settings(static_cast<Shading>(state.range(0)), static_cast<int>(state.range(1)));
  s.empty_space_skipping = state.range(2) != 0;
  frame_loop(state, r, s);
}
// (shading, coarse level, skipping)
BENCHMARK(BM_RenderHdtf)
    ->ArgNames({"shading", "coarse", "skip"})
    ->Args({static_cast<int>(Shading::occlusion), 0, 1})
    ->Args({static_cast<int>(Shading::occlusion), 2, 1})
    ->Args({static_cast<int>(Shading::occlusion), 0, 0})
    ->Args({static_cast<int>(Shading::none), 0, 1})
    ->Args({static_cast<int>(Shading::phong), 0, 1})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// The VTK-equivalent scene: shading none / phong, step 0.5 voxel, 800x800.
void BM_RenderPeerScene(benchmark::State& state) {
  Renderer r(source());
  r.set_tf(peer_tf());
  RenderSettings s = settings(static_cast<Shading>(state.range(0)));
  s.empty_space_skipping = state.range(1) != 0;
  frame_loop(state, r, s);
}
// (shading, skipping); vtk_render.py runs the skipping ones.
BENCHMARK(BM_RenderPeerScene)
    ->ArgNames({"shading", "skip"})
    ->Args({static_cast<int>(Shading::none), 1})
    ->Args({static_cast<int>(Shading::phong), 1})
    ->Args({static_cast<int>(Shading::none), 0})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// A TF change: compile, macro-cell visibility from the min/max grid (the min/max grid
// itself is built on the first set_tf and kept).
void BM_SetTf(benchmark::State& state) {
  Renderer r(source());
  const TransferFunction tf = hdtf();
  r.set_tf(tf);
  for (auto _ : state) r.set_tf(tf);
}
BENCHMARK(BM_SetTf)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// A TF change followed by the first occlusion-shaded frame: opacity at half resolution
// plus one DOS sweep, then the frame.
void BM_SetTfAndFirstOcclusionFrame(benchmark::State& state) {
  Renderer r(source());
  const TransferFunction tf = hdtf();
  const Camera cam = Camera::framing(r.source().grid(), 30, 20);
  const RenderSettings s = settings(Shading::occlusion);
  for (auto _ : state) {
    r.set_tf(tf);
    benchmark::DoNotOptimize(r.render(cam, s).samples);
  }
}
BENCHMARK(BM_SetTfAndFirstOcclusionFrame)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace
