// DICOM (PS3.10 files), read with GDCM: a series of single-frame slices in a folder (its
// subfolders too) or named by one of its files, or one multi-frame file. GDCM decodes every transfer syntax Debian's
// build knows (uncompressed, deflate, RLE, JPEG baseline and lossless, JPEG-LS, JPEG 2000).
//
// Slices are ordered by their position along the slice normal (row cosine x column cosine
// of ImageOrientationPatient), not by file name or InstanceNumber. The grid is DICOM's
// patient frame (LPS, as ITK and NRRD's default): origin = ImagePositionPatient of the
// first slice, axis 0 along the row cosine with PixelSpacing[1], axis 1 along the column
// cosine with PixelSpacing[0], axis 2 from the first slice's position to the next (so a
// tilted gantry gives a sheared grid, as the scanner took it). Voxels keep their stored type
// with the series' RescaleSlope/Intercept as AnyVolume::slope/intercept; when slices have
// different rescales the volume becomes float32 physical values.
//
// Refused, each with its own message: colour images (SamplesPerPixel > 1), slices that
// differ in size, type, spacing or orientation, two slices at one position (several echoes
// or time points in one series), uneven slice spacing (a missing file), and a folder that
// holds several series without saying which (the message lists them).
#pragma once

#include <string>
#include <vector>

#include "mvtf/core/volume.hpp"

namespace mvtf::io {

struct DicomSeries {
  std::string uid;          // SeriesInstanceUID
  std::string modality;     // "CT", "MR", ... (may be empty)
  std::string description;  // SeriesDescription (may be empty)
  std::vector<std::string> files;
};

// The image series under `folder` (recursively), by UID. Files that are not DICOM images
// (DICOMDIR, other files) are skipped.
std::vector<DicomSeries> scan_dicom_folder(const std::string& folder);

struct DicomVolume {
  AnyVolume volume;  // component_names = {modality} when the files name one
  DicomSeries series;
};

// `path`: a folder (the series `series_uid`, or its only series) or one DICOM file: a
// multi-frame file is its own volume; a single-frame one stands for its series, the files
// in its folder with its SeriesInstanceUID (as ITK-SNAP and Slicer open one).
DicomVolume read_dicom(const std::string& path, const std::string& series_uid = {});

}  // namespace mvtf::io
