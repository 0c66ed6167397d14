// Which attributes a selection is distinctive in: a data-driven suggestion of the HDTF
// axes to lock (HdAxis::locked, §4.6.2 context attributes; §4.7.2 extracts the faults
// by the semblance axis alone).
//
// For each attribute, the selected samples' histogram is compared with the histogram of
// the voxels around them (the rest of the slice the user drew on) by their overlap
// coefficient (Inman & Bradley 1989),
//
//   OVL = Σ_b min(p_sel(b), p_rest(b)),   p the normalised histograms over the dataset range,
//
// 1 when the selection's values are distributed like the surroundings', 0 when the two
// never share a bin. An attribute whose OVL exceeds `max_overlap` does not tell the
// selection from its surroundings, so a TF over it would only pass the surroundings too:
// it is locked (passes its whole range). The least-overlapping attribute is never locked,
// so a TF always constrains something.
#pragma once

#include <string>
#include <vector>

#include "mvtf/sampling/query.hpp"
#include "mvtf/tf/transfer_function.hpp"

namespace mvtf {

struct AxisLockParams {
  int bins = 64;             // histogram bins over each attribute's dataset range
  double max_overlap = 0.5;  // lock where more than half the selection lies where the rest is as dense
};

struct AxisDiscriminability {
  std::string attribute;
  double overlap = 0;  // OVL of the selection's and the rest's histograms, in [0, 1]
  bool locked = false;
};

// One entry per attribute of `selected` (in its order). `rest` must read the same
// attributes; ArgumentError otherwise, when either set is empty, bins < 1 or max_overlap
// is not in [0, 1].
std::vector<AxisDiscriminability> suggest_locked_axes(const SampleSet& selected, const SampleSet& rest,
                                                      const AxisLockParams& params = {});

// The same with `rest` = the pixels of slice `index` along `axis` outside `selection`
// (query_samples' arguments). ArgumentError as query_samples, or when the selection
// covers the whole slice.
std::vector<AxisDiscriminability> suggest_locked_axes(const MultiVolume& mv, Axis axis, std::int64_t index,
                                                      const Image<std::uint8_t>& selection,
                                                      const std::vector<std::string>& attributes = {},
                                                      const AxisLockParams& params = {});

// Sets HdAxis::locked of the axes the suggestion names (by attribute name) to its
// `locked`; axes it does not name are left as they are.
void apply_axis_locks(std::vector<HdAxis>& axes, const std::vector<AxisDiscriminability>& suggestion);

// Locks exactly the axes whose attribute `names` lists (a user's or a request's choice);
// every other axis is unlocked.
void lock_named_axes(std::vector<HdAxis>& axes, const std::vector<std::string>& names);

}  // namespace mvtf
