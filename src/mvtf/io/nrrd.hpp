// NRRD (teem's "nearly raw raster data", format spec NRRD0001-NRRD0005): attached (.nrrd)
// and detached (.nhdr + data file) headers; raw and gzip encodings (ascii and hex on read);
// every scalar type; a leading component axis for multi-component files; space directions
// and origin.
//
// Geometry is stored as the file states it: spacing = length of each axis' space
// direction, direction = that vector normalised, origin = "space origin", in the file's
// own world frame (named by NrrdFile::space; mvtf does not convert RAS to LPS).
// Component names live in the label of the component axis, joined by commas
// (labels: "FLAIR,T1,T2" "" "" ""); a single-component volume's name is its "content".
#pragma once

#include <map>
#include <optional>
#include <string>

#include "mvtf/core/volume.hpp"

namespace mvtf::io {

// Everything a NRRD header says that AnyVolume has no slot for.
struct NrrdFile {
  AnyVolume volume;
  // Canonical space name ("left-posterior-superior", "right-anterior-superior",
  // "left-anterior-superior", "scanner-xyz", "3D-right-handed", "3D-left-handed"), or empty
  // when the header gave only "space dimension" or no space at all.
  std::string space;
  std::map<std::string, std::string> key_values;  // "key:=value" lines, unescaped
};

NrrdFile read_nrrd_file(const std::string& path);
AnyVolume read_nrrd(const std::string& path);

struct NrrdWriteOptions {
  bool gzip = true;       // "encoding: gzip" (else raw)
  bool detached = false;  // write PATH (.nhdr) plus PATH-stem.raw[.gz]
  // zlib level. 1 (nibabel's default for .nii.gz too): voxel data gains a few percent from
  // higher levels and loses 2-4x in speed. Float voxels are deflated with zlib's run-length
  // strategy (see bytes_io.hpp).
  int gzip_level = 1;
  // The world frame to write the grid in. Any name read_nrrd_file reports (or its
  // abbreviation, "LPS", "RAS", "LAS"); empty writes "space dimension: 3" (frame unknown).
  // Absent: LPS (what ITK and 3D Slicer assume) for a grid in a patient frame, and no frame
  // for a grid in none (raw, SEG-Y, netCDF, synthetic data), which a named space would put
  // into a patient's coordinates that the data never had.
  std::optional<std::string> space;
  std::map<std::string, std::string> key_values;  // extra "key:=value" lines
};

void write_nrrd(const std::string& path, const AnyVolume& volume, const NrrdWriteOptions& options = {});

}  // namespace mvtf::io
