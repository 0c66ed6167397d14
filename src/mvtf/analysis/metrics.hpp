// Segmentation agreement: Dice (Sørensen) and Jaccard coefficients per label and overall,
// and the confusion counts they come from. GuideME (§5.6) and the sample-based methods are
// validated with these against ground truth.
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <utility>
#include <vector>

#include "mvtf/core/labels.hpp"

namespace mvtf {

struct Confusion {
  std::int64_t tp = 0, fp = 0, fn = 0, tn = 0;
  // 2TP / (2TP + FP + FN); 1 when both masks are empty (perfect agreement on nothing).
  double dice() const;
  // TP / (TP + FP + FN); 1 when both masks are empty.
  double jaccard() const;
};

struct LabelAgreement {
  Label id = 0;
  Confusion counts;
};

struct Agreement {
  std::vector<LabelAgreement> per_label;  // every id present in either volume, ascending
  Confusion foreground;                   // any label vs any label (0 = background)
  double mean_dice = 0;                   // over the ids present in the truth
  // counts[{result id, truth id}] over all voxels, 0 included: the full confusion matrix.
  std::map<std::pair<Label, Label>, std::int64_t> matrix;
};

// Compares `result` with `truth` voxel by voxel (same dims, else ArgumentError).
Agreement compare_labels(VolumeView<const Label> result, VolumeView<const Label> truth);

// Binary agreement of `result == result_id` against `truth == truth_id`, for labels whose
// ids differ between the two volumes (an extraction's 1 against the truth's "edema").
Confusion compare_label_pair(VolumeView<const Label> result, Label result_id, VolumeView<const Label> truth,
                             Label truth_id);

// The same for unions of ids: `result` in result_ids against `truth` in truth_ids (a tumour
// core made of the truth's enhancing rim and necrosis). Id 0 in a list counts as background,
// never as a member.
Confusion compare_label_sets(VolumeView<const Label> result, std::span<const Label> result_ids,
                             VolumeView<const Label> truth, std::span<const Label> truth_ids);

}  // namespace mvtf
