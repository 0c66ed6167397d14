#!/usr/bin/python3
"""Peer for bench_sampling's KDE: SciPy's gaussian_kde with the same bandwidth matrix
(Silverman factor 1.06 n^-1/5 of eq. 4.5 on the samples' covariance) on attribute pair 0
of the same 50 000 samples, in mvtf's bin coordinates of a 256² grid.

    MVTF_BENCH_DUMP=/tmp/sbench build/bin/bench_sampling --benchmark_filter=KdeHdtf5Pairs
    /usr/bin/python3 bench/peers/sampling_scipy_kde.py /tmp/sbench

gaussian_kde sums every sample at every cell, so the full 256² grid from 50 000 samples is
timed on 1/16 of the cells (every 4th row and column) and scaled by 16; mvtf's binned KDE
(kde_pair0.f32) is compared with it on those cells (relative L-infinity error over the
cells above 1 % of the maximum).
"""
import json
import sys
import time

import numpy as np
import scipy
from scipy import stats

d = sys.argv[1]
S = np.fromfile(f"{d}/samples.f64", dtype="<f8").reshape(-1, 6)
ours = np.fromfile(f"{d}/kde_pair0.f32", dtype="<f4").reshape(256, 256)  # [by, bx]
bw = json.load(open(f"{d}/kde.json"))["bandwidth"]
x = np.clip(S[:, 0] * 256 - 0.5, -0.5, 255.5)
y = np.clip(S[:, 1] * 256 - 0.5, -0.5, 255.5)
n = len(x)
k = stats.gaussian_kde(np.vstack([x, y]), bw_method=1.06 * n ** -0.2)
print(f"SciPy {scipy.__version__}: kernel covariance {k.covariance.ravel().round(4).tolist()}, mvtf {np.round(bw, 4).tolist()}")
g = np.arange(0, 256, 4)
gx, gy = np.meshgrid(g, g)
pts = np.vstack([gx.ravel(), gy.ravel()])
t = time.perf_counter()
ref = k(pts).reshape(len(g), len(g))
dt = time.perf_counter() - t
print(f"gaussian_kde: {dt * 1e3:.0f} ms for {pts.shape[1]} cells -> {dt * 16 * 1e3:.0f} ms for one 256² pair, "
      f"{dt * 16 * 5:.1f} s for 5 pairs")
sub = ours[np.ix_(g, g)]
m = ref > 0.01 * ref.max()
print(f"mvtf binned vs gaussian_kde: relative Linf {np.abs(sub - ref)[m].max() / ref.max():.2e}, "
      f"largest per-cell ratio {(np.abs(sub - ref)[m] / ref[m]).max():.2e}")
