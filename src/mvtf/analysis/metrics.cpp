#include "mvtf/analysis/metrics.hpp"

#include <set>

namespace mvtf {

double Confusion::dice() const {
  const auto denom = 2 * tp + fp + fn;
  return denom == 0 ? 1.0 : 2.0 * static_cast<double>(tp) / static_cast<double>(denom);
}

double Confusion::jaccard() const {
  const auto denom = tp + fp + fn;
  return denom == 0 ? 1.0 : static_cast<double>(tp) / static_cast<double>(denom);
}

namespace {
void check_same_dims(VolumeView<const Label> a, VolumeView<const Label> b) {
  if (a.dims() != b.dims())
    throw ArgumentError("label volumes differ in size: " + a.grid().describe() + " vs " + b.grid().describe(),
                        {}, "dims");
}
}  // namespace

Agreement compare_labels(VolumeView<const Label> result, VolumeView<const Label> truth) {
  check_same_dims(result, truth);
  Agreement out;
  // One pass builds the confusion matrix; every per-label count derives from it.
  for (std::int64_t i = 0; i < result.size(); ++i) ++out.matrix[{result[i], truth[i]}];

  std::map<Label, std::int64_t> in_result, in_truth;
  std::set<Label> ids;
  const std::int64_t total = result.size();
  for (const auto& [pair, n] : out.matrix) {
    in_result[pair.first] += n;
    in_truth[pair.second] += n;
    if (pair.first) ids.insert(pair.first);
    if (pair.second) ids.insert(pair.second);
    if (pair.first && pair.second) out.foreground.tp += n;
    else if (pair.first) out.foreground.fp += n;
    else if (pair.second) out.foreground.fn += n;
    else out.foreground.tn += n;
  }
  double dice_sum = 0;
  int truth_ids = 0;
  for (Label id : ids) {
    Confusion c;
    auto it = out.matrix.find({id, id});
    c.tp = it == out.matrix.end() ? 0 : it->second;
    c.fp = in_result[id] - c.tp;
    c.fn = in_truth[id] - c.tp;
    c.tn = total - c.tp - c.fp - c.fn;
    out.per_label.push_back({id, c});
    if (in_truth[id] > 0) {
      dice_sum += c.dice();
      ++truth_ids;
    }
  }
  out.mean_dice = truth_ids ? dice_sum / truth_ids : 1.0;
  return out;
}

Confusion compare_label_pair(VolumeView<const Label> result, Label result_id, VolumeView<const Label> truth,
                             Label truth_id) {
  return compare_label_sets(result, std::span<const Label>(&result_id, 1), truth, std::span<const Label>(&truth_id, 1));
}

Confusion compare_label_sets(VolumeView<const Label> result, std::span<const Label> result_ids,
                             VolumeView<const Label> truth, std::span<const Label> truth_ids) {
  check_same_dims(result, truth);
  // Membership by table: one lookup per voxel whatever the lists' lengths.
  std::vector<std::uint8_t> in_result(65536, 0), in_truth(65536, 0);
  for (Label id : result_ids)
    if (id != 0) in_result[id] = 1;
  for (Label id : truth_ids)
    if (id != 0) in_truth[id] = 1;
  Confusion c;
  for (std::int64_t i = 0; i < result.size(); ++i) {
    const bool r = in_result[result[i]], t = in_truth[truth[i]];
    if (r && t) ++c.tp;
    else if (r) ++c.fp;
    else if (t) ++c.fn;
    else ++c.tn;
  }
  return c;
}

}  // namespace mvtf
