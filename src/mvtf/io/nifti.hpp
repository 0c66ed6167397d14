// NIfTI-1 single-file images (.nii, .nii.gz): 3D scalar or 4D/5D with a few components,
// every scalar datatype, qform/sform orientation, scl_slope/scl_inter scaling.
//
// World frame: NIfTI's is RAS+. The grid read from a NIfTI file holds that RAS geometry
// as-is (no conversion to LPS; Grid::frame says RAS), taken from the sform if sform_code >
// 0, else the qform, else pixdim alone; writing converts an LPS grid to RAS (a grid of
// unknown frame is written as it is) and sets both sform and qform (code 1, scanner; no
// qform when the directions are not orthonormal). Values beyond dim[3]
// (dim[4] * dim[5] * ...) become interleaved components; they are written as dim[5]
// (intent "vector"). Header fields are float32: spacing, origin, directions and scaling
// round-trip exactly only where float32 holds them. Component names are kept in a NIfTI
// comment extension.
#pragma once

#include <string>

#include "mvtf/core/volume.hpp"

namespace mvtf::io {

// Returns the stored values; AnyVolume::slope/intercept carry scl_slope/scl_inter
// (slope 0 means "no scaling" per the standard and reads as 1).
AnyVolume read_nifti(const std::string& path);
// Gzip-compressed when path ends in .gz.
void write_nifti(const std::string& path, const AnyVolume& volume);

}  // namespace mvtf::io
