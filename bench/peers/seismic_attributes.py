#!/usr/bin/python3
"""Peers of BM_HilbertEnvelopePhase and BM_Semblance (bench/bench_synth.cpp) on the same
cube: the amplitude of `mvtf synth seismic` (default 128^3, seed 1), read from its NRRD.

  instantaneous  scipy.signal.hilbert(u, N, axis=0)[:n] with N = 256, the zero-padded
                 length mvtf uses (the smallest 5-smooth multiple of 4 >= 2n), then abs
                 and angle
  semblance      Marfurt at zero dip, 3 x 3 traces x 9 samples, clipped windows, from
                 scipy.ndimage.uniform_filter box sums (the same formula as seismic.hpp)

Both single-threaded. Prints the best of a few runs in ms and MVx/s, and the largest
difference from mvtf's own attributes in the same folder (to check both compute the same).
Usage: mvtf synth seismic --out DIR; /usr/bin/python3 bench/peers/seismic_attributes.py DIR
"""
import os
import sys
import time

import numpy as np
import scipy
import scipy.ndimage as ndi
import scipy.signal as ss

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from nrrd import read_nrrd  # noqa: E402


def fast_length(n):
    m = max((n + 3) // 4, 1)
    while True:
        r = m
        for p in (2, 3, 5):
            while r % p == 0:
                r //= p
        if r == 1:
            return 4 * m
        m += 1


def best(fn, reps=3):
    fn()
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def instantaneous(u):
    n = u.shape[0]
    a = ss.hilbert(u, N=fast_length(2 * n), axis=0)[:n]
    return np.abs(a).astype(np.float32), np.angle(a).astype(np.float32)


def box_sum(v, size):
    return ndi.uniform_filter(v, size=size, mode="constant") * np.prod(size)


def semblance(u, half_traces=1, half_samples=4):
    traces = (1, 2 * half_traces + 1, 2 * half_traces + 1)
    samples = (2 * half_samples + 1, 1, 1)
    u = u.astype(np.float64)
    s1 = box_sum(u, traces)
    e = box_sum(u * u, traces)
    j = box_sum(np.ones(u.shape[1:], np.float64)[None], traces)  # traces inside the window
    num, den = box_sum(s1 * s1, samples), j * box_sum(e, samples)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / den, 1.0).astype(np.float32)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    root = sys.argv[1]
    u = read_nrrd(os.path.join(root, "amplitude.nrrd")).astype(np.float32)
    print(f"NumPy {np.__version__}, SciPy {scipy.__version__}, cube {u.shape[::-1]} float32")
    t, (env, phase) = best(lambda: instantaneous(u))
    ref = read_nrrd(os.path.join(root, "inst_amplitude.nrrd"))
    print(f"{'scipy.signal.hilbert, abs + angle':40s} {t * 1e3:8.1f} ms {u.size / t / 1e6:8.1f} MVx/s"
          f"   max |envelope - mvtf| {np.abs(env - ref).max():.2e}")
    t, s = best(lambda: semblance(u))
    ref = read_nrrd(os.path.join(root, "semblance.nrrd"))
    print(f"{'semblance from ndimage box sums':40s} {t * 1e3:8.1f} ms {u.size / t / 1e6:8.1f} MVx/s"
          f"   max |semblance - mvtf| {np.abs(s - ref).max():.2e}")


if __name__ == "__main__":
    main()
