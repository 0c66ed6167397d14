// The CPU volume ray caster (§4.5, §5.4, §6.1): front-to-back compositing of a scene made
// of up to three layers, evaluated per trilinear sample in this order of precedence:
//
//   tags     a LabelVolume rendered smoothly (§4.5: the largest tag of the 8 neighbours
//            -> 1, the others -> 0, trilinear, > 0.5 -> that tag's colour and opacity)
//   tf       any TF of the TF model through CompiledTF::sample() of the trilinearly
//            interpolated attribute values (post-classification); a ProjectedTF
//            (Gaussian TFs in a projected space, §4.3.3) through a classification
//            precomputed at set_tf, its RGBA volume interpolated trilinearly
//   context  a TF (usually 1D over the context attribute, e.g. seismic amplitude)
//            rendered translucently (its opacity scaled) where no tag and no TF applies
//
// with opacity correction for the step (α' = 1 - (1 - α)^(Δ/Δ0), Δ0 = one voxel),
// early ray termination, empty-space skipping over a macro-cell grid (min/max of every
// attribute per 8³ cell, built once per source; per-cell visibility rebuilt by every
// set_*, only around the changed voxels by update_tags), and shading: directional occlusion (default), Phong, or none. render() is
// multi-threaded over 16x16 pixel tiles (oneTBB) and deterministic: a pixel's value
// does not depend on the thread count or the tile order.
//
// Usage (the CLI, the server's 3D view, the store's out-of-core frames):
//
//   Renderer r(std::make_shared<MultiVolume>(mv));   // or any SampleSource
//   r.set_tf(tf);                                    // compiles against the source
//   Camera cam = Camera::framing(mv.grid(), 30, 20);
//   RenderSettings s; s.width = s.height = 800;
//   Frame f = r.render(cam, s, progress);            // Cancelled if progress's token is set
//
// Progressive rendering: render with coarse_level = 2 (a 4x smaller image and 4x larger
// step, data level 2; upsampled to width x height) while the
// camera moves, then coarse_level = 0 when it rests. LatestFrame hands each request a
// token and cancels the one before, so a newer request cancels an older frame.
//
// Threading: set_* must not run concurrently with render(); render(), sample_rgba() and
// voxel_rgba() are const and may run concurrently with each other.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "mvtf/core/labels.hpp"
#include "mvtf/core/progress.hpp"
#include "mvtf/io/image.hpp"
#include "mvtf/render/camera.hpp"
#include "mvtf/render/sample_source.hpp"
#include "mvtf/tf/compiled_tf.hpp"

namespace mvtf::render {

enum class Shading {
  none,       // emission-absorption only
  occlusion,  // directional occlusion shading (see raycaster.cpp for the method)
  phong       // Blinn-Phong with a headlight, gradients by central differences of opacity
};
// "none", "occlusion", "phong"; ArgumentError otherwise.
Shading shading_from_string(const std::string& name);

struct PhongParams {
  float ambient = 0.35f, diffuse = 0.65f, specular = 0.25f, shininess = 24;
};

struct RenderSettings {
  int width = 512, height = 512;  // final image size
  double step = 0.5;              // sample distance in voxels (of the smallest spacing)
  Shading shading = Shading::occlusion;
  Rgba background{0, 0, 0, 1};  // composited behind the volume (alpha 0: transparent)
  float termination = 0.99f;    // early ray termination at this accumulated opacity
  // Progressive rendering: 0 = full frame; l > 0 renders (width >> l) x (height >> l)
  // rays with step · 2^l, reads data level l and upsamples bilinearly to width x height.
  // Level l: an in-core source's 2^l-block averages (built on first use, kept until the
  // next set_*). A multiresolution source (a store) is read at each ray's footprint level
  // (raycaster.cpp), here at least l, with the step scaled to it. A coarse frame is a
  // preview: features thinner than 2^l voxels may be missed or blurred.
  int coarse_level = 0;
  bool empty_space_skipping = true;  // off only to measure what it saves
  // Clip plane: only world points x with n·x + d >= 0 are drawn ({n_x, n_y, n_z, d}),
  // e.g. to look inside a closed surface.
  std::optional<std::array<double, 4>> clip;
  // Directional occlusion: how dark fully occluded material gets (0 = no shading, 1 =
  // black) and the opening of the occlusion cone (radius grows by this many voxels per
  // voxel travelled towards the eye).
  float occlusion_strength = 0.8f;
  float occlusion_spread = 0.5f;
  PhongParams phong;
};

// One rendered frame: RGBA8 (straight alpha, composited over the background), the data
// level the coarsest sample was read from, the number of samples taken, and how many
// source reads were answered from a coarser level than their ray's footprint asked for
// (bricks not resident yet, now requested: render again later to refine; 0 once refined).
struct Frame {
  io::Raster image;  // channels = 4
  int level_used = 0;
  std::uint64_t samples = 0;
  std::uint64_t coarser_reads = 0;
};

// Voxels lo..hi of a grid, both corners inclusive (empty where some lo > hi).
struct VoxelBox {
  Index3 lo{0, 0, 0}, hi{-1, -1, -1};
  bool empty() const { return lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2]; }
};

class Renderer {
 public:
  explicit Renderer(std::shared_ptr<const SampleSource> source);
  explicit Renderer(std::shared_ptr<const MultiVolume> volumes);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const SampleSource& source() const { return *source_; }

  // The main TF (any kind of the TF model), compiled against the source's attributes
  // (ArgumentError naming a missing attribute). A ProjectedTF needs an in-core source
  // (its classification is precomputed over the volume; ArgumentError otherwise).
  void set_tf(const TransferFunction& tf);
  void clear_tf();
  // Tags (same dims as the source grid, else ArgumentError), coloured by the label
  // table (default_label_color for ids it lacks), `opacity` per unit voxel; `hidden`
  // ids are not drawn.
  void set_tags(std::shared_ptr<const LabelVolume> tags, float opacity = 1, std::vector<Label> hidden = {});
  // The caller changed the voxels of the volume it passed to set_tags (it keeps a mutable
  // handle) only inside `changed`, and perhaps its label table and `hidden`: the same
  // renderer state as set_tags(that volume, the same opacity, hidden), but where no id's
  // visibility changed only the macro cells around `changed` are rescanned and the
  // shading caches are patched there (occlusion sweeps resume at the first changed
  // slice); the coarse-level pyramid is kept. ArgumentError without tags.
  void update_tags(const VoxelBox& changed, std::vector<Label> hidden = {});
  // The same for changes scattered over several boxes (e.g. one per changed 8³ block):
  // only the cells around each box are rescanned.
  void update_tags(const std::vector<VoxelBox>& changed, std::vector<Label> hidden = {});
  void clear_tags();
  // The context layer: its TF's opacity is multiplied by opacity_scale (translucent).
  void set_context(const TransferFunction& tf, float opacity_scale = 0.3f);
  void clear_context();
  bool has_tf() const;
  bool has_tags() const;
  bool has_context() const;

  // The unshaded classified sample at level-0 continuous index point p (layers in
  // precedence order; opacity per unit voxel, i.e. before step correction).
  Rgba sample_rgba(const Point3f& p) const;
  // The classification of voxel v itself (no interpolation): what picking tests.
  Rgba voxel_rgba(const Index3& v) const;

  // Renders a frame; Cancelled (from progress) when its token is set, checked per row
  // of tiles. ArgumentError for a size < 1 or > 16384, a step <= 0, a coarse level
  // outside [0, 8].
  Frame render(const Camera& camera, const RenderSettings& settings, const Progress& progress = {}) const;
  // The same into `frame`, reusing its pixel buffer (a server or an animation renders
  // frame after frame without touching fresh memory).
  void render_into(const Camera& camera, const RenderSettings& settings, Frame& frame,
                   const Progress& progress = {}) const;

  struct Impl;

 private:
  std::shared_ptr<const SampleSource> source_;
  std::unique_ptr<Impl> impl_;
};

// render_frame(r, camera, settings, progress) == r.render(camera, settings, progress).
Frame render_frame(const Renderer& renderer, const Camera& camera, const RenderSettings& settings,
                   const Progress& progress = {});

// Hands each new frame request a fresh cancellation token and cancels the previous one,
// so a frame superseded by a newer request stops (the server's 3D view). Requests the
// client numbers (seq > 0, increasing) may reach the server out of order: one older than
// the newest seen gets a token cancelled already, so it cannot cancel the newer frame.
class LatestFrame {
 public:
  std::shared_ptr<CancelToken> next(std::uint64_t seq = 0);

 private:
  std::mutex mutex_;
  std::shared_ptr<CancelToken> current_;
  std::uint64_t newest_ = 0;
};

}  // namespace mvtf::render
