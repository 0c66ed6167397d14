#!/usr/bin/env python3
"""Writes a small DICOM CT series with pydicom (an independent writer) into DIR and prints,
as JSON, the volume a reader must make of it: dims, spacing, origin, direction columns and
the stored values (x fastest, slices ordered by position), slope, intercept, series UID.

The series is oblique (rows along (cos 30, sin 30, 0), columns along z), 7 x 5 pixels with
PixelSpacing 0.8 (between rows) x 0.6 (between columns), 4 slices 2.5 mm apart. File names
and InstanceNumbers are shuffled against the slice order, one file is explicit-VR big
endian, the others implicit-VR little endian.

usage: write_dicom_series.py DIR CASE
  CASE  plain    the series above
        two      plus a second series (an MR of 2 slices) in the same folder
        gap      the third slice left out (uneven spacing)
        echoes   two files at the same position
        rescale  each slice its own RescaleSlope
        bits12   BitsStored 12 (signed), the 4 bits above holding overlay garbage
        sizes    the last file one row short
"""
import json
import os
import sys

import numpy as np
from pydicom.dataset import Dataset, FileMetaDataset
from pydicom.uid import CTImageStorage, ExplicitVRBigEndian, ImplicitVRLittleEndian, MRImageStorage

ROWS, COLS, SLICES, STEP = 5, 7, 4, 2.5
ROW_COS = [0.8660254037844387, 0.5, 0.0]
COL_COS = [0.0, 0.0, 1.0]
NORMAL = list(np.cross(ROW_COS, COL_COS))
ORIGIN = [-100.0, 20.0, 35.5]


def slice_file(path, series_uid, sop_class, modality, k, instance, pixels, slope, intercept, big_endian, stored=16):
    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = sop_class
    meta.MediaStorageSOPInstanceUID = "%s.%d" % (series_uid, 100 + k)
    meta.TransferSyntaxUID = ExplicitVRBigEndian if big_endian else ImplicitVRLittleEndian
    ds = Dataset()
    ds.file_meta = meta
    ds.is_little_endian = not big_endian
    ds.is_implicit_VR = not big_endian
    ds.SOPClassUID = sop_class
    ds.SOPInstanceUID = meta.MediaStorageSOPInstanceUID
    ds.StudyInstanceUID = "1.2.826.0.1.3680043.8.498.1"
    ds.SeriesInstanceUID = series_uid
    ds.Modality = modality
    ds.SeriesDescription = "phantom " + modality
    ds.PatientName = "Phantom^Test"
    ds.InstanceNumber = instance
    ds.ImagePositionPatient = [ORIGIN[a] + k * STEP * NORMAL[a] for a in range(3)]
    ds.ImageOrientationPatient = ROW_COS + COL_COS
    ds.PixelSpacing = [0.8, 0.6]
    ds.SliceThickness = STEP
    ds.Rows, ds.Columns = pixels.shape
    ds.SamplesPerPixel = 1
    ds.PhotometricInterpretation = "MONOCHROME2"
    ds.BitsAllocated, ds.BitsStored, ds.HighBit = 16, stored, stored - 1
    ds.PixelRepresentation = 1
    ds.RescaleSlope, ds.RescaleIntercept = slope, intercept
    raw = pixels.astype(np.int16)
    if stored < 16:  # two's complement in the low bits, garbage (0b1010...) above them
        raw = ((raw.astype(np.int32) & ((1 << stored) - 1)) | (0xA000 & ~((1 << stored) - 1) & 0xFFFF)).astype(np.uint16)
    ds.PixelData = raw.astype(">u2" if big_endian else "<u2").tobytes()
    ds.save_as(path, write_like_original=False)


def main():
    out, case = sys.argv[1], sys.argv[2]
    uid = "1.2.826.0.1.3680043.8.498.10"
    order = [2, 0, 3, 1]  # file k holds slice order[k]: names and instance numbers shuffled
    volume = (np.arange(SLICES * ROWS * COLS).reshape(SLICES, ROWS, COLS) * 37 % 2000 - 900).astype(np.int16)
    slices = list(range(SLICES))
    if case == "gap":
        slices.remove(2)
    for k, s in enumerate(order):
        if s not in slices:
            continue
        slope = 1.0 + 0.5 * s if case == "rescale" else 1.0
        pixels = volume[s][:-1] if case == "sizes" and k == len(order) - 1 else volume[s]
        slice_file(os.path.join(out, "IM%04d" % k), uid, CTImageStorage, "CT", s, 10 + order.index(s), pixels, slope,
                   -1024.0, big_endian=(k == 1), stored=12 if case == "bits12" else 16)
    if case == "echoes":
        slice_file(os.path.join(out, "IM9999"), uid, CTImageStorage, "CT", 1, 99, volume[1], 1.0, -1024.0, False)
    if case == "two":
        for s in range(2):
            slice_file(os.path.join(out, "MR%04d" % s), uid + ".2", MRImageStorage, "MR", s, s + 1, volume[s], 1.0, 0.0,
                       False)
    print(json.dumps({
        "uid": uid,
        "dims": [COLS, ROWS, len(slices)],
        "spacing": [0.6, 0.8, STEP],
        "origin": ORIGIN,
        "direction": [ROW_COS, COL_COS, NORMAL],  # columns of the grid's direction matrix
        "values": volume[slices].flatten().tolist(),
        "slopes": [1.0 + 0.5 * s if case == "rescale" else 1.0 for s in slices],
        "intercept": -1024.0,
    }))


if __name__ == "__main__":
    main()
