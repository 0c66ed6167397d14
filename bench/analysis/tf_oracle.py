#!/usr/bin/python3
"""How far a value-domain TF can reach on a phantom: a search that sees the ground truth.

For one labelled feature of a dataset written by `mvtf synth` it prints

  components  the truth's 26-connected components and the single-seed bound
              2 max / (max + |truth|): the best Dice any one-seed extraction (region
              growing, GuideME's dominant component) can reach without bridging bodies;
  box oracle  a binary AND TF (one interval per attribute on 64 equal bins over the
              attribute's range, the TF family of GuideME, §5.3.1) whose 26-connected
              component holding the most truth voxels is compared with the truth; the
              intervals are found by coordinate ascent on that Dice, starting from the
              truth's 1-99 % quantiles. It sees the whole 3D truth, which no lasso does, so
              its Dice is what the TF family allows, not what a method from one slice finds
              (and, being a local search, a lower bound on the family's best).

docs/guideme.md and docs/sampling.md quote its numbers for the default phantoms.
Usage: /usr/bin/python3 bench/analysis/tf_oracle.py DATASET_DIR LABEL_ID [ATTR ...]
       (default: every attribute of the manifest)
"""
import json
import os
import sys

import numpy as np
from scipy import ndimage

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from nrrd import read_nrrd  # noqa: E402

BINS = 64
STRUCTURE = np.ones((3, 3, 3), bool)  # 26-connectivity


def components(truth):
    labels, n = ndimage.label(truth, STRUCTURE)
    sizes = np.sort(np.bincount(labels.ravel())[1:])[::-1]
    return sizes, 2 * sizes[0] / (sizes[0] + truth.sum())


def box_oracle(truth, binned):
    total = truth.sum()

    def dice(masks):
        m = np.logical_and.reduce(masks)
        labels, n = ndimage.label(m, STRUCTURE)
        votes = np.bincount(labels[truth & m], minlength=n + 1)
        votes[0] = 0
        if votes.max() == 0:
            return 0.0
        c = labels == np.argmax(votes)
        return 2 * (c & truth).sum() / (c.sum() + total)

    intervals = [[int(np.quantile(b[truth], 0.01)), int(np.quantile(b[truth], 0.99))] for b in binned]
    masks = [(b >= lo) & (b <= hi) for b, (lo, hi) in zip(binned, intervals)]
    best = dice(masks)
    improved = True
    while improved:
        improved = False
        for k, b in enumerate(binned):
            for end in (0, 1):
                for v in range(BINS):
                    cand = list(intervals[k])
                    cand[end] = v
                    if cand[0] > cand[1] or cand == intervals[k]:
                        continue
                    trial = list(masks)
                    trial[k] = (b >= cand[0]) & (b <= cand[1])
                    d = dice(trial)
                    if d > best + 1e-9:
                        best, intervals[k], masks[k], improved = d, cand, trial[k], True
    return best, intervals


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    root, label = sys.argv[1], int(sys.argv[2])
    with open(os.path.join(root, "manifest.json")) as f:
        manifest = json.load(f)
    files = {a["name"]: a["file"] for a in manifest["attributes"]}
    names = sys.argv[3:] or list(files)
    unknown = [n for n in names if n not in files]
    if unknown:
        sys.exit(f"unknown attribute(s) {', '.join(unknown)}; the dataset has {', '.join(files)}")
    truth = read_nrrd(os.path.join(root, manifest["labels"]["file"])) == label
    if not truth.any():
        sys.exit(f"label {label} has no voxels")
    binned = []
    for n in names:
        a = read_nrrd(os.path.join(root, files[n])).astype(np.float64)
        lo, hi = a.min(), a.max()
        binned.append(np.minimum(((a - lo) / max(hi - lo, 1e-30) * BINS).astype(np.int16), BINS - 1))
    sizes, bound = components(truth)
    print(f"truth: {truth.sum()} voxels in {len(sizes)} components {sizes[:5].tolist()}; "
          f"single-seed bound {bound:.3f}")
    d, intervals = box_oracle(truth, binned)
    print(f"box oracle: dice {d:.3f} with " + ", ".join(f"{n} [{lo}, {hi}]" for n, (lo, hi) in zip(names, intervals)))


if __name__ == "__main__":
    main()
