"""The paper's chain result at CI size (MODEL.md §8; the full study is
bench/validation_chains.sh): disc chains R = 8, D = 1.5R, t = 0.01.
MDi: the strain changes by < 5 % from n = 16 to 32, the velocity profile is linear in X_r
(R² ≥ 0.99 at n = 32; with LSQR the end contacts bend it at n = 16, R² ≈ 0.98 — measured,
see docs/validation.md; the linear fit is linear by construction). ADV-μ: the strain changes
clearly more (it falls like 1/n) and its profile is far from linear."""
import csv
import os

import numpy as np

import common
from common import Run, expect

exe, scratch = common.args()


def last_velocity_profile(out):
    with open(os.path.join(out, "grains.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    t = max(float(r["time"]) for r in rows)
    x = np.array([float(r["x"]) for r in rows if float(r["time"]) == t])
    v = np.array([float(r["vx"]) for r in rows if float(r["time"]) == t])
    xr = (x - x[0]) / (x[-1] - x[0])
    fit = np.polyval(np.polyfit(xr, v, 1), xr)
    return 1 - np.sum((v - fit) ** 2) / np.sum((v - v.mean()) ** 2)


# The block chain's touching blocks form GBs from t = 0 (each block meets its neighbours).
out = f"{scratch}/blocks"
common.run(exe, ["-options_file", os.path.join(os.path.dirname(__file__), "..", "..", "options", "validation",
                                              "block_chain_4_mdi.opts"),
                 "-ts_max_steps", 1, "-output_interval", 1, "-monitor_interval", 100000], out)
contacts = [int(common.read_grains(out, g)[0]["contacts"]) for g in range(4)]
expect(contacts == [1, 2, 2, 1], f"block chain: contacts per grain at t = 0 {contacts} == [1, 2, 2, 1]")

res = {}
for model in ("mdi", "advmu"):
    for n in (16, 32):
        out = f"{scratch}/{model}_{n}"
        common.run(exe, ["-scene", "chain", "-n_particles", n, "-radius", 8, "-distance", 12, "-model", model,
                         "-ts_max_time", 0.01, "-output_interval", 10000, "-monitor_interval", 100000], out)
        res[(model, n)] = (Run(out).series["strain"][-1], last_velocity_profile(out))
        print(f"{model} n={n}: strain {res[(model, n)][0]:+.5f}, R^2 of v(X_r) {res[(model, n)][1]:.5f}")
ch_mdi = abs(res[("mdi", 32)][0] / res[("mdi", 16)][0] - 1)
ch_adv = abs(res[("advmu", 32)][0] / res[("advmu", 16)][0] - 1)
expect(ch_mdi < 0.05, f"MDi strain changes {100 * ch_mdi:.1f} % from n = 16 to 32 (< 5 %)")
expect(ch_adv > 3 * ch_mdi and ch_adv > 0.1, f"ADV-mu changes clearly more: {100 * ch_adv:.1f} %")
expect(res[("mdi", 32)][1] >= 0.99, f"MDi velocity profile linear in X_r at n = 32 (R^2 {res[('mdi', 32)][1]:.4f} >= 0.99)")
expect(res[("mdi", 32)][1] > res[("mdi", 16)][1], "MDi profile straightens with n (end effects)")
expect(max(res[("advmu", 16)][1], res[("advmu", 32)][1]) < 0.9, "ADV-mu velocity profile is not linear (R^2 < 0.9)")
common.finish()
