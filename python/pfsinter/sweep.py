"""Parameter sweeps through the options database.

A sweep is a base options file plus a grid of options, each with comma-separated values
(`-t_r 1e-8,1e-4 -displacement lsqr,linear`). Every combination runs as its own pfsinter
process with its own output directory, named from the values in option-name order
(`OUT/displacement=lsqr__t_r=1e-8`). A run that succeeded leaves a marker file (written
atomically, after the run) recording the command it ran; a later sweep skips that run when
the marker matches the command it would run now, and redoes every other run (failed,
interrupted, or run with another base file or value). The end values of all runs (last
row of timeseries.csv, the values, status, exit code and wall time) go to one CSV.
"""
import csv
import hashlib
import io
import itertools
import json
import os
import re
import shutil
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor

from .atomic import write_text

MARKER = "sweep_done.json"
LOG = "pfsinter.log"


class SweepError(Exception):
    """Bad input to the sweep itself: one line, names the option or file."""


def parse_grid(tokens):
    """`-name v1,v2 -other w` → [(name, [values])] in the order given.

    The token after an option name is always its value list, so negative numbers work
    (`-radius -1`). Values are kept as text: they go to pfsinter unchanged.
    """
    grid = []
    seen = set()
    i = 0
    while i < len(tokens):
        tok = tokens[i]
        if not re.fullmatch(r"-[A-Za-z][A-Za-z0-9_]*", tok):
            raise SweepError(f"expected an option name like -radius, got '{tok}'")
        name = tok[1:]
        if name in seen:
            raise SweepError(f"option -{name} is given twice")
        if name in ("output", "options_file"):
            raise SweepError(f"option -{name} is set by the sweep; it cannot be swept")
        if i + 1 >= len(tokens):
            raise SweepError(f"option -{name} needs a comma-separated list of values")
        values = tokens[i + 1].split(",")
        if any(v.strip() == "" for v in values):
            raise SweepError(f"option -{name}: empty value in '{tokens[i + 1]}'")
        if len(set(values)) != len(values):
            raise SweepError(f"option -{name}: repeated value in '{tokens[i + 1]}'")
        seen.add(name)
        grid.append((name, values))
        i += 2
    if not grid:
        raise SweepError("no options to sweep (give e.g. -dt_factor 0.5,0.9)")
    return grid


def combinations(grid):
    """Every combination as a dict name → value, the first option varying slowest."""
    names = [n for n, _ in grid]
    return [dict(zip(names, vals)) for vals in itertools.product(*[v for _, v in grid])]


def _safe(value):
    return re.sub(r"[^A-Za-z0-9.+\-]", "_", value)


def run_name(combo):
    """Directory name of one combination: name=value pairs in option-name order."""
    return "__".join(f"{n}={_safe(combo[n])}" for n in sorted(combo))


PFS_ERROR = "pfsinter: error:"
PETSC_ERROR = re.compile(r"^\[\d+\]PETSC ERROR: ")


def _error_line(stdout, stderr):
    """The run's error in one line: pfsinter's own `pfsinter: error: ...` line (stderr first,
    then stdout), else the message of a PETSc error trace (the line after its "Error
    Message" banner), else the last non-empty line of stderr, then of stdout."""
    for text in (stderr, stdout):
        for line in text.splitlines():
            if line.startswith(PFS_ERROR):
                return line.strip()
    lines = stderr.splitlines()
    for i, line in enumerate(lines[:-1]):
        if PETSC_ERROR.match(line) and "Error Message" in line and PETSC_ERROR.match(lines[i + 1]):
            return "PETSc error: " + PETSC_ERROR.sub("", lines[i + 1]).strip()
    for text in (stderr, stdout):
        rest = [ln.strip() for ln in text.splitlines() if ln.strip()]
        if rest:
            return rest[-1]
    return ""


def _merge_end_values(row, series_path):
    """Adds the last row of timeseries.csv; a column named like a swept option gets end_."""
    with open(series_path, newline="") as f:
        rows = list(csv.DictReader(f))
    for k, v in (rows[-1] if rows else {}).items():
        row[k if k not in row else f"end_{k}"] = v


class Sweep:
    """One sweep: where the program is, the base file, the grid and where runs go."""

    def __init__(self, exe, base, out, grid, jobs=None, ranks=1, mpiexec=None, timeout=None,
                 log=print):
        if not (os.path.isfile(exe) and os.access(exe, os.X_OK)):
            raise SweepError(f"pfsinter executable '{exe}' not found or not executable")
        try:
            with open(base, "rb") as f:
                self.base_hash = hashlib.sha256(f.read()).hexdigest()
        except OSError as e:
            raise SweepError(f"base options file '{base}': {e.strerror}") from None
        if ranks < 1:
            raise SweepError(f"--ranks {ranks}: needs at least 1")
        if jobs is not None and jobs < 1:
            raise SweepError(f"--jobs {jobs}: needs at least 1")
        if timeout is not None and timeout <= 0:
            raise SweepError(f"--timeout {timeout}: needs a positive number of seconds")
        self.exe = os.path.abspath(exe)
        self.base = os.path.abspath(base)
        self.out = os.path.abspath(out)
        self.grid = grid
        self.ranks = ranks
        self.mpiexec = mpiexec or os.environ.get("MPIEXEC", "mpiexec")
        cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
        self.jobs = max(1, jobs if jobs else (cores or 1) // ranks)
        self.timeout = timeout
        self.log = log
        self.combos = combinations(grid)
        names = [run_name(c) for c in self.combos]
        if len(set(names)) != len(names):
            raise SweepError("two combinations map to one directory name; values differ only "
                             "in characters other than letters, digits, '.', '+', '-'")
        try:
            os.makedirs(self.out, exist_ok=True)
        except OSError as e:
            raise SweepError(f"output directory '{out}': {e.strerror}") from None
        if not os.access(self.out, os.W_OK):
            raise SweepError(f"output directory '{out}' is not writable")

    def command(self, combo, run_dir):
        cmd = [self.exe, "-options_file", self.base]
        for n, _ in self.grid:
            cmd += [f"-{n}", combo[n]]
        cmd += ["-output", run_dir]
        if self.ranks > 1:
            cmd = [self.mpiexec, "--oversubscribe", "-n", str(self.ranks)] + cmd
        return cmd

    def _marker_matches(self, run_dir, cmd):
        try:
            with open(os.path.join(run_dir, MARKER)) as f:
                m = json.load(f)
        except (OSError, ValueError):
            return None
        if m.get("command") != cmd or m.get("base_sha256") != self.base_hash:
            return None
        if not os.path.exists(os.path.join(run_dir, "timeseries.csv")):
            return None
        return m

    def run_one(self, combo):
        """Runs (or skips) one combination; returns its result row (a dict)."""
        name = run_name(combo)
        run_dir = os.path.join(self.out, name)
        cmd = self.command(combo, run_dir)
        row = {"run": name, **combo}
        done = self._marker_matches(run_dir, cmd)
        if done is not None:
            row.update(status="skipped", exit_code=0, wall_s=done["wall_s"], error="")
            _merge_end_values(row, os.path.join(run_dir, "timeseries.csv"))
            return row
        # A stale or partial directory is removed so that no earlier frame survives.
        shutil.rmtree(run_dir, ignore_errors=True)
        os.makedirs(run_dir)
        t0 = time.monotonic()
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=self.timeout)
            code, stdout, stderr = p.returncode, p.stdout, p.stderr
        except subprocess.TimeoutExpired as e:
            code = "timeout"
            stdout = e.stdout.decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
            stderr = f"sweep: killed after {self.timeout} s"
        wall = time.monotonic() - t0
        write_text(os.path.join(run_dir, LOG), stdout + stderr)
        series = os.path.join(run_dir, "timeseries.csv")
        if code == 0 and not os.path.exists(series):
            code, stderr = "no_output", "sweep: run ended without timeseries.csv"
        row.update(exit_code=code, wall_s=f"{wall:.3f}")
        if code != 0:
            row.update(status="failed", error=_error_line(stdout, stderr))
            return row
        row.update(status="ok", error="")
        _merge_end_values(row, series)
        write_text(os.path.join(run_dir, MARKER),
                      json.dumps({"command": cmd, "base_sha256": self.base_hash,
                                  "wall_s": row["wall_s"], "values": combo}, indent=1) + "\n")
        return row

    def run(self, csv_path=None):
        """Runs every combination; writes the CSV; returns the rows in grid order."""
        n = len(self.combos)
        self.log(f"sweep: {n} runs, {self.jobs} at a time, in {self.out}")
        rows = [None] * n
        lock = threading.Lock()

        def work(i):
            r = self.run_one(self.combos[i])
            with lock:
                rows[i] = r
                extra = f" ({r['wall_s']} s)" if r["status"] == "ok" else ""
                if r["status"] == "failed":
                    extra = f" (exit {r['exit_code']}): {r['error']}"
                self.log(f"sweep: {r['status']:7s} {r['run']}{extra}")

        with ThreadPoolExecutor(max_workers=self.jobs) as pool:
            list(pool.map(work, range(n)))
        self.write_csv(rows, csv_path or os.path.join(self.out, "sweep.csv"))
        counts = {s: sum(r["status"] == s for r in rows) for s in ("ok", "skipped", "failed")}
        self.log(f"sweep: {counts['ok']} ran, {counts['skipped']} skipped, "
                 f"{counts['failed']} failed; results in {self.csv_path}")
        for r in rows:
            if r["status"] == "failed":
                print(f"sweep: error: run {r['run']} failed (exit {r['exit_code']}): "
                      f"{r['error']} (log: {os.path.join(self.out, r['run'], LOG)})",
                      file=sys.stderr)
        return rows

    def write_csv(self, rows, path):
        swept = [n for n, _ in self.grid]
        fixed = ["run"] + swept + ["status", "exit_code", "wall_s", "error"]
        series_cols = []
        for r in rows:
            for k in r:
                if k not in fixed and k not in series_cols:
                    series_cols.append(k)
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=fixed + series_cols, restval="", lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow(r)
        write_text(path, buf.getvalue())
        self.csv_path = path
