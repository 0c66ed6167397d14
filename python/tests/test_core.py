"""NumPy <-> library memory: round trips, zero-copy views, ownership, errors, progress and
cancellation."""
import gc
import threading

import numpy as np
import pytest

import mvtf


def test_dataset_round_trip_keeps_values_shape_and_grid():
    a = np.arange(4 * 5 * 6, dtype=np.float32).reshape(4, 5, 6)  # (z, y, x)
    ds = mvtf.Dataset({"v": a}, spacing=(0.5, 1, 2), origin=(1, 2, 3), name="ramp")
    assert ds.shape == (4, 5, 6)
    assert ds.grid.dims == (6, 5, 4)
    assert ds.spacing == (0.5, 1.0, 2.0) and ds.origin == (1.0, 2.0, 3.0)
    assert ds.names == ["v"] and ds.context == "v" and len(ds) == 1 and "v" in ds
    np.testing.assert_array_equal(ds["v"], a)
    assert ds.range("v") == (0.0, 119.0)
    # x is the fastest axis: voxel (x=1, y=0, z=0) is the second value in memory.
    assert ds["v"][0, 0, 1] == 1 and ds["v"][1, 0, 0] == 30


def test_attribute_view_is_zero_copy_and_writable():
    ds = mvtf.Dataset({"v": np.zeros((3, 4, 5), np.float32)})
    view = ds["v"]
    assert view.flags["C_CONTIGUOUS"] and view.flags["WRITEABLE"] and not view.flags["OWNDATA"]
    view[2, 3, 4] = 7.5
    again = ds["v"]
    assert again[2, 3, 4] == 7.5
    assert np.shares_memory(view, again)
    # The library sees the write too: a copy made by the library holds it.
    assert ds.to_volume("v").array[2, 3, 4] == 7.5
    # Ranges are recomputed on request.
    assert ds.range("v") == (0.0, 0.0)
    ds.refresh_ranges()
    assert ds.range("v") == (0.0, 7.5)


def test_input_array_is_copied_once_into_library_memory():
    a = np.ones((3, 4, 5), np.float64)
    ds = mvtf.Dataset({"v": a})
    a[0, 0, 0] = 5  # the dataset owns its own float32 copy
    assert ds["v"][0, 0, 0] == 1 and ds["v"].dtype == np.float32
    assert not np.shares_memory(a, ds["v"])


def test_view_outlives_dataset_and_removed_attribute():
    ds = mvtf.Dataset({"v": np.full((3, 3, 3), 2, np.float32), "w": np.zeros((3, 3, 3), np.float32)})
    view = ds["v"]
    del ds["v"]
    assert ds.names == ["w"] and ds.context == "w"
    del ds
    gc.collect()
    assert view.sum() == 54  # the capsule kept the attribute alive


def test_setitem_replaces_and_add_rejects_other_shapes():
    ds = mvtf.Dataset({"v": np.zeros((3, 4, 5), np.float32)})
    ds["v"] = np.ones((3, 4, 5))
    assert ds["v"].sum() == 60
    ds.add("w", np.zeros((3, 4, 5), np.int16))
    with pytest.raises(mvtf.ArgumentError) as e:
        ds.add("x", np.zeros((3, 4, 6), np.float32))
    assert "differs from the dataset grid 5x4x3" in str(e.value)
    with pytest.raises(mvtf.ArgumentError, match="attribute 'w' already exists"):
        ds.add("w", np.zeros((3, 4, 5), np.float32))


def test_unknown_attribute_raises_with_library_message():
    ds = mvtf.Dataset({"a": np.zeros((2, 2, 2), np.float32), "b": np.zeros((2, 2, 2), np.float32)})
    with pytest.raises(mvtf.ArgumentError) as e:
        ds["nope"]
    assert "nope" in str(e.value) and "a, b" in str(e.value)
    assert isinstance(e.value, mvtf.Error) and isinstance(e.value, ValueError)
    # str() is the library's "field: message" rendering; the parts are attributes.
    assert e.value.field == "attribute" and e.value.file == ""
    assert str(e.value) == "attribute: " + e.value.message == "attribute: no attribute 'nope' (have: a, b)"


@pytest.mark.parametrize("dtype", [np.uint8, np.int8, np.uint16, np.int16, np.uint32, np.int32, np.uint64, np.int64,
                                   np.float32, np.float64])
def test_volume_keeps_dtype_and_aliases_its_array(dtype):
    a = (np.arange(2 * 3 * 4) % 100).astype(dtype).reshape(2, 3, 4)
    v = mvtf.Volume(a, spacing=(1, 2, 3))
    assert v.dtype == np.dtype(dtype).name and v.components == 1
    np.testing.assert_array_equal(v.array, a)
    v.array[1, 2, 3] = 9
    assert v.array[1, 2, 3] == 9 and np.shares_memory(v.array, v.array)
    np.testing.assert_array_equal(v.to_float(), v.array.astype(np.float32))


def test_volume_components_are_the_last_axis():
    a = np.arange(2 * 3 * 4 * 2, dtype=np.float32).reshape(2, 3, 4, 2)
    v = mvtf.Volume(a, component_names=["p", "q"])
    assert v.components == 2 and v.array.shape == (2, 3, 4, 2)
    np.testing.assert_array_equal(v.to_float(1), a[..., 1])
    with pytest.raises(mvtf.ArgumentError, match="component 2 out of range"):
        v.to_float(2)


def test_big_endian_input_is_converted():
    a = np.arange(8, dtype=">i2").reshape(2, 2, 2)
    np.testing.assert_array_equal(mvtf.Volume(a).array, np.arange(8).reshape(2, 2, 2))


def test_labels_zero_copy_and_table():
    a = np.zeros((3, 4, 5), np.int32)
    a[1, 2, 3] = 4
    labels = mvtf.Labels(a, names={4: "core", 2: mvtf.LabelInfo(2, "rim", (1, 2, 3))})
    assert labels.array.dtype == np.uint16 and labels.present_ids() == [4]
    assert labels.names == {2: "rim", 4: "core"}
    labels.array[0, 0, 0] = 2
    assert labels.present_ids() == [2, 4]
    assert [(i.id, i.name, tuple(i.color)) for i in labels.infos][0] == (2, "rim", (1, 2, 3))
    with pytest.raises(mvtf.ArgumentError, match="label id 70000"):
        labels.set_info(70000, "x")


def test_dataset_labels_must_match_grid(shells):
    assert shells.labels.array.shape == shells.shape
    with pytest.raises(mvtf.ArgumentError, match="does not match the dataset grid"):
        shells.labels = mvtf.Labels(np.zeros((2, 2, 2), np.uint16))


def test_grid_world_and_equality():
    g = mvtf.Grid((4, 5, 6), spacing=(2, 2, 2), origin=(1, 0, 0))
    assert g.shape == (6, 5, 4) and g.voxel_count == 120
    assert g.world((1, 1, 1)) == (3.0, 2.0, 2.0)
    assert g == mvtf.Grid((4, 5, 6), spacing=(2, 2, 2), origin=(1, 0, 0))


def test_progress_callback_sees_fractions_in_order():
    seen = []
    mvtf.synth.make_dataset("shells", size=24, progress=lambda stage, f: seen.append((stage, f)))
    assert seen and all(isinstance(s, str) and s for s, _ in seen)
    for stage in {s for s, _ in seen}:
        fractions = [f for s, f in seen if s == stage]
        assert fractions == sorted(fractions) and fractions[-1] == 1.0, stage


def test_cancel_from_callback_raises_cancelled():
    token = mvtf.CancelToken()
    calls = []

    def cb(stage, f):
        calls.append(f)
        if f > 0:
            token.cancel()

    with pytest.raises(mvtf.Cancelled, match="cancelled"):
        mvtf.synth.make_dataset("shells", size=48, progress=cb, cancel=token)
    assert token.cancelled and calls[-1] > 0 and calls[-1] < 1


def test_callback_exception_propagates_unchanged():
    def cb(stage, f):
        raise KeyError("stop here")

    with pytest.raises(KeyError, match="stop here"):
        mvtf.synth.make_dataset("shells", size=24, progress=cb)


def test_cancel_from_another_thread_while_gil_is_released():
    token = mvtf.CancelToken()
    started = threading.Event()
    ticks = []

    def watcher():
        started.wait()
        token.cancel()

    def cb(stage, f):
        ticks.append(threading.get_ident())
        started.set()

    t = threading.Thread(target=watcher)
    t.start()
    with pytest.raises(mvtf.Cancelled):
        mvtf.synth.make_dataset("tumor", progress=cb, cancel=token)
    t.join()
    # Callbacks run on the calling thread only.
    assert set(ticks) == {threading.get_ident()}


def test_gil_is_released_during_long_calls():
    # A Python thread keeps counting while the library works; with the GIL held it could
    # only run inside the progress callbacks.
    count = [0]
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            count[0] += 1

    t = threading.Thread(target=spin)
    t.start()
    try:
        before = count[0]
        mvtf.synth.make_dataset("tumor", size=(96, 128, 96))
        during = count[0] - before
    finally:
        stop.set()
        t.join()
    assert during > 1000


def test_submodules_import_by_name():
    import importlib

    for name in ("io", "synth", "attributes", "analysis", "tf", "guideme", "render", "learn", "sampling", "store"):
        assert importlib.import_module("mvtf." + name) is getattr(mvtf, name)


def test_nested_lists_convert_and_non_numbers_raise():
    ds = mvtf.Dataset({"v": [[[1, 2], [3, 4]]]})
    assert ds.shape == (1, 2, 2) and ds["v"][0, 1, 0] == 3
    with pytest.raises(mvtf.ArgumentError, match="expected an array of numbers"):
        mvtf.Dataset({"v": "abc"})
    with pytest.raises(mvtf.ArgumentError, match="expected a \\(z, y, x\\) array"):
        mvtf.Dataset({"v": np.zeros((2, 2))})
