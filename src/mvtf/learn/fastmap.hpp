// FastMap (Faloutsos & Lin, "FastMap: a fast algorithm for indexing, data-mining and
// visualization of traditional and multimedia datasets", SIGMOD 1995; Alg. 4.1 of §4.3.3):
// the attribute vectors are projected to k dimensions by recursive projections onto lines
// through pairs of pivot objects, with the cosine law
//
//   x_i = (D(O_a, O_i)² + D(O_a, O_b)² - D(O_b, O_i)²) / (2 D(O_a, O_b))
//   D'(O_i, O_j)² = D(O_i, O_j)² - (x_i - x_j)²          (the next level's distance)
//
// and D the Euclidean distance of the attribute values after normalisation (each
// attribute mapped by (y - offset) · scale, by default its value range onto [0, 1], so no
// attribute dominates by its units). The pivots are recorded, so any voxel — not only the
// samples the map was built from — is projected by the same formulas. FastMapProjection is
// a tf/ Projection registered as type "fastmap", so a projected TF built on it is saved
// and read back through the TF JSON.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "mvtf/core/multivolume.hpp"
#include "mvtf/learn/kmeans.hpp"
#include "mvtf/tf/projection.hpp"

namespace mvtf {

class FastMapProjection final : public Projection {
 public:
  // pivots[c] = {O_a, O_b} of level c, each input_count() normalised values.
  using PivotPair = std::array<std::vector<double>, 2>;
  FastMapProjection(std::vector<double> offset, std::vector<double> scale, std::vector<PivotPair> pivots);

  std::size_t input_count() const override { return offset_.size(); }
  // The first two coordinates (the second 0 for a one-level map).
  std::array<float, 2> project(const float* values) const override;
  void project_block(const float* const* values, std::size_t n, float* u, float* v) const override;
  std::string type() const override { return "fastmap"; }
  // {"offset": [...], "scale": [...], "pivots": [[[a...], [b...]], ...]}
  nlohmann::json parameters() const override;

  std::size_t levels() const { return pivots_.size(); }
  const std::vector<PivotPair>& pivots() const { return pivots_; }
  const std::vector<double>& offset() const { return offset_; }
  const std::vector<double>& scale() const { return scale_; }
  // All levels() coordinates of one attribute vector (attribute units) into out.
  void project_all(const double* values, double* out) const;

 private:
  std::vector<double> offset_, scale_;
  std::vector<PivotPair> pivots_;
  // Per level: the pivots' own coordinates on the earlier levels, and D(O_a, O_b) there.
  std::vector<std::vector<double>> pivot_a_coords_, pivot_b_coords_;
  std::vector<double> pivot_distance_;
};

struct FastMapOptions {
  int dimensions = 2;        // k of Alg. 4.1
  int pivot_iterations = 5;  // Faloutsos & Lin's choose-distant-objects heuristic: rounds of "farthest from"
  std::uint64_t seed = 1;    // of the first, random object of the heuristic
};

struct FastMapResult {
  std::shared_ptr<const FastMapProjection> projection;
  std::vector<double> coordinates;  // count × dimensions, row-major: the image X of the samples
};

// FastMap of `samples` (rows in attribute units). `normalisation`: per attribute the range
// mapped onto [0, 1] (empty: each column's min..max over the samples); a range of width 0
// gets scale 1. Throws ArgumentError for bad samples or dimensions < 1.
FastMapResult fastmap(PointsView samples, const std::vector<Range>& normalisation = {},
                      const FastMapOptions& options = {});

// Makes "fastmap" readable by projection_from_json. FastMap's object file registers it at
// start-up whenever it is linked in; a front end that only reads TF files (and so may not
// link this object from the static library) calls this once. Idempotent.
void register_fastmap_projection();

}  // namespace mvtf
