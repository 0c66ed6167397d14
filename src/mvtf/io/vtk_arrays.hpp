// Private to io: what the .vti, .pvti and legacy .vtk readers share (the grid of an extent,
// points or cells; names of a vector's elements; which arrays a read returns). Implemented
// in vtk_image.cpp.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mvtf/io/vtk_image.hpp"

namespace mvtf::io::detail {

using Extent = std::array<std::int64_t, 6>;  // x0 x1 y0 y1 z0 z1, inclusive, in points

// Voxels along each axis: points, or cells (a flat axis of one point still has one cell).
Index3 vtk_counts(const Extent& x, bool cells);

// The grid of an extent from Origin, Spacing and Direction (row-major; each empty when
// absent): the first voxel is the extent's start point, or the centre of its first cell.
Grid vtk_grid(const std::vector<double>& origin, const std::vector<double>& spacing,
              const std::vector<double>& direction, const Extent& whole, bool cells);

// NAME for a scalar array; NAME_<given(c)> where the file names element c, else NAME_X/_Y/_Z
// for three elements (ParaView's names), NAME_0, NAME_1, ... otherwise.
std::vector<std::string> vtk_component_names(const std::string& name, int components,
                                             const std::function<std::string(int)>& given);

// `array` in its own type; with `array` empty the only array, or every array as float32
// components. read(i) returns array i with its component names.
AnyVolume vtk_select(const std::vector<VtkArrayInfo>& arrays, const std::string& array, const std::string& path,
                     const std::function<AnyVolume(std::size_t)>& read);

}  // namespace mvtf::io::detail
