// Per-brick GMM query (§6.2.2) followed by exact conditional histograms (§4.2.1) and the
// histogram PCP (§4.2.2, analysis/pcp.hpp) over the selected bricks only.
#include "mvtf/store/query.hpp"

#include <tbb/enumerable_thread_specific.h>

#include <chrono>
#include <cmath>

#include "mvtf/core/error.hpp"
#include "mvtf/core/parallel.hpp"

namespace mvtf::store {

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void check(const Store& store, const std::vector<PairQuery>& query) {
  const std::size_t na = store.attribute_count();
  for (const auto& q : query)
    if (q.pair + 1 >= na)
      throw ArgumentError("pair " + std::to_string(q.pair) + " needs attributes " + std::to_string(q.pair) + " and " +
                              std::to_string(q.pair + 1) + "; the store has " + std::to_string(na),
                          store.root().string(), "pair");
}

}  // namespace

bool voxel_matches(const std::vector<PairQuery>& query, const float* v) {
  for (const auto& q : query) {
    bool in = false;
    for (const auto& p : q.polygons)
      if (p.contains(v[q.pair], v[q.pair + 1])) {
        in = true;
        break;
      }
    if (!in) return false;
  }
  return true;
}

std::vector<std::int64_t> select_bricks(const Store& store, const std::vector<PairQuery>& query, double k) {
  check(store, query);
  if (!store.has_gmm()) throw ArgumentError("the store has no per-brick GMMs (build it with --gmm 3)", store.root().string(), "gmm");
  const std::int64_t n = store.info().brick_count(0);
  const int comps = store.info().gmm_components;
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(n), 0);
  parallel_for_slices(n, Progress{}, "query", [&](std::int64_t b) {
    for (const auto& q : query) {
      const Range rx = store.brick_range(q.pair, b), ry = store.brick_range(q.pair + 1, b);
      bool hit = false;
      for (const auto& poly : q.polygons) {
        const auto box = poly.bounds();
        // Exact: a brick whose values lie outside the polygon's box has no match there.
        if (rx.max < box[0] || rx.min > box[2] || ry.max < box[1] || ry.min > box[3]) continue;
        const BrickGaussian* g = store.gaussians(b, q.pair);
        for (int j = 0; j < comps && !hit; ++j)
          if (g[j].weight > 0 && poly.intersects_ellipse({g[j].mean[0], g[j].mean[1]}, g[j].sxx, g[j].sxy, g[j].syy, k))
            hit = true;
        if (hit) break;
      }
      if (!hit) return;
    }
    keep[static_cast<std::size_t>(b)] = 1;
  });
  std::vector<std::int64_t> out;
  for (std::int64_t b = 0; b < n; ++b)
    if (keep[static_cast<std::size_t>(b)]) out.push_back(b);
  return out;
}

QueryResult query_store(const Store& store, const std::vector<PairQuery>& query, const QueryOptions& o) {
  if (o.bins < 1 || o.bins > 4096) throw ArgumentError("bins must be in [1, 4096]", {}, "bins");
  QueryResult r;
  r.brick_total = store.info().brick_count(0);
  auto t0 = std::chrono::steady_clock::now();
  r.bricks = select_bricks(store, query, o.k_sigma);
  r.select_ms = ms_since(t0);

  const StoreInfo& info = store.info();
  const std::size_t na = info.attributes.size();
  const int bins = o.bins;
  const Index3 nb = info.bricks(0), c = info.chunk, dims = info.grid.dims;
  struct Acc {
    std::vector<std::uint64_t> h1, h2;
    std::vector<float> data, v;
    std::uint64_t scanned = 0, matched = 0;
  };
  // Scans bricks list[i]; with `histograms`, bins the matching voxels.
  auto scan = [&](const std::vector<std::int64_t>& list, bool histograms, const std::string& stage,
                  tbb::enumerable_thread_specific<Acc>& accs) {
    parallel_for_slices(static_cast<std::int64_t>(list.size()), o.progress, stage, [&](std::int64_t i) {
      Acc& a = accs.local();
      if (histograms && a.h1.empty()) {
        a.h1.assign(na * static_cast<std::size_t>(bins), 0);
        a.h2.assign((na - 1) * static_cast<std::size_t>(bins) * bins, 0);
      }
      const std::int64_t b = list[static_cast<std::size_t>(i)];
      const Index3 bi = {b % nb[0], (b / nb[0]) % nb[1], b / (nb[0] * nb[1])};
      const std::int64_t bv = info.brick_voxels();
      a.data.resize(na * static_cast<std::size_t>(bv));
      a.v.resize(na);
      for (std::size_t k = 0; k < na; ++k) store.read_brick(0, k, bi, a.data.data() + k * bv);
      const Index3 e = {std::min(c[0], dims[0] - bi[0] * c[0]), std::min(c[1], dims[1] - bi[1] * c[1]),
                        std::min(c[2], dims[2] - bi[2] * c[2])};
      std::vector<int> bin(na);
      for (std::int64_t z = 0; z < e[2]; ++z)
        for (std::int64_t y = 0; y < e[1]; ++y)
          for (std::int64_t x = 0; x < e[0]; ++x) {
            const std::int64_t off = x + c[0] * (y + c[1] * z);
            for (std::size_t k = 0; k < na; ++k) a.v[k] = a.data[k * bv + off];
            ++a.scanned;
            if (!voxel_matches(query, a.v.data())) continue;
            ++a.matched;
            if (!histograms) continue;
            for (std::size_t k = 0; k < na; ++k) {
              bin[k] = bin_of(a.v[k], info.ranges[k], bins);
              ++a.h1[k * bins + bin[k]];
            }
            for (std::size_t k = 0; k + 1 < na; ++k)
              ++a.h2[(k * bins + bin[k + 1]) * bins + bin[k]];
          }
    });
  };

  if (o.exact) {
    t0 = std::chrono::steady_clock::now();
    tbb::enumerable_thread_specific<Acc> accs;
    scan(r.bricks, true, "query histograms", accs);
    std::vector<std::uint64_t> h1(na * static_cast<std::size_t>(bins), 0), h2((na - 1) * static_cast<std::size_t>(bins) * bins, 0);
    for (const auto& a : accs) {
      r.voxels_scanned += a.scanned;
      r.matched += a.matched;
      for (std::size_t i = 0; i < a.h1.size(); ++i) h1[i] += a.h1[i];
      for (std::size_t i = 0; i < a.h2.size(); ++i) h2[i] += a.h2[i];
    }
    for (std::size_t k = 0; k < na; ++k) {
      Histogram1D h;
      h.attribute = info.attributes[k];
      h.range = info.ranges[k];
      h.bins = bins;
      h.counts.assign(h1.begin() + static_cast<std::ptrdiff_t>(k * bins), h1.begin() + static_cast<std::ptrdiff_t>((k + 1) * bins));
      r.histograms.push_back(std::move(h));
    }
    for (std::size_t k = 0; k + 1 < na; ++k) {
      Histogram2D h;
      h.x = info.attributes[k];
      h.y = info.attributes[k + 1];
      h.x_range = info.ranges[k];
      h.y_range = info.ranges[k + 1];
      h.bins = bins;
      const std::size_t n2 = static_cast<std::size_t>(bins) * bins;
      h.counts.assign(h2.begin() + static_cast<std::ptrdiff_t>(k * n2), h2.begin() + static_cast<std::ptrdiff_t>((k + 1) * n2));
      r.joints.push_back(std::move(h));
    }
    r.pcp.bins = bins;
    for (std::size_t k = 0; k < na; ++k) r.pcp.axes.push_back({info.attributes[k], info.ranges[k], r.histograms[k].counts});
    if (na >= 2) r.pcp.layers.push_back(pcp_layer(r.joints, "query", Color{0.2f, 0.4f, 1.f}, 0));
    r.exact_ms = ms_since(t0);
  }
  if (o.measure_missed) {
    t0 = std::chrono::steady_clock::now();
    std::vector<std::int64_t> rest;
    std::size_t j = 0;
    for (std::int64_t b = 0; b < r.brick_total; ++b) {
      if (j < r.bricks.size() && r.bricks[j] == b) {
        ++j;
        continue;
      }
      rest.push_back(b);
    }
    tbb::enumerable_thread_specific<Acc> accs;
    scan(rest, false, "query missed voxels", accs);
    for (const auto& a : accs) r.matched_elsewhere += a.matched;
    if (!o.exact) {
      tbb::enumerable_thread_specific<Acc> sel;
      scan(r.bricks, false, "query matched voxels", sel);
      for (const auto& a : sel) {
        r.voxels_scanned += a.scanned;
        r.matched += a.matched;
      }
    }
    const std::uint64_t all = r.matched + r.matched_elsewhere;
    r.missed_fraction = all ? static_cast<double>(r.matched_elsewhere) / static_cast<double>(all) : 0.0;
    r.missed_ms = ms_since(t0);
  }
  return r;
}

}  // namespace mvtf::store
