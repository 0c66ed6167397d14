// The sampling grid shared by every volume of a dataset: dimensions (x fastest), spacing,
// origin and axis directions in world coordinates, and which world frame those are in when
// the file said so (LPS: DICOM, ITK, NRRD's usual; RAS: NIfTI). Numbers stay as read; a
// writer whose format has a fixed frame converts them (`in_frame`), so a DICOM series or a
// NRRD written out as NIfTI stays in place in other tools.
//
//   index (i,j,k)  ->  world = origin + direction * diag(spacing) * (i,j,k)
//   linear offset  =  i + dims[0] * (j + dims[1] * k)
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace mvtf {

using Index3 = std::array<std::int64_t, 3>;
using Vec3 = std::array<double, 3>;
// Column c is the world direction of index axis c (unit length; spacing is separate).
using Mat3 = std::array<std::array<double, 3>, 3>;

inline constexpr Mat3 kIdentity3 = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};

// LPS: x to the patient's left, y to posterior, z to superior; RAS: x right, y anterior.
// unknown: the file did not say (raw, SEG-Y, netCDF, synthetic data).
enum class WorldFrame : std::uint8_t { unknown, lps, ras };

struct Grid {
  Index3 dims{0, 0, 0};
  Vec3 spacing{1, 1, 1};
  Vec3 origin{0, 0, 0};
  Mat3 direction = kIdentity3;  // direction[row][col]
  WorldFrame frame = WorldFrame::unknown;

  // The same grid in `target`: LPS and RAS differ by the sign of world x and y. Unchanged
  // when either frame is unknown or they agree.
  Grid in_frame(WorldFrame target) const;

  std::int64_t voxel_count() const { return dims[0] * dims[1] * dims[2]; }
  std::int64_t offset(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return x + dims[0] * (y + dims[1] * z);
  }
  bool contains(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return x >= 0 && y >= 0 && z >= 0 && x < dims[0] && y < dims[1] && z < dims[2];
  }
  Vec3 world(const Vec3& ijk) const;
  // Same dims and, within a relative 1e-5, the same spacing, origin and directions (the
  // frame is not compared: files that do not name one may still share the grid).
  bool same_as(const Grid& other) const;
  std::string describe() const;  // "256x256x108 spacing 0.9x0.9x1.5"
};

// The memory one volume may take as it is read: its stored bytes, plus the float32 copy
// the tools work on when a reader says so. Guards against headers (and gzip streams) that
// claim more than the machine has: the check runs before anything is allocated. Default
// half of this machine's RAM; MVTF_MAX_MEMORY (bytes) or set_memory_budget (the CLI's
// --max-memory, also `mvtf serve`'s) overrides it.
std::uint64_t memory_budget();
void set_memory_budget(std::uint64_t bytes);  // 0: back to the default

// dims[0]*dims[1]*dims[2]*components*bytes_per_element, checked: throws FormatError
// (naming `file` and `field`) if a dimension is not positive, the product overflows, or
// the bytes, with `decoded_bytes_per_element` more per element (a reader's float32 copy:
// sizeof(float)), exceed memory_budget().
std::uint64_t checked_byte_count(const Index3& dims, std::uint64_t components,
                                 std::uint64_t bytes_per_element, const std::string& file = {},
                                 const std::string& field = "sizes", std::uint64_t decoded_bytes_per_element = 0);

}  // namespace mvtf
