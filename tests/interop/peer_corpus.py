"""What the peers read of their own test corpora: pydicom's test_files (pydicom) and
nibabel's tests/data (nibabel), for tests/unit/io/peer_corpus_test.cpp.

usage: peer_corpus.py
Prints one JSON object: {"roots": {"pydicom": DIR, "nibabel": DIR}, "files": [{"path",
"peer", "read": bool, "why" (refused), "shape" (3 spatial axes as the peer indexes them),
"components", "sum", "sumsq", "moment_first", "moment_last", "nonfinite"}]}.
Values are the stored ones (no rescale; NaN and Inf count as 0 and in "nonfinite"). The
moments weight each value by 1 + its index mod 1009 in the order with components innermost
and the first (or the last) spatial axis fastest, so that a reorder or a shift shows
where a sum would not; peers differ in which axis they call first (pydicom: frames, rows,
columns; nibabel's MINC: the file's order), mvtf's x is one of the two ends.
"""
import json, os, sys, warnings

import numpy as np

warnings.simplefilter("ignore")


def stats(a, spatial, components):
    """a: the peer's array, `spatial` axes first (as the peer indexes them), components after."""
    a = np.asarray(a, dtype=np.float64)
    shape = list(a.shape[:spatial])
    while len(shape) < 3:  # a single image is one slice: [1, rows, cols] / [x, y, 1]
        shape = [1] + shape if components < 0 else shape + [1]
    a = a.reshape(list(a.shape[:spatial]) + [abs(components)])
    finite = np.isfinite(a)
    v = np.where(finite, a, 0.0)

    def moment(axes):  # components innermost, then the axes in `axes` order, fastest first
        flat = np.transpose(v, list(reversed(axes)) + [spatial]).reshape(-1)
        return float((flat * (1.0 + (np.arange(flat.size) % 1009))).sum())

    axes = list(range(spatial))
    return {"read": True, "shape": shape, "components": abs(components), "sum": float(v.sum()),
            "sumsq": float((v * v).sum()), "moment_first": moment(axes), "moment_last": moment(axes[::-1]),
            "nonfinite": int((~finite).sum())}


def pydicom_read(path):
    import pydicom
    ds = pydicom.dcmread(path)
    a = ds.pixel_array  # [frames,] rows, cols [, samples]
    spp = int(getattr(ds, "SamplesPerPixel", 1))
    spatial = a.ndim - (1 if spp > 1 else 0)
    # A negative count marks images whose missing axis is the slowest one (frames).
    return stats(a, spatial, -spp)


def nibabel_read(path):
    import nibabel as nib
    img = nib.load(path)
    proxy = img.dataobj
    a = np.asarray(proxy.get_unscaled() if hasattr(proxy, "get_unscaled") else np.asanyarray(proxy))
    spatial = min(a.ndim, 3)
    return stats(a, spatial, int(np.prod(a.shape[3:])) if a.ndim > 3 else 1)


def main():
    import pydicom, nibabel
    roots = {"pydicom": os.path.join(os.path.dirname(pydicom.__file__), "data", "test_files"),
             "nibabel": os.path.join(os.path.dirname(nibabel.__file__), "tests", "data")}
    out = []
    for peer, root in roots.items():
        for d, subdirs, files in os.walk(root):
            subdirs[:] = sorted(s for s in subdirs if s != "__pycache__")
            for f in sorted(files):
                path = os.path.join(d, f)
                entry = {"path": path, "peer": peer}
                try:
                    entry.update(pydicom_read(path) if peer == "pydicom" else nibabel_read(path))
                except Exception as e:  # the peer refuses it: mvtf may read it or refuse it
                    entry.update({"read": False, "why": f"{type(e).__name__}: {e}"[:200]})
                out.append(entry)
    json.dump({"roots": roots, "files": out}, sys.stdout)


main()
