"""-gb_response_interval N (MDi, constraint form): the boundaries' response R_b is measured on
every N-th velocity update and reused in between.
1. The summary counts the measurements: ceil(updates / N).
2. The density moves, but little: 30 grains (pfsinter-pack seed 1, R = 6), 30 steps, N = 3
   against N = 1 differ by more than round-off and by at most 1e-5 relative (measured 8e-7
   after 100 steps; docs/tradeoff.md has the long runs).
3. The same on 1 and 2 ranks (<= 1e-8 relative).
4. A restart from a checkpoint between two measurements continues bit-identically: the reused
   responses and the count since the last measurement are in the checkpoint."""
import os
import re

import numpy as np

import common
from common import Run, expect

exe, scratch = common.args()
pack = os.path.join(os.path.dirname(exe), "pfsinter-pack")
cloud = f"{scratch}/mono30.cloud"
common.run(pack, ["-n", 30, "-seed", 1, "-output", cloud])
base = ["-scene", "packing", "-packing", cloud, "-radius", 6, "-model", "mdi", "-series_interval", 5,
        "-output_interval", 1000, "-monitor_interval", 100000]


def run(tag, extra, nprocs=1):
    out = f"{scratch}/{tag}"
    p = common.run(exe, base + extra, out, nprocs=nprocs)
    return p, out


_, o1 = run("every", ["-ts_max_steps", 30])
p3, o3 = run("third", ["-ts_max_steps", 30, "-gb_response_interval", 3])
count = re.findall(r"^pfsinter: -gb_response_interval 3: the boundaries' response measured on "
                   r"(\d+) of (\d+) velocity updates", p3.stdout, re.M)
expect(count == [("10", "30")], f"the summary: R measured on 10 of 30 updates ({count})")

d1, d3 = Run(o1).series["density"], Run(o3).series["density"]
rel = np.max(np.abs(d3 - d1) / d1)
print(f"N = 3 against N = 1: density max relative difference {rel:.2e}")
expect(len(d1) == len(d3) and 1e-13 < rel <= 1e-5,
       f"N = 3 moves the density by more than round-off and at most 1e-5 ({rel:.1e})")

_, o32 = run("third_2ranks", ["-ts_max_steps", 30, "-gb_response_interval", 3], nprocs=2)
rel2 = np.max(np.abs(Run(o32).series["density"] - d3) / d3)
expect(rel2 <= 1e-8, f"N = 3 on 1 and 2 ranks: density max relative difference {rel2:.1e}")

# Checkpoint at step 14: updates 13 measured, 14 reused, so the restart starts mid-cycle.
first = ["-gb_response_interval", 3, "-checkpoint_interval", 14]
_, ocut = run("cut", ["-ts_max_steps", 14] + first)
p = common.run(exe, base + ["-ts_max_steps", 30, "-gb_response_interval", 3, "-output", ocut,
                           "-restart", ocut])
expect("restarted from" in p.stdout, "the run continued from its step-14 checkpoint")
with open(os.path.join(o3, "grains.csv")) as fa, open(os.path.join(ocut, "grains.csv")) as fb:
    expect(fa.read() == fb.read(), "restarted mid-cycle: grains.csv identical to the uninterrupted run")
a, b = Run(o3).series, Run(ocut).series
same = all(np.array_equal(a[k], b[k], equal_nan=True) for k in ("time", "density", "box_strain", "free_energy"))
expect(same, "restarted mid-cycle: time, density, box strain and F identical")
common.finish()
