// Ellipse–polygon intersection by Σ^(-½) mapping and circle–triangle tests (§6.2.2), with
// ear-clipping triangulation (Meisters' two-ears theorem, "Polygons have ears", 1975).
#include "mvtf/store/ellipse_polygon.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace mvtf::store {

namespace {

double cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

bool segments_cross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = cross(c, d, a), d2 = cross(c, d, b), d3 = cross(a, b, c), d4 = cross(a, b, d);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

bool inside_triangle(const Vec2& p, const Triangle2& t) {
  const double d1 = cross(t[0], t[1], p), d2 = cross(t[1], t[2], p), d3 = cross(t[2], t[0], p);
  const bool neg = d1 < 0 || d2 < 0 || d3 < 0, pos = d1 > 0 || d2 > 0 || d3 > 0;
  return !(neg && pos);
}

}  // namespace

double segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const double vx = b[0] - a[0], vy = b[1] - a[1];
  const double len2 = vx * vx + vy * vy;
  double t = len2 > 0 ? ((p[0] - a[0]) * vx + (p[1] - a[1]) * vy) / len2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  const double dx = a[0] + t * vx - p[0], dy = a[1] + t * vy - p[1];
  return std::sqrt(dx * dx + dy * dy);
}

bool circle_intersects_triangle(const Vec2& c, double r, const Triangle2& t) {
  if (inside_triangle(c, t)) return true;
  for (int e = 0; e < 3; ++e)
    if (segment_distance(c, t[e], t[(e + 1) % 3]) <= r) return true;
  return false;
}

bool point_in_polygon(const Vec2& p, const std::vector<Vec2>& poly) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 &a = poly[i], &b = poly[j];
    if ((a[1] > p[1]) != (b[1] > p[1]) && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0]) in = !in;
  }
  return in;
}

std::optional<std::vector<Triangle2>> triangulate(const std::vector<Vec2>& input) {
  std::vector<Vec2> poly;
  for (const auto& v : input)
    if (poly.empty() || v != poly.back()) poly.push_back(v);
  while (poly.size() > 1 && poly.front() == poly.back()) poly.pop_back();
  if (poly.size() < 3) return std::nullopt;
  // Simple: no two non-adjacent edges cross.
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;
      if (segments_cross(poly[i], poly[(i + 1) % n], poly[j], poly[(j + 1) % n])) return std::nullopt;
    }
  double area = 0;
  for (std::size_t i = 0; i < n; ++i) area += cross({0, 0}, poly[i], poly[(i + 1) % n]);
  if (area == 0) return std::nullopt;
  if (area < 0) std::reverse(poly.begin(), poly.end());  // counter-clockwise from here on
  std::vector<std::size_t> idx(n);
  for (std::size_t i = 0; i < n; ++i) idx[i] = i;
  std::vector<Triangle2> out;
  std::size_t guard = 0;
  while (idx.size() > 3 && guard < 4 * n * n) {
    bool clipped = false;
    for (std::size_t k = 0; k < idx.size(); ++k, ++guard) {
      const std::size_t ip = idx[(k + idx.size() - 1) % idx.size()], ic = idx[k], in = idx[(k + 1) % idx.size()];
      const Triangle2 t = {poly[ip], poly[ic], poly[in]};
      if (cross(t[0], t[1], t[2]) <= 0) continue;  // reflex or flat corner
      bool ear = true;
      for (std::size_t m : idx) {
        if (m == ip || m == ic || m == in) continue;
        if (inside_triangle(poly[m], t)) {
          ear = false;
          break;
        }
      }
      if (!ear) continue;
      out.push_back(t);
      idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(k));
      clipped = true;
      break;
    }
    if (!clipped) {
      // Only collinear corners remain: drop one (it adds no area).
      bool dropped = false;
      for (std::size_t k = 0; k < idx.size(); ++k) {
        const std::size_t ip = idx[(k + idx.size() - 1) % idx.size()], ic = idx[k], in = idx[(k + 1) % idx.size()];
        if (cross(poly[ip], poly[ic], poly[in]) == 0) {
          idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(k));
          dropped = true;
          break;
        }
      }
      if (!dropped) return std::nullopt;
    }
  }
  if (idx.size() == 3) out.push_back({poly[idx[0]], poly[idx[1]], poly[idx[2]]});
  return out;
}

std::optional<std::array<double, 4>> inverse_sqrt(double a, double b, double d) {
  // Eigen decomposition of the symmetric 2x2 [[a, b], [b, d]].
  const double tr = a + d, det = a * d - b * b;
  if (!(det > 0) || !(tr > 0)) return std::nullopt;
  const double disc = std::sqrt(std::max(0.0, (a - d) * (a - d) / 4 + b * b));
  const double l1 = tr / 2 + disc, l2 = tr / 2 - disc;
  if (!(l2 > 0)) return std::nullopt;
  double vx, vy;  // eigenvector of l1
  if (std::abs(b) > 1e-300) {
    vx = l1 - d;
    vy = b;
  } else if (a >= d) {
    vx = 1;
    vy = 0;
  } else {
    vx = 0;
    vy = 1;
  }
  const double n = std::hypot(vx, vy);
  vx /= n;
  vy /= n;
  const double s1 = 1 / std::sqrt(l1), s2 = 1 / std::sqrt(l2);
  // V diag(s1, s2) Vᵀ with V = [[vx, -vy], [vy, vx]].
  return std::array<double, 4>{s1 * vx * vx + s2 * vy * vy, (s1 - s2) * vx * vy, (s1 - s2) * vx * vy,
                               s1 * vy * vy + s2 * vx * vx};
}

QueryPolygon::QueryPolygon(std::vector<Vec2> vertices) : vertices_(std::move(vertices)) {
  triangles_ = triangulate(vertices_);
  bounds_ = {INFINITY, INFINITY, -INFINITY, -INFINITY};
  for (const auto& v : vertices_) {
    bounds_[0] = std::min(bounds_[0], v[0]);
    bounds_[1] = std::min(bounds_[1], v[1]);
    bounds_[2] = std::max(bounds_[2], v[0]);
    bounds_[3] = std::max(bounds_[3], v[1]);
  }
}

bool QueryPolygon::contains(double x, double y) const {
  if (x < bounds_[0] || x > bounds_[2] || y < bounds_[1] || y > bounds_[3]) return false;
  return vertices_.size() >= 3 && point_in_polygon({x, y}, vertices_);
}

bool QueryPolygon::intersects_ellipse(const Vec2& mean, double sxx, double sxy, double syy, double k) const {
  if (vertices_.size() < 3) return false;
  auto m = inverse_sqrt(sxx, sxy, syy);
  if (!m) {
    const double scale = std::max({std::abs(sxx), std::abs(syy), 1e-300});
    if (sxx == 0 && sxy == 0 && syy == 0) return contains(mean[0], mean[1]);
    m = inverse_sqrt(sxx + scale * 1e-9, sxy, syy + scale * 1e-9);
    if (!m) return contains(mean[0], mean[1]);
  }
  const auto& s = *m;
  auto map = [&](const Vec2& p) {
    const double dx = p[0] - mean[0], dy = p[1] - mean[1];
    return Vec2{s[0] * dx + s[1] * dy, s[2] * dx + s[3] * dy};
  };
  const Vec2 origin{0, 0};
  if (triangles_) {
    for (const auto& t : *triangles_)
      if (circle_intersects_triangle(origin, k, {map(t[0]), map(t[1]), map(t[2])})) return true;
    return false;
  }
  std::vector<Vec2> mapped;
  mapped.reserve(vertices_.size());
  for (const auto& v : vertices_) mapped.push_back(map(v));
  if (point_in_polygon(origin, mapped)) return true;
  for (std::size_t i = 0; i < mapped.size(); ++i)
    if (segment_distance(origin, mapped[i], mapped[(i + 1) % mapped.size()]) <= k) return true;
  return false;
}

std::vector<Vec2> widget_polygon(const Widget2D& w) {
  constexpr int kSides = 64;
  const double grow = 1 / std::cos(std::numbers::pi / kSides);  // circumscribed
  std::vector<Vec2> out;
  std::visit(
      [&](const auto& s) {
        using S = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<S, RectangleShape>) {
          out = {{s.min[0], s.min[1]}, {s.max[0], s.min[1]}, {s.max[0], s.max[1]}, {s.min[0], s.max[1]}};
        } else if constexpr (std::is_same_v<S, TriangleShape>) {
          for (const auto& v : s.vertices) out.push_back({v[0], v[1]});
        } else if constexpr (std::is_same_v<S, PolygonShape>) {
          for (const auto& v : s.vertices) out.push_back({v[0], v[1]});
        } else if constexpr (std::is_same_v<S, EllipseShape>) {
          const double a = s.angle_deg * std::numbers::pi / 180;
          for (int i = 0; i < kSides; ++i) {
            const double t = 2 * std::numbers::pi * i / kSides;
            const double u = grow * s.radii[0] * std::cos(t), v = grow * s.radii[1] * std::sin(t);
            out.push_back({s.center[0] + u * std::cos(a) - v * std::sin(a), s.center[1] + u * std::sin(a) + v * std::cos(a)});
          }
        } else {
          const auto r = s.sqrt_covariance();
          for (int i = 0; i < kSides; ++i) {
            const double t = 2 * std::numbers::pi * i / kSides;
            const double u = grow * s.cutoff * std::cos(t), v = grow * s.cutoff * std::sin(t);
            out.push_back({s.mean[0] + r[0] * u + r[1] * v, s.mean[1] + r[2] * u + r[3] * v});
          }
        }
      },
      w.shape);
  return out;
}

}  // namespace mvtf::store
