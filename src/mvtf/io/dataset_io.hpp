// Opening and saving whole datasets.
//
// A manifest (JSON) says which files/attributes form one multivariate dataset:
//   {"mvtf_dataset": 1, "name": "tumor",
//    "attributes": [{"name": "FLAIR", "file": "flair.nrrd"},
//                   {"name": "T2", "file": "multi.nrrd", "component": 1},
//                   {"name": "TEMP", "file": "levitus.cdf", "variable": "TEMP"},
//                   {"file": "f3.sgy"}],
//    "context": "T1", "labels": {"file": "truth.nrrd",
//                                 "names": {"1": {"name": "core", "color": [255,0,0]}}},
//    "description": "..."}
//
//   mvtf_dataset  required integer, the format version; only 1 is read.
//   name          optional; default the manifest's folder name.
//   attributes    required, non-empty array of objects:
//     file        required; relative to the manifest's folder, or absolute; a folder is a
//                 DICOM series.
//     component   optional integer (default 0): which component of a multi-component file.
//     variable    optional, netCDF and VTK (.vti, .vtk) only: which variable or array
//                 (default: every 3D variable that shares the first one's dimensions, or
//                 every array, as components).
//     series      optional, DICOM only: the SeriesInstanceUID to read from a folder that
//                 holds several series.
//     name        optional; default the component's name in the file (NRRD labels, netCDF
//                 variable, VTK array), else the file's stem (+ "_C" for component C of several).
//   context       optional attribute name (default the first attribute).
//   labels        optional {"file": label map, "names": {"<id 1..65535>": {"name": ...,
//                 "color": [r,g,b] (optional)}}}; names override the file's own.
//   description   optional free text. open_dataset appends what readers know beyond the
//                 voxels (SEG-Y line numbers, non-uniform netCDF axes).
//   display       optional {"geometry": "physical" | "index", "z_down": bool, "axes":
//                 [{"name", "first", "step", "unit"} x 3]}: how the data is best seen
//                 (Dataset::display; the studio's 3D view starts so, and names slices by
//                 the axes). Default: what the first file's reader says (SEG-Y: index, z
//                 down, inline/crossline/time; a geographic netCDF grid likewise), else
//                 physical, z up, plain x y z; a key given overrides.
// Unknown keys, wrong types, duplicate names, missing files, components out of range,
// unknown context and grids that differ are errors naming the manifest and the field
// ("attributes[1].component"). All attributes and the labels must share one grid.
#pragma once

#include <nlohmann/json_fwd.hpp>

#include <string>

#include "mvtf/core/dataset.hpp"

namespace mvtf::io {

// Reads one volume file of any supported format, chosen by extension (.nrrd .nhdr .nii
// .nii.gz .mha .mhd .dcm .json/.raw sidecar .sgy .segy .cdf/.nc) and checked against its
// magic, or the one DICOM series in a folder.
AnyVolume read_volume(const std::string& path);

// Writes one volume in the format its extension names: .nrrd, .nhdr (detached), .nii,
// .nii.gz, .mha, .mhd (+ .raw/.zraw) or .raw (+ .raw.json sidecar).
struct VolumeWriteOptions {
  bool compress = true;     // NRRD gzip, MetaImage zlib (NIfTI: by the name; raw: never)
  bool big_endian = false;  // raw only; the others write the machine's order and say so
};
void write_volume(const std::string& path, const AnyVolume& volume, const VolumeWriteOptions& options = {});

// Opens a manifest (or a folder holding manifest.json), a folder of one DICOM series, or a
// single volume file as a dataset (one attribute per component, named after the file or
// its component labels; a DICOM series' attribute is named by its modality, e.g. "CT").
Dataset open_dataset(const std::string& path);

// Writes DIR/manifest.json, one NRRD per attribute and the labels (NRRD) if present.
void save_dataset(const Dataset& dataset, const std::string& dir);

// A display hint's axis labels as a manifest keeps them ("display.axes") and the studio's
// HTTP API sends them: [{"name", "first", "step", "unit"} x 3].
nlohmann::json display_axes_json(const DisplayHint& hint);

// Labels as segmentations other tools open: NRRD label map (3D Slicer reads key/values
// Segment<N>_*) or NIfTI (ITK-SNAP, with a label description file beside it).
void write_labels(const std::string& path, const LabelVolume& labels);
LabelVolume read_labels(const std::string& path);

}  // namespace mvtf::io
