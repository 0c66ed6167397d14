// Scan-line polygon fill with the nonzero winding rule (Foley, van Dam et al., "Computer
// Graphics: Principles and Practice", §3.6; winding test as in Sunday's "Inclusion of a
// point in a polygon"). Each non-horizontal edge crosses the scan lines y with
// min(y_a, y_b) <= y < max(y_a, y_b) (half-open, so a vertex shared by two edges counts
// once) and carries +1 going down, -1 going up; a run of pixels between two crossings is
// inside when the running sum is nonzero.
#include "mvtf/imgproc/polygon.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "mvtf/core/error.hpp"

namespace mvtf::imgproc {

namespace {
template <class P>
double area2(const std::vector<P>& poly) {
  double a = 0;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const P& p = poly[i];
    const P& q = poly[(i + 1) % n];
    a += static_cast<double>(p.x) * static_cast<double>(q.y) - static_cast<double>(q.x) * static_cast<double>(p.y);
  }
  return a;
}
}  // namespace

double polygon_area2(const std::vector<Point2>& polygon) { return area2(polygon); }
double polygon_area2(const std::vector<Pixel>& polygon) { return area2(polygon); }

int winding_number(const std::vector<Point2>& polygon, double x, double y) {
  int wn = 0;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Point2& a = polygon[i];
    const Point2& b = polygon[(i + 1) % n];
    // Which side of a->b the point lies on (> 0: left in a y-up frame).
    const double side = (b.x - a.x) * (y - a.y) - (x - a.x) * (b.y - a.y);
    if (a.y <= y) {
      if (b.y > y && side > 0) ++wn;
    } else if (b.y <= y && side < 0) {
      --wn;
    }
  }
  return wn;
}

Image<std::uint8_t> fill_polygon(const std::vector<Point2>& polygon, int width, int height) {
  Image<std::uint8_t> out(width, height, 0);
  const std::size_t n = polygon.size();
  if (n < 3 || width <= 0 || height <= 0) return out;
  // Crossings per scan line: (x, +1/-1).
  std::vector<std::vector<std::pair<double, int>>> rows(static_cast<std::size_t>(height));
  for (std::size_t i = 0; i < n; ++i) {
    const Point2& a = polygon[i];
    const Point2& b = polygon[(i + 1) % n];
    if (a.y == b.y) continue;
    const int dir = b.y > a.y ? 1 : -1;
    const double y0 = std::min(a.y, b.y), y1 = std::max(a.y, b.y);
    const int first = std::max(0, static_cast<int>(std::ceil(y0)));
    const int last = std::min(height - 1, static_cast<int>(std::ceil(y1)) - 1);
    for (int y = first; y <= last; ++y) {
      const double x = a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y);
      rows[static_cast<std::size_t>(y)].emplace_back(x, dir);
    }
  }
  for (int y = 0; y < height; ++y) {
    auto& xs = rows[static_cast<std::size_t>(y)];
    std::sort(xs.begin(), xs.end());
    int wn = 0;
    for (std::size_t k = 0; k + 1 < xs.size(); ++k) {
      wn += xs[k].second;
      if (wn == 0) continue;
      const int x0 = std::max(0, static_cast<int>(std::ceil(xs[k].first)));
      const int x1 = std::min(width - 1, static_cast<int>(std::floor(xs[k + 1].first)));
      for (int x = x0; x <= x1; ++x) out(x, y) = 1;
    }
  }
  return out;
}

Image<std::uint8_t> fill_pixel_ring(const std::vector<Pixel>& ring, int width, int height) {
  std::vector<Point2> poly;
  poly.reserve(ring.size());
  for (const Pixel& p : ring) poly.push_back({static_cast<double>(p.x), static_cast<double>(p.y)});
  Image<std::uint8_t> out = fill_polygon(poly, width, height);
  for (const Pixel& p : ring)
    if (p.x >= 0 && p.y >= 0 && p.x < width && p.y < height) out(p.x, p.y) = 1;
  return out;
}

Image<std::uint8_t> brush_selection(const std::vector<Pixel>& stroke, int radius, int width, int height) {
  if (radius < 0) throw ArgumentError("must not be negative", {}, "brush_radius");
  Image<std::uint8_t> m(width, height);
  const long r2 = static_cast<long>(radius) * radius;
  auto stamp = [&](double cx, double cy) {
    const long x0 = std::lround(cx), y0 = std::lround(cy);
    for (long y = std::max(0L, y0 - radius); y <= std::min<long>(height - 1, y0 + radius); ++y)
      for (long x = std::max(0L, x0 - radius); x <= std::min<long>(width - 1, x0 + radius); ++x)
        if ((x - x0) * (x - x0) + (y - y0) * (y - y0) <= r2) m(static_cast<int>(x), static_cast<int>(y)) = 1;
  };
  for (std::size_t i = 0; i < stroke.size(); ++i) {
    const Pixel a = stroke[i], b = i + 1 < stroke.size() ? stroke[i + 1] : stroke[i];
    const int steps = std::max(1, 2 * std::max(std::abs(b.x - a.x), std::abs(b.y - a.y)));
    for (int s = 0; s <= steps; ++s) {
      const double t = static_cast<double>(s) / steps;
      stamp(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
    }
  }
  return m;
}

bool self_crosses(const std::vector<Point2>& polygon) {
  const std::size_t n = polygon.size();
  // The sign of the turn a -> b -> c.
  const auto orient = [](const Point2& a, const Point2& b, const Point2& c) {
    const double v = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    return (v > 0) - (v < 0);
  };
  const auto on = [](const Point2& a, const Point2& b, const Point2& p) {
    return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y && p.y <= std::max(a.y, b.y);
  };
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // they share the closing vertex
      const Point2 &a = polygon[i], &b = polygon[(i + 1) % n], &c = polygon[j], &d = polygon[(j + 1) % n];
      const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
      if (o1 != o2 && o3 != o4) return true;
      if ((o1 == 0 && on(a, b, c)) || (o2 == 0 && on(a, b, d)) || (o3 == 0 && on(c, d, a)) || (o4 == 0 && on(c, d, b)))
        return true;
    }
  return false;
}

}  // namespace mvtf::imgproc
