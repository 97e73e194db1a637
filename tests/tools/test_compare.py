"""python/compare.py on real short runs of a chain of four, LSQR against the linear fit (and
-displacement both): runs that share their series times are joined on them, values equal to
the runs' own rows; runs whose rows fall on different steps are interpolated linearly onto
the coarsest run's times, and the output says so; per scene only the meaningful quantities
(strain for chains, density for packings, RRMSE for -displacement both); cost columns
where the series has them; --dt, --end, --csv; one-line errors (an unwritable --csv
included: no table printed)."""
import csv
import glob
import os
import shutil
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "e2e"))
from common import expect, finish, run  # noqa: E402
from pfsinter.compare import compare  # noqa: E402
from pfsinter.reader import read_series  # noqa: E402

ROOT = os.path.join(HERE, "..", "..", "python")
exe, scratch = sys.argv[1], sys.argv[2]
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)


def tool(name, *args):
    return subprocess.run([sys.executable, os.path.join(ROOT, name), *args],
                          capture_output=True, text=True)


def series_at(run_dir, t, col):
    s = read_series(os.path.join(run_dir, "timeseries.csv"))
    k = np.nonzero(s["time"] == t)[0]
    return float(s[col][k[-1]]) if k.size else None


def same(a, b):
    return (np.isnan(a) and np.isnan(b)) or a == b


base = os.path.join(scratch, "chain.opts")
with open(base, "w") as f:
    f.write("-scene chain\n-n_particles 4\n-radius 6\n-model mdi\n-ts_max_time 0.002\n"
            "-monitor_interval 50\n-output_interval 100000\n")
# Shared times: rows at t = k·T where the program has -series_dt, else a fixed step
# (-ts_max_dt below the stable step) so that both runs step alike.
has_series_dt = "-series_dt" in run(exe, ["-help"], check=False).stdout
fixed = ["-series_dt", "2.5e-4"] if has_series_dt else \
    ["-ts_max_dt", "5e-6", "-series_interval", "50"]
joined_dir = os.path.join(scratch, "joined")
p = tool("sweep.py", "--jobs", "2", "--pfsinter", exe, base, joined_dir,
         "-displacement", "lsqr,linear,both", *fixed)
print(p.stdout, p.stderr)
expect(p.returncode == 0, f"sweep over -displacement with {' '.join(fixed)} ran")

# --- joined on shared times ---
cols, rows, notes = compare([joined_dir])
print("\n".join(notes))
labels = {r["run"] for r in rows}
expect(labels == {f"displacement={d}" for d in ("lsqr", "linear", "both")},
       f"labels are the differing option: {sorted(labels)}")
expect("joined" in notes[0] and not any(r["interpolated"] for r in rows),
       f"shared times: joined, nothing interpolated ({notes[0]})")
times = sorted({r["time"] for r in rows})
expect(len(times) >= 5 and times[0] == 0 and abs(times[-1] - 0.002) < 1e-12,
       f"{len(times)} common times from 0 to the end time 0.002")
dirs = {f"displacement={d}": glob.glob(os.path.join(joined_dir, f"displacement={d}__*"))[0]
        for d in ("lsqr", "linear", "both")}
exact = all(same(r[c], series_at(dirs[r["run"]], r["time"], c))
            for r in rows for c in cols if c in ("strain",) or
            (c.startswith("rrmse") and r["run"] == "displacement=both"))
expect(exact, "every value is the run's own row at that time")
expect("strain" in cols and not {"neck", "density"} & set(cols),
       f"chain: strain, no neck or density ({cols})")
expect([c for c in cols if c.startswith("rrmse")] == ["rrmse_x", "rrmse_y"],
       "2D -displacement both: rrmse_x, rrmse_y")
expect(all(r["rrmse_x"] is None for r in rows if r["run"] != "displacement=both")
       and all(r["rrmse_x"] is not None for r in rows if r["run"] == "displacement=both"),
       "RRMSE only for the -displacement both run")
both_end = [r for r in rows if r["run"] == "displacement=both" and r["time"] == times[-1]][0]
lsqr_end = [r for r in rows if r["run"] == "displacement=lsqr" and r["time"] == times[-1]][0]
expect(both_end["strain"] == lsqr_end["strain"],
       "-displacement both moves the grains with LSQR: its strain is LSQR's")
expect(all("wall" in n for n in notes[1:]), "each run's wall time noted (from pfsinter.log)")

# Runs given one by one, without the sweep's record: the RRMSE columns go by the data
# (only -displacement both writes a finite non-zero RRMSE).
plain = {}
for d in ("lsqr", "both"):
    plain[d] = os.path.join(scratch, f"plain_{d}")
    shutil.copytree(dirs[f"displacement={d}"], plain[d])
    os.remove(os.path.join(plain[d], "sweep_done.json"))
cols, rows, _ = compare([plain["lsqr"], plain["both"]])
expect("rrmse_x" in cols and all((r["rrmse_x"] is None) == (r["run"] == "plain_lsqr")
                                 for r in rows),
       "without options: RRMSE for the run that wrote one, labels from the directories")

# --- interpolated when the rows fall on different steps ---
adaptive = os.path.join(scratch, "adaptive")
p = tool("sweep.py", "--jobs", "2", "--pfsinter", exe, base, adaptive,
         "-displacement", "lsqr,linear", "-series_interval", "50")
expect(p.returncode == 0, "sweep with adaptive steps ran")
cols, rows, notes = compare([adaptive])
print("\n".join(notes))
series = {lab: read_series(glob.glob(os.path.join(adaptive, lab + "__*", "timeseries.csv"))[0])
          for lab in ("displacement=lsqr", "displacement=linear")}
expect(not np.array_equal(series["displacement=lsqr"]["time"],
                          series["displacement=linear"]["time"]),
       "the two runs' rows fall at different times")
expect("share no more than their start and end" in notes[0]
       and any(n.startswith("interpolated linearly") for n in notes),
       "the output says the values are interpolated, and for which runs")
err = 0.0
for r in rows:
    s = series[r["run"]]
    t, v = s["time"], s["strain"]
    k = np.searchsorted(t, r["time"])
    if t[min(k, t.size - 1)] == r["time"]:
        want, interp = v[k], False
    else:  # linear between the neighbouring rows, by hand
        w = (r["time"] - t[k - 1]) / (t[k] - t[k - 1])
        want, interp = (1 - w) * v[k - 1] + w * v[k], True
    err = max(err, abs(r["strain"] - want))
    expect(r["interpolated"] == interp, f"{r['run']} t = {r['time']:.6g}: "
           f"{'interpolated' if interp else 'its own row'}, marked so")
expect(err < 1e-15, f"values = the runs' rows or their linear interpolation (max diff {err:.1e})")

# --- the command line: --dt, --end, --csv ---
p = tool("compare.py", "--dt", "5e-4", "--csv", os.path.join(scratch, "t.csv"), adaptive)
print(p.stdout)
with open(os.path.join(scratch, "t.csv"), "rb") as f:
    raw = f.read()
table = list(csv.DictReader(raw.decode().splitlines()))
expect(p.returncode == 0 and b"\r" not in raw and len(table) == 2 * 5
       and sorted({float(x["time"]) for x in table}) == [0, 5e-4, 1e-3, 1.5e-3, 2e-3],
       "--dt 5e-4: t = 0, 5e-4, ..., 2e-3 for both runs; CSV with LF")
expect("# " in p.stdout and "interpolated = yes" in p.stdout, "text table with its notes")
p = tool("compare.py", "--end", adaptive)
lines = [ln for ln in p.stdout.splitlines() if not ln.startswith("#")]
expect(p.returncode == 0 and len(lines) == 3 and all("0.002" in ln for ln in lines[1:]),
       f"--end: one row per run at the end time ({lines})")

# --- costs, when the series has them (the program's solve_seconds, ...) ---
costed = os.path.join(scratch, "costed")
src = glob.glob(os.path.join(adaptive, "displacement=lsqr__*"))[0]
shutil.copytree(src, costed)
s = read_series(os.path.join(src, "timeseries.csv"))
if "solve_seconds" not in s:  # an older program: add the columns as it will write them
    with open(os.path.join(src, "timeseries.csv")) as f:
        lines = f.read().splitlines()
    with open(os.path.join(costed, "timeseries.csv"), "w") as f:
        f.write(lines[0] + ",solve_seconds,lsqr_iterations,wall_seconds\n")
        for i, ln in enumerate(lines[1:]):
            f.write(f"{ln},{0.5 * i},{10 * i},{2.0 * i}\n")
cols, rows, _ = compare([costed])
sc = read_series(os.path.join(costed, "timeseries.csv"))
expect(all(c in cols for c in ("solve_seconds", "lsqr_iterations", "wall_seconds"))
       and [r["solve_seconds"] for r in rows] == list(sc["solve_seconds"])
       and [r["wall_seconds"] for r in rows] == list(sc["wall_seconds"]),
       "solve_seconds, lsqr_iterations, wall_seconds carried from the series")

# --- a packing: density, no strain ---
cloud = os.path.join(scratch, "four.cloud")
with open(cloud, "w") as f:
    f.write("# x,y,z,r\n0,0,0,6\n11,0,0,6\n5,9,0,5\n5,4,9,5\n")
pk = os.path.join(scratch, "packing")
run(exe, ["-scene", "packing", "-packing", cloud, "-radius", "6", "-ts_max_steps", "4",
          "-series_interval", "2"], pk)
cols, rows, notes = compare([pk])
expect("density" in cols and "strain" not in cols and "scene packing" in notes[-1],
       f"packing: density, no strain ({cols}; {notes[-1]})")
expect(all(r["density"] == series_at(pk, r["time"], "density") for r in rows),
       "packing density = the series' density")

# --- bad input: one line, exit 1 ---
for args, needle in (([os.path.join(scratch, "nope")], "nope"),
                     ([scratch], "holds no timeseries.csv"),
                     (["--dt", "-1", pk], "--dt"),
                     (["--bogus", pk], "--bogus"),
                     (["--csv", os.path.join(scratch, "no_dir", "t.csv"), pk], "--csv")):
    p = tool("compare.py", *args)
    line = p.stderr.strip()
    expect(p.returncode == 1 and needle in line and "\n" not in line and not p.stdout,
           f"compare.py {' '.join(args[-2:])}: exit 1, one line: {line!r}")
expect(not os.path.exists(os.path.join(scratch, "no_dir")), "an unwritable --csv leaves nothing behind")
finish()
