// Per-brick Gaussian mixture models (§6.2.1): for every level-0 brick and every adjacent
// attribute pair (a, a+1), `gmm_components` Gaussians fitted by EM (learn/gmm.hpp) to
// the brick's joint histogram, its non-empty bins taken as points weighted by their
// counts — the compact per-block summary the query of §6.2.2 tests against TF polygons.
//
// The fit runs in bin coordinates (bins over each attribute's level-0 range), so EM's
// regularisation and tolerance do not depend on the attributes' units; the result is
// mapped back to value units, and each covariance gains the variance of a uniform
// spread over one bin (w²/12 per axis), which the bin centres alone lose. A brick whose
// pair has fewer non-empty bins than components gets one Gaussian per bin and zero-weight
// rest. The fit uses a fixed seed, so it is the same in every process (MPI).
#include <algorithm>
#include <cmath>

#include "mvtf/core/error.hpp"
#include "mvtf/core/parallel.hpp"
#include "mvtf/core/quantize.hpp"
#include "mvtf/learn/gmm.hpp"
#include "mvtf/store/build.hpp"

namespace mvtf::store {

namespace {

void fit_pair(const float* xs, const float* ys, const Index3& extent, const Index3& chunk, Range rx, Range ry,
              int bins, int k, BrickGaussian* out) {
  std::vector<double> counts(static_cast<std::size_t>(bins) * bins, 0.0);
  for (std::int64_t z = 0; z < extent[2]; ++z)
    for (std::int64_t y = 0; y < extent[1]; ++y)
      for (std::int64_t x = 0; x < extent[0]; ++x) {
        const std::int64_t i = x + chunk[0] * (y + chunk[1] * z);
        if (!std::isfinite(xs[i]) || !std::isfinite(ys[i])) continue;
        counts[static_cast<std::size_t>(bin_of(xs[i], rx, bins) + bins * bin_of(ys[i], ry, bins))] += 1;
      }
  std::vector<double> pts, w;
  for (int by = 0; by < bins; ++by)
    for (int bx = 0; bx < bins; ++bx)
      if (const double c = counts[static_cast<std::size_t>(bx + bins * by)]; c > 0) {
        pts.push_back(bx + 0.5);
        pts.push_back(by + 0.5);
        w.push_back(c);
      }
  const double wx = rx.width() > 0 ? rx.width() / bins : 1.0, wy = ry.width() > 0 ? ry.width() / bins : 1.0;
  const double spread = 1.0 / 12.0;  // variance of a uniform over one bin, in bins²
  std::fill(out, out + k, BrickGaussian{});
  const std::size_t n = w.size();
  if (n == 0) return;
  double total = 0;
  for (double c : w) total += c;
  auto store_component = [&](int j, double weight, double mx, double my, double cxx, double cxy, double cyy) {
    out[j].weight = static_cast<float>(weight);
    out[j].mean[0] = static_cast<float>(rx.min + mx * wx);
    out[j].mean[1] = static_cast<float>(ry.min + my * wy);
    out[j].sxx = static_cast<float>((cxx + spread) * wx * wx);
    out[j].sxy = static_cast<float>(cxy * wx * wy);
    out[j].syy = static_cast<float>((cyy + spread) * wy * wy);
  };
  if (n <= static_cast<std::size_t>(k)) {
    for (std::size_t j = 0; j < n; ++j) store_component(static_cast<int>(j), w[j] / total, pts[2 * j], pts[2 * j + 1], 0, 0, 0);
    return;
  }
  GmmOptions o;
  o.k = k;
  o.seed = 1;
  const GaussianMixture g = fit_gmm(PointsView{pts.data(), n, 2}, w, o);
  for (int j = 0; j < k && j < static_cast<int>(g.components.size()); ++j) {
    const auto& c = g.components[static_cast<std::size_t>(j)];
    store_component(j, c.weight, c.mean[0], c.mean[1], c.covariance(0, 0), c.covariance(0, 1), c.covariance(1, 1));
  }
}

}  // namespace

std::vector<BrickGaussian> StoreBuilder::fit_gmms(const std::vector<Range>& ranges, int part, int parts) {
  const std::size_t na = info_.attributes.size();
  const int k = info_.gmm_components;
  if (k <= 0 || na < 2) return {};
  if (ranges.size() != na) throw ArgumentError("one range per attribute needed", out_, "ranges");
  const std::int64_t nbricks = info_.brick_count(0);
  const std::size_t per_brick = (na - 1) * static_cast<std::size_t>(k);
  std::vector<BrickGaussian> table(static_cast<std::size_t>(nbricks) * per_brick);
  const Store store(out_, true);
  const Index3 nb = info_.bricks(0), c = info_.chunk, dims = info_.grid.dims;
  parallel_for_slices(nbricks, options_.progress, "store GMMs", [&](std::int64_t i) {
    if (i % parts != part) return;
    const Index3 b = {i % nb[0], (i / nb[0]) % nb[1], i / (nb[0] * nb[1])};
    const Index3 extent = {std::min(c[0], dims[0] - b[0] * c[0]), std::min(c[1], dims[1] - b[1] * c[1]),
                           std::min(c[2], dims[2] - b[2] * c[2])};
    thread_local std::vector<float> data;
    data.resize(na * static_cast<std::size_t>(info_.brick_voxels()));
    for (std::size_t a = 0; a < na; ++a) store.read_brick(0, a, b, data.data() + a * info_.brick_voxels());
    for (std::size_t p = 0; p + 1 < na; ++p)
      fit_pair(data.data() + p * info_.brick_voxels(), data.data() + (p + 1) * info_.brick_voxels(), extent, c,
               ranges[p], ranges[p + 1], info_.gmm_bins, k, &table[static_cast<std::size_t>(i) * per_brick + p * k]);
  });
  return table;
}

}  // namespace mvtf::store
