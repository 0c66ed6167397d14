#!/usr/bin/env python3
"""Writes MetaImage files with VTK's vtkMetaImageWriter into DIR and prints, as JSON, what
each holds (dims, spacing, origin, components, VTK type and the values, x fastest,
components interleaved), for mvtf's reader to be checked against:
  s.mha  int16, 2 components, zlib-compressed, header and data in one file
  f.mhd  float32, 1 component, uncompressed, data in f.raw
usage: vtk_write_metaimage.py DIR
"""
import json
import os
import sys

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkIOImage import vtkMetaImageWriter


def image(dims, components, values):
    img = vtkImageData()
    img.SetDimensions(*dims)
    img.SetSpacing(0.5, 1.25, 2.0)
    img.SetOrigin(-10.5, 20.25, 3.0)
    array = numpy_to_vtk(values.reshape(-1, components), deep=True)
    img.GetPointData().SetScalars(array)
    return img


def main():
    out = sys.argv[1]
    written = {}
    cases = [
        ("s.mha", (13, 6, 4), 2, np.int16, lambda i: (i % 977) * 3 - 1500, True),
        ("f.mhd", (12, 7, 5), 1, np.float32, lambda i: (i % 977) * 0.25 - 30, False),
    ]
    for name, dims, components, dtype, f, compress in cases:
        n = dims[0] * dims[1] * dims[2] * components
        values = f(np.arange(n)).astype(dtype)
        writer = vtkMetaImageWriter()
        writer.SetFileName(os.path.join(out, name))
        if name.endswith(".mhd"):
            writer.SetRAWFileName(os.path.join(out, name[:-4] + ".raw"))
        writer.SetCompression(compress)
        writer.SetInputData(image(dims, components, values))
        writer.Write()
        if writer.GetErrorCode() != 0:
            sys.exit("vtkMetaImageWriter failed on %s with error code %d" % (name, writer.GetErrorCode()))
        written[name] = {"dims": list(dims), "spacing": [0.5, 1.25, 2.0], "origin": [-10.5, 20.25, 3.0],
                         "components": components, "values": values.tolist()}
    print(json.dumps(written))


if __name__ == "__main__":
    main()
