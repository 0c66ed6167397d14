"""mvtf.tf: TF JSON load/save (strict reading, exact round trip) and classification."""
import json

import numpy as np
import pytest

import mvtf
from conftest import ROOT

TF_1D = {"mvtf_tf": 1, "kind": "1d", "name": "bright", "bins": 16,
         "group": {"id": 2, "name": "bright", "color": [1, 1, 0]},
         "tf": {"attribute": {"name": "a", "range": [0, 16]},
                "points": [{"value": 7.9, "color": [1, 1, 0], "opacity": 0},
                           {"value": 8.1, "color": [1, 1, 0], "opacity": 1}],
                "widgets": []}}


def test_json_round_trip_through_file_string_and_dict(tmp_path):
    tf = mvtf.tf.TransferFunction(TF_1D)
    assert tf.kind == "1d" and tf.name == "bright" and tf.bins == 16 and tf.attributes == ["a"]
    assert tf.groups == [{"id": 2, "name": "bright", "color": (1.0, 1.0, 0.0)}]
    path = str(tmp_path / "t.json")
    mvtf.tf.write(path, tf)
    back = mvtf.tf.read(path)
    assert back == tf
    assert mvtf.tf.from_json(tf.to_json()) == tf
    assert back.to_dict()["tf"]["points"][1]["value"] == pytest.approx(8.1)
    assert json.loads(open(path).read()) == tf.to_dict()


@pytest.mark.parametrize("name", ["hurricane-projected.json", "seismic-visibility.json", "shells-combined.json",
                                  "tumor-binary.json", "tumor-hdtf.json"])
def test_example_files_load_and_round_trip(name):
    tf = mvtf.tf.read(str(ROOT / "docs" / "examples" / name))
    assert mvtf.tf.from_json(tf.to_dict()) == tf
    tf.validate()


def test_unknown_key_raises_formaterror_naming_the_member():
    bad = json.loads(json.dumps(TF_1D))
    bad["group"]["colour"] = [1, 0, 0]
    with pytest.raises(mvtf.FormatError) as e:
        mvtf.tf.from_json(bad, file="mine.json")
    assert e.value.file == "mine.json" and e.value.field.startswith("group")
    assert str(e.value).startswith("mine.json: group")
    with pytest.raises(mvtf.FormatError):
        mvtf.tf.from_json("{not json")
    with pytest.raises(mvtf.IoError):
        mvtf.tf.read("/nonexistent/tf.json")


def test_classify_matches_the_threshold(levels):
    ds, a, _ = levels
    labels = mvtf.tf.classify(ds, mvtf.tf.TransferFunction(TF_1D))
    np.testing.assert_array_equal(labels.array, np.where(a >= 8, 2, 0))
    assert labels.names == {2: "bright"}
    labels, rgba = mvtf.tf.classify(ds, mvtf.tf.TransferFunction(TF_1D), rgba=True)
    assert rgba.shape == a.shape + (4,) and rgba.dtype == np.uint8
    np.testing.assert_array_equal(rgba[..., 3], np.where(a >= 8, 255, 0))
    np.testing.assert_array_equal(rgba[a >= 8][:, :3], np.tile([255, 255, 0], (np.count_nonzero(a >= 8), 1)))


def test_classify_with_missing_attribute_raises(levels):
    ds, _, _ = levels
    other = json.loads(json.dumps(TF_1D))
    other["tf"]["attribute"]["name"] = "zzz"
    with pytest.raises(mvtf.ArgumentError, match="zzz"):
        mvtf.tf.classify(ds, mvtf.tf.TransferFunction(other))


def test_classify_tumor_binary_example_finds_edema(tumor):
    tf = mvtf.tf.read(str(ROOT / "docs" / "examples" / "tumor-binary.json"))
    labels = mvtf.tf.classify(tumor, tf)
    ids = labels.present_ids()
    assert ids, "the example TF classifies something"
    truth = tumor.labels.array
    gid = ids[0]
    # The example selects the edema (truth id 7) far better than chance.
    assert mvtf.analysis.dice(labels, truth, result_id=gid, truth_id=7) > 0.5
