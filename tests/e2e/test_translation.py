"""A single grain with an imposed constant velocity (-test_velocity, test only) translates at
that velocity within 2 % and keeps its area within 1 % over a distance of 5 radii; ∫c is
conserved (MODEL.md §3: grain advection outside λ, the excess form of the solid flux,
van Leer reconstruction). R = 20 voxels: the area loss of the limited scheme falls with
resolution (≈1.8 % at R = 10, 0.8 % at R = 20; docs/validation.md)."""
import numpy as np

import common
from common import Run, expect

exe, scratch = common.args()
R, v = 20, 100.0
t_end = 5 * R * 0.1 / v
out = f"{scratch}/translate"
common.run(exe, ["-scene", "single", "-radius", R, "-test_velocity", f"{v},0", "-nx", 6 * 2 * R + 20,
                 "-ts_max_time", t_end, "-output_interval", 100000, "-monitor_interval", 100000], out)
r = Run(out)
g = common.read_grains(out)
x0, x1 = g[0]["x"], g[-1]["x"]
speed = (x1 - x0) / g[-1]["time"]
area = g[-1]["mass"] / g[0]["mass"] - 1
print(f"travelled {x1 - x0:.4f} = {(x1 - x0) / (R * 0.1):.2f} R; speed {speed:.3f} (imposed {v}); area change {area:+.4f}")
expect((x1 - x0) >= 4.99 * R * 0.1, "the grain travelled 5 radii")
expect(abs(speed / v - 1) < 0.02, f"speed within 2 % ({speed / v - 1:+.4f})")
expect(abs(area) < 0.01, f"area kept within 1 % ({area:+.4f})")
drift = np.max(np.abs(r.series["mass_drift"]))
expect(drift < 1e-12, f"solid amount conserved ({drift:.1e})")
f, _ = r.fields()
err, lo, hi = common.simplex_error(f)
expect(err < 1e-12 and lo >= 0 and hi <= 1, f"simplex holds after advection ({err:.1e})")
common.finish()
