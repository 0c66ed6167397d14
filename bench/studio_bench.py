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
"""
import argparse, http.client, json, math, os, random, re, statistics, subprocess, sys, tempfile, time
from pathlib import Path

p = argparse.ArgumentParser()
p.add_argument("--mvtf", default="build/bin/mvtf")
p.add_argument("--n", type=int, default=200)
p.add_argument("--size", default="256,256,128")
a = p.parse_args()

tmp = Path(tempfile.mkdtemp(prefix="mvtf-studio-bench-"))
subprocess.run([a.mvtf, "synth", "tumor", "--seed", "7", "--size", a.size, "--out", str(tmp / "tumor"), "--quiet"],
               check=True)
srv = subprocess.Popen([a.mvtf, "serve", str(tmp / "tumor" / "manifest.json"), "--port", "0", "--root", str(tmp)],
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


def post(c, path, obj):
    c.request("POST", path, body=json.dumps(obj), headers={"Content-Type": "application/json"})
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


try:
    c = conn()
    d = json.loads(get(c, "/api/datasets"))["datasets"][0]
    ds = f"/api/datasets/{d['id']}"
    nz = d["dims"][2]
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print(f"dataset {d['id']} {d['dims']} ({d['dims'][0]}x{d['dims'][1]} axial slices), port {port}")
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
