// Adaptive local statistics (§3.2.3, after Haidacher et al., "Volume visualization based on
// statistical transfer-function spaces", PacificVis 2010): per voxel, a spherical
// neighbourhood grows shell by shell while the new samples look normal (D'Agostino's K^2)
// and alike the samples gathered so far (Welch's t-test); the mean and standard deviation
// of the final neighbourhood span the 2D statistical TF space (mu, sigma).
//
//   region = sphere of radius 1 (the voxel and its 6 face neighbours)
//   for r = 2 .. r_max:
//     shell = voxels at distance d with r-1 < d <= r (voxel units), clipped to the volume
//     stop if the shell has >= 8 samples and K^2(shell) >= chi^2_2(normality_level)  (eq. 3.11)
//     stop if Welch(region, shell) gives p < confidence  (the shell differs from the region)
//     region += shell
//   mean = mean(region), stddev = population standard deviation of region, radius = last r
//
// Shells with fewer than 8 samples (only at corners of small volumes) skip the normality
// test; a shell with fewer than 2 samples is merged untested. Distances are in voxel steps
// (the neighbourhood is a sphere in index space), like the box of occlusion.hpp.
#pragma once

#include <array>
#include <vector>

#include "mvtf/core/progress.hpp"
#include "mvtf/core/volume.hpp"

namespace mvtf::attributes {

// The largest r_max: each voxel visits the 4/3·π·r_max³ offsets of its sphere, 137 000 at
// 32 (70 times the default's cost); at 2000 the offsets alone would not fit in memory.
constexpr int kMaxStatsRadius = 32;

struct LocalStatisticsParams {
  int r_max = 8;  // largest neighbourhood radius, voxels (1 .. kMaxStatsRadius)
  // Significance level of Welch's t-test between the region and its next shell, in (0, 1):
  // the reference used 0.1 for its CT and synthetic data and 0.001 for MRI (§3.3); smaller
  // values let neighbourhoods grow further.
  double confidence = 0.1;
  double normality_level = 0.999;  // K^2 test level (§3.2.3: 0.999 -> K^2 < 13.82)
};

// Writes mean, standard deviation and the chosen radius (any of the three views may be
// empty, data() == nullptr, to skip it; the others have in's dims). Throws ArgumentError
// for parameters out of range or a non-finite input value, Cancelled within a row of
// voxels of the progress' token being set.
void local_statistics(VolumeView<const float> in, const LocalStatisticsParams& params, VolumeView<float> mean,
                      VolumeView<float> stddev, VolumeView<float> radius, const Progress& progress = {});

struct LocalStatistics {
  Volume<float> mean, stddev, radius;
};
LocalStatistics local_statistics(VolumeView<const float> in, const LocalStatisticsParams& params = {},
                                 const Progress& progress = {});

// The offsets of shell r (r = 0: the centre alone), in z, y, x order; 0 <= r_max <=
// kMaxStatsRadius.
std::vector<std::vector<std::array<int, 3>>> sphere_shells(int r_max);

}  // namespace mvtf::attributes
