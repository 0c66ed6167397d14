#!/usr/bin/python3
"""Peer of BM_RenderPeerScene (bench/bench_render.cpp): VTK's CPU ray cast mapper
(vtkFixedPointVolumeRayCastMapper) on the same volume, TF, image size, sample distance and
camera, side by side with mvtf in one run. Reports wall time and process CPU time (all
threads) of both: on a shared machine the CPU time is the fairer comparison.

  volume  the synth tumour's T1c at 256^3, spacing 1, written by bench_render to
          $MVTF_BENCH_RENDER_NRRD (default /tmp/mvtf_bench_t1c.nrrd, raw NRRD float32)
  TF      opacity 0 at 0.5, 0.05 at 0.7, 0.8 at 1.0 per unit distance (= one voxel; VTK's
          ScalarOpacityUnitDistance 1 is the same convention as mvtf's), grey 0.5 / 0.8 / 1.0
  image   800 x 800, one ray per pixel (ImageSampleDistance 1, no auto adjustment)
  samples every 0.5 voxel (SampleDistance 0.5), trilinear interpolation
  camera  perspective, 30 degree view angle, azimuth 30 / elevation 20 around the volume
          centre at the distance mvtf's Camera::framing picks
  shading none, and Phong (VTK's gradient shading, mvtf's Phong on opacity gradients)

Usage: xvfb-run -a /usr/bin/python3 bench/peers/vtk_render.py [--mvtf build/bin/bench_render]
       [--frames 5] [--png /tmp/vtk_frame.png]
With --mvtf the mvtf benchmark runs first (it also writes the volume), then VTK, and a
table of both is printed. VTK needs an X display (xvfb-run) for its render window; the
volume mapper itself runs on the CPU with 2 threads.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np
import vtk
from vtk.util import numpy_support

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from nrrd import read_nrrd  # noqa: E402


def vtk_frames(path, frames, shade, png):
    voxels = read_nrrd(path)
    dims, data = list(voxels.shape[::-1]), voxels.ravel()
    img = vtk.vtkImageData()
    img.SetDimensions(*dims)
    img.SetSpacing(1, 1, 1)
    img.SetOrigin(0, 0, 0)
    img.GetPointData().SetScalars(numpy_support.numpy_to_vtk(data, deep=True))

    opacity = vtk.vtkPiecewiseFunction()
    for v, a in ((0.5, 0.0), (0.7, 0.05), (1.0, 0.8)):
        opacity.AddPoint(v, a)
    color = vtk.vtkColorTransferFunction()
    for v, g in ((0.5, 0.5), (0.7, 0.8), (1.0, 1.0)):
        color.AddRGBPoint(v, g, g, g)
    prop = vtk.vtkVolumeProperty()
    prop.SetScalarOpacity(opacity)
    prop.SetColor(color)
    prop.SetInterpolationTypeToLinear()
    prop.SetScalarOpacityUnitDistance(1.0)
    if shade:
        prop.ShadeOn()
    else:
        prop.ShadeOff()

    mapper = vtk.vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputData(img)
    mapper.SetNumberOfThreads(2)
    mapper.AutoAdjustSampleDistancesOff()
    mapper.LockSampleDistanceToInputSpacingOff()
    mapper.SetSampleDistance(0.5)
    mapper.SetImageSampleDistance(1.0)
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)

    ren = vtk.vtkRenderer()
    ren.AddVolume(volume)
    ren.SetBackground(0.08, 0.08, 0.1)
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.AddRenderer(ren)
    win.SetSize(800, 800)

    # mvtf's Camera::framing: target at the box centre, bounding-sphere radius r of the
    # box [-0.5, n-0.5]^3, distance r * 1.05 / sin(15 deg), eye direction
    # cos(el)(-cos(az) y + sin(az) x) + sin(el) z.
    n = np.array(dims, dtype=float)
    target = (n - 1) / 2
    r = np.linalg.norm(n) / 2
    dist = r * 1.05 / math.sin(math.radians(15))
    az, el = math.radians(30), math.radians(20)
    eye_dir = np.array([math.cos(el) * math.sin(az), -math.cos(el) * math.cos(az), math.sin(el)])
    cam = ren.GetActiveCamera()
    cam.SetFocalPoint(*target)
    cam.SetPosition(*(target + dist * eye_dir))
    cam.SetViewUp(0, 0, 1)
    cam.SetViewAngle(30)
    ren.ResetCameraClippingRange()

    win.Render()  # warm-up: gradients (shading), tables, buffers
    times, cpu = [], []
    for _ in range(frames):
        t, c = time.perf_counter(), time.process_time()
        win.Render()
        times.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    if png:
        grab = vtk.vtkWindowToImageFilter()
        grab.SetInput(win)
        grab.Update()
        w = vtk.vtkPNGWriter()
        w.SetFileName(png)
        w.SetInputConnection(grab.GetOutputPort())
        w.Write()
    return times, cpu


def mvtf_frames(binary, path):
    env = dict(os.environ, MVTF_BENCH_RENDER_NRRD=path)
    out = subprocess.run([binary, "--benchmark_filter=BM_RenderPeerScene/.*/skip:1", "--benchmark_format=json",
                          "--benchmark_min_time=2"], env=env, check=True, capture_output=True, text=True).stdout
    res = {}
    for b in json.loads(out)["benchmarks"]:
        res[int(b["name"].split("shading:")[1].split("/")[0])] = (b["real_time"], b["cpu_time"])
    return res  # shading enum (0 none, 2 phong) -> (wall ms, process CPU ms)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mvtf", help="bench_render binary to run first (writes the volume)")
    ap.add_argument("--frames", type=int, default=5)
    ap.add_argument("--png", default=None, help="save VTK's last frame (shading none) here")
    args = ap.parse_args()
    path = os.environ.get("MVTF_BENCH_RENDER_NRRD", "/tmp/mvtf_bench_t1c.nrrd")
    ours = mvtf_frames(args.mvtf, path) if args.mvtf else {}
    print(f"VTK {vtk.vtkVersion.GetVTKVersion()}, 800x800, 256^3 float32, sample distance 0.5 voxel, 2 threads")
    print(f"load average {' / '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print("| shading | VTK wall ms (median, min) | VTK CPU ms (median) | mvtf wall ms | mvtf CPU ms | "
          "VTK / mvtf wall | VTK / mvtf CPU |")
    print("|---|---|---|---|---|---|---|")
    for shade, key, name in ((False, 0, "none"), (True, 2, "phong")):
        t, c = vtk_frames(path, args.frames, shade, args.png if not shade else None)
        t, c = sorted(t), sorted(c)
        med, cmed = 1000 * t[len(t) // 2], 1000 * c[len(c) // 2]
        if key in ours:
            wall, cpu = ours[key]
            print(f"| {name} | {med:.0f} ({1000 * t[0]:.0f}) | {cmed:.0f} | {wall:.0f} | {cpu:.0f} | "
                  f"{med / wall:.2f}x | {cmed / cpu:.2f}x |")
        else:
            print(f"| {name} | {med:.0f} ({1000 * t[0]:.0f}) | {cmed:.0f} | - | - | - | - |")


if __name__ == "__main__":
    main()
