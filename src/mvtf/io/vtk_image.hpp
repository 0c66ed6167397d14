// VTK's image data: XML (.vti), what ParaView, VisIt and VTK-based simulation codes write for
// a regular grid, often with several arrays per point (temperature, pressure, velocity, ...):
// a multivariate volume; its parallel header (.pvti); and the legacy format (.vtk, DATASET
// STRUCTURED_POINTS). Only .vti is written.
//
// Read: VTKFile type="ImageData", every version VTK writes (0.1, 1.0, 2.x); byte_order
// LittleEndian or BigEndian; header_type UInt32 or UInt64; compressor none or
// vtkZLibDataCompressor (LZ4 and LZMA are refused by name); DataArray format ascii, binary
// (base64, header and blocks as VTK encodes them) or appended (raw or base64); types Int8
// to Float64. WholeExtent, Origin, Spacing and Direction (row-major, the columns are the
// axes) give the grid; the first voxel is at Origin + Direction (Spacing * extent start).
// Several Pieces are assembled by their extents. The point data is read; a file with cell
// data only is read as one voxel per cell, centred in it (Origin moves by half a spacing).
// Each array is one component, a vector array one component per element, named
// "NAME_X/_Y/_Z" as ParaView shows them (ComponentName0.. when the file names them,
// "NAME_0".. for other counts).
//
// Legacy .vtk: ASCII or BINARY (big-endian); DIMENSIONS, SPACING (or ASPECT_RATIO), ORIGIN;
// POINT_DATA (else CELL_DATA, cell-centred as above) with SCALARS (1-4 components, after
// LOOKUP_TABLE), VECTORS, NORMALS, TENSORS, TEXTURE_COORDINATES, COLOR_SCALARS and FIELD
// arrays of one tuple per voxel; LOOKUP_TABLE sections, dataset FIELD data and version 5.1
// METADATA are skipped. Other datasets (POLYDATA, UNSTRUCTURED_GRID, ...) are refused.
//
// VTK has no anatomical frame: the grid comes back with frame unknown, and a written grid
// keeps its coordinates as they are.
#pragma once

#include <string>
#include <vector>

#include "mvtf/core/volume.hpp"

namespace mvtf::io {

struct VtkArrayInfo {
  std::string name;
  DType dtype = DType::f32;
  int components = 1;
};

struct VtkImageInfo {
  Grid grid;
  bool cell_data = false;           // the arrays are the cell data (the file has no point data)
  std::vector<VtkArrayInfo> arrays;  // in file order
};

// The grid and the arrays of the file, without reading the values.
VtkImageInfo read_vti_info(const std::string& path);

// One array in its own type (its elements as components); with `array` empty, the only
// array, or all of them converted to float32 and interleaved as components (named as
// above). `cell_data`, when given, is set to whether the values are cell data.
AnyVolume read_vti(const std::string& path, const std::string& array = {}, bool* cell_data = nullptr);

// A parallel .pvti (vtkXMLPImageDataWriter, ParaView's parallel output): the whole grid
// and the arrays the header lists, each assembled from the pieces' .vti files (Source,
// relative to the .pvti) by their extents.
VtkImageInfo read_pvti_info(const std::string& path);
AnyVolume read_pvti(const std::string& path, const std::string& array = {}, bool* cell_data = nullptr);

// The same for a legacy .vtk file.
VtkImageInfo read_vtk_legacy_info(const std::string& path);
AnyVolume read_vtk_legacy(const std::string& path, const std::string& array = {}, bool* cell_data = nullptr);

struct VtiWriteOptions {
  bool compress = true;  // vtkZLibDataCompressor, as ParaView writes by default
  int level = 1;         // zlib level: see NrrdWriteOptions::gzip_level
};

// Writes version 1.0, UInt64 headers, little-endian, the data appended raw; each component
// becomes a point-data array named by component_names ("values" for one unnamed
// component, "component N" otherwise).
void write_vti(const std::string& path, const AnyVolume& volume, const VtiWriteOptions& options = {});

}  // namespace mvtf::io
