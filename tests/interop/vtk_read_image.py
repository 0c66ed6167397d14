#!/usr/bin/env python3
"""Reads a NRRD file with VTK's vtkNrrdReader, or a MetaImage with vtkMetaImageReader, and
prints dims, spacing, origin, the number of components and the point values (x fastest,
components interleaved) as JSON. Only vtkIOImage is imported, so no display is needed.
usage: vtk_read_image.py FILE.nrrd|FILE.nhdr|FILE.mha|FILE.mhd
"""
import json
import sys

from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOImage import vtkMetaImageReader, vtkNrrdReader


def main():
    path = sys.argv[1]
    reader = vtkMetaImageReader() if path.lower().endswith((".mha", ".mhd")) else vtkNrrdReader()
    reader.SetFileName(path)
    reader.Update()
    if reader.GetErrorCode() != 0:
        sys.exit("%s failed with error code %d" % (reader.GetClassName(), reader.GetErrorCode()))
    image = reader.GetOutput()
    scalars = image.GetPointData().GetScalars()
    if scalars is None:
        sys.exit("%s produced no scalars" % reader.GetClassName())
    print(json.dumps({
        "dims": list(image.GetDimensions()),
        "spacing": list(image.GetSpacing()),
        "origin": list(image.GetOrigin()),
        "components": scalars.GetNumberOfComponents(),
        "name": scalars.GetName() or "",
        "type": scalars.GetDataTypeAsString(),
        "values": vtk_to_numpy(scalars).flatten().tolist(),
    }))


if __name__ == "__main__":
    main()
