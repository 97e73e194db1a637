"""The simplex projection treats every phase alike (docs/model.md): the grains' ∫φ converges in
ε/Δx at the default resolution.

Two DO particles of the same physical size (R = 1, ε = 0.4) at ε = 4Δx (the default, R = 10
voxels) and ε = 8Δx (R = 20 voxels), t = 0.02. Each grain's ∫φ grows a little as μ falls
(the solid takes up the vapour's χμ); the growth at 4Δx is within 30 % of that at 8Δx (the
Euclidean projection: +0.45 % and +0.36 %; a 16Δx run gives +0.35 %). The projection that
clipped the grain slots and let the vapour take the excess gave +0.99 % and +0.69 %: the
grains gained at every negative foot, more the coarser the grid.
"""
import csv

import common
from common import expect

exe, scratch = common.args()


def grain_gain(out):
    with open(f"{out}/grains.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    t0, t1 = rows[0]["time"], rows[-1]["time"]
    m0 = {r["id"]: float(r["mass"]) for r in rows if r["time"] == t0}
    m1 = {r["id"]: float(r["mass"]) for r in rows if r["time"] == t1}
    return [m1[i] / m0[i] - 1 for i in sorted(m0)]


gain = {}
for cells, radius, dx in ((4, 10, 0.1), (8, 20, 0.05)):
    out = f"{scratch}/eps_{cells}dx"
    common.run(exe, ["-radius", radius, "-dx", dx, "-eps_cells", cells, "-ts_max_time", 0.02,
                     "-output_interval", 100000, "-monitor_interval", 100000], out)
    gain[cells] = grain_gain(out)
    print(f"eps = {cells} dx: grain integral of phi grows by "
          + ", ".join(f"{100 * g:+.3f} %" for g in gain[cells]))
for i, (g4, g8) in enumerate(zip(gain[4], gain[8])):
    expect(g8 > 0 and abs(g4 / g8 - 1) < 0.3,
           f"grain {i}: growth at 4 dx {100 * g4:+.3f} % within 30 % of 8 dx {100 * g8:+.3f} %")
common.finish()
