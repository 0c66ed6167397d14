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
#include <cstddef>
#include <cstdint>

#include "mvtf/core/grid.hpp"

namespace mvtf::render {

// Four floats in one SIMD register (GCC/Clang vector extension; SSE on x86-64).
using Float4 = float __attribute__((vector_size(16)));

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

  // Branch-free clamping (the ray caster calls this per sample): p <= 0 (or NaN) gives
  // (0, 0), p >= n-1 gives (n-2, 1).
  [[gnu::always_inline]] static void locate(float p, std::int64_t n, std::int64_t& i, float& f) {
    if (n <= 1) {
      i = 0;
      f = 0;
      return;
    }
    const float q = std::min(std::max(0.0f, p), static_cast<float>(n - 1));
    i = std::min(static_cast<std::int64_t>(static_cast<std::int32_t>(q)), n - 2);
    f = q - static_cast<float>(i);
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

// The same sampling with the per-grid constants hoisted out of the ray caster's inner
// loop: locate() for every axis, without its per-call branch and integer clamping, and
// interpolate() with TrilinearCell's arithmetic, so both give bit-identical values.
struct TrilinearGrid {
  float hi[3] = {0, 0, 0};    // n - 1: p is clamped to [0, hi]
  float base[3] = {0, 0, 0};  // max(n - 2, 0): the largest base voxel
  std::int64_t step[3] = {0, 0, 0};  // offset to the +1 neighbour (0 on a 1-voxel axis)
  std::int64_t stride[3] = {1, 0, 0};

  TrilinearGrid() = default;
  explicit TrilinearGrid(const Index3& dims) {
    stride[1] = dims[0];
    stride[2] = dims[0] * dims[1];
    for (std::size_t a = 0; a < 3; ++a) {
      hi[a] = static_cast<float>(std::max<std::int64_t>(dims[a] - 1, 0));
      base[a] = static_cast<float>(std::max<std::int64_t>(dims[a] - 2, 0));
      step[a] = dims[a] > 1 ? stride[a] : 0;
    }
  }

  // The base voxel's offset of point p and the fractions f within its cell.
  [[gnu::always_inline]] std::int64_t cell(const std::array<float, 3>& p, float f[3]) const {
    std::int64_t o = 0;
    for (std::size_t a = 0; a < 3; ++a) {
      // max(0, p) maps NaN to 0, as locate() does.
      const float q = std::min(std::max(0.0f, p[a]), hi[a]);
      const auto i = static_cast<std::int32_t>(std::min(q, base[a]));
      f[a] = q - static_cast<float>(i);
      o += stride[a] * i;
    }
    return o;
  }

  template <class T>
  [[gnu::always_inline]] float operator()(const T* d, const std::array<float, 3>& p) const {
    float f[3];
    const T* c = d + cell(p, f);
    const std::int64_t dx = step[0], dy = step[1], dz = step[2];
    const float c00 = TrilinearCell::lerp(c[0], c[dx], f[0]), c10 = TrilinearCell::lerp(c[dy], c[dy + dx], f[0]);
    const float c01 = TrilinearCell::lerp(c[dz], c[dz + dx], f[0]),
                c11 = TrilinearCell::lerp(c[dz + dy], c[dz + dy + dx], f[0]);
    return TrilinearCell::lerp(TrilinearCell::lerp(c00, c10, f[1]), TrilinearCell::lerp(c01, c11, f[1]), f[2]);
  }
  // Interleaved 4-channel voxels: one 16-byte fetch per corner for all channels, the
  // lerps four channels wide.
  [[gnu::always_inline]] Float4 interpolate4(const Float4* d, const std::array<float, 3>& p) const {
    float f[3];
    const Float4* c = d + cell(p, f);
    const std::int64_t dx = step[0], dy = step[1], dz = step[2];
    const Float4 fx = {f[0], f[0], f[0], f[0]}, fy = {f[1], f[1], f[1], f[1]}, fz = {f[2], f[2], f[2], f[2]};
    auto lerp = [](Float4 u, Float4 v, Float4 t) { return u + (v - u) * t; };
    const Float4 c00 = lerp(c[0], c[dx], fx), c10 = lerp(c[dy], c[dy + dx], fx);
    const Float4 c01 = lerp(c[dz], c[dz + dx], fx), c11 = lerp(c[dz + dy], c[dz + dy + dx], fx);
    return lerp(lerp(c00, c10, fy), lerp(c01, c11, fy), fz);
  }
};

}  // namespace mvtf::render
