// MetaImage (MetaIO): ITK's own format, which ITK, VTK, 3D Slicer, ITK-SNAP and elastix read
// and write. A text header of "Key = Value" lines whose last line, ElementDataFile, says
// where the voxels are: LOCAL (right after that line, the .mha layout), one file beside
// the header (.mhd + .raw or .zraw), or one file per slice (LIST, or a printf pattern with
// min, max and step).
//
// Read: NDims 1 to 3 (missing axes have size 1), DimSize, ElementType (MET_CHAR to
// MET_DOUBLE and their _ARRAY forms), ElementNumberOfChannels (interleaved components),
// ElementSpacing (else ElementSize), Offset (or Origin, Position), TransformMatrix (or
// Rotation, Orientation: the axes' direction vectors one after another, as ITK writes
// them), BinaryDataByteOrderMSB (or ElementByteOrderMSB), CompressedData (zlib),
// HeaderSize (bytes to skip in a data file; -1: the data is the file's last bytes). Other
// keys (AnatomicalOrientation, CenterOfRotation, ElementMin, user fields) are ignored.
// ASCII data (BinaryData = False) and NDims above 3 are refused.
//
// Geometry is kept as the file states it, like NRRD's: MetaImage's world frame is ITK's
// LPS, and mvtf does not convert it.
#pragma once

#include <string>

#include "mvtf/core/volume.hpp"

namespace mvtf::io {

AnyVolume read_metaimage(const std::string& path);

struct MetaImageWriteOptions {
  bool compress = true;  // CompressedData (zlib), as ITK writes with UseCompression
  int level = 1;         // zlib level: see NrrdWriteOptions::gzip_level
};

// PATH ending in .mha: the voxels follow the header (ElementDataFile = LOCAL). In .mhd: they
// go to the file beside it with the same stem and .raw (.zraw when compressed).
void write_metaimage(const std::string& path, const AnyVolume& volume, const MetaImageWriteOptions& options = {});

}  // namespace mvtf::io
