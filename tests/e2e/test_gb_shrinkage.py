"""A circular grain inside another (no vapour): R² falls linearly with slope
2(d−1)γ_gb/τ_gb (MODEL.md §8). Diffusion is switched off (-D_gb 0 -D_vol 0): without vapour
the solid amount is uniform and μ stays 0, so it only sets the step, not the physics.
"""
import numpy as np

import common
from common import Run, expect
from pfsinter import grain_phi

exe, scratch = common.args()
dx = 0.1
for dim, radius in ((2, 20), (3, 10)):
    out = f"{scratch}/embedded_{dim}d"
    t_quarter = (radius * dx) ** 2 * 8.0 / (2 * (dim - 1) * 1.0) * 0.4  # 40 % of the area gone
    common.run(exe, ["-scene", "embedded", "-dim", dim, "-radius", radius, "-D_gb", 0, "-D_vol", 0,
                     "-ts_max_time", t_quarter, "-output_interval", 20, "-monitor_interval", 100000], out)
    r = Run(out)
    t, r2 = [], []
    for i in range(len(r.frames)):
        f, ti = r.fields(i)
        vol = grain_phi(f, 1).sum() * dx ** dim  # the inner grain (id 1)
        req = np.sqrt(vol / np.pi) if dim == 2 else (3 * vol / (4 * np.pi)) ** (1 / 3)
        t.append(ti)
        r2.append(req ** 2)
    t, r2 = np.array(t), np.array(r2)
    keep = t > 0.1 * t[-1]  # skip the start-up of the profile
    slope, icpt = np.polyfit(t[keep], r2[keep], 1)
    expected = -2.0 * (dim - 1) * 1.0 / 8.0
    lin = np.max(np.abs(np.polyval([slope, icpt], t[keep]) - r2[keep])) / r2[0]
    print(f"{dim}D: d(R^2)/dt = {slope:.5f}, expected {expected:.5f}, ratio {slope/expected:.4f}, "
          f"max deviation from a line {lin:.2e} of R0^2")
    expect(abs(slope / expected - 1) < 0.05, f"{dim}D: GB shrinkage slope within 5 % ({slope/expected:.4f})")
    expect(lin < 0.01, f"{dim}D: R^2 linear in time ({lin:.2e})")
common.finish()
