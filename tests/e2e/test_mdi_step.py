"""MDi and the time step (docs/model.md, "Grain motion"; issue 12 §2, issue 11 item 8).

1. Omega's scaling: with t_r << dt the constraint form absorbs the whole deficit whatever Omega
   is, so a run at 5x the paper's Omega gives the paper-Omega strain (t = 0.02, dt_factor 0.25,
   within 3 %; the relaxation form diverged there and the limiter hid it: -4.93 % instead of
   -5.76 %). The relaxation form at 5x Omega with emission allowed oscillates and the run
   stops with one line saying why (exit 2), at the stable step and at dt_factor 0.25 (a
   smaller step does not help: the saturated jump does not shrink with it); with the default
   absorb-only the overshoot cannot flip the jump, and the run gives the paper-Omega strain.
2. A last step shortened to land on -ts_max_time moves the grains by the velocity of a whole
   step times its own length: its max speed is that of the step before (within 3 %; it was
   dt/dt_short times larger), and its strain lies on the line between the unshortened run's
   two steps around it (within 1e-4 of one step's change, measured 2e-7; the shortened step
   moved a whole step's jump before).
"""
import numpy as np

import common
from common import Run, expect

exe, scratch = common.args()
base = ["-radius", 10, "-model", "mdi", "-output_interval", 100000, "-monitor_interval", 100000]

strain = {}
for name, extra in (("paper", []), ("omega5", ["-omega", 6.1e-5])):
    out = f"{scratch}/{name}"
    common.run(exe, base + ["-ts_max_time", 0.02, "-dt_factor", 0.25] + extra, out)
    strain[name] = Run(out).series["strain"][-1]
rel = strain["omega5"] / strain["paper"] - 1
expect(abs(rel) < 0.03, f"5x Omega: strain {strain['omega5']:+.5f} vs {strain['paper']:+.5f} ({100 * rel:+.2f} %)")
out = f"{scratch}/relaxation_omega5"
common.run(exe, base + ["-ts_max_time", 0.02, "-dt_factor", 0.25, "-absorption", "relaxation",
                        "-omega", 6.1e-5], out)
rel = Run(out).series["strain"][-1] / strain["paper"] - 1
expect(abs(rel) < 0.03, f"relaxation form, 5x Omega, absorb-only: within 3 % of the paper-Omega strain ({100 * rel:+.2f} %)")
for f in (1, 0.25):
    p = common.run(exe, base + ["-ts_max_time", 0.02, "-absorption", "relaxation", "-omega", 6.1e-5,
                                "-absorb_only", "false", "-dt_factor", f],
                   f"{scratch}/relaxation_omega5_emission_{f}", check=False)
    lines = [l for l in (p.stdout + p.stderr).splitlines() if "error" in l]
    expect(p.returncode == 2 and len(lines) == 1 and "oscillates" in lines[0],
           f"relaxation form at 5x Omega with emission, dt_factor {f}, stops (exit {p.returncode}): {lines}")

out = f"{scratch}/full"
common.run(exe, base + ["-ts_max_time", 0.0015, "-series_interval", 1], out)
full = Run(out).series
k = 100
t_end = full["time"][k] + 0.1 * (full["time"][k + 1] - full["time"][k])
out = f"{scratch}/short"
common.run(exe, base + ["-ts_max_time", repr(float(t_end)), "-series_interval", 1], out)
short = Run(out).series
expect(len(short["time"]) == k + 2 and abs(short["time"][-1] - t_end) < 1e-15,
       f"the last step is shortened to land on t = {t_end:.9g} ({short['dt'][-1] / full['dt'][k + 1]:.3f} of a step)")
v_prev, v_last = short["max_speed"][-2], short["max_speed"][-1]
expect(abs(v_last / v_prev - 1) < 0.03, f"max speed of the short step {v_last:.4f} vs the step before {v_prev:.4f}")
e_line = full["strain"][k] + 0.1 * (full["strain"][k + 1] - full["strain"][k])
step = abs(full["strain"][k + 1] - full["strain"][k])
dev = abs(short["strain"][-1] - e_line)
expect(step > 0 and dev < 1e-4 * step,
       f"short step's strain {short['strain'][-1]:+.9e} on the line {e_line:+.9e} "
       f"({dev / step:.1e} of one step's change {step:.2e})")
common.finish()
