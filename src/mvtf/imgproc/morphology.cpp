// Binary morphology (morphology.hpp). The cube's max or min splits into three passes of
// width 3, one per axis, each over lines copied out with one pixel of `outside` at either
// end; hole filling floods the background from the slice's border; the distance is a
// breadth-first search from the mask. Lines and slices run in parallel (TBB).
#include "mvtf/imgproc/morphology.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <functional>
#include <vector>

#include "mvtf/core/error.hpp"

namespace mvtf::imgproc {

namespace {

void running_extreme(VolumeView<std::uint8_t> m, int axis, bool dilate, std::uint8_t outside) {
  const Index3 d = m.dims();
  const std::int64_t n = d[static_cast<std::size_t>(axis)];
  if (n < 2) return;
  const std::int64_t stride = axis == 0 ? 1 : axis == 1 ? d[0] : d[0] * d[1];
  const std::int64_t lines = m.size() / n;
  // Lines are independent: blocks of them in parallel, each with its own copy buffer.
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, lines, 256), [&](const tbb::blocked_range<std::int64_t>& r) {
    std::vector<std::uint8_t> line(static_cast<std::size_t>(n) + 2);
    for (std::int64_t l = r.begin(); l < r.end(); ++l) {
      const std::int64_t start = axis == 0 ? l * d[0] : axis == 1 ? (l % d[0]) + (l / d[0]) * d[0] * d[1] : l;
      std::uint8_t* p = m.data() + start;
      line[0] = line[static_cast<std::size_t>(n) + 1] = outside;
      for (std::int64_t i = 0; i < n; ++i) line[static_cast<std::size_t>(i) + 1] = p[i * stride];
      for (std::int64_t i = 0; i < n; ++i) {
        const std::uint8_t a = line[static_cast<std::size_t>(i)], b = line[static_cast<std::size_t>(i) + 1],
                           c = line[static_cast<std::size_t>(i) + 2];
        p[i * stride] = dilate ? std::max({a, b, c}) : std::min({a, b, c});
      }
    }
  });
}

void cube(VolumeView<std::uint8_t> m, int radius, bool dilate, std::uint8_t outside) {
  if (radius < 0) throw ArgumentError("a morphology radius must be >= 0", {}, "radius");
  for (std::int64_t i = 0; i < m.size(); ++i) m[i] = m[i] != 0;
  for (int r = 0; r < radius; ++r)
    for (int a = 0; a < 3; ++a) running_extreme(m, a, dilate, outside);
}

// Holes of one w x h slice reached through base + x * sx + y * sy; `seen` is scratch.
std::int64_t fill_holes_at(std::uint8_t* base, int w, int h, std::int64_t sx, std::int64_t sy,
                           std::vector<std::uint8_t>& seen, std::vector<std::int32_t>& stack) {
  const auto at = [&](int p) -> std::uint8_t& { return base[(p % w) * sx + (p / w) * sy]; };
  seen.assign(static_cast<std::size_t>(w) * h, 0);
  stack.clear();
  const auto push = [&](int x, int y) {
    const int p = y * w + x;
    if (!seen[static_cast<std::size_t>(p)] && !at(p)) {
      seen[static_cast<std::size_t>(p)] = 1;
      stack.push_back(p);
    }
  };
  for (int x = 0; x < w; ++x) push(x, 0), push(x, h - 1);
  for (int y = 0; y < h; ++y) push(0, y), push(w - 1, y);
  while (!stack.empty()) {
    const int p = stack.back();
    stack.pop_back();
    const int x = p % w, y = p / w;
    if (x > 0) push(x - 1, y);
    if (x + 1 < w) push(x + 1, y);
    if (y > 0) push(x, y - 1);
    if (y + 1 < h) push(x, y + 1);
  }
  std::int64_t filled = 0;
  for (int p = 0; p < w * h; ++p)
    if (!seen[static_cast<std::size_t>(p)] && !at(p)) {
      at(p) = 1;
      ++filled;
    }
  return filled;
}

}  // namespace

void dilate_cube(VolumeView<std::uint8_t> mask, int radius) { cube(mask, radius, true, 0); }

void erode_cube(VolumeView<std::uint8_t> mask, int radius, bool outside_full) {
  cube(mask, radius, false, outside_full ? 1 : 0);
}

std::int64_t fill_slice_holes(VolumeView<std::uint8_t> mask, Axis axis) {
  const Index3 d = mask.dims();
  const std::int64_t sx = 1, sy = d[0], sz = d[0] * d[1];
  // Slices are independent: in parallel, each block with its own scratch.
  return tbb::parallel_reduce(
      tbb::blocked_range<std::int64_t>(0, slice_count(mask.grid(), axis)), std::int64_t{0},
      [&](const tbb::blocked_range<std::int64_t>& r, std::int64_t filled) {
        std::vector<std::uint8_t> seen;
        std::vector<std::int32_t> stack;
        for (std::int64_t k = r.begin(); k < r.end(); ++k) {
          // The slice's columns and rows as core/slice.hpp lays them out.
          switch (axis) {
            case Axis::X:
              filled += fill_holes_at(mask.data() + k * sx, static_cast<int>(d[1]), static_cast<int>(d[2]), sy, sz, seen, stack);
              break;
            case Axis::Y:
              filled += fill_holes_at(mask.data() + k * sy, static_cast<int>(d[0]), static_cast<int>(d[2]), sx, sz, seen, stack);
              break;
            case Axis::Z:
              filled += fill_holes_at(mask.data() + k * sz, static_cast<int>(d[0]), static_cast<int>(d[1]), sx, sy, seen, stack);
              break;
          }
        }
        return filled;
      },
      std::plus<>());
}

std::int64_t fill_holes(Image<std::uint8_t>& mask) {
  std::vector<std::uint8_t> seen;
  std::vector<std::int32_t> stack;
  if (mask.pixels.empty()) return 0;
  return fill_holes_at(mask.pixels.data(), mask.width, mask.height, 1, mask.width, seen, stack);
}

Image<std::int32_t> distance_to(const Image<std::uint8_t>& mask) {
  const int w = mask.width, h = mask.height;
  Image<std::int32_t> d(w, h, -1);
  std::vector<std::int32_t> front, next;
  for (int p = 0; p < w * h; ++p)
    if (mask.pixels[static_cast<std::size_t>(p)]) {
      d.pixels[static_cast<std::size_t>(p)] = 0;
      front.push_back(p);
    }
  for (std::int32_t dist = 1; !front.empty(); ++dist) {
    next.clear();
    for (const int p : front) {
      const int x = p % w, y = p / w;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int u = x + dx, v = y + dy;
          if (u < 0 || v < 0 || u >= w || v >= h) continue;
          std::int32_t& t = d(u, v);
          if (t < 0) {
            t = dist;
            next.push_back(v * w + u);
          }
        }
    }
    front.swap(next);
  }
  return d;
}

}  // namespace mvtf::imgproc
