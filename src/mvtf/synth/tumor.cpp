// The "tumor" dataset: a four-channel brain MRI phantom (FLAIR, T1, T1c, T2) with a
// high-grade glioma, shaped after the BraTS cases of §5.6 (enhancing rim around a
// necrotic core, surrounded by edema). The construction follows the usual recipe of
// simulated-MRI phantoms (BrainWeb, Collins et al. 1998; Kwan et al. 1999): a labelled
// anatomy -> per-tissue intensities per sequence -> partial-volume blur -> smooth
// multiplicative bias field -> Rician noise (magnitude of complex Gaussian noise, Gudbjartsson
// & Patz 1995).
//
//   anatomy, by radial depth d below the deformed scalp surface (mm):
//     air | scalp 0-5 | skull 5-(11+-1.5) | CSF ~3 | cortex (GM) 3.5+-1.5 | white matter
//   plus two lateral ventricles (deformed, rotated ellipsoids), the interhemispheric
//   fissure (CSF) and, in the right frontal white matter, the tumour:
//     necrotic core r~6 < enhancing rim r~11 < edema r~24 mm (irregular, low-frequency
//     deformations), edema confined to brain tissue.
//
// Surfaces are deformed ellipsoids r(dir) = r0 (1 + a f(dir)), f a smooth random function
// on the sphere (detail::SphereField). The physical field of view is fixed at
// 160x216x176 mm; a grid of another size samples the same head (spacing = FOV / size).
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "mvtf/core/parallel.hpp"
#include "mvtf/synth/detail.hpp"
#include "mvtf/synth/synth.hpp"

namespace mvtf::synth {

namespace {

enum Tissue : Label {
  kAir = 0,
  kScalp = 1,
  kSkull = 2,
  kCsf = 3,
  kGrey = 4,
  kWhite = 5,
  kVentricle = 6,
  kEdema = 7,
  kEnhancing = 8,
  kNecrosis = 9,
  kPeriventricular = 10,  // the "brats" variant only
  kTissues = 11
};

constexpr std::array<double, 3> kFov = {160, 216, 176};  // mm

// Relative intensities (0..1) per tissue and sequence: T1 fat-bright, WM > GM > CSF;
// T1c as T1 but the enhancing rim bright (gadolinium); T2 fluid-bright, GM > WM;
// FLAIR as T2 with free fluid suppressed, so edema is the brightest tissue.
// Periventricular hyperintensity (the "brats" variant): white matter with more water, FLAIR
// bright like edema but not tumour.
//                                         air  scalp skull CSF  GM    WM    vent  edema enh   necr  periv
constexpr std::array<double, kTissues> kT1 = {0.0, 0.85, 0.12, 0.15, 0.45, 0.65, 0.14, 0.36, 0.42, 0.20, 0.55};
constexpr std::array<double, kTissues> kT1c = {0.0, 0.88, 0.14, 0.17, 0.46, 0.65, 0.15, 0.38, 0.95, 0.20, 0.56};
constexpr std::array<double, kTissues> kT2 = {0.0, 0.55, 0.10, 1.00, 0.55, 0.38, 1.00, 0.80, 0.62, 0.90, 0.72};
constexpr std::array<double, kTissues> kFlair = {0.0, 0.50, 0.08, 0.08, 0.52, 0.40, 0.07, 0.92, 0.68, 0.35, 0.80};
// The "brats" variant's necrosis has CSF's values in T1 and T1c (a cavity of fluid), and a
// FLAIR between CSF's and white matter's.
constexpr double kBratsNecrosisT1 = 0.15, kBratsNecrosisT1c = 0.17, kBratsNecrosisFlair = 0.25;

constexpr double kNoiseSigma = 0.025;  // Rician noise level, relative to the 0..1 intensities
// Bias field exp(0.10 f_coil + 0.03 f_channel): the receive-coil profile all sequences
// share (+-10 %) and a weaker per-sequence part (transmit-field effects).
constexpr double kBiasShared = 0.10, kBiasOwn = 0.03;

struct Channel {
  const char* name;
  const std::array<double, kTissues>* intensity;
};
constexpr std::array<Channel, 4> kChannels = {{{"FLAIR", &kFlair}, {"T1", &kT1}, {"T1c", &kT1c}, {"T2", &kT2}}};

struct Blob {  // a deformed, rotated ellipsoid: inside where |R^T (p - c) / axes| < 1 + a f
  std::array<double, 3> c, axes;
  double cos_a = 1, sin_a = 0;  // rotation about z
  double amplitude = 0;
  detail::SphereField f;

  // Normalised radius minus the surface radius along that direction: < 0 inside.
  double level(double x, double y, double z) const {
    const double dx = x - c[0], dy = y - c[1], dz = z - c[2];
    const double qx = (cos_a * dx + sin_a * dy) / axes[0], qy = (-sin_a * dx + cos_a * dy) / axes[1],
                 qz = dz / axes[2];
    const double rho = std::sqrt(qx * qx + qy * qy + qz * qz);
    return rho - (1 + amplitude * f(qx, qy, qz));
  }
  bool in_box(double x, double y, double z) const {  // the bounding box, with the deformation
    const double m = (1 + amplitude) * std::max({axes[0], axes[1], axes[2]});
    return std::abs(x - c[0]) < m && std::abs(y - c[1]) < m && std::abs(z - c[2]) < m;
  }
};

struct Anatomy {
  bool brats = false;
  std::array<double, 3> head_c{80, 106, 90}, head_axes{68, 92, 80};
  detail::SphereField head_shape, skull_thickness, cortex_thickness;
  Blob ventricle[2];
  std::array<double, 3> tumour_c{};
  detail::SphereField necrosis_shape, rim_shape, edema_shape;

  // `brats`: the head in the middle of a 240 x 240 x 155 mm field of view, the tumour at the
  // brain's lateral edge, periventricular hyperintensity.
  Anatomy(std::uint64_t seed, bool brats_variant) : brats(brats_variant) {
    if (brats) head_c = {120, 120, 77.5};
    detail::Sequence rng(seed, 10);
    head_shape = detail::SphereField(rng, 6, 1.5, 4.0);
    skull_thickness = detail::SphereField(rng, 4, 2.0, 5.0);
    cortex_thickness = detail::SphereField(rng, 12, 10.0, 20.0);  // gyri: higher frequency
    for (int s = 0; s < 2; ++s) {
      const double side = s == 0 ? -1 : 1;
      auto& v = ventricle[s];
      v.c = {head_c[0] + side * 8.5, head_c[1] + 4, head_c[2] + 8};
      v.axes = {5, 25, 9};
      const double angle = side * 0.2;  // the posterior horns diverge
      v.cos_a = std::cos(angle);
      v.sin_a = std::sin(angle);
      v.amplitude = 0.12;
      v.f = detail::SphereField(rng, 5, 1.5, 4.0);
    }
    // Right frontal white matter, away from the ventricles; jittered by the seed.
    tumour_c = {head_c[0] - 30 + rng.uniform(-3, 3), head_c[1] - 22 + rng.uniform(-3, 3),
                head_c[2] + 16 + rng.uniform(-3, 3)};
    // At the brain's edge: its rim reaches the cortex, its edema the skull-stripped border.
    if (brats) tumour_c[0] = head_c[0] - 44 + rng.uniform(-2, 2);
    necrosis_shape = detail::SphereField(rng, 5, 1.5, 4.0);
    rim_shape = detail::SphereField(rng, 5, 1.5, 4.0);
    edema_shape = detail::SphereField(rng, 7, 2.0, 6.0);
  }

  Tissue tissue(double x, double y, double z) const {
    const double dx = x - head_c[0], dy = y - head_c[1], dz = z - head_c[2];
    const double qx = dx / head_axes[0], qy = dy / head_axes[1], qz = dz / head_axes[2];
    const double rho = std::sqrt(qx * qx + qy * qy + qz * qz);
    const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
    // Radial depth in mm: the distance to the surface along the ray from the centre.
    const double scale = rho > 0 ? dist / rho : head_axes[0];
    const double depth = (1 + 0.035 * head_shape(qx, qy, qz) - rho) * scale;
    if (depth < 0) return kAir;
    if (depth < 5) return kScalp;
    if (depth < 11 + 1.5 * skull_thickness(qx, qy, qz)) return kSkull;
    if (depth < 14) return kCsf;
    // Brain tissue from here on: tumour and edema take precedence over normal anatomy
    // except the ventricles (the tumour does not reach them; edema stays out of them).
    for (const auto& v : ventricle)
      if (v.in_box(x, y, z) && v.level(x, y, z) < 0) return kVentricle;
    if (brats)
      for (const auto& v : ventricle)
        if (v.in_box(x, y, z) && v.level(x, y, z) < 0.35) return kPeriventricular;
    const double tx = x - tumour_c[0], ty = y - tumour_c[1], tz = z - tumour_c[2];
    const double tr = std::sqrt(tx * tx + ty * ty + tz * tz);
    if (tr < 24 * 1.3) {
      if (tr < 6 * (1 + 0.15 * necrosis_shape(tx, ty, tz))) return kNecrosis;
      if (tr < 11 * (1 + 0.12 * rim_shape(tx, ty, tz))) return kEnhancing;
      if (tr < 24 * (1 + 0.3 * edema_shape(tx, ty, tz))) return kEdema;
    }
    if (std::abs(dx) < 1.0 && dz > 5 && depth < 40) return kCsf;  // interhemispheric fissure
    if (depth < 19 && depth < 17.5 + 1.5 * cortex_thickness(qx, qy, qz)) return kGrey;
    return kWhite;
  }
};

// The challenges' preprocessing: zero outside the brain (air, scalp, skull, CSF), and the
// channel z-scored over the brain's voxels, so 0 outside is the brain's mean inside.
void skull_strip_and_z_score(Volume<float>& channel, const LabelVolume& labels) {
  const auto brain = [&](std::int64_t i) {
    const Label l = labels.voxels()[i];
    return l != kAir && l != kScalp && l != kSkull && l != kCsf;
  };
  double sum = 0, sum2 = 0, n = 0;
  for (std::int64_t i = 0; i < channel.size(); ++i)
    if (brain(i)) {
      sum += channel[i];
      sum2 += static_cast<double>(channel[i]) * channel[i];
      n += 1;
    }
  const double mean = n > 0 ? sum / n : 0, sd = n > 1 ? std::sqrt(std::max(0.0, sum2 / n - mean * mean)) : 1;
  for (std::int64_t i = 0; i < channel.size(); ++i)
    channel[i] = brain(i) ? static_cast<float>((channel[i] - mean) / (sd > 0 ? sd : 1)) : 0.0f;
}

// Separable Gaussian blur of sigma ~0.6 voxel (5 taps), the partial-volume effect of a
// point-spread function slightly wider than a voxel.
constexpr std::array<float, 5> kPsf = {0.0175f, 0.2236f, 0.5178f, 0.2236f, 0.0175f};

}  // namespace

namespace {

Dataset make_head(const SynthOptions& options, bool brats) {
  const char* name = brats ? "brats" : "tumor";
  const Index3 dims = detail::resolve_size(name, options.size, default_size(name), 5);
  const std::array<double, 3> fov = brats ? std::array<double, 3>{240, 240, 155} : kFov;
  Grid grid;
  grid.dims = dims;
  for (int a = 0; a < 3; ++a) grid.spacing[a] = fov[a] / static_cast<double>(dims[a]);
  const std::int64_t nx = dims[0], ny = dims[1], nz = dims[2], plane = nx * ny;

  const Anatomy anatomy(options.seed, brats);
  LabelVolume labels(grid);
  parallel_for_slices(nz, options.progress, "tumor: anatomy", [&](std::int64_t z) {
    const double wz = (static_cast<double>(z) + 0.5) * grid.spacing[2];
    for (std::int64_t y = 0; y < ny; ++y) {
      const double wy = (static_cast<double>(y) + 0.5) * grid.spacing[1];
      Label* row = labels.voxels().data() + plane * z + nx * y;
      for (std::int64_t x = 0; x < nx; ++x)
        row[x] = anatomy.tissue((static_cast<double>(x) + 0.5) * grid.spacing[0], wy, wz);
    }
  });

  Dataset d;
  d.name = name;
  d.attributes = MultiVolume(grid);
  detail::Sequence bias_rng(options.seed, 11);
  // Bias wavelengths of 1.5-4 field-of-view widths: smooth coil profiles.
  const double fov_voxels = static_cast<double>(std::max({nx, ny, nz}));
  const detail::GridField coil(bias_rng, dims, 4, 1.5 * fov_voxels, 4 * fov_voxels);
  Volume<float> scratch(grid);  // intensities blurred in x and y, reused per channel
  for (std::size_t c = 0; c < kChannels.size(); ++c) {
    std::array<double, kTissues> intensity = *kChannels[c].intensity;
    if (brats && kChannels[c].intensity == &kT1) intensity[kNecrosis] = kBratsNecrosisT1;
    if (brats && kChannels[c].intensity == &kT1c) intensity[kNecrosis] = kBratsNecrosisT1c;
    if (brats && kChannels[c].intensity == &kFlair) intensity[kNecrosis] = kBratsNecrosisFlair;
    const std::string stage = std::string("tumor: ") + kChannels[c].name;
    const detail::GridField own(bias_rng, dims, 3, 1.5 * fov_voxels, 4 * fov_voxels);
    const detail::Stream noise(options.seed, 20 + c);

    parallel_for_slices(nz, options.progress, stage + " (tissue)", [&](std::int64_t z) {
      std::vector<float> tmp(static_cast<std::size_t>(plane));
      const Label* lab = labels.voxels().data() + plane * z;
      for (std::int64_t i = 0; i < plane; ++i) tmp[i] = static_cast<float>(intensity[lab[i]]);
      float* out = scratch.data() + plane * z;
      for (std::int64_t y = 0; y < ny; ++y)  // blur along x: tmp -> out
        for (std::int64_t x = 0; x < nx; ++x) {
          float s = 0;
          for (int k = -2; k <= 2; ++k) s += kPsf[k + 2] * tmp[y * nx + std::clamp<std::int64_t>(x + k, 0, nx - 1)];
          out[y * nx + x] = s;
        }
      for (std::int64_t y = 0; y < ny; ++y)  // blur along y: out -> tmp -> out
        for (std::int64_t x = 0; x < nx; ++x) {
          float s = 0;
          for (int k = -2; k <= 2; ++k) s += kPsf[k + 2] * out[std::clamp<std::int64_t>(y + k, 0, ny - 1) * nx + x];
          tmp[y * nx + x] = s;
        }
      std::copy(tmp.begin(), tmp.end(), out);
    });

    Volume<float> channel(grid);
    parallel_for_slices(nz, options.progress, stage + " (bias, noise)", [&](std::int64_t z) {
      const float* src[5];
      for (int k = -2; k <= 2; ++k) src[k + 2] = scratch.data() + plane * std::clamp<std::int64_t>(z + k, 0, nz - 1);
      float* out = channel.data() + plane * z;
      const auto coil_slice = coil.slice(z), own_slice = own.slice(z);
      for (std::int64_t y = 0; y < ny; ++y) {
        const auto coil_row = coil_slice.row(y), own_row = own_slice.row(y);
        for (std::int64_t x = 0; x < nx; ++x) {
          const std::int64_t i = y * nx + x;
          double s = 0;
          for (int k = 0; k < 5; ++k) s += kPsf[k] * src[k][i];
          s *= std::exp(kBiasShared * coil_row(x) + kBiasOwn * own_row(x));
          if (options.noise) {
            // Magnitude of the complex signal s + n_re + i n_im, n ~ N(0, sigma^2).
            const auto [re, im] = noise.normal_pair(static_cast<std::uint64_t>(plane * z + i));
            const double a = s + kNoiseSigma * re, b = kNoiseSigma * im;
            s = std::sqrt(a * a + b * b);
          }
          out[i] = static_cast<float>(s);
        }
      }
    });
    if (brats) skull_strip_and_z_score(channel, labels);
    d.attributes.add(kChannels[c].name, std::move(channel));
  }
  d.attributes.set_context("T1");

  constexpr std::array<const char*, kTissues> names = {
      "background", "scalp", "skull", "CSF", "grey matter", "white matter", "ventricles",
      "edema", "enhancing tumour", "necrotic core", "periventricular hyperintensity"};
  constexpr std::array<std::array<std::uint8_t, 3>, kTissues> colors = {{{0, 0, 0},
                                                                         {230, 180, 150},
                                                                         {240, 240, 220},
                                                                         {80, 140, 230},
                                                                         {150, 150, 150},
                                                                         {235, 235, 235},
                                                                         {40, 90, 200},
                                                                         {250, 210, 40},
                                                                         {220, 40, 40},
                                                                         {120, 40, 40},
                                                                         {170, 120, 220}}};
  for (Label id = 1; id < (brats ? kTissues : kPeriventricular); ++id) labels.set_info({id, names[id], colors[id]});
  d.labels = std::move(labels);
  d.description =
      "Synthetic brain MRI phantom: FLAIR, T1, T1c, T2 (relative intensities) of a head with "
      "scalp, skull, CSF, grey and white matter, lateral ventricles and a ring-enhancing tumour "
      "(necrotic core, enhancing rim, edema); partial-volume blur, smooth bias field" +
      std::string(options.noise ? ", Rician noise sigma 0.025" : ", no noise") +
      (brats ? "; as the brain-tumour challenges prepare theirs: skull-stripped (zero outside the brain), each "
               "channel z-scored over the brain; the tumour at the brain's lateral edge, necrosis with CSF's T1 "
               "and T1c, periventricular FLAIR hyperintensity (label 10); field of view 240x240x155 mm"
             : "; field of view 160x216x176 mm") +
      "; seed " + std::to_string(options.seed) + ".";
  return d;
}

}  // namespace

Dataset make_tumor(const SynthOptions& options) { return make_head(options, false); }
Dataset make_brats(const SynthOptions& options) { return make_head(options, true); }

}  // namespace mvtf::synth
