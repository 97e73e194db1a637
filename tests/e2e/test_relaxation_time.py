"""MDi relaxation time t_r from 1e-12 to 1e2 (MODEL.md §5.3): every run is stable (finite,
on the simplex, ∫c kept), and the shrinkage stops changing once t_r ≪ Δt (≈1.4e-5):
t_r = 1e-12 and 1e-8 agree to 0.5 %; t_r = 1e-4 is within 5 % of them, larger t_r shrink
less (absorption-limited), and t_r = 1e2 is DO-like (within 2 % of the DO strain)."""
import numpy as np

import common
from common import Run, expect

exe, scratch = common.args()
base = ["-radius", 10, "-ts_max_time", 0.02, "-output_interval", 500, "-monitor_interval", 100000]
strain = {}
for tr in ("1e-12", "1e-8", "1e-4", "1e-2", "1e2"):
    out = f"{scratch}/tr_{tr}"
    common.run(exe, base + ["-model", "mdi", "-t_r", tr], out)
    r = Run(out)
    s = r.series
    strain[tr] = s["strain"][-1]
    err, lo, hi = common.simplex_error(r.fields()[0])
    ok = np.all(np.isfinite(s["strain"])) and err < 1e-12 and lo >= 0 and np.max(np.abs(s["mass_drift"])) < 1e-12
    expect(ok, f"t_r = {tr}: stable, strain {strain[tr]:+.5f}")
out = f"{scratch}/do"
common.run(exe, base + ["-model", "do"], out)
do = Run(out).series["strain"][-1]
print(f"DO strain {do:+.5f}")
expect(abs(strain["1e-12"] / strain["1e-8"] - 1) < 0.005, "t_r = 1e-12 and 1e-8 agree within 0.5 % (t_r << dt)")
expect(abs(strain["1e-4"] / strain["1e-8"] - 1) < 0.05, "t_r = 1e-4 within 5 % of the saturated rate")
expect(abs(strain["1e-2"]) < abs(strain["1e-4"]) and abs(strain["1e2"]) < abs(strain["1e-2"]),
       "larger t_r shrink less")
expect(abs(strain["1e2"] / do - 1) < 0.02, f"t_r = 1e2 is DO-like ({strain['1e2'] / do - 1:+.4f})")
common.finish()
