// Trilinear interpolation at a continuous index point (voxel centres at integers), the
// cell located once and reused for every attribute of the same grid:
//
//        c011 ---- c111        p clamped to [0, dims-1] per axis; base voxel (i, j, k) =
//        /|        /|          floor(p) (kept one below the last voxel so i+1 exists);
//     c001 ---- c101|          f = p - base in [0, 1];  value = Σ corner · Π (f or 1-f)
//       | c010 --|- c110
//       |/       |/            corners are offsets base + {0, 1} · (1, dx, dx·dy)
//     c000 ---- c100
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "mvtf/core/grid.hpp"

namespace mvtf::render {

struct TrilinearCell {
  std::int64_t base = 0;                // linear offset of corner c000
  std::int64_t dx = 1, dy = 0, dz = 0;  // offset steps to the +1 neighbour (0 on a 1-voxel axis)
  float fx = 0, fy = 0, fz = 0;
  std::int64_t ix = 0, iy = 0, iz = 0;

  TrilinearCell() = default;
  [[gnu::always_inline]] TrilinearCell(const std::array<float, 3>& p, const Index3& dims) {
    locate(p[0], dims[0], ix, fx);
    locate(p[1], dims[1], iy, fy);
    locate(p[2], dims[2], iz, fz);
    const std::int64_t sx = 1, sy = dims[0], sz = dims[0] * dims[1];
    base = ix + sy * iy + sz * iz;
    dx = dims[0] > 1 ? sx : 0;
    dy = dims[1] > 1 ? sy : 0;
    dz = dims[2] > 1 ? sz : 0;
  }

  [[gnu::always_inline]] static void locate(float p, std::int64_t n, std::int64_t& i, float& f) {
    if (n <= 1 || !(p > 0)) {
      i = 0;
      f = 0;
      return;
    }
    const float last = static_cast<float>(n - 1);
    if (p >= last) {
      i = n - 2;
      f = 1;
      return;
    }
    i = static_cast<std::int64_t>(p);
    f = p - static_cast<float>(i);
  }

  template <class T>
  [[gnu::always_inline]] float interpolate(const T* d) const {
    const T* c = d + base;
    const float c00 = lerp(c[0], c[dx], fx), c10 = lerp(c[dy], c[dy + dx], fx);
    const float c01 = lerp(c[dz], c[dz + dx], fx), c11 = lerp(c[dz + dy], c[dz + dy + dx], fx);
    return lerp(lerp(c00, c10, fy), lerp(c01, c11, fy), fz);
  }
  [[gnu::always_inline]] static float lerp(float a, float b, float t) { return a + (b - a) * t; }

  // The 8 corner offsets in the order (x fastest) 000, 100, 010, 110, 001, 101, 011, 111,
  // and their weights.
  std::array<std::int64_t, 8> corners() const {
    return {base, base + dx, base + dy, base + dy + dx, base + dz, base + dz + dx, base + dz + dy, base + dz + dy + dx};
  }
  std::array<float, 8> weights() const {
    const float gx = 1 - fx, gy = 1 - fy, gz = 1 - fz;
    return {gx * gy * gz, fx * gy * gz, gx * fy * gz, fx * fy * gz,
            gx * gy * fz, fx * gy * fz, gx * fy * fz, fx * fy * fz};
  }
};

}  // namespace mvtf::render
