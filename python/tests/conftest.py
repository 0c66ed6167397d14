"""Shared fixtures of the Python module's tests: small synthetic datasets (module-scoped,
generated once per file) and the repository root."""
import os
import pathlib

import numpy as np
import pytest

import mvtf

ROOT = pathlib.Path(os.environ.get("MVTF_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture(scope="module")
def shells():
    return mvtf.synth.make_dataset("shells", size=32, seed=3)


@pytest.fixture(scope="module")
def tumor():
    # 2 mm voxels: the phantom's whole head at a size GuideME runs on in milliseconds.
    return mvtf.synth.make_dataset("tumor", size=(80, 108, 88))


@pytest.fixture
def levels():
    """A dataset whose values are integers 0..15 (exact bin centres of 16 bins over [0, 16])
    and a second attribute 0..7, so that library and NumPy histograms must agree exactly."""
    rng = np.random.default_rng(7)
    a = rng.integers(0, 16, size=(12, 10, 9)).astype(np.float32)
    b = rng.integers(0, 8, size=(12, 10, 9)).astype(np.float32)
    a[0, 0, 0], a[0, 0, 1] = 0, 15  # pin the value range to [0, 15]
    b[0, 0, 0], b[0, 0, 1] = 0, 7
    return mvtf.Dataset({"a": a, "b": b}, spacing=(1, 2, 3), name="levels"), a, b
