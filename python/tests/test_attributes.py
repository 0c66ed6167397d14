"""mvtf.attributes: derived attributes computed into the dataset."""
import numpy as np
import pytest

import mvtf


def test_gradmag_of_a_ramp_is_its_slope_over_spacing():
    z, y, x = np.meshgrid(np.arange(6), np.arange(7), np.arange(8), indexing="ij")
    ds = mvtf.Dataset({"value": (3.0 * x).astype(np.float32)}, spacing=(0.5, 1, 1))
    assert mvtf.attributes.derive(ds, "gradmag") == ["gradmag"]
    g = ds["gradmag"]
    np.testing.assert_allclose(g, 6.0, rtol=1e-6)  # 3 per voxel / 0.5 per voxel
    np.testing.assert_allclose(g, np.abs(np.gradient(ds["value"], 1, 1, 0.5)[2]), rtol=1e-6)


def test_derive_several_and_names():
    assert mvtf.attributes.derived_attribute_names("stats") == ["mean", "stddev"]
    ds = mvtf.synth.make_dataset("shells", size=20)
    assert mvtf.attributes.derive(ds, "stats:rmax=2", source="value") == ["mean", "stddev"]
    mvtf.attributes.derive(ds, "occlusion:R=4")
    assert ds.names == ["value", "mean", "stddev", "occlusion"]
    assert ds["mean"].shape == ds.shape and np.isfinite(ds["stddev"]).all()


def test_bad_spec_and_duplicate_raise():
    ds = mvtf.Dataset({"value": np.zeros((4, 4, 4), np.float32)})
    with pytest.raises(mvtf.ArgumentError) as e:
        mvtf.attributes.derive(ds, "curvature")
    assert e.value.field == "--attr"
    mvtf.attributes.derive(ds, "gradmag")
    with pytest.raises(mvtf.ArgumentError) as e:
        mvtf.attributes.derive(ds, "gradmag")
    assert str(e.value) == "--attr: 'gradmag': the dataset already has an attribute 'gradmag'"
    assert ds.names == ["value", "gradmag"]


def test_cancelled_derive_leaves_dataset_unchanged():
    ds = mvtf.synth.make_dataset("shells", size=48)
    token = mvtf.CancelToken()
    token.cancel()
    with pytest.raises(mvtf.Cancelled):
        mvtf.attributes.derive(ds, "gradmag", cancel=token)
    assert ds.names == ["value"]
