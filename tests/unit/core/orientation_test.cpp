#include <gtest/gtest.h>

#include <cmath>

#include "mvtf/core/orientation.hpp"

using namespace mvtf;

namespace {
// A grid whose index axes x, y, z run along the given world columns.
Grid grid(WorldFrame frame, Vec3 x, Vec3 y, Vec3 z) {
  Grid g;
  g.dims = {8, 6, 4};
  g.frame = frame;
  for (int r = 0; r < 3; ++r) g.direction[r] = {x[r], y[r], z[r]};
  return g;
}

std::string summary(const SliceOrientation& o) {
  return o.plane + (o.transpose ? " T" : "") + (o.flip_x ? " fx" : "") + (o.flip_y ? " fy" : "") + " " + o.left +
         o.right + o.top + o.bottom;
}
}  // namespace

// A DICOM axial series: x to the patient's left, y to posterior, z up. Its axial slices are
// shown as stored (the PACS convention the layout came from); coronal and sagittal slices have
// their rows running up, so they are mirrored vertically.
TEST(SliceOrientation, LpsAxialSeries) {
  const Grid g = grid(WorldFrame::lps, {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
  EXPECT_EQ(summary(slice_orientation(g, Axis::Z)), "axial RLAP");
  EXPECT_EQ(summary(slice_orientation(g, Axis::Y)), "coronal fy RLSI");
  EXPECT_EQ(summary(slice_orientation(g, Axis::X)), "sagittal fy APSI");
  EXPECT_EQ(summary(slice_orientation(g, Axis::Z, false)), "axial fx LRAP");
  EXPECT_EQ(summary(slice_orientation(g, Axis::X, false)), "sagittal fy APSI");  // no left or right in it
}

// NIfTI's RAS with an identity matrix (MNI templates): x runs to the patient's right, y to anterior.
TEST(SliceOrientation, RasIdentity) {
  const Grid g = grid(WorldFrame::ras, {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
  EXPECT_EQ(summary(slice_orientation(g, Axis::Z)), "axial fx fy RLAP");
  EXPECT_EQ(summary(slice_orientation(g, Axis::Y)), "coronal fx fy RLSI");
  EXPECT_EQ(summary(slice_orientation(g, Axis::X)), "sagittal fx fy APSI");
}

// A sagittal acquisition: x posterior, y inferior, z to the left; its z slices are sagittal.
TEST(SliceOrientation, SagittalAcquisition) {
  const Grid g = grid(WorldFrame::lps, {0, 1, 0}, {0, 0, -1}, {1, 0, 0});
  EXPECT_EQ(summary(slice_orientation(g, Axis::Z)), "sagittal APSI");
  EXPECT_EQ(summary(slice_orientation(g, Axis::X)), "coronal T RLSI");  // columns y (inferior), rows z (left)
}

// Columns along superior: the screen's columns follow the slice's rows.
TEST(SliceOrientation, TransposedWhenColumnsRunUp) {
  const Grid g = grid(WorldFrame::lps, {0, 0, 1}, {1, 0, 0}, {0, 1, 0});
  EXPECT_EQ(summary(slice_orientation(g, Axis::Z)), "coronal T fy RLSI");
}

// Oblique by 30 degrees about z: each index axis takes the patient axis it is closest to.
TEST(SliceOrientation, ObliqueTakesTheNearestAxis) {
  const double c = std::cos(0.5236), s = std::sin(0.5236);
  const Grid g = grid(WorldFrame::lps, {c, s, 0}, {-s, c, 0}, {0, 0, 1});
  EXPECT_EQ(summary(slice_orientation(g, Axis::Z)), "axial RLAP");
}

// Raw, SEG-Y, netCDF and synthetic grids name no frame: the stored layout, no letters.
TEST(SliceOrientation, NoFrameKeepsTheLayout) {
  const Grid g = grid(WorldFrame::unknown, {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
  for (const Axis a : {Axis::X, Axis::Y, Axis::Z}) EXPECT_EQ(summary(slice_orientation(g, a)), " ");
}

// An ocean grid (longitude x latitude x depth, latitude growing with y): its map has north up
// and east right, its sections depth down; a patient grid ignores the hint.
TEST(SliceOrientation, GeographicGridAsAMap) {
  const Grid g = grid(WorldFrame::unknown, {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
  const DisplayHint ocean{true, true, {AxisLabel{"longitude", 20.5, 1, "°E"}, AxisLabel{"latitude", -89.5, 1, "°N"}, AxisLabel{}}};
  EXPECT_EQ(summary(slice_orientation(g, ocean, Axis::Z)), " fy WENS");
  EXPECT_EQ(summary(slice_orientation(g, ocean, Axis::Y)), " WE");
  EXPECT_EQ(summary(slice_orientation(g, ocean, Axis::X)), " SN");
  DisplayHint southward = ocean;
  southward.axes[1].step = -1;  // rows already run north to south
  EXPECT_EQ(summary(slice_orientation(g, southward, Axis::Z)), " WENS");
  const Grid patient = grid(WorldFrame::lps, {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
  EXPECT_EQ(summary(slice_orientation(patient, ocean, Axis::Z)), "axial RLAP");
}
