// Raw voxel files with a JSON sidecar (PATH.json beside PATH, or the .json given):
//   {"file": "ct.raw", "dims": [x,y,z], "dtype": "int16", "endian": "little"|"big",
//    "components": 1, "spacing": [..], "origin": [..], "header_bytes": 0}
// Optional keys: "direction" (3x3, row-major, columns = axis directions), "component_names",
// "slope", "intercept". Only "dims" and "dtype" are required; "endian" defaults to little,
// "components" to 1, spacing to 1, origin to 0, direction to identity. When the sidecar is
// given, "file" (relative to its folder; default: the sidecar's name without ".json") names
// the data; when the raw file is given, that file is the data. Components are interleaved
// (component fastest), x fastest.
//
// Without a sidecar, a name in the Open SciVis datasets' convention gives the layout:
// NAME_XxYxZ_TYPE.raw (bonsai_256x256x256_uint8.raw, chameleon_1024x1024x1080_uint16.raw),
// little-endian, one component, spacing 1 (those datasets publish their spacing beside the
// file, not in its name); the file must hold exactly that many bytes.
#pragma once

#include <string>

#include "mvtf/core/volume.hpp"

namespace mvtf::io {

// `path` is either the sidecar (.json) or the raw file whose sidecar is path + ".json" (or
// whose name gives its layout, above).
AnyVolume read_raw(const std::string& path);
// Whether read_raw takes `path`'s layout from its name: a NAME_XxYxZ_TYPE.raw with no
// .raw.json beside it.
bool raw_read_by_name(const std::string& path);
// Writes PATH and PATH.json.
void write_raw(const std::string& path, const AnyVolume& volume, bool big_endian = false);

}  // namespace mvtf::io
