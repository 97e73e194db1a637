"""-diffusion_substeps (the mu diffusion sub-cycled after the phase step, diffusion_substeps.hpp)
on the 16-disc MDi chain of options/validation/disc_chain_16_mdi.opts to t = 0.005:
- with N = 4 the step is about 3.7x Euler's (the phase-field limit caps it below 4x);
- the split converges at first order in the step: the strain differences between dt_factor
  1, 0.5 and 0.25 halve, and its limit (Richardson, from 0.5 and 0.25) is plain Euler's within
  0.2 %;
- int c is kept (drift <= 1e-12), 1 and 2 ranks give the same series (<= 1e-10);
- a restarted run reports its own substeps per attempt (N, not diluted by the steps before);
- with -ts_type rk it is a one-line error that names the option."""
import os

import numpy as np

import common
from common import Run, expect

exe, scratch = common.args()
here = os.path.dirname(os.path.abspath(__file__))
OPTS = os.path.join(here, "..", "..", "options", "validation", "disc_chain_16_mdi.opts")
BASE = ["-options_file", OPTS, "-ts_max_time", 0.005, "-output_interval", 1000000,
        "-series_interval", 10, "-monitor_interval", 100000]


def run(name, n, f, nprocs=1):
    out = f"{scratch}/{name}"
    p = common.run(exe, BASE + ["-diffusion_substeps", n, "-dt_factor", f], out, nprocs=nprocs)
    return Run(out).series, p


plain, _ = run("n1_f1", 1, 1)
plain_h, _ = run("n1_f05", 1, 0.5)
plain_q, _ = run("n1_f025", 1, 0.25)
s1, p1 = run("n4_f1", 4, 1)
s2, _ = run("n4_f05", 4, 0.5)
s4, _ = run("n4_f025", 4, 0.25)

ratio = plain["step"][-1] / s1["step"][-1]
expect(3.0 < ratio < 4.0, f"N = 4 takes {ratio:.2f}x fewer steps than plain Euler (3 to 4: the phase limit caps it)")
expect("diffusion substeps" in p1.stdout, "the run reports its substeps")
e = [float(s["strain"][-1]) for s in (s1, s2, s4)]
d1, d2 = abs(e[0] - e[1]), abs(e[1] - e[2])
expect(d2 > 0 and 1.5 < d1 / d2 < 3.0,
       f"first order in the step: strain {e[0]:.6e}, {e[1]:.6e}, {e[2]:.6e} at dt_factor 1, 0.5, 0.25; "
       f"differences {d1:.2e} / {d2:.2e} = {d1 / max(d2, 1e-300):.2f} (1.5 to 3)")
# First order: the limit is 2 e(Δt/4) − e(Δt/2) for both.
ref = 2 * float(plain_q["strain"][-1]) - float(plain_h["strain"][-1])
lim = 2 * e[2] - e[1]
off = abs(lim - ref) / abs(ref)
expect(off < 2e-3, f"the limits agree: N = 4 {lim:.6e}, plain {ref:.6e} ({100 * off:.3f} %, < 0.2 %)")
print(f"measured: end strain error against plain Euler's limit: plain at dt_factor 1 / 0.5 / 0.25 "
      + " / ".join(f"{100 * abs(float(s['strain'][-1]) - ref) / abs(ref):.2f} %" for s in (plain, plain_h, plain_q))
      + ", N = 4 at 1 / 0.5 / 0.25: " + " / ".join(f"{100 * abs(x - ref) / abs(ref):.2f} %" for x in e))
drift = max(float(np.max(np.abs(s["mass_drift"]))) for s in (s1, s2, s4))
expect(drift <= 1e-12, f"|drift of int c| {drift:.1e} <= 1e-12")

r2, _ = run("n4_f1_2ranks", 4, 1, nprocs=2)
worst = 0.0
for key in ("time", "solid_amount", "strain", "free_energy", "density"):
    a, b = s1[key], r2[key]
    worst = max(worst, float(np.max(np.abs(a - b) / np.maximum(np.abs(a), 1e-30))))
expect(len(s1["time"]) == len(r2["time"]) and worst <= 1e-10,
       f"1 vs 2 ranks: the series agree to {worst:.1e} relative (<= 1e-10)")

import re
out = f"{scratch}/n4_restart"
common.run(exe, BASE + ["-diffusion_substeps", 4, "-checkpoint_interval", 20, "-ts_max_time", 0.004], out)
p = common.run(exe, BASE + ["-diffusion_substeps", 4, "-restart", out, "-output", out])
m = re.search(r"diffusion substeps in (\d+) step attempts \(([0-9.]+) each\)", p.stdout)
expect("restarted from" in p.stdout and m is not None and int(m.group(1)) > 0
       and 3.0 <= float(m.group(2)) <= 4.0,
       f"after a restart the substeps per attempt are this run's: {m.group(0) if m else p.stdout[-300:]!r} (3 to 4)")
# The contact solve's time and iterations are checkpointed for the series; the summary gives
# this run's share: fewer iterations than the whole run from t = 0, GB integrals not negative.
its = lambda text: int(re.search(r"contact solve: LSQR \S+ s, (\d+) iterations", text).group(1))
gb = float(re.search(r"GB integrals (\S+) s", p.stdout).group(1))
expect(0 < its(p.stdout) < its(p1.stdout) and gb >= 0,
       f"the restarted run's summary is its own: {its(p.stdout)} LSQR iterations against {its(p1.stdout)} "
       f"from t = 0, GB integrals {gb} s >= 0")

p = common.run(exe, BASE + ["-diffusion_substeps", 4, "-ts_type", "rk"], f"{scratch}/rk", check=False)
lines = [l for l in p.stderr.splitlines() if l.strip()]
expect(p.returncode != 0 and len(lines) == 1 and "-diffusion_substeps" in lines[0]
       and "PETSC ERROR" not in p.stderr,
       f"-ts_type rk: one line naming the option, non-zero exit (got {p.returncode}: {p.stderr.strip()!r})")
expect(not os.path.exists(f"{scratch}/rk/timeseries.csv"), "the refused run wrote no output")
common.finish()
