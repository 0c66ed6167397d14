// The brick cache as the ray caster's sample source (§6.1.1; mapping and fall-back in
// store_source.hpp).
#include "mvtf/store/store_source.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include "mvtf/render/trilinear.hpp"

namespace mvtf::store {

CachedStoreSource::CachedStoreSource(std::shared_ptr<BrickCache> cache) : cache_(std::move(cache)) {
  const StoreInfo& info = cache_->store().info();
  grid_ = info.grid;
  chunk_ = info.chunk;
  shifts_ = true;
  for (int d = 0; d < 3; ++d) {
    const std::int64_t c = chunk_[d];
    chunk_shift_[d] = (c & (c - 1)) == 0 ? static_cast<int>(std::countr_zero(static_cast<std::uint64_t>(c))) : -1;
    shifts_ = shifts_ && chunk_shift_[d] >= 0;
  }
  for (int l = 0; l < info.levels; ++l) {
    Level lv;
    lv.inv = std::ldexp(1.f, -l);
    lv.shift = (std::ldexp(1.f, l) - 1) / 2;
    const Index3 dims = info.dims(l);
    for (int d = 0; d < 3; ++d) {
      lv.hi[d] = static_cast<float>(std::max<std::int64_t>(dims[d] - 1, 0));
      lv.base[d] = static_cast<float>(std::max<std::int64_t>(dims[d] - 2, 0));
      lv.step[d] = dims[d] > 1 ? 1 : 0;
    }
    lv.bricks = info.bricks(l);
    levels_.push_back(lv);
  }
}

namespace {

// Trilinear interpolation inside one brick (v: the brick's voxel of corner 000), in
// TrilinearCell's operation order.
[[gnu::always_inline]] inline float interpolate(const float* v, std::int64_t dx, std::int64_t dy, std::int64_t dz,
                                                const float f[3]) {
  using render::TrilinearCell;
  const float c00 = TrilinearCell::lerp(v[0], v[dx], f[0]), c10 = TrilinearCell::lerp(v[dy], v[dy + dx], f[0]);
  const float c01 = TrilinearCell::lerp(v[dz], v[dz + dx], f[0]),
              c11 = TrilinearCell::lerp(v[dz + dy], v[dz + dy + dx], f[0]);
  return TrilinearCell::lerp(TrilinearCell::lerp(c00, c10, f[1]), TrilinearCell::lerp(c01, c11, f[1]), f[2]);
}

}  // namespace

// TrilinearCell::locate as TrilinearGrid computes it (the same cell and fractions), and
// the bricks of the cell's corners.
[[gnu::always_inline]] inline void CachedStoreSource::locate(const render::Point3f& p, const Level& lv,
                                                             Cell& cell) const {
  for (int d = 0; d < 3; ++d) {
    const float q = std::min(std::max(0.0f, (p[d] - lv.shift) * lv.inv), lv.hi[d]);
    const auto id = static_cast<std::int32_t>(std::min(q, lv.base[d]));
    cell.f[d] = q - static_cast<float>(id);
    cell.i[d] = id;
    cell.i1[d] = id + lv.step[d];
    cell.b[d] = shifts_ ? cell.i[d] >> chunk_shift_[d] : cell.i[d] / chunk_[d];
    cell.b1[d] = shifts_ ? cell.i1[d] >> chunk_shift_[d] : cell.i1[d] / chunk_[d];
  }
}

// Offsets of a one-brick cell inside its brick: corner 000 and the +1 steps.
[[gnu::always_inline]] inline void CachedStoreSource::in_brick(const Cell& cell, std::int64_t& base, std::int64_t& dx,
                                                               std::int64_t& dy, std::int64_t& dz) const {
  const Index3& c = chunk_;
  const std::int64_t lx = cell.i[0] - cell.b[0] * c[0], ly = cell.i[1] - cell.b[1] * c[1],
                     lz = cell.i[2] - cell.b[2] * c[2];
  base = lx + c[0] * (ly + c[1] * lz);
  dx = cell.i1[0] - cell.i[0];
  dy = (cell.i1[1] - cell.i[1]) * c[0];
  dz = (cell.i1[2] - cell.i[2]) * c[0] * c[1];
}

bool CachedStoreSource::sample_level(const render::Point3f& p, int level, const std::size_t* attrs, std::size_t n,
                                     float* out, bool request) const {
  const Level& lv = levels_[static_cast<std::size_t>(level)];
  const Index3& c = chunk_;
  Cell cell;
  locate(p, lv, cell);
  const auto& i = cell.i;
  const auto& i1 = cell.i1;
  const auto& b = cell.b;
  const auto& b1 = cell.b1;
  const Index3& nb = lv.bricks;
  const std::int64_t bv = cache_->brick_floats();
  if (cell.one_brick()) {
    const float* data = cache_->lookup(level, brick_index(nb, b), request);
    if (!data) return false;
    if (!out) return true;
    std::int64_t base, dx, dy, dz;
    in_brick(cell, base, dx, dy, dz);
    for (std::size_t k = 0; k < n; ++k)
      out[k] = interpolate(data + static_cast<std::int64_t>(attrs[k]) * bv + base, dx, dy, dz, cell.f);
    return true;
  }
  // The cell straddles bricks: each corner from its own brick.
  const float* corner_data[8];
  std::int64_t corner_offset[8];
  bool ok = true;
  for (int k = 0; k < 8; ++k) {
    const int sx = k & 1, sy = (k >> 1) & 1, sz = (k >> 2) & 1;
    const std::int64_t x = sx ? i1[0] : i[0], y = sy ? i1[1] : i[1], z = sz ? i1[2] : i[2];
    const std::int64_t bx = sx ? b1[0] : b[0], by = sy ? b1[1] : b[1], bz = sz ? b1[2] : b[2];
    corner_data[k] = cache_->lookup(level, brick_index(nb, {bx, by, bz}), request);
    if (!corner_data[k]) ok = false;  // keep looking: every missing brick gets requested
    corner_offset[k] = (x - bx * c[0]) + c[0] * ((y - by * c[1]) + c[1] * (z - bz * c[2]));
  }
  if (!ok) return false;
  if (!out) return true;
  const float* f = cell.f;
  for (std::size_t k = 0; k < n; ++k) {
    float v[8];
    for (int j = 0; j < 8; ++j) v[j] = corner_data[j][static_cast<std::int64_t>(attrs[k]) * bv + corner_offset[j]];
    using render::TrilinearCell;
    const float c00 = TrilinearCell::lerp(v[0], v[1], f[0]), c10 = TrilinearCell::lerp(v[2], v[3], f[0]);
    const float c01 = TrilinearCell::lerp(v[4], v[5], f[0]), c11 = TrilinearCell::lerp(v[6], v[7], f[0]);
    out[k] = TrilinearCell::lerp(TrilinearCell::lerp(c00, c10, f[1]), TrilinearCell::lerp(c01, c11, f[1]), f[2]);
  }
  return true;
}

int CachedStoreSource::sample_run(const render::Point3f* p, std::size_t count, int level, std::size_t attr,
                                  float* out, std::uint64_t& coarser) const {
  level = std::clamp(level, finest_, static_cast<int>(levels_.size()) - 1);
  const Level& lv = levels_[static_cast<std::size_t>(level)];
  const Index3& nb = lv.bricks;
  const std::int64_t attr_offset = static_cast<std::int64_t>(attr) * cache_->brick_floats();
  // The brick of the previous point: consecutive samples of a ray mostly share one.
  std::int64_t last = -1;
  const float* data = nullptr;
  int used = level;
  for (std::size_t k = 0; k < count; ++k) {
    Cell cell;
    locate(p[k], lv, cell);
    if (cell.one_brick()) {
      const std::int64_t index = brick_index(nb, cell.b);
      if (index != last) {
        data = cache_->lookup(level, index, true);
        last = data ? index : -1;
      }
      if (data) {
        std::int64_t base, dx, dy, dz;
        in_brick(cell, base, dx, dy, dz);
        out[k] = interpolate(data + attr_offset + base, dx, dy, dz, cell.f);
        continue;
      }
    }
    // Straddling bricks or not resident: the general path (requests, falls back).
    const int got = sample(p[k], level, &attr, 1, out + k);
    used = std::max(used, got);
    coarser += got > level ? 1 : 0;
  }
  return used;
}

int CachedStoreSource::sample(const render::Point3f& p, int level, const std::size_t* attrs, std::size_t n,
                              float* out) const {
  const int levels = static_cast<int>(levels_.size());
  level = std::clamp(level, finest_, levels - 1);
  if (sample_level(p, level, attrs, n, out, true)) return level;
  for (int l = level + 1; l < levels; ++l)
    if (sample_level(p, l, attrs, n, out, false)) return l;
  // Unreachable while the coarsest level is pinned; kept total for a store whose
  // coarsest brick failed to load: zeros, reported as the coarsest level.
  std::fill(out, out + n, 0.f);
  return levels - 1;
}

int CachedStoreSource::level_fitting_cache() const {
  const CacheStats s = cache_->stats();
  const std::uint64_t free_slots = s.slots - s.pinned;
  for (int l = 0; l < level_count(); ++l)
    if (l >= s.pinned_finest_level || static_cast<std::uint64_t>(cache_->store().info().brick_count(l)) <= free_slots)
      return l;
  return level_count() - 1;
}

int CachedStoreSource::resident_level(const render::Point3f& p, int level) const {
  const int levels = level_count();
  level = std::clamp(level, finest_, levels - 1);
  for (int l = level; l < levels; ++l)
    if (sample_level(p, l, nullptr, 0, nullptr, false)) return l;
  return levels - 1;
}

Range CachedStoreSource::bounds(std::size_t attribute, const Index3& lo, const Index3& hi) const {
  return cache_->store().range_over(attribute, lo, hi);
}

std::vector<Range> CachedStoreSource::cell_bounds(std::size_t attribute, int cell) const {
  if (cache_->store().info().range_block != Index3{cell, cell, cell}) return {};
  const std::span<const Range> t = cache_->store().block_ranges(attribute);
  return {t.begin(), t.end()};
}

}  // namespace mvtf::store
