"""Step rejection (issue 5), two MDi particles R = 8:
- explicit Euler at 2x the stable step stops with a one-line message or recovers by rejection;
  no NaN reaches any output;
- a NaN injected into one cell of the RHS (-test_nan_step) is caught and the step retried
  (euler: rolled back by the post-step; rk, arkimex: rejected inside the step), the run
  finishes, no NaN in the output;
- injected at every attempt (-test_nan_repeat): the run stops with exit 2 and a message naming
  the step, and the last good state (the step before) is written, finite;
- bad input of the new options: a one-line error naming the option, exit 1, no output."""
import glob
import os

import h5py
import numpy as np

import common
from common import Run, expect

exe, scratch = common.args()
BASE = ["-scene", "two_particle", "-radius", 8, "-model", "mdi", "-ts_max_time", 0.002,
        "-output_interval", 1, "-monitor_interval", 100000]
IMEX = ["-ts_type", "arkimex", "-ts_arkimex_type", "a2", "-dt_factor", 100, "-imex_diffusion_factor", 5]


def all_finite(out):
    """Every dataset of every field file and every number of timeseries.csv is finite."""
    for fn in glob.glob(os.path.join(out, "fields_*.h5")):
        with h5py.File(fn, "r") as f:
            for k in f.keys():
                if not np.all(np.isfinite(f[k][()])):
                    return False
    s = Run(out).series
    return all(np.all(np.isfinite(v)) for k, v in s.items() if v.dtype.kind == "f"
               and k not in ("strain", "coordination") and not k.startswith("rrmse"))  # NaN = undefined


def last_step(out):
    return max(int(os.path.basename(f)[7:-3]) for f in glob.glob(os.path.join(out, "fields_*.h5")))


out = f"{scratch}/f2"
p = common.run(exe, BASE + ["-dt_factor", 2], out, check=False)
msg = [ln for ln in p.stderr.splitlines() if ln.startswith("pfsinter: error:")]
# MDi may stop first: the unstable fields make its jumps oscillate (one line naming it).
stopped = (p.returncode == 2 and len(msg) == 1 and ("rejected" in msg[0] or "oscillates" in msg[0])
           and "last good state" in msg[0])
recovered = p.returncode == 0 and "rejected" in p.stdout
expect((stopped or recovered) and all_finite(out),
       f"explicit f = 2: {'stopped: ' + msg[0] if stopped else 'recovered' if recovered else 'exit %d' % p.returncode}; output finite")

for name, opts in (("euler", []), ("rk", ["-ts_type", "rk"]), ("arkimex", IMEX)):
    out = f"{scratch}/nan_{name}"
    p = common.run(exe, BASE + opts + ["-test_nan_step", 5], out, check=False)
    s = Run(out).series
    expect(p.returncode == 0 and "rejected" in p.stdout and all_finite(out) and s["time"][-1] >= 0.002 * (1 - 1e-9),
           f"{name}: NaN injected at step 5 caught and retried; run finished, output finite")

    out = f"{scratch}/nan_repeat_{name}"
    p = common.run(exe, BASE + opts + ["-test_nan_step", 5, "-test_nan_repeat"], out, check=False)
    msg = [ln for ln in p.stderr.splitlines() if ln.startswith("pfsinter: error:")]
    ok = p.returncode == 2 and len(msg) == 1 and "step 6" in msg[0] and "rejected" in msg[0]
    expect(ok and last_step(out) == 5 and all_finite(out),
           f"{name}: NaN at every attempt: exit {p.returncode}, {msg[0] if msg else 'no message'}; "
           f"last written step {last_step(out)} (5), finite")

cases = [
    (["-max_rejections", "-1"], "-max_rejections"),
    (["-reject_violation", "0"], "-reject_violation"),
    (["-imex_diffusion_factor", "abc"], "-imex_diffusion_factor"),
    (["-imex_diffusion_factor", "-2"], "-imex_diffusion_factor"),
    (["-test_nan_step", "-2"], "-test_nan_step"),
    (["-test_nan_repeat", "perhaps"], "-test_nan_repeat"),
    (["-ts_type", "beuler"], "-ts_type"),
    (["-ts_type", "arkimex", "-ts_arkimex_fully_implicit"], "-ts_arkimex_fully_implicit"),
]
for i, (opts, name) in enumerate(cases):
    out = f"{scratch}/bad_{i}"
    p = common.run(exe, BASE[:6] + opts + ["-output", out], None, check=False)
    err = [ln for ln in p.stderr.strip().splitlines() if ln.strip()]
    one_line = len(err) == 1 and err[0].startswith("pfsinter: error:") and name in err[0]
    expect(p.returncode == 1 and one_line and not os.path.exists(out),
           f"{' '.join(opts)}: exit {p.returncode}, stderr {err!r}")
common.finish()
