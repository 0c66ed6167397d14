// The "seismic" dataset: a post-stack amplitude cube from the 1D convolutional model
// (trace = reflectivity * wavelet, Robinson 1957), the standard way of building
// synthetic seismic with known structure (e.g. Wu et al., FaultSeg3D, Geophysics 2019).
//
//   1. A stack of layers in relative geologic time tau, random thicknesses (3-12 samples)
//      and acoustic impedances (a compaction trend plus AR(1) deviations, adjacent layers
//      differing by at least kMinContrast).
//   2. Structure maps each voxel (x, y, t) to tau by a vertical shift field:
//        tau = t - dip(x, y) - folds(x, y) * growth(t) + uplift_salt(x, y, t)
//   3. A meandering channel (sinuous centreline, parabolic cross-section) cut from one
//      horizon downwards in tau and filled with low-impedance sand.
//   4. A salt diapir (rounded crest, near-cylindrical stem, deformed outline): high,
//      nearly uniform impedance with weak random (chaotic) perturbations; the sediments
//      at its flank are dragged upward and those above its crest arched (the uplift).
//   5. A planar normal fault dipping towards +x: the hanging wall is displaced down by
//      kSeismicFaultThrow samples (the value at (x,y,t) is the unfaulted one at t - throw).
//   6. Impedance averaged over each sample (layers exactly, salt and channel from 4
//      sub-samples) so that dipping horizons do not staircase,
//      reflectivity r = (I[t+1] - I[t]) / (I[t+1] + I[t]), optional noise added to r
//      (so it is band-limited like real noise), convolution with a Ricker wavelet of
//      kSeismicPeakFrequency at 4 ms.
//   7. Derived attributes (attributes/seismic.hpp): envelope, instantaneous phase,
//      semblance, phase entropy.
//
// Stored x = inline, y = crossline, z = time; spacing 25 m x 25 m x 4 ms.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "mvtf/attributes/seismic.hpp"
#include "mvtf/core/parallel.hpp"
#include "mvtf/synth/detail.hpp"
#include "mvtf/synth/synth.hpp"

namespace mvtf::synth {

namespace {

constexpr double kDt = 0.004;  // s
constexpr int kSubsamples = 4;
constexpr double kNoiseSigma = 0.003;  // on reflectivity, ~1/4 of its rms
constexpr double kSaltChaos = 0.03;    // impedance perturbations inside the salt
constexpr double kMinContrast = 0.3;   // between adjacent layers
constexpr double kAmplitudeScale = 10.0;  // amplitudes of order 1

enum : Label { kNone = 0, kChannel = 1, kSalt = 2, kFault = 3 };

struct Model {
  std::int64_t nx, ny, nz;
  // Layers: boundary k at tau = top[k], impedance imp[k] below it.
  std::vector<double> top, imp, cumulative;  // cumulative[k]: integral up to top[k]
  // Structure.
  double dip_x, dip_y;
  struct Fold {
    double kx, ky, phi, a;
  };
  std::array<Fold, 3> folds;
  // Salt.
  double salt_x, salt_y, salt_r, salt_crest, salt_height, salt_uplift, salt_reach, salt_fade;
  detail::SphereField salt_shape;
  double salt_impedance = 9.0;
  // Channel.
  double ch_x, ch_a1, ch_f1, ch_p1, ch_a2, ch_f2, ch_p2, ch_half_width, ch_top, ch_depth;
  double ch_impedance;
  // Fault: g = (x - x0) - st (t - nz/2) - sy (y - ny/2); g > 0 hanging wall.
  double fault_x, fault_st, fault_sy, fault_norm;

  Model(const Index3& dims, std::uint64_t seed) : nx(dims[0]), ny(dims[1]), nz(dims[2]) {
    detail::Sequence rng(seed, 30);
    const double tau0 = -0.6 * static_cast<double>(nz) - 40, tau1 = 1.6 * static_cast<double>(nz) + 40;
    double dev = 0;
    for (double t = tau0; t < tau1; t += rng.uniform(3, 12)) {
      dev = 0.4 * dev + 0.35 * rng.normal();
      double i = std::max(2.0, 5.0 + 2.5 * (t - tau0) / (tau1 - tau0) + dev);
      // Every boundary reflects (|r| >= ~0.02): no stretch of the section goes blank by
      // chance, so blank means salt.
      if (!imp.empty() && std::abs(i - imp.back()) < kMinContrast)
        i = imp.back() + (i >= imp.back() ? kMinContrast : -kMinContrast);
      top.push_back(t);
      imp.push_back(i);
    }
    cumulative.assign(top.size(), 0.0);
    for (std::size_t k = 1; k < top.size(); ++k) cumulative[k] = cumulative[k - 1] + imp[k - 1] * (top[k] - top[k - 1]);
    const double fx = static_cast<double>(nx), fy = static_cast<double>(ny), fz = static_cast<double>(nz);
    dip_x = rng.uniform(4, 8) / fx;  // samples per trace: 4-8 samples across the cube
    dip_y = -rng.uniform(2, 4) / fy;
    for (auto& f : folds) {
      const double angle = rng.uniform(0, 2 * std::numbers::pi);
      const double k = 2 * std::numbers::pi / rng.uniform(0.6, 1.5);  // per cube width
      f = {k * std::cos(angle) / fx, k * std::sin(angle) / fy, rng.uniform(0, 2 * std::numbers::pi),
           rng.uniform(1.0, 2.5) * fz / 128};
    }
    const double m = static_cast<double>(std::min(nx, ny));
    salt_x = 0.5 * fx + rng.uniform(-0.03, 0.03) * fx;
    salt_y = 0.6 * fy + rng.uniform(-0.03, 0.03) * fy;
    salt_r = 0.14 * m;
    salt_crest = 0.45 * fz;
    salt_height = 0.15 * fz;
    salt_uplift = 0.1 * fz;
    salt_reach = 0.07 * m;
    salt_fade = 0.2 * fz;
    salt_shape = detail::SphereField(rng, 5, 1.5, 4.0);

    ch_x = 0.22 * fx;
    ch_a1 = 0.07 * fx;
    ch_f1 = 2 * std::numbers::pi * rng.uniform(1.4, 2.0) / fy;
    ch_p1 = rng.uniform(0, 2 * std::numbers::pi);
    ch_a2 = 0.025 * fx;
    ch_f2 = 2 * std::numbers::pi * rng.uniform(3.5, 5.0) / fy;
    ch_p2 = rng.uniform(0, 2 * std::numbers::pi);
    ch_half_width = std::max(2.5, 0.035 * fx);
    ch_depth = std::max(3.0, 0.04 * fz);
    // The channel is cut from a horizon: the layer boundary nearest to 28 % of the section.
    const auto it = std::lower_bound(top.begin(), top.end(), 0.28 * fz);
    ch_top = it == top.end() ? 0.28 * fz : *it;
    ch_impedance = layer_impedance(ch_top + 1) - 1.0;

    fault_x = 0.78 * fx;
    fault_st = 0.15;  // traces per sample: ~60 degrees at 3 km/s
    fault_sy = 0.1;
    fault_norm = std::sqrt(1 + fault_st * fault_st + fault_sy * fault_sy);
  }

  double layer_impedance(double tau) const {
    auto it = std::upper_bound(top.begin(), top.end(), tau);
    const std::size_t k = it == top.begin() ? 0 : static_cast<std::size_t>(it - top.begin()) - 1;
    return imp[k];
  }

  double fault_g(double x, double y, double t) const {
    return (x - fault_x) - fault_st * (t - 0.5 * static_cast<double>(nz)) -
           fault_sy * (y - 0.5 * static_cast<double>(ny));
  }

  // What of the model depends only on the trace position.
  struct Column {
    double x, y, dx, dy, r, shift, fold, channel_d;
  };
  Column column(double x, double y) const {
    Column c{x, y, x - salt_x, y - salt_y, 0, 0, 0, 0};
    c.r = std::sqrt(c.dx * c.dx + c.dy * c.dy);
    c.shift = dip_x * (x - 0.5 * static_cast<double>(nx)) + dip_y * (y - 0.5 * static_cast<double>(ny));
    for (const auto& f : folds) c.fold += f.a * std::cos(f.kx * x + f.ky * y + f.phi);
    const double centre = ch_x + ch_a1 * std::sin(ch_f1 * y + ch_p1) + ch_a2 * std::sin(ch_f2 * y + ch_p2);
    const double slope = ch_a1 * ch_f1 * std::cos(ch_f1 * y + ch_p1) + ch_a2 * ch_f2 * std::cos(ch_f2 * y + ch_p2);
    c.channel_d = std::abs(x - centre) / std::sqrt(1 + slope * slope);  // across the channel
    return c;
  }

  // Salt radius at time t along the column's azimuth: 0 above the crest.
  double salt_radius(const Column& c, double t) const {
    if (t < salt_crest) return 0;
    const double grow = std::sqrt(std::min(1.0, (t - salt_crest) / salt_height));
    return salt_r * grow * (1 + 0.12 * salt_shape(c.dx, c.dy, 0.3 * (t - salt_crest)));
  }

  double tau_at(const Column& c, double t, double rs) const {
    double uplift = salt_uplift * std::exp(-(c.r - rs) / salt_reach);
    if (t < salt_crest) uplift *= std::exp(-(salt_crest - t) / salt_fade);
    return t - c.shift - c.fold * (0.3 + 0.7 * t / static_cast<double>(nz)) + uplift;
  }

  // The integral of the layer impedance from the first boundary to tau.
  double layer_integral(double tau) const {
    auto it = std::upper_bound(top.begin(), top.end(), tau);
    const std::size_t k = it == top.begin() ? 0 : static_cast<std::size_t>(it - top.begin()) - 1;
    return cumulative[k] + imp[k] * (tau - top[k]);
  }

  // The mean impedance of the unfaulted column over [t0, t1] and what its centre is.
  // Layers are averaged exactly (box filter in tau: horizons move continuously with
  // position instead of snapping to samples); salt and channel take the centre's value.
  double mean_impedance(const Column& c, double t0, double t1, Label& what) const {
    const double t = 0.5 * (t0 + t1);
    double rs = 0;  // beyond 12 reaches of the widest outline rs changes the uplift by < 1e-4
    if (t >= salt_crest && c.r < salt_r * 1.12 + salt_reach * 12) {
      rs = salt_radius(c, t);
      if (c.r < rs) {
        what = kSalt;
        return salt_impedance;
      }
    }
    const double tau = tau_at(c, t, rs);
    if (tau >= ch_top && c.channel_d < ch_half_width) {
      const double q = c.channel_d / ch_half_width;
      if (tau < ch_top + ch_depth * (1 - q * q)) {
        what = kChannel;
        return ch_impedance;
      }
    }
    what = kNone;
    const double ta = tau_at(c, t0, rs), tb = tau_at(c, t1, rs);
    if (tb - ta > 1e-9) return (layer_integral(tb) - layer_integral(ta)) / (tb - ta);
    return layer_impedance(tau);
  }

  // The faulted model: the hanging wall comes from kSeismicFaultThrow samples shallower.
  double faulted(const Column& c, double t0, double t1, Label& what) const {
    const double shift = fault_g(c.x, c.y, 0.5 * (t0 + t1)) > 0 ? kSeismicFaultThrow : 0;
    return mean_impedance(c, t0 - shift, t1 - shift, what);
  }
};

std::vector<double> ricker(double f, double dt) {
  const int half = static_cast<int>(std::ceil(1.5 / (f * dt)));
  std::vector<double> w(static_cast<std::size_t>(2 * half + 1));
  for (int k = -half; k <= half; ++k) {
    const double a = std::numbers::pi * f * k * dt;
    w[static_cast<std::size_t>(k + half)] = (1 - 2 * a * a) * std::exp(-a * a);
  }
  return w;
}

}  // namespace

Dataset make_seismic(const SynthOptions& options) {
  const Index3 dims = detail::resolve_size("seismic", options.size, default_size("seismic"), 5);
  Grid grid;
  grid.dims = dims;
  grid.spacing = {25, 25, 4};  // m, m, ms
  const std::int64_t nx = dims[0], ny = dims[1], nz = dims[2];
  const Model model(dims, options.seed);
  const std::vector<double> wavelet = ricker(kSeismicPeakFrequency, kDt);
  const std::int64_t half = static_cast<std::int64_t>(wavelet.size() / 2);
  const detail::Stream chaos(options.seed, 31), noise(options.seed, 32);

  LabelVolume labels(grid);
  Volume<float> amplitude(grid);
  parallel_for_slices(ny, options.progress, "seismic: model", [&](std::int64_t y) {
    std::vector<double> imp(static_cast<std::size_t>(nz)), refl(static_cast<std::size_t>(nz));
    const double wy = static_cast<double>(y);
    for (std::int64_t x = 0; x < nx; ++x) {
      const double wx = static_cast<double>(x);
      const Model::Column col = model.column(wx, wy);
      for (std::int64_t t = 0; t < nz; ++t) {
        const std::int64_t i = grid.offset(x, y, t);
        double sum = 0;
        int salt = 0;
        Label what = kNone;
        for (int k = 0; k < kSubsamples; ++k) {
          const double t0 = static_cast<double>(t) - 0.5 + static_cast<double>(k) / kSubsamples;
          sum += model.faulted(col, t0, t0 + 1.0 / kSubsamples, what);
          salt += what == kSalt;
        }
        // The label is what the voxel centre is.
        model.faulted(col, static_cast<double>(t) - 1e-3, static_cast<double>(t) + 1e-3, what);
        // Chaotic salt interior: weak uncorrelated impedance perturbations.
        imp[t] = sum / kSubsamples + kSaltChaos * (salt / double(kSubsamples)) * chaos.normal(static_cast<std::uint64_t>(i));
        if (std::abs(model.fault_g(wx, wy, static_cast<double>(t))) / model.fault_norm <= 1.5) what = kFault;
        labels.voxels()[i] = what;
      }
      for (std::int64_t t = 0; t < nz; ++t) {
        refl[t] = t + 1 < nz ? (imp[t + 1] - imp[t]) / (imp[t + 1] + imp[t]) : 0.0;
        if (options.noise) refl[t] += kNoiseSigma * noise.normal(static_cast<std::uint64_t>(grid.offset(x, y, t)));
      }
      for (std::int64_t t = 0; t < nz; ++t) {
        double s = 0;
        for (std::int64_t k = std::max<std::int64_t>(0, t - half); k <= std::min(nz - 1, t + half); ++k)
          s += refl[k] * wavelet[static_cast<std::size_t>(t - k + half)];
        amplitude(x, y, t) = static_cast<float>(kAmplitudeScale * s);
      }
    }
  });

  Volume<float> envelope(grid), phase(grid), semb(grid), entropy(grid);
  attributes::hilbert_envelope_phase(amplitude.view(), envelope.view(), phase.view(), options.progress);
  attributes::semblance(amplitude.view(), semb.view(), 1, 4, options.progress);
  attributes::phase_entropy(phase.view(), entropy.view(), 16, 2, 1, options.progress);

  Dataset d;
  d.name = "seismic";
  d.attributes = MultiVolume(grid);
  d.attributes.add("amplitude", std::move(amplitude));
  d.attributes.add("inst_amplitude", std::move(envelope));
  d.attributes.add("inst_phase", std::move(phase));
  d.attributes.add("semblance", std::move(semb));
  d.attributes.add("phase_entropy", std::move(entropy));
  d.attributes.set_context("amplitude");
  // 25 m x 25 m x 4 ms: seen in samples, time down, numbered as a survey is.
  d.display = {true, true, {AxisLabel{"inline", 0, 1, ""}, AxisLabel{"crossline", 0, 1, ""}, AxisLabel{"time", 0, 4, "ms"}}};
  labels.set_info({kChannel, "channel", {230, 60, 40}});
  labels.set_info({kSalt, "salt dome", {250, 210, 40}});
  labels.set_info({kFault, "fault", {40, 180, 60}});
  d.labels = std::move(labels);
  d.description =
      "Synthetic seismic (convolutional model): folded, dipping layers convolved with a 25 Hz "
      "Ricker wavelet at 4 ms, a meandering sand channel, a salt diapir with upturned flanks, a "
      "normal fault with 8 samples throw" +
      std::string(options.noise ? ", band-limited noise" : ", no noise") +
      "; attributes amplitude, inst_amplitude, inst_phase, semblance (3x3 traces, +-4 samples), "
      "phase_entropy (5x5 traces, +-1 sample, 16 bins); x inline, y crossline, z time; seed " +
      std::to_string(options.seed) + ".";
  return d;
}

}  // namespace mvtf::synth
