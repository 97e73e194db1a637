"""ParaView opens a run's fields.xmf: pvpython reads every frame and field with the right
cell count, extent and values, and renders a PNG that shows the grains. Skipped (exit 77)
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
out = os.path.join(scratch, "run")
run(exe, ["-scene", "chain", "-n_particles", "3", "-radius", "6", "-ts_max_steps", "40",
          "-monitor_interval", "20", "-output_interval", "20"], out)
r = Run(out)
last, _ = r.fields(-1)
with h5py.File(r.frames[-1], "r") as f:
    ny, nx = f["phi_vapour"].shape
expected = {"times": list(r.times()), "fields": sorted(last), "cells": nx * ny,
            "extent": sorted([nx * 0.1, ny * 0.1]),
            "range": [float(last["phi_vapour"].min()), float(last["phi_vapour"].max())]}

png = os.path.join(scratch, "render.png")
script = os.path.join(scratch, "render.py")
with open(script, "w") as f:
    f.write(f'''
import json
from paraview.simple import *
r = OpenDataFile({os.path.join(out, "fields.xmf")!r})
times = list(r.TimestepValues)
r.UpdatePipeline(times[-1])
info = r.GetDataInformation()
b = info.GetBounds()
ext = [b[1] - b[0], b[3] - b[2], b[5] - b[4]]
flat = min(range(3), key=lambda k: ext[k])  # 2D data lie in one plane; look along its normal
v = GetActiveViewOrCreate("RenderView")
v.ViewSize = [480, 360]
v.OrientationAxesVisibility = 0
d = Show(r, v)
ColorBy(d, ("CELLS", "phi_vapour"))
d.RescaleTransferFunctionToDataRange(True)
c = [(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2]
pos = list(c)
pos[flat] += 10 * max(ext)
v.CameraFocalPoint = c
v.CameraPosition = pos
v.CameraViewUp = [0, 0, 1] if flat != 2 else [0, 1, 0]
v.ResetCamera()
SaveScreenshot({png!r}, v, ImageResolution=[480, 360])
print("PVRESULT " + json.dumps({{
    "reader": type(r).__name__, "times": times, "fields": sorted(r.CellData.keys()),
    "cells": info.GetNumberOfCells(), "extent": sorted(ext)[1:], "flat_axis": flat,
    "range": list(r.CellData["phi_vapour"].GetRange())}}))
''')
# Under load a fresh Xvfb sometimes refuses the first connection ("bad X server
# connection"): try up to three times, saying so; any other failure counts at once.
for attempt in range(3):
    p = subprocess.run(prefix + [pvpython, script], capture_output=True, text=True, timeout=120)
    if p.returncode == 0 or "bad X server connection" not in p.stdout + p.stderr:
        break
    print(f"pvpython attempt {attempt + 1}: the X server refused the connection; retrying")
res_line = [ln for ln in p.stdout.splitlines() if ln.startswith("PVRESULT ")]
expect(p.returncode == 0 and res_line, f"pvpython ran the script (exit {p.returncode})")
if not res_line:
    print(p.stdout[-3000:], p.stderr[-3000:])
    finish()
res = json.loads(res_line[0][len("PVRESULT "):])
print("pvpython:", res)
expect(np.allclose(res["times"], expected["times"], rtol=1e-12, atol=0),
       f"{len(res['times'])} time steps, the frames' times")
expect(res["fields"] == expected["fields"], f"cell fields {res['fields']}")
expect(res["cells"] == expected["cells"], f"{res['cells']} cells = nx·ny = {expected['cells']}")
expect(np.allclose(res["extent"], expected["extent"], rtol=1e-6),
       f"extent {res['extent']} = grid size × dx {expected['extent']}")
expect(np.allclose(res["range"], expected["range"], atol=1e-12),
       f"phi_vapour range {res['range']} = the HDF5 data's")
import matplotlib.image as mpimg  # noqa: E402

img = mpimg.imread(png)[..., :3] if os.path.exists(png) else np.zeros((1, 1, 3))
bg = img[0, 0]
shown = float((np.abs(img - bg).sum(axis=2) > 0.05).mean())
colours = len(np.unique((img * 255).astype(int).reshape(-1, 3), axis=0))
expect(img.shape[:2] == (360, 480), f"PNG rendered, {img.shape[1]}x{img.shape[0]}")
expect(shown > 0.2 and colours > 20,
       f"the render shows the field ({100 * shown:.0f}% of pixels, {colours} colours)")
finish()
