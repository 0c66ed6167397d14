#!/usr/bin/python3
"""Writes a large six-attribute seismic survey for bench/scale_run.sh, the way §6.3 built
its 21.6 GB test set: a small survey with derived attributes (here `mvtf synth seismic`:
amplitude, inst_amplitude, inst_phase, semblance, phase_entropy, plus the gradient
magnitude of the amplitude) repeated along x, y and z. One float32 raw file per attribute
(x fastest) with its JSON sidecar, and a dataset manifest over them.

usage: scale_gen.py MVTF OUTDIR NX NY NZ TX TY TZ
"""
import gzip, json, os, subprocess, sys, time
import numpy as np

mvtf, out = sys.argv[1], sys.argv[2]
nx, ny, nz, tx, ty, tz = (int(v) for v in sys.argv[3:9])
os.makedirs(out, exist_ok=True)
tile_dir = os.path.join(out, "tile")
subprocess.run([mvtf, "synth", "seismic", "--out", tile_dir, "--size", f"{tx},{ty},{tz}", "--quiet"], check=True)


def read_nrrd(path):
    data = open(path, "rb").read()
    head, _, payload = data.partition(b"\n\n")
    fields = dict(l.split(": ", 1) for l in head.decode().splitlines()[1:] if ": " in l and not l.startswith("#"))
    sizes = [int(v) for v in fields["sizes"].split()]
    if fields.get("encoding", "raw") in ("gzip", "gz"):
        payload = gzip.decompress(payload)
    assert fields["type"] == "float", fields["type"]
    dt = ">f4" if fields.get("endian") == "big" else "<f4"
    return np.frombuffer(payload, dtype=dt).astype("<f4").reshape(sizes[2], sizes[1], sizes[0])


manifest = json.load(open(os.path.join(tile_dir, "manifest.json")))
tiles = {a["name"]: read_nrrd(os.path.join(tile_dir, a["file"])) for a in manifest["attributes"]}
gz, gy, gx = np.gradient(tiles["amplitude"])
tiles["amplitude_gradient"] = np.sqrt(gx * gx + gy * gy + gz * gz).astype("<f4")
names = list(tiles)
assert len(names) == 6, names
t0 = time.time()
files = {n: open(os.path.join(out, n + ".raw"), "wb") for n in names}
reps = ((ny + ty - 1) // ty, (nx + tx - 1) // tx)
for z in range(nz):
    for n in names:
        files[n].write(np.ascontiguousarray(np.tile(tiles[n][z % tz], reps)[:ny, :nx]).tobytes())
for n, f in files.items():
    f.close()
    json.dump({"dims": [nx, ny, nz], "dtype": "float32", "spacing": [25, 25, 4]}, open(os.path.join(out, n + ".raw.json"), "w"))
json.dump({"mvtf_dataset": 1, "name": "scale survey",
           "attributes": [{"name": n, "file": n + ".raw.json"} for n in names]},
          open(os.path.join(out, "manifest.json"), "w"), indent=1)
total = nx * ny * nz * 4 * len(names)
print(json.dumps({"bytes": total, "write_s": time.time() - t0, "attributes": names}))
