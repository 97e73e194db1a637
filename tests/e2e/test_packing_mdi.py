"""MDi on packings (issue 6).
1. Two touching spheres from a .cloud file approach under MDi, whichever is listed first and
   along x or the diagonal. (The packing's μ start was 2γ_s/R of -radius while the spheres are
   built with R + neck: supersaturated, the GBs stayed above μ̂ and MDi pushed them apart.)
2. The 51-grain packing on 1 and 2 ranks: the same density curve (<= 1e-8 relative), and the
   same label-field grains, contacts and coordination number.
3. Start-up (issue 15): a generated monodisperse 30-grain packing (pfsinter-pack, seed 1) under
   MDi's defaults for 100 steps at R = 6: the density never falls below its start by more than
   1e-3 and ends above it, int c drifts <= 1e-10, and 1 and 2 ranks give the same density.
4. -gb_response_floor: the summary's count of floored boundary updates, equal on 1 and 2 ranks."""
import math
import os
import re

import numpy as np

import common
from common import Run, expect

exe, scratch = common.args()
pair = {"ordered": "10,10,10,10\n30,10,10,10\n", "swapped": "30,10,10,10\n10,10,10,10\n",
        "diagonal": "10,10,10,10\n21.547,21.547,21.547,10\n"}
for name, text in pair.items():
    cloud = f"{scratch}/{name}.cloud"
    os.makedirs(scratch, exist_ok=True)
    with open(cloud, "w") as f:
        f.write(text)
    out = f"{scratch}/pair_{name}"
    common.run(exe, ["-scene", "packing", "-packing", cloud, "-radius", 6, "-model", "mdi",
                     "-ts_max_steps", 60, "-output_interval", 60, "-monitor_interval", 100000], out)
    a, b = common.read_grains(out, 0), common.read_grains(out, 1)
    dist = [math.dist([float(a[i][k]) for k in "xyz"], [float(b[i][k]) for k in "xyz"]) for i in (0, -1)]
    rel = dist[1] / dist[0] - 1
    print(f"{name}: centre distance {dist[0]:.6f} -> {dist[1]:.6f} ({rel:+.2e})")
    expect(rel < -1e-4, f"{name}: the two spheres approach under MDi ({rel:+.2e})")

packing = os.path.join(os.path.dirname(__file__), "..", "..", "data", "packings", "51particles.cloud")
series = []
for n in (1, 2):
    out = f"{scratch}/p51_{n}"
    common.run(exe, ["-scene", "packing", "-packing", packing, "-radius", 6, "-eps_cells", 3,
                     "-model", "mdi", "-ts_max_steps", 30, "-series_interval", 10,
                     "-output_interval", 1000, "-monitor_interval", 100000, "-coord_margin", 1],
               out, nprocs=n)
    series.append(Run(out).series)
for key in ("time", "density", "free_energy", "coordination"):
    a, b = series[0][key], series[1][key]
    rel = np.max(np.abs(a - b) / np.maximum(np.abs(a), 1e-300))
    expect(len(a) == len(b) == 4 and rel <= 1e-8, f"51 grains: {key} on 1 and 2 ranks, max rel diff {rel:.1e}")
for key in ("grains", "contacts", "coord_grains"):
    expect(np.array_equal(series[0][key], series[1][key]), f"51 grains: {key} equal on 1 and 2 ranks")
# ∫c of the initial state is a compensated sum: equal on 1 and 2 ranks to an ulp or two (the
# plain running sum differed by 2e-12, and the mass drift jumped by that on a restart with
# another rank count).
c0 = [series[n]["solid_amount"][0] for n in (0, 1)]
expect(abs(c0[0] - c0[1]) <= 4e-16 * abs(c0[0]), f"51 grains: int c at t = 0 on 1 and 2 ranks {c0[0]!r} {c0[1]!r}")
s = series[0]
print("51 grains: density", np.round(s["density"], 6), "contacts", s["contacts"], "coordination",
      np.round(s["coordination"], 3), "of", s["coord_grains"], "inner grains")
expect(np.all(s["grains"] == 51), "every grain labels cells")
# A packing has no first and last grain: no two-grain strain, but the density box's strain.
expect(np.all(np.isnan(s["strain"])) and np.all(np.isnan(s["rigid_strain"])),
       "packing: the first/last-grain strain is not reported (nan)")
expect(s["box_strain"][0] == 0 and np.all(np.isfinite(s["box_strain"])),
       f"packing: box strain reported from 0 ({s['box_strain']})")
expect(np.all(s["coordination"] > 1) and np.all(s["coordination"] < 14), "coordination within (1, 14)")

pack = os.path.join(os.path.dirname(exe), "pfsinter-pack")
cloud30 = f"{scratch}/mono30.cloud"
common.run(pack, ["-n", 30, "-seed", 1, "-output", cloud30])
start = []
for n in (1, 2):
    out = f"{scratch}/mono30_{n}"
    common.run(exe, ["-scene", "packing", "-packing", cloud30, "-radius", 6, "-model", "mdi",
                     "-ts_max_steps", 100, "-series_interval", 5, "-output_interval", 1000,
                     "-monitor_interval", 100000], out, nprocs=n)
    start.append(Run(out).series)
d = start[0]["density"]
dip = d[0] - d.min()
print("30 grains: density", np.round(d[::4], 6))
expect(dip <= 1e-3 and d[-1] > d[0], f"30 grains, MDi start-up: density falls by {dip:.1e} at most, "
       f"{d[0]:.5f} -> {d[-1]:.5f}")
drift = np.max(np.abs(start[0]["mass_drift"]))
expect(drift <= 1e-10, f"30 grains: int c drift {drift:.1e}")
rel = np.max(np.abs(start[0]["density"] - start[1]["density"]) / start[0]["density"])
expect(len(start[1]["density"]) == len(d) and rel <= 1e-8, f"30 grains: density on 1 and 2 ranks, max rel diff {rel:.1e}")
# -gb_response_floor 1 floors every boundary whose response is below the mean (docs/model.md
# §5): the summary counts them, the same on 1 and 2 ranks (the mean is over all boundaries).
floored = []
for n in (1, 2):
    p = common.run(exe, ["-scene", "packing", "-packing", cloud30, "-radius", 6, "-model", "mdi",
                         "-gb_response_floor", 1, "-ts_max_steps", 10, "-output_interval", 1000,
                         "-monitor_interval", 100000], f"{scratch}/floor1_{n}", nprocs=n)
    line = re.findall(r"^pfsinter: -gb_response_floor 1\.?: (\d+) boundary updates", p.stdout, re.M)
    floored.append(int(line[0]) if len(line) == 1 else -1)
expect(floored[0] > 0 and floored[0] == floored[1],
       f"30 grains, floor 1: the summary counts floored boundary updates, 1 and 2 ranks {floored}")
common.finish()
