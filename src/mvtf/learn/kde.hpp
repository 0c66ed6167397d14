// 2D kernel density estimation on a histogram's bin grid (§4.3.2, eqs. 4.4–4.6;
// Silverman, "Density Estimation for Statistics and Data Analysis", 1986).
//
//   f(c) = Σ_i w_i N(c - x_i; H) / Σ_i w_i,     H = h² Σ,   h = 1.06 n^(-1/5)       (eq. 4.5)
//
// evaluated at the centres c of a B × B grid. Coordinates are in bin units (bin b's
// centre is at b), so H and f are too (f sums to about 1 over the grid). Eq. 4.5 is read
// as Silverman's factor applied to the samples' covariance Σ (the multivariate form
// SciPy's gaussian_kde uses): its √det Σ is the kernel's area scale, √det H = h² √det Σ;
// the scalar formula taken literally mixes an area with a length. Σ is the unbiased
// (weighted, as numpy.cov with aweights) covariance and n the total weight.
//
// kde_2d_binned: a shear U = x + c y (c = -h_xy / h_yy) makes the kernel axis-aligned in
// (U, y), H' = diag(h_xx - h_xy² / h_yy, h_yy), so it factors into two 1D Gaussians. The
// samples are linearly binned onto the integer (U, y) nodes (each splits its weight over
// the 4 surrounding nodes; Wand, "Fast computation of multivariate kernel density
// estimates", 1994), the counts convolved along y, and each output row y evaluated along U
// at the bin centres' own sheared positions x + c y (a row-specific sampling of the U
// Gaussian, no interpolation). The kernel is H' less the mean variance the binning adds
// (1/6 bin² per sheared axis), cut at `truncation` σ along each sheared axis. When
// |h_xy| > h_yy the roles of x and y swap (|c| <= 1 either way, as |c_x c_y| = ρ²). Its
// error against kde_2d_exact, which sums the kernel over every sample at every centre, is
// measured in tests/unit/learn/kde_test.cpp and docs/sampling.md.
#pragma once

#include <array>
#include <span>
#include <vector>

namespace mvtf {

// Kernel covariance in bin units: {hxx, hxy, hyy}.
using Bandwidth2D = std::array<double, 3>;

struct KdeOptions {
  // Silverman's factor h of eq. 4.5; 0: 1.06 n^(-1/5).
  double factor = 0;
  // Kernel covariance to use instead of h² Σ (all three 0: derive it).
  Bandwidth2D bandwidth{0, 0, 0};
  // Radius in σ along each (sheared) kernel axis beyond which the kernel is cut (e^(-8) ≈
  // 3e-4 of its peak at 4).
  double truncation = 4;
};

struct Kde2D {
  int bins = 0;
  std::vector<float> density;  // bins², index bx + bins*by: f at the bin centres (bin units)
  Bandwidth2D bandwidth{0, 0, 0};
  double total_weight = 0;
};

// h² Σ of the samples (x[i], y[i]) with weights (empty: 1 each). The kernel never gets
// narrower than half a bin: when the smallest eigenvalue of h² Σ is below 0.25 bin² it is
// raised to that (a constant attribute would otherwise give a singular kernel).
Bandwidth2D silverman_bandwidth(std::span<const double> x, std::span<const double> y,
                                std::span<const double> weights, double factor = 0);

// Throw ArgumentError for mismatched lengths, bad weights, non-finite or out-of-grid
// coordinates (outside [-0.5, bins - 0.5]), bins < 1 or a non-positive-definite bandwidth;
// kde_2d_binned also for a bandwidth whose sheared variances are not above the binning's
// 1/6 bin² (silverman_bandwidth's half-bin floor never gives one).
Kde2D kde_2d_binned(std::span<const double> x, std::span<const double> y, std::span<const double> weights, int bins,
                    const KdeOptions& options = {});
Kde2D kde_2d_exact(std::span<const double> x, std::span<const double> y, std::span<const double> weights, int bins,
                   const KdeOptions& options = {});

}  // namespace mvtf
