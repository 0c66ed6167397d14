"""mvtf.learn against the peers: k-means and GMM on separated blobs (scikit-learn), KDE
against SciPy's gaussian_kde, FastMap's projection reproducing its coordinates."""
import numpy as np
import pytest

import mvtf

CENTRES = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]])


@pytest.fixture(scope="module")
def blobs():
    rng = np.random.default_rng(11)
    pts = np.vstack([c + rng.normal(scale=(0.5, 1.0), size=(300, 2)) for c in CENTRES])
    return pts


def test_kmeans_finds_the_blobs(blobs):
    # Random initial means may start two in one blob (seed 2 does, and stays in that local
    # minimum); seed 1 draws one per blob.
    r = mvtf.learn.kmeans(blobs, k=3, seed=1)
    order = [int(np.argmin(np.linalg.norm(r["centers"] - c, axis=1))) for c in CENTRES]
    assert sorted(order) == [0, 1, 2]
    np.testing.assert_allclose(r["centers"][order], CENTRES, atol=0.2)
    assert r["converged"] and r["labels"].shape == (900,)
    # Each blob's points share one label.
    assert all(len(set(r["labels"][i * 300:(i + 1) * 300])) == 1 for i in range(3))
    stuck = mvtf.learn.kmeans(blobs, k=3, seed=2)
    assert stuck["inertia"] > 10 * r["inertia"]
    fixed = mvtf.learn.kmeans(blobs, k=3, initial=blobs[[0, 300, 600]])
    np.testing.assert_allclose(fixed["centers"], r["centers"][order], atol=1e-12)
    inertia = sum(np.sum((blobs[r["labels"] == j] - r["centers"][j]) ** 2) for j in range(3))
    assert r["inertia"] == pytest.approx(inertia, rel=1e-9)


def test_gmm_matches_scikit_learn(blobs):
    mixture = pytest.importorskip("sklearn.mixture")
    g = mvtf.learn.fit_gmm(blobs, k=3, seed=1)
    ref = mixture.GaussianMixture(3, tol=1e-3, reg_covar=1e-6, random_state=0).fit(blobs)
    ours = sorted(zip(g.weights, [tuple(m) for m in g.means]), key=lambda t: t[1])
    theirs = sorted(zip(ref.weights_, [tuple(m) for m in ref.means_]), key=lambda t: t[1])
    for (w, m), (rw, rm) in zip(ours, theirs):
        assert w == pytest.approx(rw, abs=1e-3)
        np.testing.assert_allclose(m, rm, atol=1e-2)
    assert g.mean_log_likelihood == pytest.approx(ref.score(blobs), abs=1e-3)
    np.testing.assert_allclose(g.log_density(blobs[:5]), ref.score_samples(blobs[:5]), atol=1e-2)
    assert len(set(g.predict(blobs[:300]))) == 1


def test_kde_exact_matches_scipy_and_binned_is_close():
    stats = pytest.importorskip("scipy.stats")
    rng = np.random.default_rng(5)
    x = rng.normal(20, 4, 400)
    y = 0.5 * x + rng.normal(12, 3, 400)
    k = mvtf.learn.kde_2d(x, y, bins=48, exact=True)
    factor = 1.06 * len(x) ** (-1 / 5)
    ref = stats.gaussian_kde(np.vstack([x, y]), bw_method=factor)
    bx, by = np.meshgrid(np.arange(48), np.arange(48), indexing="ij")
    expected = ref(np.vstack([bx.ravel(), by.ravel()])).reshape(48, 48)
    assert k["density"].shape == (48, 48)
    np.testing.assert_allclose(k["density"], expected, atol=2e-3 * expected.max())
    np.testing.assert_allclose(k["bandwidth"], [ref.covariance[0, 0], ref.covariance[0, 1], ref.covariance[1, 1]],
                               rtol=1e-6)
    binned = mvtf.learn.kde_2d(x, y, bins=48)
    np.testing.assert_allclose(binned["density"], k["density"], atol=0.05 * expected.max())
    with pytest.raises(mvtf.ArgumentError):
        mvtf.learn.kde_2d(x, y[:-1], bins=48)


def test_fastmap_projection_reproduces_its_coordinates():
    rng = np.random.default_rng(8)
    samples = rng.random((200, 4)) * [1, 10, 100, 1000]
    r = mvtf.learn.fastmap(samples, dimensions=2, seed=3)
    proj = r["projection"]
    assert proj.type == "fastmap" and proj.input_count == 4 and proj.to_dict()["type"] == "fastmap"
    np.testing.assert_allclose(proj.project(samples.astype(np.float32)), r["coordinates"], atol=1e-4)
