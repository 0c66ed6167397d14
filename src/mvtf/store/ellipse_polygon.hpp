// The runtime intersection test of §6.2.2: does the k-σ ellipse of a 2D Gaussian
// {x : (x - μ)ᵀ Σ⁻¹ (x - μ) <= k²} meet a TF polygon? The map x -> Σ^(-½) (x - μ) takes
// the ellipse to the disc of radius k about the origin and every triangle to a triangle,
// so after triangulating the polygon the test is one circle–triangle test per triangle:
//
//   disc(c, r) ∩ triangle ≠ ∅  <=>  c inside the triangle, or dist(c, some edge) <= r
//
// Polygons are triangulated by ear clipping (simple polygons, either orientation; the
// lasso's even-odd rule agrees with its interior there). A self-intersecting lasso has
// no triangulation of its even-odd region by ears; it is tested by the equivalent
// direct rule in the mapped space: centre inside (even-odd), or some edge within r.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "mvtf/tf/widget2d.hpp"

namespace mvtf::store {

using Vec2 = std::array<double, 2>;
using Triangle2 = std::array<Vec2, 3>;

// Ear-clipping triangulation; nullopt when the polygon is not simple (or degenerate
// beyond repair: fewer than 3 distinct vertices).
std::optional<std::vector<Triangle2>> triangulate(const std::vector<Vec2>& polygon);

bool circle_intersects_triangle(const Vec2& c, double r, const Triangle2& t);
double segment_distance(const Vec2& p, const Vec2& a, const Vec2& b);
bool point_in_polygon(const Vec2& p, const std::vector<Vec2>& polygon);  // even-odd

// Σ = [[sxx, sxy], [sxy, syy]]; returns Σ^(-½) row-major, or nullopt when Σ is not
// positive definite.
std::optional<std::array<double, 4>> inverse_sqrt(double sxx, double sxy, double syy);

// A TF polygon prepared once for many ellipse tests.
class QueryPolygon {
 public:
  explicit QueryPolygon(std::vector<Vec2> vertices);
  const std::vector<Vec2>& vertices() const { return vertices_; }
  bool simple() const { return triangles_.has_value(); }
  const std::vector<Triangle2>& triangles() const { return *triangles_; }
  std::array<double, 4> bounds() const { return bounds_; }  // xmin, ymin, xmax, ymax
  bool contains(double x, double y) const;

  // The k-σ ellipse of N(μ, Σ) meets the polygon (§6.2.2). A degenerate Σ (a point or a
  // segment) is tested by sampling-free limits: a point by containment, else it is
  // widened by a relative 1e-9 of its scale.
  bool intersects_ellipse(const Vec2& mean, double sxx, double sxy, double syy, double k) const;

 private:
  std::vector<Vec2> vertices_;
  std::optional<std::vector<Triangle2>> triangles_;
  std::array<double, 4> bounds_{};
};

// The polygon of a 2D widget in value space: rectangles and triangles exactly, lassos as
// drawn; ellipses and Gaussians (at their cutoff) by the circumscribed 64-gon, so the
// query stays conservative.
std::vector<Vec2> widget_polygon(const Widget2D& w);

}  // namespace mvtf::store
