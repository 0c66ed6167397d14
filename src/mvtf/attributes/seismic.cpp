// Seismic trace attributes (see seismic.hpp for the definitions).
//
// Instantaneous amplitude and phase: complex trace analysis (Taner, Koehler & Sheriff,
// "Complex seismic trace analysis", Geophysics 44(6), 1979). The analytic signal is formed
// in the frequency domain (Marple, "Computing the discrete-time analytic signal via FFT",
// IEEE TSP 47(9), 1999): keep DC (and Nyquist for even n), double the positive
// frequencies, zero the negative ones, inverse FFT. Each trace is zero-padded to at least
// twice its length first, as Seismic Unix's suattributes does (nfft >= 2 nt): the FFT
// treats a trace as periodic, so without padding the last samples' reflections leak into
// the first ones and back (on the real F3 crop, whose first 12 samples are muted, the
// envelope there was 844 at the top sample without padding, 126 with). The padded length
// is a multiple of 4, so both transforms run as kissfft's half-length real ones.
//
// Semblance: Marfurt, Kirlin, Farmer & Bahorich, "3-D seismic attributes using a
// semblance-based coherency algorithm", Geophysics 63(4), 1998, at zero dip. Per output
// row y, the window sums over traces are formed plane by plane and the sums over time
// come from prefix sums, so the cost is independent of the window length:
//
//        x-h .. x+h
//      +-----------+  y+h      s1(t) = sum_j u_j(t),  e(t) = sum_j u_j(t)^2
//      |  J traces |           S = sum_{|t'-t|<=N} s1^2 / (J sum_{|t'-t|<=N} e)
//      +-----------+  y-h
//
// Phase entropy: the Shannon entropy of the local histogram of instantaneous phase, an
// attribute of the "InstPhase_Entropy" kind the dissertation's seismic cases use (§5.6).
// A sliding histogram along time keeps sum_b c_b log c_b up to date in O(1) per voxel.
#include "mvtf/attributes/seismic.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <unsupported/Eigen/FFT>
#include <vector>

#include "mvtf/core/parallel.hpp"

namespace mvtf::attributes {

namespace {

void require_same_grid(const Grid& a, const Grid& b, const char* what) {
  if (a.dims != b.dims)
    throw ArgumentError(std::string(what) + " has dims " + b.describe() + ", the input " + a.describe(),
                        {}, what);
}

// The smallest multiple of 4 >= n with no prime factor above 5: kissfft's fast radices,
// and the multiple of 4 its real transforms need to run as half-length complex ones.
std::size_t fast_real_fft_length(std::size_t n) {
  for (std::size_t m = std::max<std::size_t>((n + 3) / 4, 1);; ++m) {
    std::size_t r = m;
    for (std::size_t p : {2, 3, 5})
      while (r % p == 0) r /= p;
    if (r == 1) return 4 * m;
  }
}

void require_nonnegative(int v, const char* field) {
  if (v < 0) throw ArgumentError("must be >= 0, got " + std::to_string(v), {}, field);
}

}  // namespace

void hilbert_envelope_phase(VolumeView<const float> amplitude, VolumeView<float> envelope,
                            VolumeView<float> phase, const Progress& progress) {
  require_same_grid(amplitude.grid(), envelope.grid(), "envelope");
  require_same_grid(amplitude.grid(), phase.grid(), "phase");
  const std::int64_t nx = amplitude.dims()[0], ny = amplitude.dims()[1], nz = amplitude.dims()[2];
  if (amplitude.size() == 0) return;
  const std::size_t n = static_cast<std::size_t>(nz), padded = fast_real_fft_length(2 * n);

  parallel_for_slices(ny, progress, "instantaneous amplitude and phase", [&](std::int64_t y) {
    Eigen::FFT<double> fft;  // plans are cached per object: one per task, not shared
    fft.SetFlag(Eigen::FFT<double>::HalfSpectrum);
    std::vector<double> trace(padded, 0.0), hilbert(padded);  // trace samples n.. stay zero
    std::vector<std::complex<double>> spectrum(padded / 2 + 1);
    for (std::int64_t x = 0; x < nx; ++x) {
      for (std::int64_t t = 0; t < nz; ++t) trace[t] = amplitude(x, y, t);
      fft.fwd(spectrum.data(), trace.data(), static_cast<Eigen::Index>(padded));
      // H[u] = IFFT(-i sign(k) U(k)), zero at DC and Nyquist: the imaginary part of the
      // analytic signal, a real series, so both transforms are real ones.
      spectrum.front() = spectrum.back() = 0.0;
      for (std::size_t k = 1; k + 1 < spectrum.size(); ++k) spectrum[k] = {spectrum[k].imag(), -spectrum[k].real()};
      fft.inv(hilbert.data(), spectrum.data(), static_cast<Eigen::Index>(padded));
      for (std::int64_t t = 0; t < nz; ++t) {
        // The real part of the analytic signal is the trace itself. sqrt, not std::abs's
        // hypot: float samples cannot overflow a double square, and hypot costs twice.
        const double re = trace[t], im = hilbert[t];
        envelope(x, y, t) = static_cast<float>(std::sqrt(re * re + im * im));
        phase(x, y, t) = static_cast<float>(std::atan2(im, re));
      }
    }
  });
}

void semblance(VolumeView<const float> amplitude, VolumeView<float> out, int half_traces,
               int half_samples, const Progress& progress) {
  require_same_grid(amplitude.grid(), out.grid(), "semblance");
  require_nonnegative(half_traces, "half_traces");
  require_nonnegative(half_samples, "half_samples");
  const std::int64_t nx = amplitude.dims()[0], ny = amplitude.dims()[1], nz = amplitude.dims()[2];
  if (amplitude.size() == 0) return;
  const std::int64_t h = half_traces, hs = half_samples;

  parallel_for_slices(ny, progress, "semblance", [&](std::int64_t y) {
    const std::int64_t y0 = std::max<std::int64_t>(0, y - h), y1 = std::min(ny - 1, y + h);
    const std::size_t row = static_cast<std::size_t>(nx);
    // p1[t][x], p2[t][x]: prefix sums over time of s1^2 and e (row t = samples before t).
    std::vector<double> p1((static_cast<std::size_t>(nz) + 1) * row, 0.0), p2(p1.size(), 0.0);
    std::vector<double> col1(row), col2(row);
    std::vector<std::int64_t> jx(row);
    for (std::int64_t x = 0; x < nx; ++x)
      jx[x] = std::min(nx - 1, x + h) - std::max<std::int64_t>(0, x - h) + 1;
    for (std::int64_t t = 0; t < nz; ++t) {
      for (std::int64_t x = 0; x < nx; ++x) {
        double s = 0, e = 0;
        for (std::int64_t yy = y0; yy <= y1; ++yy) {
          const double u = amplitude(x, yy, t);
          s += u;
          e += u * u;
        }
        col1[x] = s;
        col2[x] = e;
      }
      const std::size_t base = static_cast<std::size_t>(t) * row, next = base + row;
      for (std::int64_t x = 0; x < nx; ++x) {
        double s = 0, e = 0;
        for (std::int64_t xx = std::max<std::int64_t>(0, x - h); xx <= std::min(nx - 1, x + h); ++xx) {
          s += col1[xx];
          e += col2[xx];
        }
        p1[next + x] = p1[base + x] + s * s;
        p2[next + x] = p2[base + x] + e;
      }
    }
    const double jy = static_cast<double>(y1 - y0 + 1);
    for (std::int64_t t = 0; t < nz; ++t) {
      const std::size_t lo = static_cast<std::size_t>(std::max<std::int64_t>(0, t - hs)) * row;
      const std::size_t hi = static_cast<std::size_t>(std::min(nz - 1, t + hs) + 1) * row;
      for (std::int64_t x = 0; x < nx; ++x) {
        const double num = p1[hi + x] - p1[lo + x];
        const double den = static_cast<double>(jx[x]) * jy * (p2[hi + x] - p2[lo + x]);
        out(x, y, t) = den > 0 ? static_cast<float>(std::clamp(num / den, 0.0, 1.0)) : 1.0f;
      }
    }
  });
}

void phase_entropy(VolumeView<const float> phase, VolumeView<float> out, int bins, int half_traces,
                   int half_samples, const Progress& progress) {
  require_same_grid(phase.grid(), out.grid(), "phase_entropy");
  if (bins < 2 || bins > 4096)
    throw ArgumentError("must be in [2, 4096], got " + std::to_string(bins), {}, "bins");
  require_nonnegative(half_traces, "half_traces");
  require_nonnegative(half_samples, "half_samples");
  const std::int64_t nx = phase.dims()[0], ny = phase.dims()[1], nz = phase.dims()[2];
  if (phase.size() == 0) return;
  const std::int64_t h = half_traces, hs = half_samples;

  // Bin of every voxel; `bins` marks a non-finite phase, which no histogram counts.
  std::vector<std::uint16_t> bin(static_cast<std::size_t>(phase.size()));
  const double two_pi = 2 * std::numbers::pi;
  parallel_for_slices(nz, progress, "phase entropy: bins", [&](std::int64_t t) {
    const std::int64_t begin = t * nx * ny, end = begin + nx * ny;
    for (std::int64_t i = begin; i < end; ++i) {
      const double p = phase[i];
      if (!std::isfinite(p)) {
        bin[i] = static_cast<std::uint16_t>(bins);
        continue;
      }
      const double f = (p + std::numbers::pi) / two_pi;  // one turn -> [0, 1)
      const auto b = static_cast<std::int64_t>(std::floor((f - std::floor(f)) * bins));
      bin[i] = static_cast<std::uint16_t>(std::clamp<std::int64_t>(b, 0, bins - 1));
    }
  });

  const std::int64_t max_count = (2 * h + 1) * (2 * h + 1) * (2 * hs + 1);
  std::vector<double> clogc(static_cast<std::size_t>(max_count) + 1, 0.0);
  for (std::int64_t c = 1; c <= max_count; ++c)
    clogc[c] = static_cast<double>(c) * std::log(static_cast<double>(c));
  const double norm = 1.0 / std::log(static_cast<double>(bins));

  parallel_for_slices(ny, progress, "phase entropy", [&](std::int64_t y) {
    const std::int64_t y0 = std::max<std::int64_t>(0, y - h), y1 = std::min(ny - 1, y + h);
    std::vector<std::int64_t> count(static_cast<std::size_t>(bins) + 1);
    for (std::int64_t x = 0; x < nx; ++x) {
      const std::int64_t x0 = std::max<std::int64_t>(0, x - h), x1 = std::min(nx - 1, x + h);
      std::fill(count.begin(), count.end(), 0);
      double s = 0;  // sum over bins of c log c
      std::int64_t w = 0;
      auto update = [&](std::int64_t t, int delta) {
        for (std::int64_t yy = y0; yy <= y1; ++yy)
          for (std::int64_t xx = x0; xx <= x1; ++xx) {
            const std::uint16_t b = bin[static_cast<std::size_t>(xx + nx * (yy + ny * t))];
            if (b == bins) continue;
            std::int64_t& c = count[b];
            s -= clogc[c];
            c += delta;
            s += clogc[c];
            w += delta;
          }
      };
      for (std::int64_t t = 0; t < std::min(nz, hs); ++t) update(t, +1);
      for (std::int64_t t = 0; t < nz; ++t) {
        // Leaving slice first: added first, the window would hold 2 hs + 2 slices for a
        // moment and a count could pass max_count, the end of clogc.
        if (t - hs - 1 >= 0) update(t - hs - 1, -1);
        if (t + hs < nz) update(t + hs, +1);
        double e = 0;
        if (w > 0) {
          const double wd = static_cast<double>(w);
          e = (std::log(wd) - s / wd) * norm;
        }
        out(x, y, t) = static_cast<float>(std::clamp(e, 0.0, 1.0));
      }
    }
  });
}

}  // namespace mvtf::attributes
