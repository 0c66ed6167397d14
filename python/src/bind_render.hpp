// Shared by the bindings that take a renderer (render, sampling's screen seeds).
#pragma once

#include <mutex>

#include "bindings.hpp"
#include "mvtf/render/raycaster.hpp"
#include "mvtf/store/cache.hpp"

namespace mvtf::python {

// mvtf.render.Renderer: a Renderer over a snapshot of the dataset's attribute list (the
// volumes themselves are shared, so writes through NumPy views show in later frames;
// attributes added to the dataset afterwards do not).
//
// Over a store (mvtf.store.renderer) it samples a brick cache instead: each frame starts
// with the cache's begin_frame() (evictions happen only between frames), and a frame that
// had to fall back to coarser bricks can be refined by rendering again once they loaded.
struct PyRenderer {
  explicit PyRenderer(const PyDataset& d) : renderer(std::make_shared<MultiVolume>(d.attributes)) {}
  PyRenderer(std::shared_ptr<const render::SampleSource> source, std::shared_ptr<store::BrickCache> c)
      : renderer(std::move(source)), cache(std::move(c)) {}
  render::Renderer renderer;
  std::shared_ptr<store::BrickCache> cache;  // null: in-core
  std::mutex frames;  // one cache frame at a time
};

}  // namespace mvtf::python
