// The two-stage multivariate query of §6.2: 2D polygon TF widgets over adjacent attribute
// pairs (a_i, a_i+1) select the level-0 bricks where, for every constrained pair, some
// Gaussian of the brick's GMM meets some polygon of that pair at its k-σ ellipse (the
// ellipse–polygon test, ellipse_polygon.hpp), and whose exact value ranges (brick_ranges)
// overlap the polygons' boxes; then the exact conditional histograms and the PCP are
// computed from the voxels of the selected bricks only.
//
// A voxel matches when, for every constrained pair, its (a_i, a_i+1) lies inside one of
// that pair's polygons (even-odd) — the ID-map AND of §6.1.2 over the pairs the user
// constrained. The GMM summarises a brick, so a brick can hold matching voxels that no
// ellipse reaches: `missed_fraction` is the share of all matching voxels that lie in
// unselected bricks, measured (when asked) by scanning the other bricks too.
#pragma once

#include <cstdint>
#include <vector>

#include "mvtf/analysis/pcp.hpp"
#include "mvtf/store/ellipse_polygon.hpp"
#include "mvtf/store/store.hpp"

namespace mvtf::store {

struct PairQuery {
  std::size_t pair = 0;                 // attributes (pair, pair + 1) of the store
  std::vector<QueryPolygon> polygons;   // x = attribute pair, y = attribute pair + 1
};

struct QueryOptions {
  double k_sigma = 3;  // ellipse level (Mahalanobis radius)
  int bins = kDefaultBins;
  bool exact = true;           // compute the histograms and PCP from the selected bricks
  bool measure_missed = false;  // also scan the unselected bricks for matching voxels
  Progress progress;
};

struct QueryResult {
  std::vector<std::int64_t> bricks;  // selected level-0 bricks, ascending
  std::int64_t brick_total = 0;
  double select_ms = 0, exact_ms = 0, missed_ms = 0;
  std::uint64_t voxels_scanned = 0;  // voxels of the selected bricks
  std::uint64_t matched = 0;         // matching voxels in the selected bricks
  std::uint64_t matched_elsewhere = 0;  // in unselected bricks (measure_missed)
  double missed_fraction = 0;           // matched_elsewhere / (matched + matched_elsewhere)
  std::vector<Histogram1D> histograms;  // per attribute, of the matching voxels
  std::vector<Histogram2D> joints;      // per adjacent pair, of the matching voxels
  PcpGeometry pcp;                      // axes = store attributes, one layer "query"
};

// Stage 1 only: the selected bricks (needs the store's GMMs).
std::vector<std::int64_t> select_bricks(const Store& store, const std::vector<PairQuery>& query, double k_sigma);
// Both stages.
QueryResult query_store(const Store& store, const std::vector<PairQuery>& query, const QueryOptions& options = {});
// Does the voxel with attribute values v[0 .. N) match?
bool voxel_matches(const std::vector<PairQuery>& query, const float* v);

}  // namespace mvtf::store
