// Label volumes: one uint16 group id per voxel (0 = unlabelled) and a table naming and
// colouring each id, as segmentation tools (3D Slicer, ITK-SNAP) expect.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mvtf/core/volume.hpp"

namespace mvtf {

using Label = std::uint16_t;

struct LabelInfo {
  Label id = 0;
  std::string name;
  std::array<std::uint8_t, 3> color{255, 255, 255};
};

// A distinct, readable colour for label id (a fixed qualitative palette, cycled).
std::array<std::uint8_t, 3> default_label_color(Label id);
// The name of a label that has none: "Label <id>", as 3D Slicer and ITK-SNAP call them.
std::string default_label_name(Label id);

class LabelVolume {
 public:
  LabelVolume() = default;
  explicit LabelVolume(const Grid& grid) : voxels_(grid, 0) {}
  explicit LabelVolume(Volume<Label> voxels) : voxels_(std::move(voxels)) {}

  const Grid& grid() const { return voxels_.grid(); }
  Volume<Label>& voxels() { return voxels_; }
  const Volume<Label>& voxels() const { return voxels_; }

  const std::vector<LabelInfo>& infos() const { return infos_; }
  // Adds or replaces the entry for info.id.
  void set_info(LabelInfo info);
  const LabelInfo* info(Label id) const;
  // Ids that occur in the voxels, ascending, 0 excluded.
  std::vector<Label> present_ids() const;

 private:
  Volume<Label> voxels_;
  std::vector<LabelInfo> infos_;
};

}  // namespace mvtf
