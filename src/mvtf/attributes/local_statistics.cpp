// Adaptive local statistics of §3.2.3 (Haidacher et al., PacificVis 2010, with D'Agostino's
// K^2 in place of Jarque-Bera as the reference does).
//
// Per row (y, z) the kernel first accumulates, for every shell r <= r_max and every voxel x
// of the row, the count and the power sums of (sample - centre value):
//
//   sums[r][k][x] = sum over shell-r offsets o inside the volume of (I(x+o) - I(x))^k, k = 0..4
//
// Each offset adds a contiguous run of the neighbour row to a contiguous run of the
// accumulators, so the loop vectorises; shifting by the centre keeps the fourth powers small
// (no cancellation in homogeneous regions, where it matters). The growth then walks the
// shells per voxel using only these sums: K^2 and Welch need nothing else. Welch's decision
// p < confidence is read from a table of critical |t| over a log grid of degrees of freedom;
// since the critical value falls with df, a t outside the bracket of the two neighbouring
// grid points decides at once and only the rare t inside it gets the exact p-value.
#include "mvtf/attributes/local_statistics.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "mvtf/attributes/separable.hpp"
#include "mvtf/attributes/statistical_tests.hpp"
#include "mvtf/core/parallel.hpp"

namespace mvtf::attributes {

std::vector<std::vector<std::array<int, 3>>> sphere_shells(int r_max) {
  if (r_max < 0 || r_max > kMaxStatsRadius)
    throw ArgumentError("r_max must be in 0.." + std::to_string(kMaxStatsRadius), {}, "r_max");
  std::vector<std::vector<std::array<int, 3>>> shells(static_cast<std::size_t>(r_max) + 1);
  for (int dz = -r_max; dz <= r_max; ++dz)
    for (int dy = -r_max; dy <= r_max; ++dy)
      for (int dx = -r_max; dx <= r_max; ++dx) {
        const int d2 = dx * dx + dy * dy + dz * dz;
        if (d2 > r_max * r_max) continue;
        int r = 0;
        while (r * r < d2) ++r;  // smallest r with d2 <= r^2, i.e. (r-1)^2 < d2 <= r^2
        shells[static_cast<std::size_t>(r)].push_back({dz, dy, dx});
      }
  return shells;
}

namespace {

// Welch's "p < alpha" through a table of critical |t| on the grid
// df_i = (1/2 + (i mod K)/(2K)) 2^(i div K), K = 128 per octave (steps below 0.8%), whose
// index frexp gives without a logarithm.
class WelchDecision {
 public:
  WelchDecision(double alpha, double max_df) : alpha_(alpha), first_(index_of(1.0)) {
    double t = 0;
    for (int i = first_; i <= index_of(max_df) + 1; ++i)
      critical_.push_back(t = student_t_critical(alpha, df_at(i), t));
  }

  bool different(double t, double df) const {
    const double at = std::abs(t);
    if (std::isinf(at)) return true;
    if (df >= 1) {
      const auto j = static_cast<std::size_t>(index_of(df) - first_);
      if (j + 1 < critical_.size()) {
        if (at >= critical_[j]) return true;      // beyond the larger critical value
        if (at < critical_[j + 1]) return false;  // below the smaller one
      }
    }
    return student_t_two_sided_p(t, df) < alpha_;
  }

 private:
  static constexpr int kPerOctave = 128;
  static int index_of(double df) {
    int e = 0;
    const double m = std::frexp(df, &e);  // df = m 2^e, m in [1/2, 1)
    return e * kPerOctave + static_cast<int>((m - 0.5) * 2 * kPerOctave);
  }
  static double df_at(int i) { return std::ldexp(0.5 + (i % kPerOctave) / (2.0 * kPerOctave), i / kPerOctave); }

  double alpha_;
  int first_;
  std::vector<double> critical_;  // critical_[i - first_] at df_at(i), falling with i
};

// The hot loop (~2000 offsets per voxel at r_max = 8): power sums of (neighbour - centre),
// multi-versioned (separable.hpp). Keeping a chunk's sums in registers across offsets
// instead measured only ~10% faster: the loop is bound by streaming the neighbour rows.

// One offset's run of x: s_k[x] += (src[x] - centre[x])^k.
MVTF_VECTOR_CLONES
void accumulate_offset(const float* __restrict src, const float* __restrict centre, std::int64_t x0, std::int64_t x1,
                       double* __restrict s1, double* __restrict s2, double* __restrict s3, double* __restrict s4) {
  for (std::int64_t x = x0; x < x1; ++x) {
    const double d = static_cast<double>(src[x] - centre[x]);
    const double d2 = d * d;
    s1[x] += d;
    s2[x] += d2;
    s3[x] += d2 * d;
    s4[x] += d2 * d2;
  }
}

struct Accumulators {
  std::vector<double> sums;  // [(r * 5 + k) * nx + x]
};

bool all_finite(VolumeView<const float> v) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::int64_t>(0, v.size(), 1 << 16), true,
      [&](const tbb::blocked_range<std::int64_t>& r, bool ok) {
        for (std::int64_t i = r.begin(); ok && i < r.end(); ++i) ok = std::isfinite(v[i]);
        return ok;
      },
      [](bool a, bool b) { return a && b; });
}

}  // namespace

void local_statistics(VolumeView<const float> in, const LocalStatisticsParams& params, VolumeView<float> mean,
                      VolumeView<float> stddev, VolumeView<float> radius, const Progress& progress) {
  for (VolumeView<float> out : {mean, stddev, radius})
    if (out.data()) detail::require_same_dims(in.grid(), out.grid(), "local_statistics");
  if (params.r_max < 1 || params.r_max > kMaxStatsRadius)
    throw ArgumentError("r_max must be in 1.." + std::to_string(kMaxStatsRadius) + ", got " + std::to_string(params.r_max),
                        {}, "r_max");
  if (!(params.confidence > 0 && params.confidence < 1))
    throw ArgumentError("confidence must be in (0, 1), got " + std::to_string(params.confidence), {}, "conf");
  const double k2_limit = k2_critical_value(params.normality_level);
  if (in.size() == 0) return;
  if (!all_finite(in)) throw ArgumentError("local_statistics: the input has non-finite values", {}, "in");

  const auto shells = sphere_shells(params.r_max);
  const int shell_count = params.r_max + 1;
  std::size_t sphere_size = 0, max_shell = 0;
  for (const auto& s : shells) sphere_size += s.size(), max_shell = std::max(max_shell, s.size());
  const WelchDecision welch(params.confidence, static_cast<double>(sphere_size));
  std::vector<std::unique_ptr<DagostinoK2>> k2_of(max_shell + 1);
  for (std::size_t n = 8; n <= max_shell; ++n) k2_of[n] = std::make_unique<DagostinoK2>(static_cast<double>(n));

  const std::int64_t nx = in.dims()[0], ny = in.dims()[1], nz = in.dims()[2];
  tbb::enumerable_thread_specific<Accumulators> scratch;
  parallel_for_slices(nz, progress, "local statistics", [&](std::int64_t z) {
    auto& sums_v = scratch.local().sums;
    sums_v.resize(static_cast<std::size_t>(shell_count * 5 * nx));
    double* sums = sums_v.data();
    for (std::int64_t y = 0; y < ny; ++y) {
      // A slice at a large r_max takes seconds: a cancel is honoured row by row (the next
      // progress step throws).
      if (progress.cancelled()) return;
      std::fill(sums_v.begin(), sums_v.end(), 0.0);
      const float* centre = &in(0, y, z);
      for (int r = 0; r < shell_count; ++r) {
        double* s0 = sums + (r * 5 + 0) * nx;
        double *s1 = sums + (r * 5 + 1) * nx, *s2 = sums + (r * 5 + 2) * nx, *s3 = sums + (r * 5 + 3) * nx,
               *s4 = sums + (r * 5 + 4) * nx;
        for (const auto& [dz, dy, dx] : shells[static_cast<std::size_t>(r)]) {
          const std::int64_t yy = y + dy, zz = z + dz;
          if (yy < 0 || yy >= ny || zz < 0 || zz >= nz) continue;
          const std::int64_t x0 = std::max<std::int64_t>(0, -dx), x1 = std::min<std::int64_t>(nx, nx - dx);
          if (x0 >= x1) continue;
          // Counts through a difference array: +1 where the run starts, -1 past its end.
          s0[x0] += 1.0;
          if (x1 < nx) s0[x1] -= 1.0;
          accumulate_offset(&in(0, yy, zz) + dx, centre, x0, x1, s1, s2, s3, s4);
        }
        for (std::int64_t x = 1; x < nx; ++x) s0[x] += s0[x - 1];
      }
      for (std::int64_t x = 0; x < nx; ++x) {
        auto at = [&](int r, int k) { return sums[(r * 5 + k) * nx + x]; };
        const double c = centre[x];
        // The region needs only its count, mean and variance: the higher sums are for shells.
        double n = at(0, 0) + at(1, 0), a1 = at(0, 1) + at(1, 1), a2 = at(0, 2) + at(1, 2);
        int grown = 1;
        for (int r = 2; r < shell_count; ++r) {
          const double sn = at(r, 0);
          if (sn >= 2) {
            const Moments shell = moments_from_power_sums(sn, c, at(r, 1), at(r, 2), at(r, 3), at(r, 4));
            if (sn >= 8 && (*k2_of[static_cast<std::size_t>(sn)])(shell).k2 >= k2_limit) break;
            if (n >= 2) {
              const Moments region = moments_from_power_sums(n, c, a1, a2, 0, 0);
              const WelchTest w =
                  welch_t_statistic(n, region.mean, region.sample_variance(), sn, shell.mean, shell.sample_variance());
              if (welch.different(w.t, w.df)) break;
            }
          }
          n += sn, a1 += at(r, 1), a2 += at(r, 2);
          grown = r;
        }
        const Moments m = moments_from_power_sums(n, c, a1, a2, 0, 0);
        if (mean.data()) mean(x, y, z) = static_cast<float>(m.mean);
        if (stddev.data()) stddev(x, y, z) = static_cast<float>(std::sqrt(m.m2));
        if (radius.data()) radius(x, y, z) = static_cast<float>(grown);
      }
    }
  });
}

LocalStatistics local_statistics(VolumeView<const float> in, const LocalStatisticsParams& params,
                                 const Progress& progress) {
  LocalStatistics s{Volume<float>(in.grid()), Volume<float>(in.grid()), Volume<float>(in.grid())};
  local_statistics(in, params, s.mean.view(), s.stddev.view(), s.radius.view(), progress);
  return s;
}

}  // namespace mvtf::attributes
