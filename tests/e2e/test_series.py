"""What the time series and the end-of-run summary say (issue 11):
- `-series_dt T` puts rows at t = kT exactly, so two runs (LSQR and the linear fit) can be
  compared row by row; the steps land on those times.
- the contact solve is reported apart from the GB integrals: cumulative `solve_seconds`,
  `lsqr_iterations` and `wall_seconds` in timeseries.csv, and one summary line per method;
  `-displacement both` ends with one line of RRMSE per dimension (max and last) and both times.
- RRMSE is undefined (nan) in a dimension the scene does not move in (a chain's y), not a
  ratio of round-off.
- a row's strain means the first/last grain of a chain; the progress line is printed once at
  the last step; a contact that opens or closes is logged.
"""
import re

import numpy as np

import common
from common import Run, expect

exe, scratch = common.args()
chain = ["-scene", "chain", "-n_particles", 4, "-radius", 8, "-distance", 12, "-model", "mdi",
         "-ts_max_time", 0.003, "-output_interval", 100000, "-monitor_interval", 40]

# -series_dt: rows at 0, 0.001, 0.002, 0.003 for both methods, at the same times to round-off.
runs = {}
for method in ("lsqr", "linear", "both"):
    out = f"{scratch}/chain_{method}"
    p = common.run(exe, chain + ["-displacement", method, "-series_dt", 0.001], out)
    runs[method] = (Run(out).series, p.stdout)
for method, (s, _) in runs.items():
    expect(np.allclose(s["time"], [0, 0.001, 0.002, 0.003], rtol=0, atol=1e-15),
           f"{method}: rows at t = k * 0.001 exactly ({s['time']})")
    expect(np.all(np.diff(s["wall_seconds"]) > 0), f"{method}: wall_seconds grows")
    expect(np.all(np.diff(s["solve_seconds"]) >= 0) and s["solve_seconds"][-1] > 0,
           f"{method}: solve_seconds cumulative and positive ({s['solve_seconds'][-1]:.2e} s)")
    expect(np.all(np.isfinite(s["strain"])) and s["strain"][-1] < 0, f"{method}: a chain's strain is reported")
lsqr, linear = runs["lsqr"][0], runs["linear"][0]
expect(lsqr["lsqr_iterations"][-1] > 0 and np.all(linear["lsqr_iterations"] == 0),
       "LSQR iterations counted for LSQR, none for the linear fit")
rel = abs(linear["strain"][-1] / lsqr["strain"][-1] - 1)
expect(0 < rel < 0.1, f"LSQR and linear fit compared at t = 0.003: strain differs by {100 * rel:.2f} %")

out_both, log_both = runs["both"]
expect(np.all(np.isnan(out_both["rrmse_y"])) and np.all(np.isnan(out_both["rrmse_z"])),
       "chain along x: rrmse_y and rrmse_z undefined (nan) in every row")
expect(np.all(np.isfinite(out_both["rrmse_x"][1:])) and np.all(out_both["rrmse_x"][1:] > 0),
       f"rrmse_x a number after the first update ({out_both['rrmse_x']})")
line = [ln for ln in log_both.splitlines() if ln.startswith("pfsinter: LSQR vs linear fit:")]
expect(len(line) == 1 and re.search(r"x max [0-9.e+-]+ last [0-9.e+-]+; y max undefined last undefined", line[0])
       and re.search(r"LSQR [0-9.e+-]+ s \(\d+ iterations\), linear fit [0-9.e+-]+ s", line[0]),
       f"-displacement both: one summary line with RRMSE per dimension and both times: {line}")
summary = [ln for ln in runs["lsqr"][1].splitlines() if "contact solve" in ln]
expect(len(summary) == 2 and "GB integrals" in summary[0] and "LSQR" in summary[1],
       f"the contact solve is reported apart from the GB integrals: {summary}")
last = [ln for ln in runs["lsqr"][1].splitlines() if ln.startswith("step") and "(end)" in ln]
expect(len(last) == 1, f"the last progress line is printed once ({len(last)} times)")

# A block chain whose ligaments are too thin for its GBs, with emission allowed (it pushes the
# middle grains apart): the contact that breaks is logged.
p = common.run(exe, ["-scene", "block_chain", "-n_particles", 4, "-pore_radius", 5, "-model", "mdi",
                     "-absorb_only", "false",
                     "-ts_max_steps", 150, "-series_interval", 10, "-output_interval", 100000,
                     "-monitor_interval", 100000], f"{scratch}/blocks")
closed = [ln for ln in p.stdout.splitlines() if "contacts closed 1-2" in ln]
expect(len(closed) == 1, f"a GB that breaks is logged: {closed}")
common.finish()
