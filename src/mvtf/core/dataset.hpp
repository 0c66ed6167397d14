// A dataset as the user opens it: the multivariate attributes, optionally a label volume
// (ground truth or an exported extraction), and where it came from.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "mvtf/core/labels.hpp"
#include "mvtf/core/multivolume.hpp"

namespace mvtf {

// How the data is best looked at in 3D, where its producer knows: a survey's x, y in
// metres and z in milliseconds is seen in samples (unit voxels), its time axis down. The
// studio's 3D view starts so; a manifest keeps it ("display").
//
// What a slice index means to the user, where the producer says so: a survey's inline and
// crossline numbers and its time in ms. Index i along the axis is first + i * step; an empty
// name is the plain x, y or z.
struct AxisLabel {
  std::string name;
  double first = 0, step = 1;
  std::string unit;
  bool operator==(const AxisLabel&) const = default;
};

struct DisplayHint {
  bool index_geometry = false;  // unit voxels instead of the physical spacing
  bool z_down = false;          // z is a time or depth axis
  std::array<AxisLabel, 3> axes{};
  bool operator==(const DisplayHint&) const = default;
};

struct Dataset {
  std::string name;
  MultiVolume attributes;
  std::optional<LabelVolume> labels;
  std::string description;  // free text: provenance, modelling notes
  DisplayHint display;
};

}  // namespace mvtf
