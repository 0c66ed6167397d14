#include "mvtf/core/grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "mvtf/core/error.hpp"

namespace mvtf {

Vec3 Grid::world(const Vec3& ijk) const {
  Vec3 w = origin;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) w[r] += direction[r][c] * spacing[c] * ijk[c];
  return w;
}

namespace {
bool close(double a, double b) {
  return std::abs(a - b) <= 1e-5 * std::max({1.0, std::abs(a), std::abs(b)});
}
}  // namespace

Grid Grid::in_frame(WorldFrame target) const {
  Grid g = *this;
  if (frame == WorldFrame::unknown || target == WorldFrame::unknown || frame == target) return g;
  const auto flip = [](double v) { return v == 0 ? 0.0 : -v; };  // no -0 in headers
  for (std::size_t r = 0; r < 2; ++r) {
    g.origin[r] = flip(origin[r]);
    for (std::size_t c = 0; c < 3; ++c) g.direction[r][c] = flip(direction[r][c]);
  }
  g.frame = target;
  return g;
}

bool Grid::same_as(const Grid& o) const {
  if (dims != o.dims) return false;
  for (int i = 0; i < 3; ++i) {
    if (!close(spacing[i], o.spacing[i]) || !close(origin[i], o.origin[i])) return false;
    for (int j = 0; j < 3; ++j)
      if (!close(direction[i][j], o.direction[i][j])) return false;
  }
  return true;
}

std::string Grid::describe() const {
  std::ostringstream s;
  s << dims[0] << "x" << dims[1] << "x" << dims[2] << " spacing " << spacing[0] << "x"
    << spacing[1] << "x" << spacing[2];
  return s.str();
}

std::uint64_t max_volume_bytes() {
  if (const char* env = std::getenv("MVTF_MAX_VOLUME_BYTES")) {
    char* end = nullptr;
    unsigned long long v = std::strtoull(env, &end, 10);
    if (end != env && *end == '\0' && v > 0) return v;
  }
  return 16ull << 30;  // 16 GiB: most of a 24 GiB workstation
}

std::uint64_t checked_byte_count(const Index3& dims, std::uint64_t components,
                                 std::uint64_t bytes_per_element, const std::string& file,
                                 const std::string& field) {
  std::uint64_t total = bytes_per_element * components;
  if (components == 0) throw FormatError("component count must be positive", file, field);
  for (int i = 0; i < 3; ++i) {
    if (dims[i] <= 0)
      throw FormatError("dimension " + std::to_string(i) + " is " + std::to_string(dims[i]) +
                            ", must be positive",
                        file, field);
    auto d = static_cast<std::uint64_t>(dims[i]);
    if (total > std::numeric_limits<std::uint64_t>::max() / d)
      throw FormatError("dimensions overflow a 64-bit byte count", file, field);
    total *= d;
  }
  if (total > max_volume_bytes())
    throw FormatError("volume needs " + std::to_string(total) + " bytes, more than the limit of " +
                          std::to_string(max_volume_bytes()) + " (MVTF_MAX_VOLUME_BYTES)",
                      file, field);
  return total;
}

}  // namespace mvtf
