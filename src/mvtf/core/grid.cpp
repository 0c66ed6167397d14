#include "mvtf/core/grid.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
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

namespace {
std::atomic<std::uint64_t> budget_override{0};

std::uint64_t half_the_ram() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return 8ull << 30;
  return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page) / 2;
}
}  // namespace

std::uint64_t memory_budget() {
  if (const std::uint64_t b = budget_override.load()) return b;
  if (const char* env = std::getenv("MVTF_MAX_MEMORY")) {
    char* end = nullptr;
    const unsigned long long v = std::strtoull(env, &end, 10);
    if (end != env && *end == '\0' && v > 0) return v;
  }
  static const std::uint64_t half = half_the_ram();
  return half;
}

void set_memory_budget(std::uint64_t bytes) { budget_override = bytes; }

std::uint64_t checked_byte_count(const Index3& dims, std::uint64_t components,
                                 std::uint64_t bytes_per_element, const std::string& file,
                                 const std::string& field, std::uint64_t decoded_bytes_per_element) {
  std::uint64_t total = bytes_per_element * components;
  if (components == 0) throw FormatError("component count must be positive", file, field);
  std::uint64_t elements = components;
  for (int i = 0; i < 3; ++i) {
    if (dims[i] <= 0)
      throw FormatError("dimension " + std::to_string(i) + " is " + std::to_string(dims[i]) +
                            ", must be positive",
                        file, field);
    auto d = static_cast<std::uint64_t>(dims[i]);
    if (total > std::numeric_limits<std::uint64_t>::max() / d / 16)
      throw FormatError("dimensions overflow a 64-bit byte count", file, field);
    total *= d;
    elements *= d;
  }
  const std::uint64_t needed = total + elements * decoded_bytes_per_element;
  if (needed > memory_budget())
    throw FormatError("volume needs " + std::to_string(needed) + " bytes" +
                          (decoded_bytes_per_element ? " as read (" + std::to_string(total) + " stored + " +
                                                           std::to_string(needed - total) + " as float32)"
                                                     : std::string()) +
                          ", more than the memory budget of " + std::to_string(memory_budget()) +
                          " (--max-memory, MVTF_MAX_MEMORY; default half the RAM)",
                      file, field);
  return total;
}

}  // namespace mvtf
