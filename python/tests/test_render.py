"""mvtf.render: frames as RGBA arrays, determinism, picking, back-projection against the
screen-lasso refinement, colour maps."""
import numpy as np
import pytest

import mvtf

OPAQUE = {"mvtf_tf": 1, "kind": "1d", "name": "all", "bins": 256,
          "group": {"id": 1, "name": "all", "color": [1, 0, 0]},
          "tf": {"attribute": {"name": "v"}, "points": [{"value": 0, "color": [1, 0, 0], "opacity": 1}],
                 "widgets": []}}
NOTHING = {**OPAQUE, "tf": {**OPAQUE["tf"], "points": [{"value": 0, "color": [1, 0, 0], "opacity": 0}]}}


@pytest.fixture(scope="module")
def cube():
    return mvtf.Dataset({"v": np.ones((16, 16, 16), np.float32)}, spacing=(1, 1, 1))


def test_invisible_tf_gives_the_background(cube):
    img = mvtf.render.render(cube, mvtf.tf.TransferFunction(NOTHING), width=32, height=24,
                             background=(0.2, 0.4, 0.6, 1))
    assert img.shape == (24, 32, 4) and img.dtype == np.uint8
    np.testing.assert_array_equal(img.reshape(-1, 4), np.tile([51, 102, 153, 255], (32 * 24, 1)))


def test_opaque_tf_shows_its_colour_at_the_centre(cube):
    img = mvtf.render.render(cube, mvtf.tf.TransferFunction(OPAQUE), width=32, height=32, shading="none")
    assert tuple(img[16, 16]) == (255, 0, 0, 255)
    assert tuple(img[0, 0]) == (0, 0, 0, 255)  # the corner ray misses the framed cube


def test_renderer_is_deterministic_and_matches_render(cube):
    cam = mvtf.render.Camera.framing(cube, 40, 25)
    r = mvtf.render.Renderer(cube)
    r.set_tf(mvtf.tf.TransferFunction(OPAQUE))
    a = r.render(cam, width=40, height=30)
    b = mvtf.render.render(cube, mvtf.tf.TransferFunction(OPAQUE), camera=cam, width=40, height=30)
    np.testing.assert_array_equal(a, b)
    assert r.voxel_rgba((3, 3, 3)) == (1.0, 0.0, 0.0, 1.0)
    hit = r.pick(cam, 40, 30, (20, 15))
    assert hit is not None and all(0 <= c < 16 for c in hit["voxel"]) and hit["opacity"] == 1.0
    assert r.pick(cam, 40, 30, (0.5, 0.5)) is None


def test_tags_layer_uses_the_label_colour(cube):
    tags = mvtf.Labels(np.ones((16, 16, 16), np.uint16), names={1: mvtf.LabelInfo(1, "x", (0, 255, 0))})
    img = mvtf.render.render(cube, tags=tags, width=32, height=32, shading="none")
    assert tuple(img[16, 16]) == (0, 255, 0, 255)


def test_back_projection_agrees_with_screen_lasso_refinement(cube):
    cam = mvtf.render.Camera.framing(cube, 30, 20)
    polygon = np.array([[8, 8], [40, 10], [36, 40], [10, 30]], float)
    mask = mvtf.render.back_project(polygon, cam, 48, 48, cube)
    assert mask.shape == cube.shape and 0 < mask.sum() < mask.size
    labels = mvtf.Labels(np.ones(cube.shape, np.uint16))
    vp, viewport = cam.screen_projection(48, 48)
    mvtf.guideme.refine_with_screen_lasso(labels, 1, vp, polygon, mode="keep", viewport=viewport)
    np.testing.assert_array_equal(labels.array, mask)


def test_camera_matrices_map_the_target_to_the_screen_centre(cube):
    cam = mvtf.render.Camera.framing(cube, 10, 5)
    clip = cam.view_projection(1.0) @ np.array([*cam.target, 1.0])
    np.testing.assert_allclose(clip[:2] / clip[3], [0, 0], atol=1e-12)
    np.testing.assert_allclose(cam.view_projection(1.5), cam.projection(1.5) @ cam.view(), atol=1e-12)


def test_cancelled_render_raises(cube):
    token = mvtf.CancelToken()
    token.cancel()
    with pytest.raises(mvtf.Cancelled):
        mvtf.render.render(cube, mvtf.tf.TransferFunction(OPAQUE), width=64, height=64, cancel=token)


def test_bad_settings_raise(cube):
    with pytest.raises(mvtf.ArgumentError):
        mvtf.render.render(cube, mvtf.tf.TransferFunction(OPAQUE), shading="toon")
    with pytest.raises(mvtf.ArgumentError):
        mvtf.render.render(cube, mvtf.tf.TransferFunction(OPAQUE), width=0)


def test_colorize_window_ends_and_overlay():
    s = np.array([[0.0, 0.5, 1.0]], np.float32)
    g = mvtf.render.colorize(s, (0, 1))
    assert g.shape == (1, 3, 3) and tuple(g[0, 0]) == (0, 0, 0) and tuple(g[0, 2]) == (255, 255, 255)
    table = mvtf.Labels(np.zeros((1, 1, 3), np.uint16), names={1: mvtf.LabelInfo(1, "r", (255, 0, 0))})
    o = mvtf.render.overlay_labels(g, np.array([[0, 1, 0]], np.uint16), table, opacity=1.0)
    assert tuple(o[0, 1]) == (255, 0, 0) and tuple(o[0, 0]) == (0, 0, 0)
    assert "viridis" in mvtf.render.colormaps()


def test_context_tf_is_a_gray_ramp_for_unsigned_data(cube):
    ds = mvtf.Dataset({"v": np.linspace(0, 1, 4 * 4 * 4, dtype=np.float32).reshape(4, 4, 4)})
    tf = mvtf.render.context_tf(ds, "v", opacity=0.5)
    assert tf.kind == "1d" and tf.attributes == ["v"] and tf.groups[0]["name"] == "v"
    rgba = mvtf.tf.classify(ds, tf, rgba=True)[1]
    alpha = rgba[..., 3].ravel()
    assert alpha[0] == 0 and alpha[-1] in (127, 128) and np.all(np.diff(alpha.astype(int)) >= 0)
