"""mvtf.store: build from a dataset, read back every level (checked against NumPy and
zarr-python), and the two-stage GMM brick query against a NumPy count."""
import numpy as np
import pytest

import mvtf


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    rng = np.random.default_rng(9)
    z, y, x = np.meshgrid(np.arange(16), np.arange(24), np.arange(32), indexing="ij")
    a = (x / 31.0 + 0.05 * rng.standard_normal(x.shape)).astype(np.float32)
    b = (z / 15.0 + 0.05 * rng.standard_normal(x.shape)).astype(np.float32)
    ds = mvtf.Dataset({"a": a, "b": b}, spacing=(1, 1, 2), name="ramps")
    out = str(tmp_path_factory.mktemp("store") / "ramps.zarr")
    report = mvtf.store.build(ds, out, chunk=8, gmm_components=2, gmm_bins=16)
    return ds, a, b, out, report


def test_build_report_and_info(built):
    ds, a, _, out, report = built
    assert report["chunks_written"] > 0 and report["source_bytes"] == 2 * a.nbytes
    s = mvtf.store.open(out)
    info = s.info
    assert info["attributes"] == ["a", "b"] and info["complete"] and info["chunk"] == (8, 8, 8)
    assert info["grid"].dims == (32, 24, 16) and info["grid"].spacing == (1.0, 1.0, 2.0)
    assert s.levels == info["levels"] >= 2 and s.has_gmm
    assert info["ranges"][0] == pytest.approx(ds.range("a"))
    assert s.bricks(0) == (4, 3, 2)


def test_levels_are_the_mean_pyramid(built):
    _, a, b, out, _ = built
    s = mvtf.store.Store(out)
    np.testing.assert_array_equal(s.read_volume("a"), a)
    level1 = b.astype(np.float64).reshape(8, 2, 12, 2, 16, 2).mean(axis=(1, 3, 5)).astype(np.float32)
    np.testing.assert_allclose(s.read_volume("b", level=1), level1, rtol=1e-6)
    np.testing.assert_array_equal(s.read_box(0, (3, 4, 5), (20, 10, 9)), a[5:9, 4:10, 3:20])
    d1 = s.read_level(1)
    assert d1.names == ["a", "b"] and d1.shape == (8, 12, 16) and d1.spacing == (2.0, 2.0, 4.0)
    lo, hi = s.brick_range("a", 0)  # conservative: covers the brick's values
    assert lo <= a[:8, :8, :8].min() and hi >= a[:8, :8, :8].max() and hi < a.max()
    g = s.gaussians(0, 0)
    assert len(g) == 2 and sum(c["weight"] for c in g) == pytest.approx(1.0, abs=1e-5)
    with pytest.raises(mvtf.ArgumentError, match="no attribute 'c'"):
        s.read_volume("c")


def test_zarr_python_reads_the_chunks(built):
    zarr = pytest.importorskip("zarr")
    _, a, _, out, _ = built
    np.testing.assert_array_equal(zarr.open(out + "/a/0", mode="r")[:], a)


def test_query_matches_a_numpy_count(built):
    _, a, b, out, _ = built
    s = mvtf.store.open(out)
    square = np.array([[0.6, 0.6], [1.2, 0.6], [1.2, 1.2], [0.6, 1.2]])  # a in (0.6, 1.2), b in (0.6, 1.2)
    r = mvtf.store.query(s, {0: [square]}, bins=32, measure_missed=True)
    expected = np.count_nonzero((a > 0.6) & (a < 1.2) & (b > 0.6) & (b < 1.2))
    assert r["matched"] + r["matched_elsewhere"] == expected
    assert r["brick_total"] == 24 and 0 < len(r["bricks"]) < 24
    assert r["voxels_scanned"] == 512 * len(r["bricks"])
    np.testing.assert_array_equal(mvtf.store.select_bricks(s, {("a", "b"): [square]}), r["bricks"])
    name, counts = r["histograms"][0]
    assert name == "a" and counts.sum() == r["matched"]
    assert [l["name"] for l in r["pcp"].layers][-1] == "query"
    everything = np.array([[-1, -1], [3, -1], [3, 3], [-1, 3]], float)
    full = mvtf.store.query(s, {0: [everything]}, measure_missed=True)
    assert full["matched"] == a.size and full["missed_fraction"] == 0


def test_build_from_file_and_errors(tmp_path, built):
    ds = built[0]
    mvtf.io.save_dataset(ds, str(tmp_path / "ds"))
    out = str(tmp_path / "f.zarr")
    mvtf.store.build(str(tmp_path / "ds" / "manifest.json"), out, chunk=8, gmm_components=0)
    s = mvtf.store.open(out)
    assert not s.has_gmm
    np.testing.assert_array_equal(s.read_volume("b"), ds["b"])
    with pytest.raises(mvtf.FormatError):
        mvtf.store.open(str(tmp_path / "ds"))
    with pytest.raises(mvtf.ArgumentError):
        mvtf.store.build(ds, str(tmp_path / "g.zarr"), codec="lzma")


def test_store_renderer_refines_to_the_in_core_frame(built):
    ds, _, _, out, _ = built
    tf = mvtf.tf.TransferFunction({"mvtf_tf": 1, "kind": "1d", "bins": 64, "group": {"id": 1},
                                   "tf": {"attribute": {"name": "a"},
                                          "points": [{"value": 0.3, "opacity": 0}, {"value": 1, "opacity": 0.6}],
                                          "widgets": []}})
    r = mvtf.store.renderer(mvtf.store.open(out), cache_bytes=1 << 22)
    r.set_tf(tf)
    cam = mvtf.render.Camera.framing(ds, 30, 20)
    image, level, frames = r.render(cam, width=48, height=48)
    assert level == 0 and frames >= 1
    # Level-0 samples of the cache equal the in-core source's bit for bit (store_source.hpp).
    np.testing.assert_array_equal(image, mvtf.render.render(ds, tf, camera=cam, width=48, height=48))
