#!/usr/bin/env python3
"""Reading a real CT as a DICOM series, as MetaImage and as VTK XML image data: mvtf (Python
module, in process) against the peers in Debian, same files, same machine, best of three.

The volume is the InVesalius CT head (data/real/invesalius-cranium/CT.nrrd, 256 x 256 x 108,
int16, from scripts/fetch-data). It is written once as 108 DICOM files by pydicom
(uncompressed, explicit VR little endian, RescaleIntercept -1024 style HU) and as MetaImage
by VTK (raw and zlib), and as .vti by VTK's vtkXMLImageDataWriter (appended raw, appended raw
with zlib, inline base64 with zlib). Peers: pydicom (read every file, stack the pixel arrays
in slice order: what a Python user writes), VTK's vtkDICOMImageReader, vtkMetaImageReader,
vtkXMLImageDataReader.

usage: PYTHONPATH=build/python /usr/bin/python3 bench/peers/io_formats.py [CT.nrrd]
"""
import os
import sys
import tempfile
import time

import numpy as np
import pydicom
from pydicom.dataset import Dataset, FileMetaDataset
from pydicom.uid import CTImageStorage, ExplicitVRLittleEndian
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkIOImage import vtkDICOMImageReader, vtkMetaImageReader, vtkMetaImageWriter
from vtkmodules.vtkIOXML import vtkXMLImageDataReader, vtkXMLImageDataWriter

import mvtf

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
import nrrd  # noqa: E402  (bench/nrrd.py)


def best(fn, runs=3):
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def write_series(vol, spacing, folder):
    uid = "1.2.826.0.1.3680043.8.498.77"
    for k in range(vol.shape[0]):
        meta = FileMetaDataset()
        meta.MediaStorageSOPClassUID = CTImageStorage
        meta.MediaStorageSOPInstanceUID = "%s.%d" % (uid, k + 1)
        meta.TransferSyntaxUID = ExplicitVRLittleEndian
        ds = Dataset()
        ds.file_meta = meta
        ds.is_little_endian, ds.is_implicit_VR = True, False
        ds.SOPClassUID, ds.SOPInstanceUID = CTImageStorage, meta.MediaStorageSOPInstanceUID
        ds.StudyInstanceUID, ds.SeriesInstanceUID = uid + ".0", uid
        ds.Modality, ds.InstanceNumber = "CT", k + 1
        ds.ImagePositionPatient = [0.0, 0.0, k * spacing[2]]
        ds.ImageOrientationPatient = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        ds.PixelSpacing = [spacing[1], spacing[0]]
        ds.Rows, ds.Columns = vol.shape[1], vol.shape[2]
        ds.SamplesPerPixel, ds.PhotometricInterpretation = 1, "MONOCHROME2"
        ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 16, 16, 15, 1
        ds.RescaleSlope, ds.RescaleIntercept = 1.0, 0.0
        ds.PixelData = vol[k].astype("<i2").tobytes()
        ds.save_as(os.path.join(folder, "CT%04d.dcm" % k), write_like_original=False)


def pydicom_read(folder):
    files = [pydicom.dcmread(os.path.join(folder, f)) for f in sorted(os.listdir(folder))]
    files.sort(key=lambda d: float(d.ImagePositionPatient[2]))
    return np.stack([d.pixel_array for d in files])


def vtk_read(reader_class, path, is_dir=False):
    r = reader_class()
    (r.SetDirectoryName if is_dir else r.SetFileName)(path)
    r.Update()
    return vtk_to_numpy(r.GetOutput().GetPointData().GetScalars())


def main():
    src = sys.argv[1] if len(sys.argv) > 1 else "data/real/invesalius-cranium/CT.nrrd"
    vol = np.asarray(nrrd.read_nrrd(src)).astype(np.int16)  # (z, y, x)
    spacing = (0.957031, 0.957031, 1.5)
    with tempfile.TemporaryDirectory() as tmp:
        folder = os.path.join(tmp, "dicom")
        os.makedirs(folder)
        write_series(vol, spacing, folder)
        for compress in (False, True):
            img = vtkImageData()
            img.SetDimensions(vol.shape[2], vol.shape[1], vol.shape[0])
            img.SetSpacing(*spacing)
            img.GetPointData().SetScalars(numpy_to_vtk(vol.ravel(), deep=True))
            w = vtkMetaImageWriter()
            w.SetFileName(os.path.join(tmp, "ct_z.mha" if compress else "ct.mha"))
            w.SetCompression(compress)
            w.SetInputData(img)
            w.Write()
        for name, mode, compress in (("ct.vti", "Appended", False), ("ct_z.vti", "Appended", True),
                                     ("ct_b64z.vti", "Binary", True)):
            w = vtkXMLImageDataWriter()
            w.SetFileName(os.path.join(tmp, name))
            w.SetInputData(img)
            getattr(w, "SetDataModeTo" + mode)()
            w.SetEncodeAppendedData(False)
            w.SetCompressorTypeToZLib() if compress else w.SetCompressorTypeToNone()
            w.Write()

        mb = vol.nbytes / 1e6
        rows = []
        t_m, (v, _) = best(lambda: mvtf.io.read_dicom(folder))
        assert np.array_equal(v.array, vol)
        t_p, a = best(lambda: pydicom_read(folder))
        assert np.array_equal(a, vol)
        t_v, a = best(lambda: vtk_read(vtkDICOMImageReader, folder, True))
        rows.append(("DICOM series, 108 files", t_m, [("pydicom + numpy.stack", t_p), ("vtkDICOMImageReader", t_v)]))
        for name, label, ours, peer in (
                ("ct.mha", "MetaImage raw", mvtf.io.read_metaimage, vtkMetaImageReader),
                ("ct_z.mha", "MetaImage zlib", mvtf.io.read_metaimage, vtkMetaImageReader),
                ("ct.vti", "VTK .vti appended raw", mvtf.io.read_vti, vtkXMLImageDataReader),
                ("ct_z.vti", "VTK .vti appended zlib", mvtf.io.read_vti, vtkXMLImageDataReader),
                ("ct_b64z.vti", "VTK .vti base64 zlib", mvtf.io.read_vti, vtkXMLImageDataReader)):
            path = os.path.join(tmp, name)
            t_m, v = best(lambda: ours(path))
            assert np.array_equal(v.array, vol)
            t_v, a = best(lambda: vtk_read(peer, path))
            assert np.array_equal(a, vol.ravel())
            rows.append((label, t_m, [(peer.__name__, t_v)]))
        print("| file | mvtf | peer | peer time | ratio |")
        print("|---|---|---|---|---|")
        for label, t_m, peers in rows:
            for peer, t in peers:
                print("| %s (%.1f MB) | %.0f ms | %s | %.0f ms | %.2f |" % (label, mb, 1e3 * t_m, peer, 1e3 * t, t / t_m))


if __name__ == "__main__":
    main()
