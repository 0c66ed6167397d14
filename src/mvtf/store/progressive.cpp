// Progressive out-of-core frames: the refinement loop of progressive.hpp.
#include "mvtf/store/progressive.hpp"

namespace mvtf::store {

ProgressiveResult render_until_resident(const render::Renderer& renderer, BrickCache& cache,
                                        const render::Camera& camera, const render::RenderSettings& settings,
                                        int max_frames, const Progress& progress,
                                        const std::function<void(const render::Frame&)>& on_frame) {
  ProgressiveResult r;
  do {
    cache.begin_frame();
    r.frame = renderer.render(camera, settings, progress);
    ++r.frames;
    if (on_frame) on_frame(r.frame);
    if (r.frame.coarser_reads > 0) cache.wait_idle();
  } while (r.frame.coarser_reads > 0 && r.frames < max_frames);
  return r;
}

}  // namespace mvtf::store
