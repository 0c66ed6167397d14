#include "mvtf/core/orientation.hpp"

#include <cmath>

namespace mvtf {

namespace {

// The patient axis (0: L-R, 1: P-A, 2: S-I in LPS) index axis c lies closest to, and whether
// the index runs toward L, P, S (+1) or R, A, I (-1).
struct PatientAxis {
  int axis = 0, sign = 1;
};

PatientAxis patient_axis(const Grid& g, int c) {
  PatientAxis p;
  double best = -1;
  for (int r = 0; r < 3; ++r) {
    // RAS differs from LPS by the sign of world x and y.
    const double v = (g.frame == WorldFrame::ras && r < 2 ? -1 : 1) * g.direction[r][c];
    if (std::abs(v) > best) best = std::abs(v), p = {r, v < 0 ? -1 : 1};
  }
  return p;
}

const char* letter(int patient_axis, int sign) {
  static const char* const plus[] = {"L", "P", "S"};
  static const char* const minus[] = {"R", "A", "I"};
  return sign > 0 ? plus[patient_axis] : minus[patient_axis];
}

}  // namespace

SliceOrientation slice_orientation(const Grid& g, Axis axis, bool radiological) {
  SliceOrientation o;
  if (g.frame == WorldFrame::unknown) return o;
  // core/slice.hpp: columns along the lower remaining index axis, rows along the higher.
  const int a = static_cast<int>(axis), cu = a == 0 ? 1 : 0, cv = a == 2 ? 1 : 2;
  const PatientAxis u = patient_axis(g, cu), v = patient_axis(g, cv), n = patient_axis(g, a);
  if (u.axis == v.axis || n.axis == u.axis || n.axis == v.axis) return o;  // degenerate: as stored
  o.plane = n.axis == 2 ? "axial" : n.axis == 1 ? "coronal" : "sagittal";
  // Up: superior where the plane has it, else anterior (axial).
  const int vertical = n.axis == 2 ? 1 : 2;
  o.transpose = u.axis == vertical;
  const PatientAxis across = o.transpose ? v : u, down = o.transpose ? u : v;
  // Screen right: the patient's left (radiological) or right; in a sagittal plane posterior.
  const int right_sign = across.axis == 0 && !radiological ? -1 : 1;
  o.flip_x = across.sign != right_sign;
  // Screen down: inferior, or posterior on an axial slice.
  const int down_sign = vertical == 2 ? -1 : 1;
  o.flip_y = down.sign != down_sign;
  o.right = letter(across.axis, right_sign);
  o.left = letter(across.axis, -right_sign);
  o.bottom = letter(down.axis, down_sign);
  o.top = letter(down.axis, -down_sign);
  return o;
}

SliceOrientation slice_orientation(const Grid& g, const DisplayHint& hint, Axis axis, bool radiological) {
  const AxisLabel &x = hint.axes[0], &y = hint.axes[1];
  if (g.frame != WorldFrame::unknown || x.name != "longitude" || y.name != "latitude")
    return slice_orientation(g, axis, radiological);
  SliceOrientation o;
  const bool east = x.step > 0, north = y.step > 0;  // as the index grows
  const auto across = [](bool plus, const char* p, const char* m, std::string& left, std::string& right, bool& flip) {
    flip = !plus;
    left = m;
    right = p;
  };
  if (axis == Axis::Z) {
    across(east, "E", "W", o.left, o.right, o.flip_x);
    o.flip_y = north;  // rows run down the screen: north up means the last row at the top
    o.top = "N";
    o.bottom = "S";
  } else if (axis == Axis::Y) {
    across(east, "E", "W", o.left, o.right, o.flip_x);
  } else {
    across(north, "N", "S", o.left, o.right, o.flip_x);
  }
  return o;
}

}  // namespace mvtf
