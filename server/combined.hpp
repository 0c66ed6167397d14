// What the studio's combined 2D+1D editor (§3.1.3) asks of a dataset: the joint histogram
// of the primary × secondary space its 2D widgets are drawn on, the 1D histogram of a
// tertiary attribute over the voxels one widget selects (C_j of eq. 3.1, where the entry's
// 1D TF then classifies), and the combination scores of §3.1.2 that rank the candidate
// tertiary attributes. The editor's result is an ordinary CombinedTF (TF JSON), applied
// through the feature endpoint like any other TF.
#pragma once

#include <cstddef>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mvtf/analysis/scoring.hpp"
#include "mvtf/core/multivolume.hpp"
#include "mvtf/tf/transfer_function.hpp"

namespace mvtf::server {

// {"x", "y", "x_range", "y_range", "bins", "counts" (bins², x fastest), "max", "total"}
// over every voxel; ranges default to the attributes' value ranges.
nlohmann::json joint_histogram_json(const MultiVolume& mv, const std::string& x, const std::string& y, int bins,
                                    std::optional<Range> x_range = {}, std::optional<Range> y_range = {});

// Entry `entry` of the combined TF `tf`: the histogram of its tertiary attribute over C_j,
// the voxels where the entry's 2D widget (over the TF's primary × secondary, at the TF's
// quantization) is non-zero. {"entry", "attribute", "range", "bins", "counts", "max",
// "selected" (|C_j|)}; the range is the tertiary axis's own, else the attribute's.
// ArgumentError naming the field for a TF of another kind or an entry out of range.
nlohmann::json tertiary_histogram_json(const MultiVolume& mv, const TransferFunction& tf, std::size_t entry,
                                       int bins);

// The §3.1.2 property statistics (correlation matrix, entropies) of an attribute snapshot
// (DatasetState::attributes()), computed once per snapshot: a whole-volume pass (~2 s on
// 25 M voxels × 6 attributes) that every primary/secondary choice in the editor would
// otherwise repeat. A derived attribute publishes a new snapshot, hence a new entry; the
// entries of snapshots nobody holds any more are dropped.
class StatisticsCache {
 public:
  std::shared_ptr<const PropertyStatistics> get(const std::shared_ptr<const MultiVolume>& mv);

 private:
  std::mutex mutex_;
  std::vector<std::pair<std::weak_ptr<const MultiVolume>, std::shared_ptr<const PropertyStatistics>>> entries_;
};

// The tertiary candidates for primary × secondary, best first (eq. 3.3 with weight a):
// {"primary", "secondary", "a", "scores": [{"name", "score", "correlation",
// "normalized_entropy", "entropy"}]}; the request is checked before the statistics of `mv`
// are taken from (or computed into) `cache`.
nlohmann::json tertiary_scores_json(const std::shared_ptr<const MultiVolume>& mv, StatisticsCache& cache,
                                    const std::string& primary, const std::string& secondary, double a);

}  // namespace mvtf::server
