"""Every reader and writer of mvtf.io, round trips through files, and the errors bad files raise."""
import json

import numpy as np
import pytest

import mvtf


@pytest.fixture
def vol():
    a = (np.arange(5 * 6 * 7) * 3 % 251).astype(np.int16).reshape(5, 6, 7)
    return mvtf.Volume(a, spacing=(0.5, 0.75, 2), origin=(10, -4, 1)), a


@pytest.mark.parametrize("name,options", [("v.nrrd", {}), ("v.nrrd", {"gzip": False}), ("v.nhdr", {"detached": True})])
def test_nrrd_round_trip(tmp_path, vol, name, options):
    v, a = vol
    path = str(tmp_path / name)
    mvtf.io.write_nrrd(path, v, key_values={"note": "hi"}, **options)
    back, space, kv = mvtf.io.read_nrrd(path)
    np.testing.assert_array_equal(back.array, a)
    assert back.dtype == "int16" and back.spacing == (0.5, 0.75, 2.0) and back.origin == (10.0, -4.0, 1.0)
    assert space == "" and kv["note"] == "hi"  # the grid names no patient frame, so the file names none
    np.testing.assert_array_equal(mvtf.io.read_volume(path).array, a)


@pytest.mark.parametrize("name", ["v.nii", "v.nii.gz"])
def test_nifti_round_trip(tmp_path, vol, name):
    v, a = vol
    path = str(tmp_path / name)
    mvtf.io.write_nifti(path, v)
    back = mvtf.io.read_nifti(path)
    np.testing.assert_array_equal(back.array, a)
    assert back.spacing == (0.5, 0.75, 2.0)


@pytest.mark.parametrize("name,compress", [("v.mha", True), ("v.mha", False), ("v.mhd", True)])
def test_metaimage_round_trip(tmp_path, vol, name, compress):
    v, a = vol
    path = str(tmp_path / name)
    mvtf.io.write_metaimage(path, v, compress=compress)
    back = mvtf.io.read_metaimage(path)
    np.testing.assert_array_equal(back.array, a)
    assert back.dtype == "int16" and back.spacing == (0.5, 0.75, 2.0) and back.origin == (10.0, -4.0, 1.0)
    np.testing.assert_array_equal(mvtf.io.read_volume(path).array, a)


@pytest.mark.parametrize("compress", [True, False])
def test_vti_round_trip_and_vtk_reads_it(tmp_path, vol, compress):
    v, a = vol
    path = str(tmp_path / "v.vti")
    mvtf.io.write_vti(path, v, compress=compress)
    arrays = mvtf.io.vti_arrays(path)
    assert [d["dtype"] for d in arrays] == ["int16"] and not arrays[0]["cell_data"]
    back = mvtf.io.read_vti(path, arrays[0]["name"])
    np.testing.assert_array_equal(back.array, a)
    assert back.spacing == (0.5, 0.75, 2.0) and back.origin == (10.0, -4.0, 1.0)
    vtk_xml = pytest.importorskip("vtkmodules.vtkIOXML")
    from vtkmodules.util.numpy_support import vtk_to_numpy
    r = vtk_xml.vtkXMLImageDataReader()
    r.SetFileName(path)
    r.Update()
    image = r.GetOutput()
    nx, ny, nz = image.GetDimensions()
    seen = vtk_to_numpy(image.GetPointData().GetArray(0)).reshape(nz, ny, nx)
    np.testing.assert_array_equal(seen, a)
    # The same image through VTK's legacy writer, read back by mvtf. (vtkDataWriter leaves the
    # process in the C locale, so files are read with an explicit encoding in these tests.)
    vtk_legacy = pytest.importorskip("vtkmodules.vtkIOLegacy")
    w = vtk_legacy.vtkStructuredPointsWriter()
    w.SetFileName(str(tmp_path / "v.vtk"))
    w.SetInputData(image)
    w.SetFileTypeToBinary()
    w.Write()
    np.testing.assert_array_equal(mvtf.io.read_vtk_legacy(str(tmp_path / "v.vtk")).array, a)


def test_write_volume_by_extension(tmp_path, vol):
    v, a = vol
    for name in ["w.nrrd", "w.nii.gz", "w.mha", "w.mhd", "w.vti", "w.raw"]:
        path = str(tmp_path / name)
        mvtf.io.write_volume(path, v)
        np.testing.assert_array_equal(mvtf.io.read_volume(path).array, a)
    with pytest.raises(mvtf.ArgumentError, match="unknown output format"):
        mvtf.io.write_volume(str(tmp_path / "w.tif"), v)


def test_dicom_series_written_by_pydicom(tmp_path):
    pytest.importorskip("pydicom")
    import json
    import os
    import subprocess
    import sys
    script = os.path.join(os.path.dirname(__file__), "..", "..", "tests", "interop", "write_dicom_series.py")
    expected = json.loads(subprocess.check_output([sys.executable, script, str(tmp_path), "two"]))
    series = mvtf.io.list_dicom_series(str(tmp_path))
    assert [s["modality"] for s in series] == ["CT", "MR"] and len(series[0]["files"]) == 4
    with pytest.raises(mvtf.ArgumentError, match="holds 2 series"):
        mvtf.io.read_dicom(str(tmp_path))
    v, info = mvtf.io.read_dicom(str(tmp_path), series=expected["uid"])
    assert info["modality"] == "CT" and v.grid.shape == (4, 5, 7) and v.spacing == (0.6, 0.8, 2.5)
    np.testing.assert_array_equal(v.array.ravel(), expected["values"])


def test_nifti_matches_nibabel(tmp_path, vol):
    nib = pytest.importorskip("nibabel")
    v, a = vol
    path = str(tmp_path / "v.nii.gz")
    mvtf.io.write_nifti(path, v)
    img = nib.load(path)
    # nibabel indexes (x, y, z): the transpose of our (z, y, x) view.
    np.testing.assert_array_equal(np.asarray(img.dataobj), a.T)


@pytest.mark.parametrize("big_endian", [False, True])
def test_raw_round_trip(tmp_path, vol, big_endian):
    v, a = vol
    path = str(tmp_path / "v.raw")
    mvtf.io.write_raw(path, v, big_endian=big_endian)
    sidecar = json.loads((tmp_path / "v.raw.json").read_text(encoding="utf-8"))
    assert sidecar["dims"] == [7, 6, 5] and sidecar["endian"] == ("big" if big_endian else "little")
    np.testing.assert_array_equal(mvtf.io.read_raw(path).array, a)
    raw = np.fromfile(path, dtype=">i2" if big_endian else "<i2").reshape(5, 6, 7)
    np.testing.assert_array_equal(raw, a)


def test_multicomponent_volume_round_trip(tmp_path):
    a = np.random.default_rng(1).random((4, 5, 6, 3), dtype=np.float32)
    v = mvtf.Volume(a, component_names=["p", "q", "r"])
    path = str(tmp_path / "m.nrrd")
    mvtf.io.write_nrrd(path, v)
    back = mvtf.io.read_volume(path)
    assert back.components == 3 and back.component_names == ["p", "q", "r"]
    np.testing.assert_array_equal(back.array, a)
    ds = mvtf.io.open_dataset(path)
    assert ds.names == ["p", "q", "r"]
    np.testing.assert_array_equal(ds["q"], a[..., 1])


def test_dataset_save_open_round_trip(tmp_path, shells):
    out = tmp_path / "shells"
    mvtf.io.save_dataset(shells, str(out))
    manifest = json.loads((out / "manifest.json").read_text(encoding="utf-8"))
    assert manifest["mvtf_dataset"] == 1
    back = mvtf.io.open_dataset(str(out / "manifest.json"))
    assert back.names == shells.names and back.shape == shells.shape and back.name == shells.name
    np.testing.assert_array_equal(back["value"], shells["value"])
    np.testing.assert_array_equal(back.labels.array, shells.labels.array)
    assert back.labels.names == shells.labels.names


@pytest.mark.parametrize("name", ["l.nrrd", "l.nii.gz", "l.mha"])
def test_labels_round_trip(tmp_path, shells, name):
    path = str(tmp_path / name)
    mvtf.io.write_labels(path, shells.labels)
    back = mvtf.io.read_labels(path)
    np.testing.assert_array_equal(back.array, shells.labels.array)
    assert back.names[5] == "larger sphere"


def test_netcdf_read_matches_scipy_writer(tmp_path):
    netcdf = pytest.importorskip("scipy.io").netcdf_file
    path = str(tmp_path / "t.nc")
    temp = np.arange(3 * 4 * 5, dtype=np.float32).reshape(3, 4, 5)
    with netcdf(path, "w") as f:
        f.createDimension("depth", 3)
        f.createDimension("lat", 4)
        f.createDimension("lon", 5)
        for name, n, step in (("depth", 3, 10.0), ("lat", 4, 1.0), ("lon", 5, 2.0)):
            c = f.createVariable(name, "f4", (name,))
            c[:] = np.arange(n) * step
        t = f.createVariable("TEMP", "f4", ("depth", "lat", "lon"))
        t[:] = temp
        s = f.createVariable("SALT", "f4", ("depth", "lat", "lon"))
        s[:] = temp * 2
    infos = mvtf.io.list_netcdf_volumes(path)
    assert [i["name"] for i in infos] == ["TEMP", "SALT"] and infos[0]["dims"] == (5, 4, 3)
    v = mvtf.io.read_netcdf(path, "TEMP")
    np.testing.assert_array_equal(v.array, temp)
    assert v.spacing == (2.0, 1.0, 10.0)
    both = mvtf.io.read_netcdf(path)
    assert both.components == 2 and both.component_names == ["TEMP", "SALT"]
    np.testing.assert_array_equal(both.array[..., 1], temp * 2)
    info = mvtf.io.read_netcdf_volume(path, "SALT")
    assert info["missing_count"] == 0 and info["axes"][2]["values"] == [0.0, 10.0, 20.0]


def test_segy_read_matches_segyio_writer(tmp_path):
    segyio = pytest.importorskip("segyio")
    path = str(tmp_path / "c.sgy")
    ni, nx, ns = 4, 3, 20
    cube = np.random.default_rng(2).standard_normal((ni, nx, ns)).astype(np.float32)
    spec = segyio.spec()
    spec.ilines, spec.xlines, spec.samples = list(range(10, 10 + ni)), list(range(100, 100 + nx)), list(range(ns))
    spec.sorting, spec.format = 2, 1
    with segyio.create(path, spec) as f:
        tr = 0
        for i, il in enumerate(spec.ilines):
            for j, xl in enumerate(spec.xlines):
                f.header[tr] = {segyio.su.iline: il, segyio.su.xline: xl, segyio.su.dt: 4000}
                f.trace[tr] = cube[i, j]
                tr += 1
        f.bin.update(hns=ns, hdt=4000)
    c = mvtf.io.read_segy(path)
    assert c["inlines"] == spec.ilines and c["crosslines"] == spec.xlines and c["sample_interval_ms"] == 4.0
    # x = inline, y = crossline, z = time: the (z, y, x) view is the cube transposed.
    np.testing.assert_allclose(c["volume"].array, cube.transpose(2, 1, 0), rtol=1e-6)


def test_png_and_jpeg(tmp_path):
    rgb = np.zeros((6, 8, 3), np.uint8)
    rgb[..., 0] = np.arange(8) * 30
    rgb[2, 3] = (1, 2, 3)
    path = str(tmp_path / "i.png")
    mvtf.io.write_png(path, rgb)
    np.testing.assert_array_equal(mvtf.io.read_png(path), rgb)
    gray = np.arange(48, dtype=np.uint8).reshape(6, 8)
    assert mvtf.io.encode_png(gray)[:8] == b"\x89PNG\r\n\x1a\n"
    jpeg = mvtf.io.encode_jpeg(np.full((16, 16, 3), 128, np.uint8), quality=95)
    decoded = mvtf.io.decode_jpeg(jpeg)
    assert decoded.shape == (16, 16, 3) and abs(int(decoded.mean()) - 128) <= 1


def test_missing_file_raises_ioerror_naming_it(tmp_path):
    path = str(tmp_path / "absent.nrrd")
    with pytest.raises(mvtf.IoError) as e:
        mvtf.io.read_volume(path)
    assert isinstance(e.value, OSError) and e.value.file == path and str(e.value).startswith(path + ": ")


def test_bad_file_raises_formaterror_naming_field(tmp_path):
    path = tmp_path / "bad.nrrd"
    path.write_bytes(b"NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2\nencoding: raw\n\n")
    with pytest.raises(mvtf.FormatError) as e:
        mvtf.io.read_volume(str(path))
    assert e.value.file == str(path) and e.value.field and e.value.message in str(e.value)


def test_bad_png_input_raises_argumenterror():
    with pytest.raises(mvtf.ArgumentError, match="uint8 pixels"):
        mvtf.io.encode_png(np.zeros((2, 2, 2), np.uint8))
