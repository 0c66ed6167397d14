"""mvtf.sampling: selections, sample queries, sample-based TFs (KDE HDTF, Gaussian TFs on
FastMap) and the spatial refinement of features."""
import numpy as np
import pytest

import mvtf

EDEMA = 7
CLICKS = np.array([(22, 31), (32, 35), (36, 43), (28, 51), (17, 50), (16, 39)], float)


@pytest.fixture(scope="module")
def edema_samples(tumor):
    sel = mvtf.sampling.lasso_selection(CLICKS, 80, 108)
    return sel, mvtf.sampling.query_samples(tumor, axis="z", index=57, selection=sel)


def test_lasso_brush_and_combine():
    rect = mvtf.sampling.lasso_selection(np.array([(2, 2), (6, 2), (6, 5), (2, 5)], float), 10, 8)
    expected = np.zeros((8, 10), np.uint8)
    expected[2:6, 2:7] = 1  # inside plus outline: x 2..6, y 2..5
    np.testing.assert_array_equal(rect, expected)
    brush = mvtf.sampling.brush_selection([(4, 4)], 1, 10, 8)
    assert brush[4, 4] == 1 and brush.sum() == 5  # the pixels within distance 1
    both = mvtf.sampling.combine_selection(rect, brush, "add")
    np.testing.assert_array_equal(both, (rect | brush))
    np.testing.assert_array_equal(mvtf.sampling.combine_selection(rect, brush, "remove"), rect & (1 - brush))
    np.testing.assert_array_equal(mvtf.sampling.combine_selection(rect, brush, "new"), brush)
    with pytest.raises(mvtf.ArgumentError):
        mvtf.sampling.combine_selection(rect, brush, "xor")


def test_magic_wand_stops_at_the_edge():
    img = np.zeros((20, 30), np.float32)
    img[:, 15:] = 1.0
    wand = mvtf.sampling.magic_wand(img, (0, 1), [(5, 10)], iterations=200)
    assert wand[10, 5] == 1 and wand[:, :15].sum() > 100 and wand[:, 16:].sum() == 0
    density = mvtf.sampling.magic_wand(img, (0, 1), [(5, 10)], density=True)
    assert density.dtype == np.float32 and density[10, 5] == 1.0


def test_query_samples_are_the_selected_voxels(tumor, edema_samples):
    sel, s = edema_samples
    assert s.attributes == tumor.names and len(s) == sel.sum()
    x, y, z = s.voxels.T
    assert set(z) == {57}
    assert sel[y, x].all()
    for k, name in enumerate(s.attributes):
        np.testing.assert_array_equal(s.values[:, k], tumor[name][z, y, x])
    assert s.ranges[0] == tumor.range("FLAIR")
    mask = np.zeros(tumor.shape, bool)
    mask[57][sel > 0] = True
    m = mvtf.sampling.query_samples(tumor, mask=mask, attributes=["T2", "FLAIR"])
    assert m.attributes == ["T2", "FLAIR"] and len(m) == len(s)
    np.testing.assert_array_equal(np.sort(m.values[:, 1]), np.sort(s.values[:, 0]))


def test_sample_joint_histograms_equal_the_region_histograms(tumor, edema_samples):
    sel, _ = edema_samples
    hs = mvtf.sampling.sample_joint_histograms(tumor, ["FLAIR", "T1", "T2"], "z", 57, sel, bins=32)
    assert len(hs) == 2
    ref, _, _ = mvtf.analysis.joint_histogram(tumor, "T1", "T2", bins=32, axis="z", index=57, region=sel)
    np.testing.assert_array_equal(hs[1][0], ref)
    assert hs[0][0].sum() == sel.sum()


def test_kde_hdtf_from_samples_finds_the_edema(tumor, edema_samples):
    _, s = edema_samples
    tf = mvtf.sampling.kde_transfer_function([s], [{"id": 1, "name": "edema"}], bins=64)
    assert tf.kind == "hdtf" and tf.groups[0]["name"] == "edema"
    assert mvtf.tf.from_json(tf.to_json()) == tf
    labels = mvtf.tf.classify(tumor, tf)
    assert mvtf.analysis.dice(labels, tumor.labels, result_id=1, truth_id=EDEMA) > 0.65
    mvtf.sampling.add_kde_group(tf, s, 2, bins=64, threshold=0.5)
    assert [g["id"] for g in tf.groups] == [1, 2]
    t = mvtf.sampling.kde_threshold_keeping(s, 0.9, bins=64)
    kept = mvtf.sampling.kde_transfer_function([s], [{"id": 1, "name": "edema"}], bins=64, threshold=t)
    assert mvtf.sampling.selection_coverage(kept, s) >= 0.9


def test_gaussian_tfs_on_fastmap(tumor, edema_samples):
    _, s = edema_samples
    g = mvtf.sampling.gmm_transfer_function(s, k=3, seed=1)
    tf = g["tf"]
    assert tf.kind == "projected" and [x["id"] for x in tf.groups] == [1, 2, 3]
    assert g["mixture"].weights.sum() == pytest.approx(1.0)
    assert g["coordinates"].shape == (len(s), 2)
    np.testing.assert_allclose(g["projection"].project(s.values), g["coordinates"], atol=1e-4)
    assert mvtf.tf.from_json(tf.to_dict()) == tf
    labels = mvtf.tf.classify(tumor, tf)
    # Every sample lies inside one of the Gaussians fitted to the samples' own projection.
    x, y, z = s.voxels.T
    assert np.mean(labels.array[z, y, x] > 0) > 0.9
    assert mvtf.sampling.selection_coverage(tf, s) == pytest.approx(np.mean(labels.array[z, y, x] > 0))


def test_refinement_groups_apply_and_export():
    grid = mvtf.Grid((12, 10, 8))
    r = mvtf.sampling.Refinement(grid)
    a = r.add_group("a", color=(1, 0, 0))
    b = r.add_group("b")
    assert (a, b) == (1, 2) and [g["name"] for g in r.groups] == ["a", "b"]
    box = np.zeros((8, 10, 12), np.uint8)
    box[2:6, 2:7, 3:9] = 1
    assert r.apply(a, box, "new") == box.sum()  # closing a box adds nothing
    other = np.zeros_like(box)
    other[4:8, 4:10, 6:12] = 1
    n_b = r.apply(b, other, "add", closing=False)
    assert n_b == np.sum((other > 0) & (box == 0))  # voxels of a are not taken
    assert r.apply(a, other, "remove") == np.sum((box > 0) & (other == 0))
    v = r.voxels
    assert not v.flags["WRITEABLE"] and set(np.unique(v)) == {0, 1, 2}
    r.set_visible(b, False)
    exported = r.export_labels()
    assert exported.present_ids() == [1] and exported.names[1] == "a"
    assert r.export_labels(visible_only=False).present_ids() == [1, 2]
    with pytest.raises(mvtf.ArgumentError):
        r.apply(9, box, "new")


def test_grow_region_and_closing():
    allowed = np.zeros((6, 6, 12), np.uint8)
    allowed[1:5, 1:5, 1:4] = 1
    allowed[1:5, 1:5, 7:11] = 1
    grown = mvtf.sampling.grow_region(allowed, [(2, 2, 2)])
    np.testing.assert_array_equal(grown[:, :, :6], allowed[:, :, :6])
    assert grown[:, :, 6:].sum() == 0
    # Closing fills a one-voxel hole of a box that keeps 2 voxels from the border (nearer
    # the border it also grows: outside counts as full when eroding).
    solid = np.zeros((9, 9, 9), np.uint8)
    solid[2:7, 2:7, 2:7] = 1
    holed = solid.copy()
    holed[4, 4, 4] = 0
    np.testing.assert_array_equal(mvtf.sampling.close_one_voxel(holed), solid)
    seeds = mvtf.sampling.slice_brush_seeds(mvtf.Grid((12, 6, 6)), "z", 3, [(2, 2)], 0)
    assert seeds.tolist() == [[2, 2, 3]]


def test_screen_tools_agree_with_the_renderer():
    cube = mvtf.Dataset({"v": np.ones((16, 16, 16), np.float32)})
    tf = mvtf.tf.TransferFunction({"mvtf_tf": 1, "kind": "1d", "bins": 16, "group": {"id": 1},
                                   "tf": {"attribute": {"name": "v"}, "points": [{"value": 0, "opacity": 1}],
                                          "widgets": []}})
    r = mvtf.render.Renderer(cube)
    r.set_tf(tf)
    cam = mvtf.render.Camera.framing(cube, 30, 20)
    seeds = mvtf.sampling.screen_seeds(r, cam, 40, 40, [(20, 20), (0.5, 0.5)])
    assert seeds.tolist() == [list(r.pick(cam, 40, 40, (20, 20))["voxel"])]
    allowed = np.zeros((16, 16, 16), np.uint8)
    allowed[:, :, :8] = 1
    polygon = np.array([[5, 5], [35, 5], [35, 35], [5, 35]], float)
    region = mvtf.sampling.screen_lasso_region(allowed, polygon, cam, 40, 40)
    np.testing.assert_array_equal(region, mvtf.render.back_project(polygon, cam, 40, 40, cube) & allowed)
