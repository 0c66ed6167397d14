#!/usr/bin/python3
"""GuideME on every dataset with ground truth: the defaults, --reference, and an oracle.

Each case runs the judge's stand-in user (../shared/tools/stand-in-user.py: 12 clicks on the
truth's outer contour on its largest slice, `mvtf guideme --anchors`, Dice by nibabel) with
the defaults and with --reference. The oracle is the simple baseline a method must approach:
the best single threshold on the boundary attribute (either direction, 48 quantiles of the
volume's values) followed by the 26-connected component that overlaps the truth most; it
knows the truth, so no method from one lasso should beat it by much.

A second table nests a child feature in its parent (`--parent`): the stand-in's result for the
parent, then the child's stand-in run alone and inside it.

usage: /usr/bin/python3 bench/guideme_real.py [build/bin/mvtf] [--cases NAME,...] [--no-oracle] [--no-nested]
Prints Markdown tables (bench/RESULTS.md keeps the last ones). Needs make data and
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

# Nested features (`--parent`): name, dataset, (parent ids, boundary), (child ids, boundary).
# The parent is what the stand-in's clicks on the parent's outline give with the defaults;
# the child is then the stand-in's run with `--parent` that result. "synth/brats@2" is seed 2.
NESTED = [
    ("synth brats: core in its whole tumour", "synth/brats", ("7,8,9", "FLAIR"), ("8,9", "T1c")),
    ("synth brats seed 2: core in its whole tumour", "synth/brats@2", ("7,8,9", "FLAIR"), ("8,9", "T1c")),
    ("synth brats seed 3: core in its whole tumour", "synth/brats@3", ("7,8,9", "FLAIR"), ("8,9", "T1c")),
    ("synth tumour: core in its whole tumour", "synth/tumor", ("7,8,9", "FLAIR"), ("8,9", "T1c")),
    ("CT bone in the head (InVesalius)", "real/invesalius-cranium", ("1,2", "CT"), ("2", "CT")),
    ("Colin27 putamen L in the brain", "real/colin27", (",".join(str(i) for i in range(1, 117)), "T1"), ("73", "T1")),
    ("Colin27 caudate L in the brain", "real/colin27", (",".join(str(i) for i in range(1, 117)), "T1"), ("71", "T1")),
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


def parent_feature(mvtf, manifest, ids, boundary, extra, out):
    """The stand-in's result for `ids`, written to `out`: its clicks, run again by mvtf guideme."""
    cmd = ["/usr/bin/python3", STAND_IN, mvtf, manifest, "--label", ids, "--boundary", boundary]
    if extra:
        cmd += ["--"] + extra
    p = subprocess.run(cmd, capture_output=True, text=True, check=True)
    m = re.search(r"slice (\w) = (\d+), \d+ anchors: (.*)", p.stdout)
    dice = float(re.search(r"dice ([0-9.]+)", p.stdout).group(1))
    subprocess.run([mvtf, "guideme", manifest, "--axis", m.group(1), "--index", m.group(2), "--boundary", boundary,
                    "--anchors", m.group(3).strip(), "--out", out, "--quiet"] + extra, check=True, capture_output=True)
    return dice


def dataset(mvtf, where, tmp):
    """The manifest of data/real/NAME or of a synth dataset (NAME@SEED) made in `tmp`; None if absent."""
    kind, ds = where.split("/")
    if kind == "real":
        manifest = os.path.join(ROOT, "data", "real", ds, "manifest.json")
        return manifest if os.path.exists(manifest) else None
    name, _, seed = ds.partition("@")
    manifest = os.path.join(tmp, ds, "manifest.json")
    if not os.path.exists(manifest):
        subprocess.run([mvtf, "synth", name, "--out", os.path.dirname(manifest)] + (["--seed", seed] if seed else []),
                       check=True, capture_output=True)
    return manifest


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


def selected(table, a, tmp):
    """The rows of `table` that --cases names, each with its manifest and the extra mvtf
    arguments (the brats cases take the judge's two channels); an absent dataset is a row."""
    for row in table:
        name, where = row[0], row[1]
        if a.cases and not any(c in name for c in a.cases.split(",")):
            continue
        manifest = dataset(a.mvtf, where, tmp)
        if not manifest:
            print(f"| {name} | absent: run make data | | | |")
            continue
        yield row, manifest, ["--attributes", "FLAIR,T1c"] if "brats" in where else []


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mvtf", nargs="?", default=os.path.join(ROOT, "build", "bin", "mvtf"))
    ap.add_argument("--cases", help="comma-separated substrings of case names to run")
    ap.add_argument("--no-oracle", action="store_true")
    ap.add_argument("--no-nested", action="store_true", help="skip the nested features' table (--parent)")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        print("| case | defaults | --reference | oracle (best threshold + component) | defaults time |")
        print("|---|---|---|---|---|")
        for (name, where, ids, boundary), manifest, extra in selected(CASES, a, tmp):
            d, ms, err = stand_in(a.mvtf, manifest, ids, boundary, extra)
            r, _, err_r = stand_in(a.mvtf, manifest, ids, boundary, extra + ["--reference"])
            o = float("nan")
            if not a.no_oracle:
                truth = np.isin(nifti(a.mvtf, manifest, "labels", tmp), [int(i) for i in ids.split(",")])
                o = oracle(nifti(a.mvtf, manifest, boundary, tmp).astype(np.float32), truth)
            note = "; ".join(err + err_r)
            print(f"| {name} | {d:.3f} | {r:.3f} | {o:.3f} | {ms:.0f} ms{' ' + note if note else ''} |", flush=True)
        if a.no_nested:
            return
        print()
        print("| nested case | parent | child alone | child with --parent | time |")
        print("|---|---|---|---|---|")
        for (name, where, (pids, pb), (cids, cb)), manifest, extra in selected(NESTED, a, tmp):
            out = os.path.join(tmp, "parent.nii.gz")
            pd = parent_feature(a.mvtf, manifest, pids, pb, extra, out)
            alone, _, err = stand_in(a.mvtf, manifest, cids, cb, extra)
            nested, ms, err_n = stand_in(a.mvtf, manifest, cids, cb, extra + ["--parent", out])
            note = "; ".join(err + err_n)
            print(f"| {name} | {pd:.3f} | {alone:.3f} | {nested:.3f} | {ms:.0f} ms{' ' + note if note else ''} |", flush=True)


main()
