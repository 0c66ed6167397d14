// The combined 2D+1D editor's data (§3.1.3, eqs. 3.1–3.2; scores eq. 3.3 of §3.1.2), all
// from the library: joint and conditional histograms (analysis/histogram.hpp), the one TF
// model compiled to decide C_j (tf/compiled_tf.hpp), the combination scores
// (analysis/scoring.hpp). C_j is computed by compiling the entry's 2D widget alone as a 2D
// TF at the combined TF's axes and bins, so the voxels counted are exactly those the
// combined TF's entry j reads its tertiary TF in.
#include "server/combined.hpp"

#include <algorithm>
#include <variant>

#include "mvtf/analysis/histogram.hpp"
#include "mvtf/analysis/scoring.hpp"
#include "mvtf/tf/compiled_tf.hpp"

namespace mvtf::server {

using nlohmann::json;

namespace {

json counts_json(const std::vector<std::uint64_t>& counts) {
  return {{"counts", counts}, {"max", counts.empty() ? 0 : *std::max_element(counts.begin(), counts.end())}};
}

std::size_t index_of(const MultiVolume& mv, const std::string& name, const char* field) {
  const auto i = mv.find(name);
  if (!i) throw ArgumentError("no attribute '" + name + "'", {}, field);
  return *i;
}

}  // namespace

json joint_histogram_json(const MultiVolume& mv, const std::string& x, const std::string& y, int bins,
                          std::optional<Range> x_range, std::optional<Range> y_range) {
  index_of(mv, x, "x");
  index_of(mv, y, "y");
  HistogramRequest req;
  req.pairs = {{x, y}};
  req.bins = bins;
  if (x_range) req.ranges[x] = *x_range;
  if (y_range && x != y) req.ranges[y] = *y_range;
  const HistogramSet set = compute_histograms(mv, req);
  const Histogram2D& h = set.joints.at(0);
  json out = counts_json(h.counts);
  out.update({{"x", h.x},
              {"y", h.y},
              {"x_range", {h.x_range.min, h.x_range.max}},
              {"y_range", {h.y_range.min, h.y_range.max}},
              {"bins", h.bins},
              {"total", h.total()}});
  return out;
}

json tertiary_histogram_json(const MultiVolume& mv, const TransferFunction& tf, std::size_t entry, int bins) {
  const auto* c = std::get_if<CombinedTF>(&tf.kind);
  if (!c) throw ArgumentError(std::string("expected a combined TF, got '") + kind_name(tf.kind) + "'", {}, "kind");
  if (entry >= c->entries.size())
    throw ArgumentError("entry " + std::to_string(entry) + " out of range (the TF has " +
                            std::to_string(c->entries.size()) + ")",
                        {}, "entry");
  const CombinedEntry& e = c->entries[entry];
  const std::string& tertiary = e.tertiary.attribute.name;
  index_of(mv, tertiary, "tertiary");

  TransferFunction region;
  region.bins = tf.bins;
  region.kind = TwoDimensionalTF{c->primary, c->secondary, {TfGroup{1, {}, {}}}, {GroupWidget{1, e.widget}}};
  validate(region);

  HistogramRequest req;
  req.attributes = {tertiary};
  req.bins = bins;
  if (e.tertiary.attribute.range) req.ranges[tertiary] = *e.tertiary.attribute.range;
  req.condition = HistogramCondition::in_any_group(compile_tf(region, mv));
  const HistogramSet set = compute_histograms(mv, req);
  const Histogram1D& h = set.singles.at(0);
  json out = counts_json(h.counts);
  out.update({{"entry", entry},
              {"attribute", h.attribute},
              {"range", {h.range.min, h.range.max}},
              {"bins", h.bins},
              {"selected", set.counted}});
  return out;
}

std::shared_ptr<const PropertyStatistics> StatisticsCache::get(const std::shared_ptr<const MultiVolume>& mv) {
  {
    const std::lock_guard lock(mutex_);
    std::erase_if(entries_, [](const auto& e) { return e.first.expired(); });
    for (const auto& [snapshot, stats] : entries_)
      if (snapshot.lock() == mv) return stats;
  }
  // Computed without the lock, so other datasets' requests do not wait for this pass; two
  // concurrent first requests for one snapshot both compute it and the first stored wins.
  auto computed = std::make_shared<const PropertyStatistics>(property_statistics(*mv));
  const std::lock_guard lock(mutex_);
  for (const auto& [snapshot, stats] : entries_)
    if (snapshot.lock() == mv) return stats;
  entries_.emplace_back(mv, computed);
  return computed;
}

json tertiary_scores_json(const std::shared_ptr<const MultiVolume>& mv, StatisticsCache& cache,
                          const std::string& primary, const std::string& secondary, double a) {
  const std::size_t p = index_of(*mv, primary, "primary");
  const std::size_t q = index_of(*mv, secondary, "secondary");
  if (p == q) throw ArgumentError("primary and secondary must differ", {}, "secondary");
  if (!(a >= 0 && a < 1)) throw ArgumentError("a must be in [0, 1)", {}, "a");
  if (mv->size() < 3) throw ArgumentError("scores need a third attribute (derive one first)", {}, "attributes");
  const PropertyStatistics& stats = *cache.get(mv);
  json scores = json::array();
  for (const TertiaryScore& s : score_tertiary(stats, p, q, a))
    scores.push_back({{"name", s.name},
                      {"score", s.score},
                      {"correlation", s.correlation},
                      {"normalized_entropy", s.normalized_entropy},
                      {"entropy", stats.entropy[s.index]}});
  return {{"primary", primary}, {"secondary", secondary}, {"a", a}, {"scores", scores}};
}

}  // namespace mvtf::server
