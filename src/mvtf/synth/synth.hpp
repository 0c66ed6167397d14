// Synthetic datasets with ground truth, deterministic for a seed. They exist to test the
// methods against known answers (Dice against the truth); docs/datasets.md describes how
// each is modelled, its attributes, units and label ids.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mvtf/core/dataset.hpp"
#include "mvtf/core/progress.hpp"

namespace mvtf::synth {

struct SynthOptions {
  // Voxels per axis; 0 in a dimension takes that dimension of the dataset's default size.
  // Every dimension must be at least 16 (ArgumentError naming field "size").
  Index3 size{0, 0, 0};
  std::uint64_t seed = 1;
  // The acquisition noise of each model (shells: the low-amplitude Gaussian noise of
  // §3.3.1; tumor: Rician noise; seismic: band-limited noise; hurricane: turbulent
  // perturbations). false gives the noise-free field the ground truth describes, e.g.
  // the shells materials with exactly their specified (mu, sigma).
  bool noise = true;
  Progress progress;  // step(stage, fraction) per slice block; cancellation throws Cancelled
};

// "shells", "tumor", "brats", "seismic", "hurricane".
std::vector<std::string> dataset_names();
// Throws ArgumentError (field "name") for an unknown name.
Index3 default_size(const std::string& name);

// Throws ArgumentError for an unknown name (field "name") or a size too small for the
// model (field "size").
Dataset make_dataset(const std::string& name, const SynthOptions& options = {});

Dataset make_shells(const SynthOptions& options = {});     // §3.3.1
Dataset make_tumor(const SynthOptions& options = {});      // 4-channel MRI-like phantom
// The same head prepared as brain-tumour challenges prepare theirs, with what broke GuideME
// on real cases: skull-stripped, z-scored, the tumour at the brain's edge, CSF-like
// necrosis, periventricular FLAIR hyperintensity (docs/datasets.md).
Dataset make_brats(const SynthOptions& options = {});
Dataset make_seismic(const SynthOptions& options = {});    // layered reflectivity * Ricker
Dataset make_hurricane(const SynthOptions& options = {});  // pressure, temperature, ...

// Model constants that tests and docs refer to.
inline constexpr double kShellsNoiseSigma = 0.02;   // §3.3.1 "low amplitude" noise
inline constexpr int kSeismicFaultThrow = 8;         // samples, hanging wall down
inline constexpr double kSeismicPeakFrequency = 25;  // Hz, Ricker wavelet
inline constexpr double kHurricaneRmwSurface = 35;   // km, radius of maximum wind at z = 0

}  // namespace mvtf::synth
