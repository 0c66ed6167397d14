"""mvtf.analysis against NumPy: histogram counts, joint histograms, selections, conditional
histograms, PCP quads, correlation, entropy and scores, Dice."""
import math

import numpy as np
import pytest

import mvtf

BOX_TF = {"mvtf_tf": 1, "kind": "1d", "name": "upper", "bins": 16,
          "group": {"id": 3, "name": "upper", "color": [1, 0, 0]},
          "tf": {"attribute": {"name": "a", "range": [0, 16]}, "points": [],
                 "widgets": [{"shape": "box", "lo": 8, "hi": 16, "opacity": 1}]}}


def test_histogram_counts_equal_numpy(levels):
    ds, a, _ = levels
    counts, edges = mvtf.analysis.histogram(ds, "a", bins=16, range=(0, 16))
    ref, ref_edges = np.histogram(a, bins=16, range=(0, 16))
    np.testing.assert_array_equal(counts, ref)
    np.testing.assert_allclose(edges, ref_edges)
    assert counts.dtype == np.uint64 and counts.sum() == a.size


def test_histogram_over_value_range_by_default(levels):
    ds, a, _ = levels
    counts, edges = mvtf.analysis.histogram(ds, "a", bins=15)
    assert edges[0] == 0 and edges[-1] == 15
    # Values clamp into the end bins: 15 lands in the last bin, as numpy's closed last edge.
    np.testing.assert_array_equal(counts, np.histogram(a, bins=15, range=(0, 15))[0])


def test_joint_histogram_equals_numpy_histogram2d(levels):
    ds, a, b = levels
    counts, xe, ye = mvtf.analysis.joint_histogram(ds, "a", "b", bins=16, ranges={"a": (0, 16), "b": (0, 16)})
    ref, rxe, rye = np.histogram2d(a.ravel(), b.ravel(), bins=16, range=[(0, 16), (0, 16)])
    np.testing.assert_array_equal(counts, ref.astype(np.uint64))
    assert counts[int(a[3, 4, 5]), int(b[3, 4, 5])] > 0


def test_slice_region_and_mask_selections_equal_numpy(levels):
    ds, a, _ = levels
    region = np.zeros((10, 9), np.uint8)  # a z slice is (y, x)
    region[2:7, 1:5] = 1
    counts, _ = mvtf.analysis.histogram(ds, "a", bins=16, range=(0, 16), axis="z", index=4, region=region)
    np.testing.assert_array_equal(counts, np.histogram(a[4][region > 0], bins=16, range=(0, 16))[0])
    counts, _ = mvtf.analysis.histogram(ds, "a", bins=16, range=(0, 16), axis="x", index=2)
    np.testing.assert_array_equal(counts, np.histogram(a[:, :, 2], bins=16, range=(0, 16))[0])
    mask = a > 11
    counts, _ = mvtf.analysis.histogram(ds, "a", bins=16, range=(0, 16), mask=mask)
    np.testing.assert_array_equal(counts, np.histogram(a[mask], bins=16, range=(0, 16))[0])
    labels = mvtf.Labels((a % 3).astype(np.uint16))
    counts, _ = mvtf.analysis.histogram(ds, "a", bins=16, range=(0, 16), mask=labels, mask_label=2)
    np.testing.assert_array_equal(counts, np.histogram(a[a % 3 == 2], bins=16, range=(0, 16))[0])


def test_conditional_histogram_counts_only_visible_voxels(levels):
    ds, a, b = levels
    tf = mvtf.tf.TransferFunction(BOX_TF)
    counts, _ = mvtf.analysis.histogram(ds, "b", bins=8, range=(0, 8), tf=tf)
    np.testing.assert_array_equal(counts, np.histogram(b[a >= 8], bins=8, range=(0, 8))[0])
    same, _ = mvtf.analysis.histogram(ds, "b", bins=8, range=(0, 8), tf=tf, group=3)
    np.testing.assert_array_equal(same, counts)
    with pytest.raises(mvtf.ArgumentError, match="the TF has no group 4"):
        mvtf.analysis.histogram(ds, "b", tf=tf, group=4)


def test_histograms_in_one_pass(levels):
    ds, a, b = levels
    out = mvtf.analysis.histograms(ds, attributes=["a", "b"], pairs=[("b", "a")], bins=16,
                                   ranges={"a": (0, 16), "b": (0, 16)})
    assert out["counted"] == a.size and len(out["singles"]) == 2 and len(out["joints"]) == 1
    np.testing.assert_array_equal(out["singles"][1][0], np.histogram(b, bins=16, range=(0, 16))[0])
    ref = np.histogram2d(b.ravel(), a.ravel(), bins=16, range=[(0, 16), (0, 16)])[0]
    np.testing.assert_array_equal(out["joints"][0][0], ref)


def test_pcp_quads_are_the_nonzero_joint_bins(levels):
    ds, a, b = levels
    pcp = mvtf.analysis.pcp_geometry(ds, ["a", "b"], bins=16)
    assert pcp.bins == 16 and [ax["attribute"] for ax in pcp.axes] == ["a", "b"]
    lo_a, hi_a = ds.range("a")
    lo_b, hi_b = ds.range("b")
    ref = np.histogram2d(a.ravel(), b.ravel(), bins=16, range=[(lo_a, hi_a), (lo_b, hi_b)])[0]
    (context,) = pcp.layers
    assert context["group"] == 0 and len(context["from"]) == np.count_nonzero(ref)
    got = np.zeros((16, 16))
    got[context["from"], context["to"]] = context["count"]
    np.testing.assert_array_equal(got, ref)
    total = a.size
    np.testing.assert_allclose(context["intensity"], np.log1p(context["count"]) / math.log1p(total), rtol=1e-6)
    with_tf = mvtf.analysis.pcp_geometry(ds, ["a", "b"], bins=16, tf=mvtf.tf.TransferFunction(BOX_TF))
    assert [l["group"] for l in with_tf.layers] == [0, 3]
    assert with_tf.layers[1]["count"].sum() == np.count_nonzero(a >= 8)
    assert pcp.to_binary()[:8] == b"MVTFPCP1" and '"mvtf_pcp":1' in pcp.to_json()
    assert pcp.render(width=400, height=200).shape == (200, 400, 3)


def test_correlation_matches_numpy_corrcoef(levels):
    ds, a, b = levels
    c = mvtf.analysis.correlation_matrix(ds)
    np.testing.assert_allclose(c, np.corrcoef(a.ravel(), b.ravel()), atol=1e-9)


def test_entropy_and_scores_follow_eq_3_3():
    rng = np.random.default_rng(3)
    p = rng.integers(0, 256, (8, 8, 8)).astype(np.float32)
    q = rng.integers(0, 256, (8, 8, 8)).astype(np.float32)
    r = (p + rng.integers(0, 4, p.shape)).astype(np.float32)  # correlated with p
    s = rng.integers(0, 2, p.shape).astype(np.float32)       # low entropy
    ds = mvtf.Dataset({"p": p, "q": q, "r": r, "s": s})
    stats = mvtf.analysis.property_statistics(ds)
    R = np.corrcoef([x.ravel() for x in (p, q, r, s)])
    E = []
    for x in (p, q, r, s):
        _, n = np.unique(x, return_counts=True)
        f = n / n.sum()
        E.append(-(f * np.log2(f)).sum())
    np.testing.assert_allclose(stats["entropy"], E, rtol=1e-12)
    assert mvtf.analysis.entropy(ds, "s") == pytest.approx(E[3])
    scores = mvtf.analysis.score_tertiary(ds, "p", "q", a=0.4)
    expected = {n: -0.4 * abs(R[0, i]) + 0.6 * E[i] / max(E) for i, n in ((2, "r"), (3, "s"))}
    assert [t["name"] for t in scores] == sorted(expected, key=expected.get, reverse=True)
    for t in scores:
        assert t["score"] == pytest.approx(expected[t["name"]], abs=1e-12)
    with pytest.raises(mvtf.ArgumentError):
        mvtf.analysis.score_tertiary(ds, "p", "p")


def test_dice_and_agreement_equal_numpy(shells):
    truth = shells.labels.array
    result = truth.copy()
    result[truth == 5] = 0
    result[0, 0, :4] = 5
    d = mvtf.analysis.dice(result, truth, result_id=5, truth_id=5)
    tp = np.sum((result == 5) & (truth == 5))
    assert d == pytest.approx(2 * tp / (np.sum(result == 5) + np.sum(truth == 5)))
    agreement = mvtf.analysis.compare_labels(result, shells.labels)
    assert agreement["per_label"][3]["dice"] == 1.0
    assert agreement["per_label"][5]["tp"] == tp
    assert agreement["matrix"][(0, 5)] == np.sum(truth == 5)
    c = mvtf.analysis.confusion(result.astype(np.uint8), 5, truth, [5, 6])
    assert c["tp"] == np.sum((result == 5) & ((truth == 5) | (truth == 6)))
    assert c["fn"] == np.sum((truth == 5) | (truth == 6)) - c["tp"]
    with pytest.raises(mvtf.ArgumentError, match="differ|dims|match"):
        mvtf.analysis.compare_labels(result[:-1], truth)
    with pytest.raises(mvtf.ArgumentError, match="integers"):
        mvtf.analysis.dice(result.astype(np.float32), truth)


def test_tf_space_that_encodes_the_labels_scores_one():
    rng = np.random.default_rng(4)
    labels = rng.integers(1, 4, (10, 10, 10)).astype(np.uint16)
    ds = mvtf.Dataset({"value": labels.astype(np.float32), "noise": rng.random((10, 10, 10), dtype=np.float32)},
                      labels=mvtf.Labels(labels))
    s = mvtf.analysis.score_tf_space(ds, axes=["value"], bins=3)
    assert s["accuracy"] == 1.0 and s["mean_dice"] == 1.0 and s["scored_voxels"] == 1000
    n = mvtf.analysis.score_tf_space(ds, axes=["noise"], bins=2)
    assert n["accuracy"] < 0.6
    assert [sp["axes"] for sp in mvtf.analysis.standard_tf_spaces()][0] == ["value"]


def test_plots_are_images(levels):
    ds, _, _ = levels
    counts, edges = mvtf.analysis.histogram(ds, "a", bins=16)
    assert mvtf.analysis.plot_histogram(counts, (edges[0], edges[-1]), width=96, height=64).shape == (64, 96, 3)
    joint, _, _ = mvtf.analysis.joint_histogram(ds, "a", "b", bins=16)
    img = mvtf.analysis.plot_joint_histogram(joint, scale=2)
    assert img.shape[2] == 3 and img.shape[0] >= 32
