// The brick cache as the ray caster's sample source (§6.1.1; mapping and fall-back in
// store_source.hpp).
#include "mvtf/store/store_source.hpp"

#include <algorithm>
#include <cmath>

#include "mvtf/render/trilinear.hpp"

namespace mvtf::store {

CachedStoreSource::CachedStoreSource(std::shared_ptr<BrickCache> cache) : cache_(std::move(cache)) {
  grid_ = cache_->store().info().grid;
}

bool CachedStoreSource::sample_level(const render::Point3f& p, int level, const std::size_t* attrs, std::size_t n,
                                     float* out, bool request) const {
  const StoreInfo& info = cache_->store().info();
  const Index3 dims = info.dims(level);
  const Index3 c = info.chunk;
  const float scale = std::ldexp(1.f, level), shift = (scale - 1) / 2;
  std::int64_t i[3], i1[3];
  float f[3];
  for (int d = 0; d < 3; ++d) {
    const float q = level == 0 ? p[d] : (p[d] - shift) / scale;
    render::TrilinearCell::locate(q, dims[d], i[d], f[d]);
    i1[d] = dims[d] > 1 ? i[d] + 1 : i[d];
  }
  const Index3 nb = info.bricks(level);
  const std::int64_t bv = cache_->brick_floats();
  const bool one_brick = i[0] / c[0] == i1[0] / c[0] && i[1] / c[1] == i1[1] / c[1] && i[2] / c[2] == i1[2] / c[2];
  if (one_brick) {
    const Index3 b = {i[0] / c[0], i[1] / c[1], i[2] / c[2]};
    const float* data = cache_->lookup(level, brick_index(nb, b), request);
    if (!data) return false;
    if (!out) return true;
    const std::int64_t lx = i[0] - b[0] * c[0], ly = i[1] - b[1] * c[1], lz = i[2] - b[2] * c[2];
    const std::int64_t base = lx + c[0] * (ly + c[1] * lz);
    const std::int64_t dx = i1[0] - i[0], dy = (i1[1] - i[1]) * c[0], dz = (i1[2] - i[2]) * c[0] * c[1];
    for (std::size_t k = 0; k < n; ++k) {
      const float* v = data + static_cast<std::int64_t>(attrs[k]) * bv + base;
      using render::TrilinearCell;
      const float c00 = TrilinearCell::lerp(v[0], v[dx], f[0]), c10 = TrilinearCell::lerp(v[dy], v[dy + dx], f[0]);
      const float c01 = TrilinearCell::lerp(v[dz], v[dz + dx], f[0]),
                  c11 = TrilinearCell::lerp(v[dz + dy], v[dz + dy + dx], f[0]);
      out[k] = TrilinearCell::lerp(TrilinearCell::lerp(c00, c10, f[1]), TrilinearCell::lerp(c01, c11, f[1]), f[2]);
    }
    return true;
  }
  // The cell straddles bricks: each corner from its own brick.
  const float* corner_data[8];
  std::int64_t corner_offset[8];
  bool ok = true;
  for (int k = 0; k < 8; ++k) {
    const std::int64_t x = (k & 1) ? i1[0] : i[0], y = (k & 2) ? i1[1] : i[1], z = (k & 4) ? i1[2] : i[2];
    const Index3 b = {x / c[0], y / c[1], z / c[2]};
    corner_data[k] = cache_->lookup(level, brick_index(nb, b), request);
    if (!corner_data[k]) ok = false;  // keep looking: every missing brick gets requested
    corner_offset[k] = (x - b[0] * c[0]) + c[0] * ((y - b[1] * c[1]) + c[1] * (z - b[2] * c[2]));
  }
  if (!ok) return false;
  if (!out) return true;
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

int CachedStoreSource::sample(const render::Point3f& p, int level, const std::size_t* attrs, std::size_t n,
                              float* out) const {
  const int levels = level_count();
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

}  // namespace mvtf::store
