"""Reads the NRRD files mvtf writes (raw or gzip, one volume) for the bench scripts."""
import sys
import zlib

import numpy as np

TYPES = {"float": "<f4", "unsigned char": "u1", "uint8": "u1", "short": "<i2", "unsigned short": "<u2"}


def read_nrrd(path):
    """The voxels of an NRRD as mvtf writes it (raw or gzip), indexed [z, y, x]."""
    with open(path, "rb") as f:
        blob = f.read()
    head, _, body = blob.partition(b"\n\n")
    fields = {}
    for line in head.decode("latin-1").splitlines()[1:]:
        if ": " in line and not line.startswith("#"):
            k, v = line.split(": ", 1)
            fields[k.strip()] = v.strip()
    if fields.get("encoding", "raw") in ("gzip", "gz"):
        body = zlib.decompress(body, 47)
    elif fields.get("encoding", "raw") != "raw":
        sys.exit(f"{path}: encoding {fields['encoding']} is not read here")
    sizes = [int(s) for s in fields["sizes"].split()]
    return np.frombuffer(body, TYPES[fields["type"]]).reshape(sizes[::-1])
