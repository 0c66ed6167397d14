#!/usr/bin/python3
"""Peer timing for bench_sampling's EM: scikit-learn's GaussianMixture (k = 3, full
covariances, tol 1e-3, reg_covar 1e-6) on the same 50 000 FastMap-projected points from
the same k-means initialisation as mvtf's fit_gmm.

    MVTF_BENCH_DUMP=/tmp/sbench build/bin/bench_sampling --benchmark_filter=FastMapEm
    /usr/bin/python3 bench/peers/sampling_sklearn.py /tmp/sbench

Prints the wall time (best of 5) of fit() from the given initialisation, its EM
iterations and mean log-likelihood next to mvtf's, and, for reference, the time of a fit
with scikit-learn's own k-means initialisation (n_init = 1).
"""
import json
import sys
import time

import numpy as np
import sklearn
from sklearn.mixture import GaussianMixture

d = sys.argv[1]
X = np.fromfile(f"{d}/projected.f64", dtype="<f8").reshape(-1, 2)
init = json.load(open(f"{d}/init.json"))
ours = json.load(open(f"{d}/fit.json"))
prec = np.array([np.linalg.inv(c) for c in init["covariances"]])


def fit(**kw):
    best, gm = 1e9, None
    for _ in range(5):
        g = GaussianMixture(3, covariance_type="full", tol=1e-3, reg_covar=1e-6, max_iter=100, **kw)
        t = time.perf_counter()
        g.fit(X)
        best = min(best, time.perf_counter() - t)
        gm = g
    return best, gm


t, gm = fit(weights_init=init["weights"], means_init=init["means"], precisions_init=prec)
print(f"scikit-learn {sklearn.__version__}, numpy {np.__version__}, {len(X)} points")
print(f"same init : fit {t * 1e3:.1f} ms, {gm.n_iter_} EM iterations, mean log-likelihood {gm.score(X):.6f}")
print(f"mvtf      : {ours['iterations']} EM iterations, mean log-likelihood {ours['mean_log_likelihood']:.6f}"
      f" (|diff| {abs(gm.score(X) - ours['mean_log_likelihood']):.2e})")
t2, gm2 = fit(random_state=1, n_init=1)
print(f"own k-means init: fit {t2 * 1e3:.1f} ms, {gm2.n_iter_} EM iterations")
