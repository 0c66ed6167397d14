#!/usr/bin/env python3
"""VTK's own image data files, for mvtf's .vti reader and writer and its legacy .vtk reader
to be checked against.

  vtk_vti.py write DIR          writes, with vtkXMLImageDataWriter, one file per case in
                                CASES into DIR and prints as JSON what each holds
  vtk_vti.py write-legacy DIR   the same with vtkStructuredPointsWriter (LEGACY_CASES)
  vtk_vti.py write-parallel DIR writes p.pvti and its three pieces with vtkXMLPImageDataWriter
                                (a wavelet source, streamed in pieces) and prints what
                                vtkXMLPImageDataReader reads back from them
  vtk_vti.py read FILE          reads FILE with vtkXMLImageDataReader and prints the same

What is printed per file: dims, spacing, origin (the world position of the first point),
direction (row-major), and each point-data array (cell data when there is none) with its
name, VTK type, component count and values (x fastest, components interleaved).
Only IO, imaging and filter modules are imported, so no display is needed.
"""
import json
import os
import sys

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkIOLegacy import vtkStructuredPointsWriter
from vtkmodules.vtkFiltersCore import vtkArrayCalculator
from vtkmodules.vtkImagingCore import vtkRTAnalyticSource
from vtkmodules.vtkIOParallelXML import vtkXMLPImageDataWriter
from vtkmodules.vtkIOXML import vtkXMLImageDataReader, vtkXMLImageDataWriter, vtkXMLPImageDataReader


def describe(image):
    data = image.GetPointData()
    if data.GetNumberOfArrays() == 0:
        data = image.GetCellData()
    arrays = []
    for i in range(data.GetNumberOfArrays()):
        a = data.GetArray(i)
        arrays.append({"name": a.GetName(), "type": a.GetDataTypeAsString(),
                       "components": a.GetNumberOfComponents(),
                       "values": vtk_to_numpy(a).flatten().tolist()})
    m = image.GetDirectionMatrix()
    first = [0.0, 0.0, 0.0]
    image.TransformIndexToPhysicalPoint(list(image.GetExtent()[0::2]), first)
    return {"dims": list(image.GetDimensions()), "spacing": list(image.GetSpacing()),
            "origin": first,
            "direction": [m.GetElement(r, c) for r in range(3) for c in range(3)],
            "cell_data": data is image.GetCellData(), "arrays": arrays}


def array(name, values, components=1):
    a = numpy_to_vtk(values.reshape(-1, components), deep=True)
    a.SetName(name)
    return a


def image(extent, cell=False, direction=None):
    img = vtkImageData()
    img.SetExtent(*extent)
    img.SetSpacing(0.5, 1.25, 2.0)
    img.SetOrigin(-10.5, 20.25, 3.0)
    if direction:
        img.SetDirectionMatrix(*direction)
    n = img.GetNumberOfCells() if cell else img.GetNumberOfPoints()
    data = img.GetCellData() if cell else img.GetPointData()
    i = np.arange(n)
    data.AddArray(array("temperature", (i % 977) * 0.25 - 30.0))  # float64
    data.AddArray(array("velocity", ((np.arange(3 * n) % 301) * 3 - 450).astype(np.float32), 3))
    data.AddArray(array("material", (i % 7).astype(np.uint8)))
    data.AddArray(array("id", (i * 40503 % 70001 - 35000).astype(np.int32)))
    return img


CASES = {
    # name: (data mode, compressed, encode appended, header type, big endian, pieces)
    "ascii.vti": ("Ascii", False, True, 32, False, 1),
    "binary.vti": ("Binary", False, True, 32, False, 1),
    "binary-zlib.vti": ("Binary", True, True, 64, False, 1),
    "appended-base64.vti": ("Appended", False, True, 32, False, 1),
    "appended-raw.vti": ("Appended", False, False, 64, False, 1),
    "appended-raw-zlib.vti": ("Appended", True, False, 32, False, 1),
    "big-endian-zlib.vti": ("Appended", True, False, 64, True, 1),
    "pieces.vti": ("Appended", True, False, 64, False, 3),
    "cells.vti": ("Binary", True, True, 64, False, 1),
    "rotated.vti": ("Appended", False, False, 64, False, 1),
}


def write(out):
    written = {}
    for name, (mode, compressed, encode, header, big, pieces) in CASES.items():
        if name == "cells.vti":
            img = image((0, 6, 0, 5, 0, 4), cell=True)
        elif name == "rotated.vti":
            img = image((2, 9, -1, 4, 0, 3), direction=(0, -1, 0, 1, 0, 0, 0, 0, 1))
        else:
            img = image((0, 12, 0, 6, 0, 4))
        w = vtkXMLImageDataWriter()
        w.SetFileName(os.path.join(out, name))
        w.SetInputData(img)
        getattr(w, "SetDataModeTo" + mode)()
        if compressed:
            w.SetCompressorTypeToZLib()
            w.SetBlockSize(1024)  # several blocks per array, the last one partial
        else:
            w.SetCompressorTypeToNone()
        w.SetEncodeAppendedData(encode)
        w.SetHeaderTypeToUInt64() if header == 64 else w.SetHeaderTypeToUInt32()
        w.SetByteOrderToBigEndian() if big else w.SetByteOrderToLittleEndian()
        w.SetNumberOfPieces(pieces)
        if w.Write() != 1:
            sys.exit("vtkXMLImageDataWriter failed on " + name)
        written[name] = describe(img)
    print(json.dumps(written))


# name: (binary, cell data, 4-component uint8 colour scalars instead of float64 scalars)
LEGACY_CASES = {
    "ascii.vtk": (False, False, False),
    "binary.vtk": (True, False, False),
    "cells.vtk": (True, True, False),
    "colors-ascii.vtk": (False, False, True),
    "colors-binary.vtk": (True, False, True),
}


def write_legacy(out):
    written = {}
    for name, (binary, cell, colors) in LEGACY_CASES.items():
        img = image((0, 6, 0, 5, 0, 4) if cell else (0, 12, 0, 6, 0, 4), cell=cell)
        data = img.GetCellData() if cell else img.GetPointData()
        n = img.GetNumberOfCells() if cell else img.GetNumberOfPoints()
        # Scalars and vectors by role, so the writer uses SCALARS and VECTORS; the others
        # go out as FIELD arrays.
        if colors:
            data.RemoveArray("temperature")
            data.SetScalars(array("rgba", (np.arange(4 * n) % 256).astype(np.uint8), 4))
        else:
            data.SetActiveScalars("temperature")
        data.SetActiveVectors("velocity")
        w = vtkStructuredPointsWriter()
        w.SetFileName(os.path.join(out, name))
        w.SetInputData(img)
        w.SetFileTypeToBinary() if binary else w.SetFileTypeToASCII()
        if w.Write() != 1:
            sys.exit("vtkStructuredPointsWriter failed on " + name)
        written[name] = describe(img)
    print(json.dumps(written))


def write_parallel(out):
    src = vtkRTAnalyticSource()
    src.SetWholeExtent(-2, 9, 0, 5, 1, 4)
    calc = vtkArrayCalculator()  # a second, float64 array
    calc.SetInputConnection(src.GetOutputPort())
    calc.AddScalarArrayName("RTData")
    calc.SetFunction("RTData * 2 - 7")
    calc.SetResultArrayName("derived")
    calc.SetResultArrayType(11)  # VTK_DOUBLE
    w = vtkXMLPImageDataWriter()
    w.SetFileName(os.path.join(out, "p.pvti"))
    w.SetInputConnection(calc.GetOutputPort())
    w.SetNumberOfPieces(3)
    w.SetStartPiece(0)
    w.SetEndPiece(2)
    w.SetDataModeToAppended()
    w.SetEncodeAppendedData(False)
    if w.Write() != 1:
        sys.exit("vtkXMLPImageDataWriter failed")
    r = vtkXMLPImageDataReader()
    r.SetFileName(os.path.join(out, "p.pvti"))
    r.Update()
    print(json.dumps(describe(r.GetOutput())))


def read(path):
    r = vtkXMLImageDataReader()
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0:
        sys.exit("vtkXMLImageDataReader failed with error code %d" % r.GetErrorCode())
    print(json.dumps(describe(r.GetOutput())))


if __name__ == "__main__":
    {"write": write, "write-legacy": write_legacy, "write-parallel": write_parallel,
     "read": read}[sys.argv[1]](sys.argv[2])
