"""python/sweep.py on a 2x2 grid of short two-particle runs: every combination runs with its
values, the CSV holds them, a second sweep skips finished runs, an interrupted run and a
changed base file are redone, a bad value gives a failed row with the program's one-line
error and exit 1, the CSV has LF line endings, and bad input to the sweep itself gives one
line and exit 2."""
import csv
import os
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "e2e"))
from common import expect, finish  # noqa: E402
from pfsinter.sweep import _error_line  # noqa: E402

SWEEP = os.path.join(HERE, "..", "..", "python", "sweep.py")
exe, scratch = sys.argv[1], sys.argv[2]
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)
base = os.path.join(scratch, "base.opts")
with open(base, "w") as f:
    f.write("# tiny runs for the sweep test\n-scene two_particle\n-radius 6\n-ts_max_steps 20\n"
            "-monitor_interval 10\n-output_interval 10\n")
out = os.path.join(scratch, "out")
GRID = ["-dt_factor", "0.5,0.9", "-gamma_gb", "0.5,1"]
NAMES = {f"dt_factor={a}__gamma_gb={b}": (a, b) for a in ("0.5", "0.9") for b in ("0.5", "1")}


def sweep(*args, out_dir=out):
    t0 = time.monotonic()
    p = subprocess.run([sys.executable, SWEEP, "--jobs", "2", "--pfsinter", exe, *args[:1],
                        out_dir, *args[1:]], capture_output=True, text=True)
    return p, time.monotonic() - t0


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def last_series_row(run_dir):
    with open(os.path.join(run_dir, "timeseries.csv"), newline="") as f:
        return list(csv.DictReader(f))[-1]


# --- the error column's line, from what a failed run printed ---
TRACE = ("[0]PETSC ERROR: --------------------- Error Message -------------------\n"
         "[0]PETSC ERROR: contact LSQR (dimension 0) did not converge: DIVERGED_ITS\n"
         "[0]PETSC ERROR: See https://petsc.org/release/faq/ for trouble shooting.\n"
         "[0]PETSC ERROR: #1 solve_lsqr_dim() at src/contact_solver.cpp:103\n"
         "[0]PETSC ERROR: #2 simulate() at src/run.cpp:76\n")
MPI_TAIL = ("--------------------------------------------------------------------------\n"
            "MPI_ABORT was invoked on rank 0 in communicator MPI_COMM_WORLD\n"
            "with errorcode 1.\n")
for out_, err_, want in (
        ("step 0 ...\n", "pfsinter: error: option -radius = -1 is out of range\n" + MPI_TAIL,
         "pfsinter: error: option -radius = -1 is out of range"),
        ("pfsinter: error: step 3 rejected 11 times\n", "",
         "pfsinter: error: step 3 rejected 11 times"),
        ("step 0 ...\n", TRACE,
         "PETSc error: contact LSQR (dimension 0) did not converge: DIVERGED_ITS"),
        ("step 0 ...\nlast words\n\n", "", "last words"),
        ("step 0\n", "Segmentation fault\n\n", "Segmentation fault")):
    got = _error_line(out_, err_)
    expect(got == want, f"error column {got!r} (want {want!r})")

# --- first sweep: all four run ---
p, wall1 = sweep(base, *GRID)
print(p.stdout, p.stderr)
expect(p.returncode == 0, f"first sweep exits 0 (got {p.returncode})")
expect("4 ran, 0 skipped, 0 failed" in p.stdout, "first sweep ran all 4")
with open(os.path.join(out, "sweep.csv"), "rb") as f:
    raw = f.read()
expect(b"\r" not in raw and raw.endswith(b"\n") and raw.count(b"\n") == 5,
       "sweep.csv: header and 4 rows, LF line endings")
r = rows(os.path.join(out, "sweep.csv"))
expect(len(r) == 4, f"sweep.csv has 4 rows (got {len(r)})")
expect({x["run"] for x in r} == set(NAMES), "one row per combination, named from its values")
by = {}
for x in r:
    a, b = NAMES.get(x["run"], (None, None))
    expect(x["dt_factor"] == a and x["gamma_gb"] == b, f"{x['run']}: swept values in the row")
    expect(x["status"] == "ok" and x["exit_code"] == "0", f"{x['run']}: status ok, exit 0")
    expect(float(x["wall_s"]) > 0, f"{x['run']}: wall time recorded ({x['wall_s']} s)")
    end = last_series_row(os.path.join(out, x["run"]))
    expect(all(x[k] == v for k, v in end.items()), f"{x['run']}: end values = last series row")
    expect(x["step"] == "20", f"{x['run']}: the run reached step 20")
    by[(x["dt_factor"], x["gamma_gb"])] = x
# The values reached the program: time after 20 steps scales with -dt_factor, and a lower
# grain-boundary energy lowers the free energy.
ratio = float(by[("0.9", "1")]["time"]) / float(by[("0.5", "1")]["time"])
expect(abs(ratio / 1.8 - 1) < 0.05, f"end time ratio dt_factor 0.9/0.5 = {ratio:.4f} (1.8)")
fe_lo, fe_hi = float(by[("0.5", "0.5")]["free_energy"]), float(by[("0.5", "1")]["free_energy"])
expect(fe_lo < fe_hi, f"free energy with gamma_gb 0.5 ({fe_lo:.4f}) < with 1 ({fe_hi:.4f})")

# --- second sweep: everything skipped, nothing rewritten ---
mtimes = {n: os.stat(os.path.join(out, n, "timeseries.csv")).st_mtime_ns for n in NAMES}
p, wall2 = sweep(base, *GRID)
expect(p.returncode == 0, "second sweep exits 0")
expect("0 ran, 4 skipped, 0 failed" in p.stdout, "second sweep skips all 4")
r2 = rows(os.path.join(out, "sweep.csv"))
expect(all(x["status"] == "skipped" for x in r2) and len(r2) == 4, "CSV rows say skipped")
expect(all(x["time"] == by[(x["dt_factor"], x["gamma_gb"])]["time"] for x in r2),
       "skipped rows keep the runs' end values")
expect(all(os.stat(os.path.join(out, n, "timeseries.csv")).st_mtime_ns == mtimes[n]
           for n in NAMES), "skipped runs' files untouched")
print(f"wall: first sweep {wall1:.2f} s, second (all skipped) {wall2:.2f} s")

# --- an interrupted run (no marker, a stray partial file) is redone from scratch ---
victim = os.path.join(out, "dt_factor=0.9__gamma_gb=0.5")
os.remove(os.path.join(victim, "sweep_done.json"))
open(os.path.join(victim, "fields_99999999.h5"), "w").close()
p, _ = sweep(base, *GRID)
expect("1 ran, 3 skipped, 0 failed" in p.stdout, "interrupted run redone, others skipped")
expect(not os.path.exists(os.path.join(victim, "fields_99999999.h5")),
       "the redone run's directory holds no stale file")

# --- a changed base file invalidates the markers ---
with open(base, "a") as f:
    f.write("-output_interval 20\n")
p, _ = sweep(base, *GRID)
expect("4 ran, 0 skipped, 0 failed" in p.stdout, "changed base file: all 4 redone")

# --- a bad value: failed row, the good run still done, exit 1 ---
bad_out = os.path.join(scratch, "bad")
p, _ = sweep(base, "-radius", "-1,6", out_dir=bad_out)
print(p.stdout, p.stderr)
expect(p.returncode == 1, f"a failed run makes the sweep exit 1 (got {p.returncode})")
rb = {x["radius"]: x for x in rows(os.path.join(bad_out, "sweep.csv"))}
expect(set(rb) == {"-1", "6"}, "bad sweep CSV has both rows")
expect(rb["-1"]["status"] == "failed" and rb["-1"]["exit_code"] == "1",
       "radius -1: status failed, exit code 1")
expect("-radius" in rb["-1"]["error"] and "\n" not in rb["-1"]["error"],
       f"radius -1: one-line error naming the option: {rb['-1']['error']!r}")
expect(rb["-1"]["time"] == "", "radius -1: no end values")
expect(rb["6"]["status"] == "ok", "radius 6 still ran")
expect("run radius=-1 failed (exit 1)" in p.stderr, "stderr names the failed combination")
p, _ = sweep(base, "-radius", "-1,6", out_dir=bad_out)
expect("0 ran, 1 skipped, 1 failed" in p.stdout, "a failed run is retried, not skipped")

# --- a run that fails inside the solver: its error, not the last line of a stack trace ---
solver_out = os.path.join(scratch, "solver")
p, _ = sweep(base, "-scene", "chain", "-model", "mdi", "-contact_ksp_max_it", "1,200",
             out_dir=solver_out)
print(p.stdout, p.stderr)
rs = {x["contact_ksp_max_it"]: x for x in rows(os.path.join(solver_out, "sweep.csv"))}
err = rs["1"]["error"]
expect(rs["1"]["status"] == "failed" and rs["200"]["status"] == "ok",
       "LSQR with 1 iteration fails, with 200 runs")
expect("contact_ksp_max_it" in err and "\n" not in err and not re.search(r"#\d+ \w+\(\)", err),
       f"solver failure: the error itself, naming the option: {err!r}")

# --- bad input to the sweep itself ---
for args, needle in (([os.path.join(scratch, "nope.opts"), "-radius", "6"], "nope.opts"),
                     ([base, "-radius"], "-radius"),
                     ([base, "-radius", "6,,7"], "-radius"),
                     ([base, "-output", "x,y"], "-output"),
                     ([base, "radius", "6"], "radius")):
    p, _ = sweep(*args, out_dir=os.path.join(scratch, "never"))
    line = p.stderr.strip()
    expect(p.returncode == 2 and needle in line and "\n" not in line and not p.stdout,
           f"bad sweep input {args[1:]}: exit 2, one line naming {needle}: {line!r}")
expect(not os.path.exists(os.path.join(scratch, "never", "sweep.csv")), "bad input writes nothing")
finish()
