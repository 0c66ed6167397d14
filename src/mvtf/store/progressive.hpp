// Progressive out-of-core frames (§6.1.1): a frame samples whatever is resident and asks
// the cache for the rest; the next frame, once the loaders have delivered, draws finer.
// Every front end that renders a store (mvtf render, Python) refines
// through this one loop.
#pragma once

#include <functional>

#include "mvtf/core/progress.hpp"
#include "mvtf/render/raycaster.hpp"
#include "mvtf/store/cache.hpp"

namespace mvtf::store {

struct ProgressiveResult {
  render::Frame frame;  // the last frame drawn
  int frames = 0;       // how many were drawn
  // The last frames still read coarser data and the loaders brought nothing new for them:
  // the bricks they want cannot be read, or do not fit the cache beside the pinned ones.
  bool stalled = false;
};

// Frames of `renderer` (whose source samples `cache`) until one reads every sample from the
// level its ray's footprint asked for (Frame::coarser_reads == 0), or `max_frames` are
// drawn (a cache thrashing between frames must not loop forever). Each frame first marks a
// new cache frame (LRU age); after one that fell back to coarser data the loaders are
// waited for; when two frames in a row brought no brick, refining stops (`stalled`) instead
// of drawing the same frame until `max_frames`. `on_frame` sees every frame as it is drawn.
ProgressiveResult render_until_resident(const render::Renderer& renderer, BrickCache& cache,
                                        const render::Camera& camera, const render::RenderSettings& settings,
                                        int max_frames, const Progress& progress = {},
                                        const std::function<void(const render::Frame&)>& on_frame = {});

// Throws FormatError naming `store_path` and field "chunk" when bricks could not be read
// while `cache` served frames (a missing or corrupt chunk drew a coarser level, or
// nothing, in their place): such a frame is not the data, and no front end passes it off
// as such. Call it once the frame is shown or written.
void check_bricks_read(const BrickCache& cache, const std::string& store_path);

}  // namespace mvtf::store
