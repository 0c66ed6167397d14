// Progressive out-of-core frames: the refinement loop of progressive.hpp.
#include "mvtf/store/progressive.hpp"

namespace mvtf::store {

ProgressiveResult render_until_resident(const render::Renderer& renderer, BrickCache& cache,
                                        const render::Camera& camera, const render::RenderSettings& settings,
                                        int max_frames, const Progress& progress,
                                        const std::function<void(const render::Frame&)>& on_frame) {
  ProgressiveResult r;
  // Frames in a row after which the loaders brought nothing: one may be a full cache whose
  // next begin_frame evicts to make room, two means nothing will come.
  int idle = 0;
  do {
    cache.begin_frame();
    const std::uint64_t loaded = cache.stats().loads;
    r.frame = renderer.render(camera, settings, progress);
    ++r.frames;
    if (on_frame) on_frame(r.frame);
    if (r.frame.coarser_reads == 0) break;
    cache.wait_idle();
    idle = cache.stats().loads == loaded ? idle + 1 : 0;
    r.stalled = idle >= 2;
  } while (!r.stalled && r.frames < max_frames);
  return r;
}

void check_bricks_read(const BrickCache& cache, const std::string& store_path) {
  const CacheStats s = cache.stats();
  if (s.failed_bricks == 0) return;
  throw FormatError(std::to_string(s.failed_bricks) + (s.failed_bricks == 1 ? " brick" : " bricks") +
                        " could not be read and the frame shows coarser data in their place; the first: " +
                        s.first_failure,
                    store_path, "chunk");
}

}  // namespace mvtf::store
