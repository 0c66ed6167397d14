#!/usr/bin/env python3
"""Studio latency from a loopback client (issue 8's speed targets).

Starts `mvtf serve` on `synth tumor` sized so that an axial (z) slice is 256 x 256, then
times, over one keep-alive connection each:
  slice    GET a colour-mapped (viridis, RGB) 256^2 PNG of a random slice (target <= 15 ms)
  slice-gray  the same in the gray map (a one-channel PNG)
  livewire GET the live-wire path to a cursor moving round the core    (target <= 20 ms)
  coarse   GET a level-2 3D frame (384^2 view) while orbiting 5 deg    (target <= 80 ms)
  full     GET the full-resolution frame at rest (for reference)
and prints median / p95 / max wall time of the round trip in milliseconds, plus the
server's CPU time per request (from /proc; it does not grow when other jobs share the
cores, the wall time does: state the load average with the numbers).

  python3 bench/studio_bench.py [--mvtf build/bin/mvtf] [--n 200]

With --features (issue 9's target): `synth seismic` at 213 x 276 x 426 plus its gradient
magnitude (`mvtf derive`, 6 attributes, 25 M voxels), then times a TF widget drag: each
step PUTs the feature's TF (docs/http-api.md "TF features") with a widget moved, and then
  overlay  GETs the label overlay of the slice in view              (target <= 150 ms)
  coarse   GETs a level-2 3D frame (384^2)                         (target <= 250 ms)
measured from the PUT's start, for an HDTF with a 2D rectangle dragged on one pair
(small body) and for a KDE HDTF from a salt-dome lasso with a box dragged on one axis.

  python3 bench/studio_bench.py --features [--mvtf build/bin/mvtf] [--n 20]
"""
import argparse, http.client, json, math, os, random, re, statistics, subprocess, sys, tempfile, time
from pathlib import Path

p = argparse.ArgumentParser()
p.add_argument("--mvtf", default="build/bin/mvtf")
p.add_argument("--n", type=int, default=200)
p.add_argument("--size", default="256,256,128")
p.add_argument("--features", action="store_true", help="issue 9: TF feature drags on a 6-attribute seismic volume")
a = p.parse_args()

tmp = Path(tempfile.mkdtemp(prefix="mvtf-studio-bench-"))
if a.features:
    t0 = time.perf_counter()
    subprocess.run([a.mvtf, "synth", "seismic", "--size", "213,276,426", "--out", str(tmp / "s5"), "--quiet"], check=True)
    subprocess.run([a.mvtf, "derive", str(tmp / "s5" / "manifest.json"), "--attr", "gradmag", "--out", str(tmp / "data"),
                    "--quiet"], check=True)
    print(f"data prepared in {time.perf_counter() - t0:.0f} s")
else:
    subprocess.run([a.mvtf, "synth", "tumor", "--seed", "7", "--size", a.size, "--out", str(tmp / "data"), "--quiet"],
                   check=True)
srv = subprocess.Popen([a.mvtf, "serve", str(tmp / "data" / "manifest.json"), "--port", "0", "--root", str(tmp)],
                       stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
port = None
for line in srv.stdout:
    m = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
    if m:
        port = int(m.group(1))
        break
if port is None:
    sys.exit("mvtf serve did not start")


def conn():
    return http.client.HTTPConnection("127.0.0.1", port, timeout=30)


def get(c, path):
    c.request("GET", path)
    r = c.getresponse()
    body = r.read()
    if r.status != 200:
        raise SystemExit(f"{path}: {r.status} {body[:200]!r}")
    return body


def post(c, path, obj, method="POST"):
    c.request(method, path, body=json.dumps(obj), headers={"Content-Type": "application/json"})
    r = c.getresponse()
    body = r.read()
    if r.status != 200:
        raise SystemExit(f"{path}: {r.status} {body[:200]!r}")
    return json.loads(body)


def server_cpu_ms():
    """The server's user + system CPU time so far: independent of other load on the machine."""
    fields = open(f"/proc/{srv.pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) * 1000 / os.sysconf("SC_CLK_TCK")


def timed(label, fn, n, warm=10):
    for i in range(warm):
        fn(i)
    ts = []
    cpu0 = server_cpu_ms()
    for i in range(n):
        t = time.perf_counter()
        fn(i)
        ts.append((time.perf_counter() - t) * 1000)
    cpu = (server_cpu_ms() - cpu0) / n
    ts.sort()
    print(f"{label:10s} n={n:4d}  median {statistics.median(ts):7.2f} ms  p95 {ts[int(0.95 * (n - 1))]:7.2f} ms  "
          f"max {ts[-1]:7.2f} ms  server CPU {cpu:7.2f} ms/request")
    return statistics.median(ts)


def feature_drags(c, d, ds):
    """Issue 9: PUT a feature per drag step, then the overlay of the slice in view and a coarse frame."""
    names = [x["name"] for x in d["attributes"]]
    rng = {x["name"]: (x["min"], x["max"]) for x in d["attributes"]}
    z = d["dims"][2] // 2
    print(f"{len(names)} attributes: {', '.join(names)}")

    def drag(label, make_tf):
        put, overlay, coarse, classify, merge, server = [], [], [], [], [], []
        for i in range(a.n + 2):
            t = time.perf_counter()
            r = post(c, f"{ds}/features/bench", {"tf": make_tf(i)}, "PUT")
            t_put = time.perf_counter()
            get(c, f"{ds}/labels/slice?axis=z&index={z}&v={r['version']}")
            t_overlay = time.perf_counter()
            get(c, f"{ds}/render?azimuth=30&elevation=20&width=384&height=384&level=2&client=bench&v={r['version']}")
            t_coarse = time.perf_counter()
            if i >= 2:  # warm-up: the first PUTs allocate the scratch and undo buffers
                put.append((t_put - t) * 1000)
                overlay.append((t_overlay - t) * 1000)
                coarse.append((t_put - t + t_coarse - t_overlay) * 1000)
                classify.append(r["times_ms"]["classify"])
                merge.append(r["times_ms"]["merge"])
                server.append(r["times_ms"]["total"])
        med = statistics.median
        print(f"{label:16s} n={a.n}  PUT {med(put):6.1f} ms (server {med(server):6.1f}: classify {med(classify):6.1f}, "
              f"merge {med(merge):5.1f})  "
              f"-> overlay {med(overlay):6.1f} ms (p95 {sorted(overlay)[int(0.95 * (a.n - 1))]:6.1f})  "
              f"-> coarse frame {med(coarse):6.1f} ms (p95 {sorted(coarse)[int(0.95 * (a.n - 1))]:6.1f})")

    # For reference: the frame alone, with no edit in between (no tag re-sync).
    timed("coarse-only", lambda i: get(c, f"{ds}/render?azimuth={30 + 5 * i}&elevation=20&width=384&height=384"
                                          "&level=2&client=bench"), a.n, warm=2)
    x, y = names[1], names[3]

    def rect_tf(i):
        lo_x, hi_x = rng[x]
        lo_y, hi_y = rng[y]
        w, h = hi_x - lo_x, hi_y - lo_y
        shift = 0.02 * (i % 10)
        pairs = [{"all": True} for _ in range(len(names) - 1)]
        pairs[2] = {"widgets": [{"shape": "rectangle", "min": [lo_x + (0.3 + shift) * w, lo_y + 0.2 * h],
                                 "max": [lo_x + (0.7 + shift) * w, lo_y + 0.8 * h]}]}
        order = [names[0], names[2], x, y, names[4], names[5]]
        return {"mvtf_tf": 1, "kind": "hdtf", "axes": [{"name": n} for n in order],
                "groups": [{"id": 1, "name": "drag", "color": [1, 0.3, 0.2], "pairs": pairs}]}

    drag("hdtf-rectangle", rect_tf)

    # A KDE HDTF from the salt dome's truth contour (largest z slice), then a box dragged
    # on one axis: the browser multiplies the KDE rasters by the box (web/src/pcp.ts).
    t = json.loads(get(c, f"{ds}/truth-anchors?axis=z&ids=2&boundary={names[0]}&count=64&snap=0"))
    post(c, f"{ds}/samples", {"axis": "z", "index": t["index"], "tool": "lasso", "polygon": t["anchors"]})
    kde = post(c, f"{ds}/samples/kde", {"locked": [names[0]], "group": {"id": 1}})["tf"]
    print(f"KDE HDTF of {sum(len(p.get('raster', [])) for p in kde['groups'][0]['pairs'])} raster bins, "
          f"{len(json.dumps(kde)) / 1e6:.1f} MB of JSON")
    axis = kde["axes"][2]["name"]
    lo, hi = rng[axis]

    def kde_tf(i):
        box_lo = lo + (0.1 + 0.01 * (i % 10)) * (hi - lo)
        tf = json.loads(json.dumps(kde))
        bins = tf.get("bins", 256)
        keep = lambda b: box_lo <= lo + (b + 0.5) / bins * (hi - lo)
        pairs = tf["groups"][0]["pairs"]
        pairs[1]["raster"] = [e for e in pairs[1]["raster"] if keep(e[1])]
        pairs[2]["raster"] = [e for e in pairs[2]["raster"] if keep(e[0])]
        return tf

    drag("kde-axis-box", kde_tf)


try:
    c = conn()
    d = json.loads(get(c, "/api/datasets"))["datasets"][0]
    ds = f"/api/datasets/{d['id']}"
    nz = d["dims"][2]
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print(f"dataset {d['id']} {d['dims']} ({d['dims'][0]}x{d['dims'][1]} axial slices), port {port}")
    if a.features:
        feature_drags(c, d, ds)
        sys.exit(0)
    rng = random.Random(1)
    timed("slice", lambda i: get(c, f"{ds}/slice?attribute=T1c&axis=z&index={rng.randrange(nz)}&colormap=viridis"), a.n)
    timed("slice-gray", lambda i: get(c, f"{ds}/slice?attribute=T1c&axis=z&index={rng.randrange(nz)}&colormap=gray"), a.n)

    t = json.loads(get(c, f"{ds}/truth-anchors?axis=z&ids=8,9&boundary=T1c&count=12"))
    z, anchors = t["index"], t["anchors"]
    cx = sum(p[0] for p in anchors) / len(anchors)
    cy = sum(p[1] for p in anchors) / len(anchors)
    wire = post(c, f"{ds}/livewire", {"axis": "z", "index": z, "boundary": ["T1c"], "anchor": anchors[0]})["wire"]

    def cursor(i):
        ang = 2 * math.pi * i / 97
        x, y = int(cx + 14 * math.cos(ang)), int(cy + 14 * math.sin(ang))
        get(c, f"/api/livewire/{wire}/path?x={x}&y={y}")

    timed("livewire", cursor, a.n)
    timed("coarse", lambda i: get(c, f"{ds}/render?azimuth={30 + 5 * i}&elevation=20&width=384&height=384&level=2"
                                     "&client=bench"), a.n // 2)
    timed("full", lambda i: get(c, f"{ds}/render?azimuth={30 + 5 * i}&elevation=20&width=384&height=384&level=0"
                                   "&client=bench"), 10, warm=2)
finally:
    srv.terminate()
    srv.wait()
    subprocess.run(["rm", "-rf", str(tmp)])
