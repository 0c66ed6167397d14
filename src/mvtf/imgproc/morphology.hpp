// Binary morphology on 0/1 masks: dilation and erosion by the 3 x 3 x 3 cube (separable:
// a running max or min of width 3 along each axis, `radius` times), and the filling of
// enclosed holes slice by slice. An axis of extent 1 is left alone, so a one-slice volume
// is an image and the cube its 3 x 3 square.
#pragma once

#include <cstdint>

#include "mvtf/core/slice.hpp"
#include "mvtf/core/volume.hpp"

namespace mvtf::imgproc {

// Dilation: outside the grid counts as empty.
void dilate_cube(VolumeView<std::uint8_t> mask, int radius = 1);
// Erosion: outside the grid counts as empty (`outside_full` false: the border erodes, as an
// opening must see it) or as full (true: a closing then only adds voxels, at the border too).
void erode_cube(VolumeView<std::uint8_t> mask, int radius = 1, bool outside_full = false);

// Sets, on every slice along `axis`, the zero pixels that no 4-connected path of zero pixels
// joins to the slice's border: the holes each cross-section encloses. Returns how many it set.
std::int64_t fill_slice_holes(VolumeView<std::uint8_t> mask, Axis axis);

// The same for one image.
std::int64_t fill_holes(Image<std::uint8_t>& mask);

// Chebyshev (8-neighbour) distance of every pixel to the nearest nonzero pixel of `mask`:
// 0 on the mask, -1 everywhere when it is empty.
Image<std::int32_t> distance_to(const Image<std::uint8_t>& mask);

}  // namespace mvtf::imgproc
