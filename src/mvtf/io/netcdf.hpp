// netCDF (classic, 64-bit offset and netCDF-4/HDF5) volumes, read through Unidata's
// libnetcdf, with the CF conventions that matter for values: _FillValue, missing_value,
// valid_min/valid_max/valid_range (all read as NaN) and scale_factor/add_offset.
//
// A "volume" is a variable with three dimensions (more are allowed when the extra leading
// ones have length 1, e.g. a single time step). netCDF stores C order, last dimension
// fastest, so a variable (depth, lat, lon) becomes x = lon, y = lat, z = depth.
//
// Coordinates: a dimension's coordinate variable (the 1D variable of the same name) gives
// the origin (its first value) and the spacing (the mean step, |last - first| / (n - 1));
// a descending axis gets a negative direction. Without one, spacing 1 and origin 0.
// Non-uniform axes (Levitus depth levels 0, 10, 20, 30, 50, ... m) cannot be expressed by
// a Grid; we keep the mean step as spacing so extents are right, and carry the exact
// coordinate values in NetcdfAxis::values, flagged uniform = false, so callers can say so
// (open_dataset writes it into the dataset description) or resample.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "mvtf/core/dataset.hpp"
#include "mvtf/core/volume.hpp"

namespace mvtf::io {

struct NetcdfAxis {
  std::string dimension;       // netCDF dimension name
  std::string units;           // of the coordinate variable, if any
  std::vector<double> values;  // coordinate values; empty without a coordinate variable
  bool uniform = true;         // steps equal within 1e-6 of the mean step
};

struct NetcdfVolumeInfo {
  std::string name, long_name, units;
  Index3 dims{0, 0, 0};                  // x, y, z
  std::array<std::string, 3> dimensions;  // names of the x, y, z dimensions
};

struct NetcdfVolume {
  NetcdfVolumeInfo info;
  AnyVolume volume;                 // float32, physical values, NaN where missing
  std::array<NetcdfAxis, 3> axes;   // x, y, z
  std::int64_t missing_count = 0;   // voxels set to NaN
  // One line per non-uniform axis: "z (ZAXLEVITR, METERS) is non-uniform: 0 10 20 ...".
  std::string describe_axes() const;
  // How an ocean or atmosphere grid is best looked at, from its axes' units (CF): longitude
  // and latitude in degrees over depth or pressure mix units, so it is seen in index geometry
  // with z down (Levitus: 360 x 180 x 20 at 1 degree x 1 degree x 263 m is otherwise a
  // sliver), its axes numbered in degrees (a non-uniform depth is left unnumbered). Other
  // grids: no hint.
  DisplayHint display_hint() const;
};

// The volume-like variables of the file (see above), in file order.
std::vector<NetcdfVolumeInfo> list_netcdf_volumes(const std::string& path);

NetcdfVolume read_netcdf_volume(const std::string& path, const std::string& variable);

// The variable's values as a float32 AnyVolume (component_names = {variable}).
AnyVolume read_netcdf(const std::string& path, const std::string& variable);

// Every volume variable that shares the first one's dimensions, interleaved as components
// named after the variables (Levitus: TEMP, SALT).
AnyVolume read_netcdf_all(const std::string& path);

}  // namespace mvtf::io
