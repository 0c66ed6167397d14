"""mvtf.synth: names, sizes, determinism, ground truth and errors."""
import numpy as np
import pytest

import mvtf


def test_names_and_default_sizes():
    assert mvtf.synth.dataset_names() == ["shells", "tumor", "brats", "seismic", "hurricane"]
    assert mvtf.synth.default_size("tumor") == (160, 216, 176)


def test_same_seed_same_bytes_other_seed_differs():
    a = mvtf.synth.make_dataset("shells", size=20, seed=5)
    b = mvtf.synth.make_dataset("shells", size=20, seed=5)
    c = mvtf.synth.make_dataset("shells", size=20, seed=6)
    assert a["value"].tobytes() == b["value"].tobytes()
    assert a["value"].tobytes() != c["value"].tobytes()


def test_noise_free_shells_have_the_specified_moments():
    ds = mvtf.synth.make_dataset("shells", size=40, noise=False)
    v, l = ds["value"], ds.labels.array
    # docs/datasets.md: region 5 (larger sphere) ~ N(0.80, 0.13), moment-matched exactly.
    assert abs(v[l == 5].mean() - 0.80) < 1e-4 and abs(v[l == 5].std() - 0.13) < 1e-4


def test_every_dataset_has_its_attributes_and_labels():
    expected = {"seismic": ["amplitude", "inst_amplitude", "inst_phase", "semblance", "phase_entropy"],
                "hurricane": ["pressure", "temperature", "QVAPOR", "QCLOUD", "wind_speed"]}
    for name, attrs in expected.items():
        ds = mvtf.synth.make_dataset(name, size=(24, 24, 16))
        assert ds.names == attrs and ds.shape == (16, 24, 24)
        assert ds.labels.present_ids() == [1, 2, 3]


def test_errors_name_the_field():
    with pytest.raises(mvtf.ArgumentError) as e:
        mvtf.synth.make_dataset("nope")
    assert e.value.field == "name"
    with pytest.raises(mvtf.ArgumentError) as e:
        mvtf.synth.make_dataset("shells", size=8)
    assert e.value.field == "size"
