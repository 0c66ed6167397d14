#include "mvtf/core/labels.hpp"

#include <algorithm>

namespace mvtf {

std::string default_label_name(Label id) { return "Label " + std::to_string(id); }

std::array<std::uint8_t, 3> default_label_color(Label id) {
  // Tableau-10-like qualitative palette; id 0 is background and black.
  static constexpr std::array<std::array<std::uint8_t, 3>, 10> palette = {{{31, 119, 180},
                                                                           {255, 127, 14},
                                                                           {44, 160, 44},
                                                                           {214, 39, 40},
                                                                           {148, 103, 189},
                                                                           {140, 86, 75},
                                                                           {227, 119, 194},
                                                                           {188, 189, 34},
                                                                           {23, 190, 207},
                                                                           {127, 127, 127}}};
  if (id == 0) return {0, 0, 0};
  return palette[(id - 1) % palette.size()];
}

void LabelVolume::set_info(LabelInfo info) {
  for (auto& i : infos_)
    if (i.id == info.id) {
      i = std::move(info);
      return;
    }
  infos_.push_back(std::move(info));
  std::sort(infos_.begin(), infos_.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
}

const LabelInfo* LabelVolume::info(Label id) const {
  for (const auto& i : infos_)
    if (i.id == id) return &i;
  return nullptr;
}

std::vector<Label> LabelVolume::present_ids() const {
  std::vector<bool> seen(65536, false);
  for (Label l : voxels_.values()) seen[l] = true;
  std::vector<Label> ids;
  for (std::size_t i = 1; i < seen.size(); ++i)
    if (seen[i]) ids.push_back(static_cast<Label>(i));
  return ids;
}

}  // namespace mvtf
