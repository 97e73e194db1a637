"""ParaView opens a run's fields.xmf: pvpython reads every frame and its cell fields (label,
phi_vapour, mu, c: the frame's datasets of one value per cell) with the right cell count,
bounds and values (each sampled cell's phi_vapour and label are the HDF5 values at the cell's
position), a 2D run lies in the x–y plane (z extent 0) and renders a PNG that shows the
grains; a 3D run reads the same through every XDMF reader ParaView has. Skipped (exit 77)
with the reason when pvpython, or a display to render into, is missing."""
import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "e2e"))
from common import expect, finish, run  # noqa: E402
from pfsinter import Run  # noqa: E402

SKIP = 77


def skip(why):
    print(f"SKIPPED: {why}")
    sys.exit(SKIP)


pvpython = shutil.which("pvpython")
if not pvpython:
    skip("pvpython not found; ParaView is optional: PFS_WITH_PARAVIEW=1 scripts/setup "
         "installs Debian's paraview (and xvfb to render without a display)")
# Debian's ParaView renders through X only: without a display it needs a virtual one.
prefix = []
if not os.environ.get("DISPLAY"):
    if not shutil.which("xvfb-run"):
        skip("pvpython found but there is no X display and no xvfb-run to render into "
             "(apt-get install xvfb, or PFS_WITH_PARAVIEW=1 scripts/setup)")
    prefix = ["xvfb-run", "-a", "-s", "-screen 0 640x480x24 -nolisten tcp"]

exe, scratch = sys.argv[1], sys.argv[2]
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)
DX = 0.1
out2 = os.path.join(scratch, "run2d")
run(exe, ["-scene", "chain", "-n_particles", "3", "-radius", "6", "-ts_max_steps", "40",
          "-monitor_interval", "20", "-output_interval", "20"], out2)
# 3D: three spheres, so that nx, ny and nz differ and a swapped axis shows.
cloud = os.path.join(scratch, "three.cloud")
with open(cloud, "w") as f:
    f.write("# x,y,z,r\n0,0,0,6\n11,0,0,6\n5,9,0,5\n")
out3 = os.path.join(scratch, "run3d")
run(exe, ["-scene", "packing", "-packing", cloud, "-radius", "6", "-ts_max_steps", "2",
          "-output_interval", "1"], out3)

png = os.path.join(scratch, "render.png")
script = os.path.join(scratch, "render.py")
with open(script, "w") as f:
    f.write(f'''
import json
from paraview.simple import *


def probe(r):
    """Times, fields, bounds and sampled cells (centre, phi_vapour, label) of the last frame."""
    tv = r.TimestepValues
    times = list(tv) if hasattr(tv, "__len__") else [tv]
    r.UpdatePipeline(times[-1])
    d = servermanager.Fetch(r)
    if d.IsA("vtkMultiBlockDataSet"):
        d = d.GetBlock(0)
    arr = d.GetCellData().GetArray("phi_vapour")
    lab = d.GetCellData().GetArray("label")
    n = d.GetNumberOfCells()
    cells = []
    for i in range(0, n, max(1, n // 97)) if arr is not None else []:
        b = d.GetCell(i).GetBounds()
        cells.append([[(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2], arr.GetValue(i),
                      lab.GetValue(i) if lab is not None else None])
    names = [d.GetCellData().GetArrayName(k) for k in range(d.GetCellData().GetNumberOfArrays())]
    return {{"reader": type(r).__name__, "times": times, "fields": sorted(names), "cells": n,
             "bounds": list(d.GetBounds()), "sampled": cells,
             "range": list(arr.GetRange()) if arr is not None else None}}


res = {{}}
for key, path in (("2d", {os.path.join(out2, "fields.xmf")!r}),
                  ("3d", {os.path.join(out3, "fields.xmf")!r})):
    res[key + " default"] = probe(OpenDataFile(path))  # the reader pvpython picks
    res[key + " Xdmf3ReaderT"] = probe(Xdmf3ReaderT(FileName=[path]))
    if key == "3d":  # the legacy reader cannot read cell data of one node layer (2D)
        res[key + " XDMFReader"] = probe(XDMFReader(FileNames=[path]))

r = OpenDataFile({os.path.join(out2, "fields.xmf")!r})
r.UpdatePipeline(list(r.TimestepValues)[-1])
b = r.GetDataInformation().GetBounds()
v = GetActiveViewOrCreate("RenderView")
v.ViewSize = [480, 360]
v.OrientationAxesVisibility = 0
d = Show(r, v)
ColorBy(d, ("CELLS", "phi_vapour"))
d.RescaleTransferFunctionToDataRange(True)
c = [(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2]
v.CameraFocalPoint = c
v.CameraPosition = [c[0], c[1], c[2] + 10 * max(b[1] - b[0], b[3] - b[2])]  # look down −z
v.CameraViewUp = [0, 1, 0]
v.ResetCamera()
SaveScreenshot({png!r}, v, ImageResolution=[480, 360])
print("PVRESULT " + json.dumps(res))
''')
# Under load a fresh Xvfb sometimes refuses the first connection ("bad X server
# connection"): try up to three times, saying so; any other failure counts at once.
for attempt in range(3):
    p = subprocess.run(prefix + [pvpython, script], capture_output=True, text=True, timeout=180)
    if p.returncode == 0 or "bad X server connection" not in p.stdout + p.stderr:
        break
    print(f"pvpython attempt {attempt + 1}: the X server refused the connection; retrying")
res_line = [ln for ln in p.stdout.splitlines() if ln.startswith("PVRESULT ")]
expect(p.returncode == 0 and res_line, f"pvpython ran the script (exit {p.returncode})")
if not res_line:
    print(p.stdout[-3000:], p.stderr[-3000:])
    finish()
results = json.loads(res_line[0][len("PVRESULT "):])


def check(key, res, out):
    r = Run(out)
    with h5py.File(r.frames[-1], "r") as f:
        data = {k: f[k][()] for k in f.keys()}
    pv, label = data["phi_vapour"], data["label"]
    n = pv.shape[::-1] + (0,) * (3 - pv.ndim)  # cells along x, y, z (2D: none along z)
    cell_fields = sorted(k for k, v in data.items() if v.shape == pv.shape)
    what = f"{key} ({res['reader']})"
    print(what, {k: v for k, v in res.items() if k != "sampled"})
    expect(np.allclose(res["times"], r.times(), rtol=1e-12, atol=0),
           f"{what}: {len(res['times'])} time steps, the frames' times")
    expect(res["fields"] == cell_fields == ["c", "label", "mu", "phi_vapour"],
           f"{what}: cell fields {res['fields']} (the frame's: {cell_fields})")
    expect(res["cells"] == pv.size, f"{what}: {res['cells']} cells = {pv.size}")
    want = [x for k in range(3) for x in (0.0, n[k] * DX)]
    expect(np.allclose(res["bounds"], want, rtol=1e-6, atol=1e-9),
           f"{what}: bounds {np.round(res['bounds'], 6).tolist()} = {want}"
           + (" (the x–y plane, z extent 0)" if pv.ndim == 2 else ""))
    bad = 0
    for centre, value, lab in res["sampled"]:
        idx = tuple(int(np.floor(centre[k] / DX)) for k in reversed(range(pv.ndim)))
        bad += not (all(0 <= i < m for i, m in zip(idx, pv.shape)) and pv[idx] == value
                    and lab is not None and int(label[idx]) == int(lab))
    expect(len(res["sampled"]) > 50 and bad == 0,
           f"{what}: {len(res['sampled'])} sampled cells hold the HDF5 values at their "
           f"position ({bad} do not)")
    expect(res["range"] == [float(pv.min()), float(pv.max())], f"{what}: phi_vapour range")


for key, res in results.items():
    check(key, res, out2 if key.startswith("2d") else out3)
expect(results["2d default"]["reader"].startswith("Xdmf3"),
       f"OpenDataFile picks an Xdmf3 reader ({results['2d default']['reader']})")
import matplotlib.image as mpimg  # noqa: E402

img = mpimg.imread(png)[..., :3] if os.path.exists(png) else np.zeros((1, 1, 3))
bg = img[0, 0]
shown = float((np.abs(img - bg).sum(axis=2) > 0.05).mean())
colours = len(np.unique((img * 255).astype(int).reshape(-1, 3), axis=0))
expect(img.shape[:2] == (360, 480), f"PNG rendered, {img.shape[1]}x{img.shape[0]}")
expect(shown > 0.2 and colours > 20,
       f"the 2D run seen down the z axis shows the field ({100 * shown:.0f}% of pixels, "
       f"{colours} colours)")
finish()
