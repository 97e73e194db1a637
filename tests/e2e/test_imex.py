"""IMEX (TSARKIMEX, the mu diffusion implicit) against explicit Euler, on two MDi particles
R = 8 to t = 0.003 (issue 5):
- at the explicit limit (-imex_diffusion_factor 1) IMEX reproduces Euler's strain curve
  within 1 %;
- at 5x that step it runs without a rejection, keeps int c to 1e-9, and its strain error
  against Euler at half the step (the reference) is printed;
- -snes_fd_color gives the analytic Jacobian's result (tight solver tolerances);
- 1 vs 2 ranks give the same IMEX time series (<= 1e-8 relative);
- the same options run with -ts_type euler, rk, ssp, arkimex (scheme options of the other
  types are no error);
- -ts_adapt_type basic (rk 3bs, arkimex a2) keeps the explicit criteria as caps."""
import numpy as np

import common
from common import Run, expect
from pfsinter import dense_fields

exe, scratch = common.args()
BASE = ["-scene", "two_particle", "-radius", 8, "-model", "mdi", "-ts_max_time", 0.003,
        "-output_interval", 20, "-monitor_interval", 100000]
IMEX = ["-ts_type", "arkimex", "-ts_arkimex_type", "a2", "-dt_factor", 100]


def series(name, opts, nprocs=1):
    out = f"{scratch}/{name}"
    p = common.run(exe, BASE + opts, out, nprocs=nprocs)
    return Run(out).series, p


def strain_error(s, ref):
    """Largest |e(t) - e_ref(t)| over the reference's output times, relative to max |e_ref|."""
    e = np.interp(ref["time"], s["time"], s["strain"])
    return float(np.max(np.abs(e - ref["strain"])) / np.max(np.abs(ref["strain"])))


ref, _ = series("euler_half", ["-dt_factor", 0.5])
expl, _ = series("euler", [])
imex1, p1 = series("imex_1x", IMEX + ["-imex_diffusion_factor", 1])
imex5, p5 = series("imex_5x", IMEX + ["-imex_diffusion_factor", 5])

err1 = strain_error(imex1, expl)
expect(err1 < 0.01, f"IMEX at the explicit limit: strain curve within {100 * err1:.3f} % of Euler's (< 1 %)")
steps_ratio = len(expl["time"]) and (expl["step"][-1] / imex5["step"][-1])
expect(steps_ratio > 4.5, f"IMEX at 5x takes {steps_ratio:.2f}x fewer steps than Euler (> 4.5)")
expect("rejected" not in p5.stdout and np.all(np.isfinite(imex5["strain"])),
       "IMEX at 5x: no rejected step, finite strain")
drift = float(np.max(np.abs(imex5["mass_drift"])))
expect(drift < 1e-9, f"IMEX at 5x: |drift of int c| {drift:.2e} <= 1e-9")
print(f"measured: strain error vs Euler at f = 0.5: Euler f = 1 {100 * strain_error(expl, ref):.2f} %, "
      f"IMEX 1x {100 * strain_error(imex1, ref):.2f} %, IMEX 5x {100 * strain_error(imex5, ref):.2f} %")

# Finite-difference colouring of the same Jacobian pattern: the same result.
tight = ["-snes_rtol", 1e-12, "-snes_atol", 1e-9, "-ksp_rtol", 1e-12, "-ksp_atol", 1e-13,
         "-ts_max_time", 0.0005, "-imex_diffusion_factor", 5]
an, _ = series("analytic", IMEX + tight)
fd, _ = series("fd_color", IMEX + tight + ["-snes_fd_color"])
# Per grain (φ of each grain id), φ_V, μ and c: the two runs' entry lists may differ where a φ is 0.
fa = dense_fields(Run(f"{scratch}/analytic").fields()[0])
ff = dense_fields(Run(f"{scratch}/fd_color").fields()[0])
expect(sorted(fa) == sorted(ff), f"the same grains in both final frames ({sorted(fa)} vs {sorted(ff)})")
dfield = max(float(np.max(np.abs(fa[k] - ff[k])) / max(1e-30, float(np.max(np.abs(fa[k]))))) for k in fa
             if k in ff)
expect(dfield < 1e-8, f"-snes_fd_color vs analytic Jacobian: final fields agree to {dfield:.1e} (<= 1e-8)")

# Ranks.
r1, _ = series("ranks1", IMEX + tight)
r2, _ = series("ranks2", IMEX + tight, nprocs=2)
worst = 0.0
for key in ("time", "solid_amount", "strain", "free_energy", "neck"):
    a, b = r1[key], r2[key]
    worst = max(worst, float(np.max(np.abs(a - b) / np.maximum(np.abs(a), 1e-30))))
expect(len(r1["time"]) == len(r2["time"]) and worst < 1e-8,
       f"IMEX 1 vs 2 ranks: time series agree to {worst:.1e} relative (<= 1e-8)")

# One options file, every scheme (scheme options of other types are not "unused").
with open(f"{scratch}/all.opts", "w") as f:
    f.write("-ts_arkimex_type a2\n-ts_rk_type 3bs\n-imex_diffusion_factor 2\n")
for ts in ("euler", "rk", "ssp", "arkimex"):
    p = common.run(exe, BASE + ["-options_file", f"{scratch}/all.opts", "-ts_type", ts,
                                "-ts_max_time", 0.0003], None, check=False)
    expect(p.returncode == 0 and "done:" in p.stdout, f"-ts_type {ts} from the same options file: exit {p.returncode}")

# Adaptive steps: the explicit criteria remain caps.
for opts in (["-ts_type", "rk", "-ts_rk_type", "3bs"], IMEX + ["-imex_diffusion_factor", 5]):
    s, p = series("adapt_" + opts[1], opts + ["-ts_adapt_type", "basic", "-ts_max_time", 0.001,
                                                "-output_interval", 1])
    capped = set(s["dt_limit"][1:]) <= {"adapt", "phase", "diffusion", "end", "rejected"}
    # Explicit rk at its stability cap has a small error: the controller never needs to cut
    # there. IMEX at 5x the diffusion limit: it does.
    proposes = "adapt" in set(s["dt_limit"]) or opts[1] == "rk"
    expect(p.returncode == 0 and np.all(np.isfinite(s["strain"])) and proposes and capped,
           f"-ts_adapt_type basic with {' '.join(map(str, opts[:4]))}: runs, limits {sorted(set(s['dt_limit'][1:]))}")
common.finish()
