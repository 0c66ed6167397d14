"""mvtf.guideme on the tumour phantom: each stage, the whole pipeline, its evaluation
against the truth (Dice), and the screen-lasso refinement."""
import numpy as np
import pytest

import mvtf

EDEMA = 7


@pytest.fixture(scope="module")
def setup(tumor):
    index = mvtf.guideme.largest_label_slice(tumor.labels, [EDEMA], "z")
    conf = mvtf.guideme.boundary_confidence(tumor, "z", index, ["FLAIR"])
    anchors = mvtf.guideme.place_truth_anchors(tumor.labels.array[index], [EDEMA], conf, count=12, seed=1)
    return index, conf, anchors


def test_confidence_is_a_slice_in_unit_range(tumor, setup):
    index, conf, _ = setup
    assert conf.shape == tumor.shape[1:] and conf.dtype == np.float32
    assert conf.min() >= 0 and conf.max() == 1
    stages = mvtf.guideme.attribute_boundary(tumor["FLAIR"][index], tumor.range("FLAIR"))
    np.testing.assert_array_equal(stages["confidence"], conf)  # one boundary attribute: MAX of one
    assert 0 < stages["t_lo"] < stages["t_up"] and stages["edges"].max() == 1
    np.testing.assert_allclose(stages["scaled"], 255 * (tumor["FLAIR"][index] - tumor.range("FLAIR")[0])
                               / (tumor.range("FLAIR")[1] - tumor.range("FLAIR")[0]), rtol=1e-5, atol=1e-3)


def test_live_wire_paths_are_8_connected(setup):
    _, conf, anchors = setup
    path = mvtf.guideme.live_wire_path(conf, tuple(anchors[0]), tuple(anchors[1]))
    assert tuple(path[0]) == tuple(anchors[0]) and tuple(path[-1]) == tuple(anchors[1])
    assert np.abs(np.diff(path, axis=0)).max() == 1
    ring = mvtf.guideme.closed_live_wire(conf, anchors)
    steps = np.abs(np.diff(np.vstack([ring, ring[:1]]), axis=0))
    assert steps.max() == 1 and (steps.sum(axis=1) > 0).all()
    wire = mvtf.guideme.LiveWire(conf)
    wire.set_anchor(tuple(anchors[0]))
    np.testing.assert_array_equal(wire.path_to(tuple(anchors[1])), path)
    assert wire.cost_to(tuple(anchors[0])) == 0


def test_stages_compose_to_the_pipeline(tumor, setup):
    index, conf, anchors = setup
    ring = mvtf.guideme.closed_live_wire(conf, anchors)
    lasso = mvtf.guideme.lasso_image(ring, conf.shape[1], conf.shape[0])
    assert lasso.shape == conf.shape and lasso.sum() > 100
    tuning = mvtf.guideme.tune_binary_tf(tumor, "z", index, lasso)
    assert tuning["tf"].kind == "binary" and tuning["final"]["R"] >= tuning["initial"]["R"]
    assert tuning["iterations"] == len(tuning["steps"]) and set(tuning["order"]) == set(tumor.names)
    feature, info = mvtf.guideme.extract_feature(tumor, tuning["tf"], "z", index, lasso)
    assert feature.shape == tumor.shape and info["voxels"] == feature.sum()
    # The stage functions are the reference's (Alg. 5.1/5.2, §5.3.2).
    run = mvtf.guideme.run(tumor, "z", index, ["FLAIR"], anchors, params=mvtf.guideme.Params(reference=True))
    np.testing.assert_array_equal(run.lasso, lasso)
    np.testing.assert_array_equal(run.lasso_path, ring)
    np.testing.assert_array_equal(run.feature, feature)
    assert run.tf == tuning["tf"] and run.extraction["voxels"] == info["voxels"]
    # The tuned TF is an ordinary TF: classifying with it selects a superset of the feature.
    classified = mvtf.tf.classify(tumor, run.tf)
    assert np.all(classified.array[feature > 0] == 1)


def test_full_scan_and_depth_reach_the_tuning(tumor, setup):
    index, conf, anchors = setup
    lasso = mvtf.guideme.lasso_image(mvtf.guideme.closed_live_wire(conf, anchors), conf.shape[1], conf.shape[0])
    params = mvtf.guideme.Params(full_scan=True, tuning_depth=4, reference=True)
    assert params.full_scan and params.tuning_depth == 4 and params.reference
    # They are the reference's options: without it, one clear error.
    with pytest.raises(mvtf.ArgumentError, match="reference=True"):
        mvtf.guideme.Params(full_scan=True)
    greedy = mvtf.guideme.tune_binary_tf(tumor, "z", index, lasso)
    deep = mvtf.guideme.tune_binary_tf(tumor, "z", index, lasso, params=params)
    # The full scan tries every drop point of a direction, where the greedy rule stops at
    # the first that does not raise R.
    assert deep["iterations"] > greedy["iterations"]
    with pytest.raises(mvtf.ArgumentError, match="depth"):
        mvtf.guideme.tune_binary_tf(tumor, "z", index, lasso, params=mvtf.guideme.Params(tuning_depth=-1))


def test_evaluate_scores_the_edema(tumor):
    e = mvtf.guideme.evaluate(tumor, ["edema"], axis="z", boundary=["FLAIR"], clicks=12, seed=1)
    result = e["result"]
    assert e["clicks"] == 12 and e["anchors"].shape == (12, 2)
    dice = mvtf.analysis.dice(result.labels(), tumor.labels, result_id=1, truth_id=EDEMA)
    assert e["dice"] == pytest.approx(dice, abs=1e-12)
    assert dice > 0.85
    c = e["confusion"]
    assert c["tp"] == np.sum((result.feature > 0) & (tumor.labels.array == EDEMA))


def test_run_reports_progress_and_times(tumor, setup):
    index, _, anchors = setup
    stages = []
    r = mvtf.guideme.run(tumor, "z", index, ["FLAIR"], anchors, params=mvtf.guideme.Params(w_r=0.6),
                         progress=lambda s, f: stages.append(s))
    assert stages and r.times["total"] > 0 and r.confidence.shape == tumor.shape[1:]
    # A feature that passes the sanity checks carries no warning; the default method says
    # what its leak control and hole filling did.
    assert r.warnings == [] and r.extraction["cut_voxels"] >= 0 and r.extraction["filled_voxels"] >= 0
    assert 0 < r.extraction["slice_dice"] <= 1


def test_errors_before_any_work(tumor):
    with pytest.raises(mvtf.ArgumentError, match="anchor"):
        mvtf.guideme.run(tumor, "z", 40, ["FLAIR"], [(1, 1), (2, 2)])
    with pytest.raises(mvtf.ArgumentError):
        mvtf.guideme.run(tumor, "z", 4000, ["FLAIR"], [(1, 1), (20, 2), (5, 20)])
    with pytest.raises(mvtf.ArgumentError, match="nope"):
        mvtf.guideme.boundary_confidence(tumor, "z", 40, ["nope"])
    with pytest.raises(mvtf.ArgumentError, match="edema2"):
        mvtf.guideme.evaluate(tumor, ["edema2"], boundary=["FLAIR"])
    with pytest.raises(mvtf.ArgumentError, match="binary"):
        mvtf.guideme.extract_feature(tumor, mvtf.tf.read(str(__import__("conftest").ROOT / "docs/examples/tumor-hdtf.json")),
                                     "z", 40, np.ones(tumor.shape[1:], np.uint8))


def test_screen_lasso_refinement_keeps_the_inside():
    labels = mvtf.Labels(np.ones((4, 4, 4), np.uint16))
    # Orthographic view-projection scaling world by 1/4: voxel (i, j, k) lands on screen at
    # sx = 50 + 12.5 i, sy = 50 - 12.5 j in a 100x100 viewport (y down).
    vp = np.eye(4) * 0.25
    vp[3, 3] = 1
    polygon = np.array([[40, 20], [70, 20], [70, 60], [40, 60]], float)  # sx 50, 62.5; sy 50, 37.5, 25
    removed = mvtf.guideme.refine_with_screen_lasso(labels, 1, vp, polygon, mode="keep", viewport=(0, 0, 100, 100))
    expected = np.zeros((4, 4, 4), np.uint16)
    expected[:, 0:3, 0:2] = 1  # [k, j, i]
    np.testing.assert_array_equal(labels.array, expected)
    assert removed == 64 - 24
    with pytest.raises(mvtf.ArgumentError, match="mode"):
        mvtf.guideme.refine_with_screen_lasso(labels, 1, vp, polygon, mode="cut", viewport=(0, 0, 100, 100))


def test_evaluate_with_the_screen_lasso_stand_in(tumor):
    plain = mvtf.guideme.evaluate(tumor, ["edema"], boundary=["FLAIR"])
    e = mvtf.guideme.evaluate(tumor, ["edema"], boundary=["FLAIR"], refine=(0, 89.9), viewport=(400, 300))
    r = e["refined"]
    assert "refined" not in plain and r["polygon"].shape == (12, 2)
    assert (r["polygon"][:, 0] < 400).all() and (r["polygon"][:, 1] < 300).all()
    feature = e["result"].feature > 0
    assert r["confusion"]["tp"] == np.sum(feature & (tumor.labels.array == EDEMA))
    assert r["removed"] == (plain["result"].feature > 0).sum() - feature.sum()
    assert r["dice"] > 0.85
    with pytest.raises(mvtf.ArgumentError, match="viewport"):
        mvtf.guideme.evaluate(tumor, ["edema"], boundary=["FLAIR"], refine=(0, 0), viewport=(0, 10))


def test_evaluate_refines_in_the_display_geometry(tumor):
    side = dict(boundary=["FLAIR"], refine=(90, 0))
    physical = mvtf.guideme.evaluate(tumor, ["edema"], **side)
    # 2 mm isotropic voxels: unit voxels are the same picture, framed the same.
    index = mvtf.guideme.evaluate(tumor, ["edema"], geometry="index", **side)
    np.testing.assert_allclose(index["refined"]["polygon"], physical["refined"]["polygon"], atol=1e-6)
    assert index["refined"]["dice"] == physical["refined"]["dice"]
    tall = mvtf.guideme.evaluate(tumor, ["edema"], geometry="index", exaggerate_z=2, refine_clicks=30, **side)
    assert tall["clicks"] == 12 and tall["refined"]["polygon"].shape == (30, 2)
    # z twice as long, the box framed 1.38 times smaller (its diagonal 221 voxels against 161).
    height = lambda e: np.ptp(e["refined"]["polygon"][:, 1])
    assert 1.35 < height(tall) / height(index) < 1.55
    with pytest.raises(mvtf.ArgumentError, match="expected physical or index, got 'world'"):
        mvtf.guideme.evaluate(tumor, ["edema"], geometry="world", **side)
    with pytest.raises(mvtf.ArgumentError, match="exaggeration must be positive"):
        mvtf.guideme.evaluate(tumor, ["edema"], exaggerate_z=0, **side)


def test_session_prompts_refine_and_errors_name_the_prompt(tumor, setup):
    index, _, anchors = setup
    first = {"kind": "include", "shape": "lasso", "axis": "z", "index": int(index),
             "points": [[int(x), int(y)] for x, y in anchors]}
    s = mvtf.guideme.Session(tumor, ["FLAIR"], first)
    # The first prompt is mvtf.guideme.run with those anchors.
    r = mvtf.guideme.run(tumor, "z", index, ["FLAIR"], anchors)
    np.testing.assert_array_equal(s.result.feature, r.feature)
    # An exclude stroke through the feature's middle on its own slice removes those voxels.
    mid = [int(v) for v in np.argwhere(s.result.feature[index] > 0).mean(axis=0)]  # (y, x)
    before = int(s.result.feature.sum())
    s.add({"kind": "exclude", "shape": "stroke", "axis": "z", "index": int(index), "points": [[mid[1], mid[0]]],
           "radius": 1})
    assert s.prompts == 2 and s.result.feature[index, mid[0], mid[1]] == 0
    assert int(s.result.feature.sum()) <= before and s.last_update_ms > 0
    with pytest.raises(mvtf.ArgumentError, match=r"prompts\[2\]: the lasso crosses itself"):
        s.add({"kind": "exclude", "index": 3, "points": [[10, 10], [20, 20], [20, 10], [10, 20]]})
    with pytest.raises(mvtf.ArgumentError, match="first prompt must be an include lasso"):
        mvtf.guideme.Session(tumor, ["FLAIR"], dict(first, kind="exclude"))


def test_parent_keeps_the_feature_inside_and_errors(tumor, setup):
    index, _, anchors = setup
    free = mvtf.guideme.run(tumor, "z", index, ["FLAIR"], anchors)
    # The left half of the volume (x < the feature's middle column) as the parent.
    mid = int(np.argwhere(free.feature[index] > 0)[:, 1].mean())
    half = np.zeros(tumor.shape[:3], dtype=bool)
    half[:, :, :mid] = True
    p = mvtf.guideme.Params(parent=half)
    assert p.parent.dtype == np.uint8 and int(p.parent.sum()) == int(half.sum())
    nested = mvtf.guideme.run(tumor, "z", index, ["FLAIR"], anchors, params=p)
    assert nested.feature[:, :, mid:].sum() == 0
    assert 0 < nested.feature.sum() < free.feature.sum()
    s = mvtf.guideme.Session(tumor, ["FLAIR"], {"index": int(index), "points": [[int(x), int(y)] for x, y in anchors]},
                             params=p)
    np.testing.assert_array_equal(s.result.feature, nested.feature)
    p.parent = None
    assert p.parent is None
    with pytest.raises(mvtf.ArgumentError, match="the parent feature is 4x4x4"):
        mvtf.guideme.run(tumor, "z", index, ["FLAIR"], anchors, params=mvtf.guideme.Params(parent=np.ones((4, 4, 4))))
    empty_here = np.zeros(tumor.shape[:3], dtype=np.uint8)
    empty_here[index + 1] = 1
    with pytest.raises(mvtf.ArgumentError, match=f"no voxel on z = {index}"):
        mvtf.guideme.run(tumor, "z", index, ["FLAIR"], anchors, params=mvtf.guideme.Params(parent=empty_here))
