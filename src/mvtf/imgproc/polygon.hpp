// Polygons on a pixel grid: scan-line fill by the nonzero winding rule, point-in-polygon
// and area. Pixel (x, y) has its centre at the point (x, y); y grows downwards (rows).
#pragma once

#include <cstdint>
#include <vector>

#include "mvtf/core/slice.hpp"

namespace mvtf::imgproc {

struct Pixel {
  int x = 0, y = 0;
  friend bool operator==(const Pixel&, const Pixel&) = default;
};

struct Point2 {
  double x = 0, y = 0;
};

// Twice the signed area of the closed polygon (shoelace formula); positive when the
// vertices run clockwise on screen (y down), i.e. counter-clockwise in (x, y).
double polygon_area2(const std::vector<Point2>& polygon);
double polygon_area2(const std::vector<Pixel>& polygon);

// Winding number of the closed polygon around (x, y); nonzero means inside.
int winding_number(const std::vector<Point2>& polygon, double x, double y);

// 1 at every pixel of a w x h image whose centre the closed polygon winds around (nonzero
// rule, so a lasso crossing itself still selects each loop). A centre exactly on the
// boundary may fall either way (scan lines are half-open in y); fill_pixel_ring adds its
// path explicitly.
Image<std::uint8_t> fill_polygon(const std::vector<Point2>& polygon, int width, int height);

// fill_polygon of a closed pixel path (consecutive pixels 8-neighbours, last joined to
// first), with every pixel of the path itself set too.
Image<std::uint8_t> fill_pixel_ring(const std::vector<Pixel>& ring, int width, int height);

// The brush of a stroke: every pixel within `radius` of a stroke point (consecutive points
// are joined by straight segments), clipped to the slice. Throws ArgumentError (field
// "brush_radius") for a negative radius.
Image<std::uint8_t> brush_selection(const std::vector<Pixel>& stroke, int radius, int width, int height);

// Whether two non-adjacent edges of the closed polygon cross or touch (a figure eight, a
// lasso drawn over itself).
bool self_crosses(const std::vector<Point2>& polygon);

}  // namespace mvtf::imgproc
