#!/usr/bin/python3
"""GuideME on every dataset with ground truth: the defaults, --reference, and an oracle.

Each case runs the judge's stand-in user (../shared/tools/stand-in-user.py: 12 clicks on the
truth's outer contour on its largest slice, `mvtf guideme --anchors`, Dice by nibabel) with
the defaults and with --reference. The oracle is the simple baseline a method must approach:
the best single threshold on the boundary attribute (either direction, 48 quantiles of the
volume's values) followed by the 26-connected component that overlaps the truth most; it
knows the truth, so no method from one lasso should beat it by much.

usage: /usr/bin/python3 bench/guideme_real.py [build/bin/mvtf] [--cases NAME,...] [--no-oracle]
Prints a Markdown table (bench/RESULTS.md keeps the last one). Needs make data and
Debian's numpy, scipy, nibabel, opencv.
"""
import argparse, os, re, subprocess, sys, tempfile

import nibabel as nib
import numpy as np
from scipy import ndimage

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STAND_IN = os.path.join(ROOT, "..", "shared", "tools", "stand-in-user.py")

# name, dataset (relative to data/real or a synth name), label ids, boundary, axis
CASES = [
    ("T1 brain (ITK)", "real/itk-kmeans-t1", "4,5,6", "T1"),
    ("CT skin (InVesalius)", "real/invesalius-cranium", "1", "CT"),
    ("CT bone (InVesalius)", "real/invesalius-cranium", "2", "CT"),
    ("CT head (InVesalius)", "real/invesalius-cranium", "1,2", "CT"),
    ("Colin27 cerebellum", "real/colin27", ",".join(str(i) for i in range(91, 109)), "T1"),
    ("Colin27 thalamus L", "real/colin27", "77", "T1"),
    ("Colin27 putamen L", "real/colin27", "73", "T1"),
    ("Colin27 caudate L", "real/colin27", "71", "T1"),
    ("synth brats: whole (FLAIR, T1c)", "synth/brats", "7,8,9", "FLAIR"),
    ("synth brats: core (FLAIR, T1c)", "synth/brats", "8,9", "T1c"),
    ("synth tumour: whole", "synth/tumor", "7,8,9", "FLAIR"),
    ("synth tumour: core", "synth/tumor", "8,9", "T1c"),
    ("synth tumour: edema", "synth/tumor", "7", "FLAIR"),
    ("synth seismic: channel", "synth/seismic", "1", "inst_amplitude"),
    ("synth seismic: salt dome", "synth/seismic", "2", "semblance"),
]


def stand_in(mvtf, manifest, ids, boundary, extra):
    cmd = ["/usr/bin/python3", STAND_IN, mvtf, manifest, "--label", ids, "--boundary", boundary]
    if extra:
        cmd += ["--"] + extra
    p = subprocess.run(cmd, capture_output=True, text=True)
    m = re.search(r"dice ([0-9.]+).*pipeline ([0-9.]+) ms", p.stdout)
    if not m:
        return float("nan"), float("nan"), (p.stderr or p.stdout).strip().splitlines()[-1:]
    return float(m.group(1)), float(m.group(2)), []


def nifti(mvtf, manifest, what, tmp):
    out = os.path.join(tmp, what.replace("/", "_") + ".nii.gz")
    args = [mvtf, "convert", manifest, "--labels", out] if what == "labels" else [mvtf, "convert", manifest, out, "--attribute", what]
    subprocess.run(args, check=True, capture_output=True)
    return np.asarray(nib.load(out).dataobj)


def oracle(values, truth):
    finite = values[np.isfinite(values)]
    best = 0.0
    for t in np.unique(np.quantile(finite, np.linspace(0.02, 0.98, 48))):
        for sel in (values >= t, values <= t):
            lab, n = ndimage.label(sel, structure=np.ones((3, 3, 3)))
            if n == 0:
                continue
            overlap = np.bincount(lab[truth], minlength=n + 1)
            overlap[0] = 0
            k = int(np.argmax(overlap))
            if overlap[k] == 0:
                continue
            comp = lab == k
            best = max(best, 2.0 * overlap[k] / (comp.sum() + truth.sum()))
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mvtf", nargs="?", default=os.path.join(ROOT, "build", "bin", "mvtf"))
    ap.add_argument("--cases", help="comma-separated substrings of case names to run")
    ap.add_argument("--no-oracle", action="store_true")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        print("| case | defaults | --reference | oracle (best threshold + component) | defaults time |")
        print("|---|---|---|---|---|")
        for name, where, ids, boundary in CASES:
            if a.cases and not any(c in name for c in a.cases.split(",")):
                continue
            kind, ds = where.split("/")
            if kind == "real":
                manifest = os.path.join(ROOT, "data", "real", ds, "manifest.json")
                if not os.path.exists(manifest):
                    print(f"| {name} | absent: run make data | | | |")
                    continue
            else:
                manifest = os.path.join(tmp, ds, "manifest.json")
                if not os.path.exists(manifest):
                    subprocess.run([a.mvtf, "synth", ds, "--out", os.path.dirname(manifest)], check=True, capture_output=True)
            # The brats cases take the judge's two channels.
            extra = ["--attributes", "FLAIR,T1c"] if ds == "brats" else []
            d, ms, err = stand_in(a.mvtf, manifest, ids, boundary, extra)
            r, _, err_r = stand_in(a.mvtf, manifest, ids, boundary, extra + ["--reference"])
            o = float("nan")
            if not a.no_oracle:
                truth = np.isin(nifti(a.mvtf, manifest, "labels", tmp), [int(i) for i in ids.split(",")])
                o = oracle(nifti(a.mvtf, manifest, boundary, tmp).astype(np.float32), truth)
            note = "; ".join(err + err_r)
            print(f"| {name} | {d:.3f} | {r:.3f} | {o:.3f} | {ms:.0f} ms{' ' + note if note else ''} |", flush=True)


main()
