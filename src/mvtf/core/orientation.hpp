// How a slice is shown as radiologists expect it (3D Slicer, ITK-SNAP, a PACS), read from the
// grid's direction matrix: superior up (an axial slice: anterior up), the patient's left on
// the screen's right (radiological; neurological puts it on the left), a sagittal slice seen
// from the patient's left (anterior on the screen's left). A grid in no patient frame (raw,
// SEG-Y, netCDF, synthetic data) keeps core/slice.hpp's layout, rows down: a survey's time
// runs down the screen. Oblique grids take the patient axis each index axis is closest to.
//
// The screen image of a slice (width w, height h): transpose first (the screen's columns run
// along the slice's rows; the screen is then h wide), then mirror across the screen's width
// and height as flip_x and flip_y say.
#pragma once

#include <string>

#include "mvtf/core/dataset.hpp"
#include "mvtf/core/grid.hpp"
#include "mvtf/core/slice.hpp"

namespace mvtf {

struct SliceOrientation {
  bool transpose = false, flip_x = false, flip_y = false;
  std::string plane;                     // "axial", "coronal", "sagittal"; "" without a frame
  std::string left, right, top, bottom;  // patient directions at the screen's edges: "L", "R", "A", "P", "S", "I"
};

SliceOrientation slice_orientation(const Grid& g, Axis axis, bool radiological = true);

// The same, and for a geographic grid in no patient frame (its display hint numbers x and y
// as longitude and latitude, core/dataset.hpp) a map's conventions: north up on the z
// (horizontal) slices, east to the right, N, S, E, W at the edges; sections keep depth down.
SliceOrientation slice_orientation(const Grid& g, const DisplayHint& hint, Axis axis, bool radiological = true);

}  // namespace mvtf
