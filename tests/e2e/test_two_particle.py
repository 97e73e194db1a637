"""Two particles under the DO model (MODEL.md §8).

1. The default geometry (R = 10 voxels, GB from t = 0): the neck grows monotonically, the
   centres approach, the free energy never rises, Σφ = 1 and 0 ≤ φ ≤ 1, ∫c drift ≤ 1e-6.
2. Dihedral angle: started from two circles whose GB meets the surfaces at 141°
   (centres R/1.5 apart, R = 12 voxels), the pair relaxes to the equilibrium
   2 arccos(γ_gb / 2γ_s) = 151.0°, measured on the fields (circle fits of the free surfaces).
"""
import numpy as np

import common
from common import Run, expect
from pfsinter.analysis import dihedral_angle

exe, scratch = common.args()

out = f"{scratch}/default"
common.run(exe, ["-ts_max_time", 0.05, "-output_interval", 200, "-monitor_interval", 100000], out)
r = Run(out)
s = r.series
neck, dist, F = s["neck"], s["centre_distance"], s["free_energy"]
expect(np.all(np.diff(neck) > 0), f"neck grows monotonically ({neck[0]:.4f} -> {neck[-1]:.4f})")
expect(np.all(np.diff(dist) < 0), f"centres approach ({dist[0]:.4f} -> {dist[-1]:.4f})")
expect(np.all(np.diff(F) <= 1e-12 * abs(F[0])), f"free energy never rises ({F[0]:.5f} -> {F[-1]:.5f})")
c0 = r.fields(0)[0]["c"].sum() * 0.1 ** 2
expect(s["solid_amount"][0] > 0 and abs(s["solid_amount"][0] / c0 - 1) < 1e-12,
       f"solid amount {s['solid_amount'][0]:.6f} is the sum of the stored c ({c0:.6f})")
drift = np.max(np.abs(s["mass_drift"]))
expect(drift <= 1e-6, f"relative drift of the solid amount {drift:.2e} <= 1e-6")
worst = (0.0, 0.0, 1.0)
for i in range(len(r.frames)):
    err, lo, hi = common.simplex_error(r.fields(i)[0])
    worst = (max(worst[0], err), min(worst[1], lo), max(worst[2], hi))
expect(worst[0] < 1e-12 and worst[1] >= 0 and worst[2] <= 1,
       f"simplex in every output: |sum-1| {worst[0]:.1e}, min {worst[1]}, max {worst[2]}")

out = f"{scratch}/dihedral"
common.run(exe, ["-radius", 12, "-distance", 8, "-ts_max_time", 1.5, "-output_interval", 100000,
                 "-monitor_interval", 100000], out)
r = Run(out)
start, _ = dihedral_angle(r.fields(0)[0], 0.1, 0.5)
end, both = dihedral_angle(r.fields(-1)[0], 0.1, 0.5)
print(f"dihedral angle: {start:.2f} at t = 0, {end:.2f} at t = {r.fields(-1)[1]} ({both})")
expect(abs(start - 141.06) < 1.0, f"initial geometry has the intended 141 deg ({start:.2f})")
expect(abs(end - 151.04) <= 3.0, f"equilibrium dihedral angle 151 +- 3 deg ({end:.2f})")
common.finish()
