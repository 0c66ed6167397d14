// Seismic attributes derived from an amplitude cube stored x = inline, y = crossline,
// z = time (core/slice.hpp), the attributes the seismic use cases of §4.7.2 and §5.6
// work with: instantaneous amplitude and phase (complex trace analysis, Taner, Koehler &
// Sheriff 1979), semblance (Marfurt et al. 1998) and the entropy of the instantaneous phase.
//
// Every kernel reads a view and writes into outputs of the same grid the caller provides;
// each throws ArgumentError when the grids differ or a parameter is out of range.
#pragma once

#include "mvtf/core/progress.hpp"
#include "mvtf/core/volume.hpp"

namespace mvtf::attributes {

// The analytic signal a(t) = u(t) + i H[u](t) of every trace, H the Hilbert transform
// along z computed with the FFT of the trace zero-padded to N samples, N the smallest
// multiple of 4 >= 2 nz with no prime factor above 5, so the trace's ends do not wrap onto
// each other: scipy.signal.hilbert(u, N)[:nz]. envelope = |a| (instantaneous amplitude,
// >= |u|), phase = arg a in (-pi, pi] radians (instantaneous phase).
void hilbert_envelope_phase(VolumeView<const float> amplitude, VolumeView<float> envelope,
                            VolumeView<float> phase, const Progress& progress = {});

// Marfurt semblance: over the (2*half_traces+1)^2 traces j around each trace and the
// samples t within +-half_samples,
//   S = sum_t (sum_j u_j(t))^2 / (J * sum_t sum_j u_j(t)^2)   in [0, 1],
// 1 where the traces are identical, ~1/J for incoherent noise. Windows are clipped at the
// volume's faces (J counts the traces inside); a window with no energy gives 1 (its
// traces are identical). half_traces, half_samples >= 0.
struct SemblanceParams {
  int half_traces = 1, half_samples = 4;
};
void semblance(VolumeView<const float> amplitude, VolumeView<float> out,
               int half_traces = SemblanceParams{}.half_traces, int half_samples = SemblanceParams{}.half_samples,
               const Progress& progress = {});

// Normalised Shannon entropy of the histogram of the instantaneous phase (radians, any
// range is wrapped to [-pi, pi)) over `bins` equal bins in the window of
// (2*half_traces+1)^2 traces x (2*half_samples+1) samples (clipped at the faces):
//   E = -sum_b p_b log p_b / log(bins)   in [0, 1];
// 0 where the phase is constant across the window, 1 where every bin is equally filled.
// The phase turns through a full cycle per wavelet period along time, so the window is
// wide across traces and short in time: continuous reflectors, whose traces share a
// phase at each time, score low; chaotic zones (salt interiors, noise) score high.
// bins in [2, 4096], half_traces, half_samples >= 0.
struct PhaseEntropyParams {
  int bins = 16, half_traces = 2, half_samples = 1;
};
void phase_entropy(VolumeView<const float> phase, VolumeView<float> out, int bins = PhaseEntropyParams{}.bins,
                   int half_traces = PhaseEntropyParams{}.half_traces,
                   int half_samples = PhaseEntropyParams{}.half_samples, const Progress& progress = {});

}  // namespace mvtf::attributes
