"""One table over several runs at common times (e.g. LSQR against the linear fit).

Per run: a label (the options that differ between the runs, else the directory name) and
its scene kind (runinfo.scene_kind); per common time the quantities that mean something for
that kind: strain (chains, two particles), neck (two particles), density and box_strain
(packings), the RRMSE per dimension (runs with `-displacement both`), and the cumulative
contact-solve seconds, LSQR iterations and wall seconds where the series has them.

Common times: the times at which every run has a series row (runs with the same
`-series_dt` share them all), when they share more than their start and end; otherwise the
rows of the run with the fewest rows in the common time range. A run without a row at a
common time gets its value by linear interpolation between its neighbouring rows, and the
table marks it (`interpolated`).
"""
import csv
import io
import os
import re
import xml.etree.ElementTree as ET

import numpy as np

from .reader import read_series
from .runinfo import MARKER, run_options, scene_kind

# (series column, scene kinds it is shown for; None: every kind)
QUANTITIES = [("strain", {"pair", "chain"}), ("neck", {"pair"}),
              ("density", {"packing"}), ("box_strain", {"packing"})]
COSTS = ["solve_seconds", "lsqr_iterations", "wall_seconds"]
RRMSE = ["rrmse_x", "rrmse_y", "rrmse_z"]


class CompareError(Exception):
    """A directory that is not a run, or runs without a common time."""


def run_dim(run_dir):
    """2 or 3, from fields.xmf's topology (a 2D grid is one node layer in z); 3 if unknown."""
    try:
        topo = ET.parse(os.path.join(run_dir, "fields.xmf")).getroot().find(".//Topology")
        dims = topo.get("Dimensions").split()
    except (OSError, ET.ParseError, AttributeError):
        return 3
    return 2 if len(dims) == 2 or dims[0] == "1" else 3


def _log_wall_seconds(run_dir):
    """The program's closing `pfsinter: wall time X s` from the sweep's pfsinter.log."""
    try:
        with open(os.path.join(run_dir, "pfsinter.log")) as f:
            m = re.findall(r"^pfsinter: wall time ([0-9.eE+-]+) s", f.read(), re.M)
    except OSError:
        return None
    return float(m[-1]) if m else None


class RunSeries:
    def __init__(self, run_dir):
        path = os.path.join(run_dir, "timeseries.csv")
        if not os.path.isfile(path):
            raise CompareError(f"'{run_dir}' holds no timeseries.csv (not a pfsinter run)")
        self.dir = run_dir
        self.series = read_series(path)
        if "time" not in self.series or self.series["time"].size == 0:
            raise CompareError(f"{path}: no rows")
        self.time = self.series["time"]
        self.options = run_options(run_dir)
        self.kind = scene_kind(run_dir)
        self.dim = run_dim(run_dir)
        # -displacement both: from the options, else from the data (only such runs write a
        # finite non-zero RRMSE; others write 0 or nan).
        if "displacement" in self.options:
            self.both = self.options["displacement"] == "both"
        else:
            vals = [self.column(c) for c in RRMSE]
            self.both = any(v is not None and np.any(np.isfinite(v) & (v != 0)) for v in vals)
        self.label = os.path.basename(os.path.normpath(run_dir))

    def column(self, name):
        v = self.series.get(name)
        return None if v is None or v.dtype.kind not in "fi" else v.astype(float)

    def at(self, t, name, tol):
        """(value, interpolated) of a column at time t; (nan, False) without the column."""
        v = self.column(name)
        if v is None:
            return float("nan"), False
        k = np.nonzero(np.abs(self.time - t) <= tol)[0]
        if k.size:
            return float(v[k[-1]]), False
        return float(np.interp(t, self.time, v)), True

    def end_wall_seconds(self):
        v = self.column("wall_seconds")
        return float(v[-1]) if v is not None else _log_wall_seconds(self.dir)


def expand(dirs):
    """(run directories, notes): a sweep's output directory (with sweep.csv) stands for its
    finished runs (those with the sweep's completion marker); the others are named in a note."""
    out, notes = [], []
    for d in dirs:
        if not os.path.isdir(d):
            raise CompareError(f"'{d}' is not a directory")
        if os.path.exists(os.path.join(d, "sweep.csv")) and \
                not os.path.exists(os.path.join(d, "timeseries.csv")):
            subs = sorted(os.path.join(d, s) for s in os.listdir(d)
                          if os.path.isfile(os.path.join(d, s, "timeseries.csv")))
            done = [s for s in subs if os.path.exists(os.path.join(s, MARKER))]
            if not done:
                raise CompareError(f"sweep directory '{d}' holds no finished run")
            if len(done) < len(subs):
                notes.append("left out (failed or unfinished in the sweep): "
                             + ", ".join(os.path.basename(s) for s in subs if s not in done))
            out += done
        else:
            out.append(d)
    return out, notes


def label_runs(runs):
    """Each run's label: name=value of the options that differ between the runs."""
    if len(runs) > 1 and all(r.options for r in runs):
        keys = sorted(set().union(*(r.options for r in runs)))
        differ = [k for k in keys if len({r.options.get(k, "(default)") for r in runs}) > 1]
        labels = [" ".join(f"{k}={r.options.get(k, '(default)')}" for k in differ)
                  for r in runs]
        if differ and len(set(labels)) == len(labels):
            for r, lab in zip(runs, labels):
                r.label = lab


def common_times(runs, dt=None, end_only=False):
    """(times, tolerance, how): the times the table is given at, and a sentence saying how
    they were chosen."""
    t0 = max(r.time[0] for r in runs)
    t1 = min(r.time[-1] for r in runs)
    if t1 < t0:
        raise CompareError("the runs share no time range: "
                           + ", ".join(f"{r.label} [{r.time[0]:g}, {r.time[-1]:g}]" for r in runs))
    tol = 1e-9 * max(abs(t1), 1e-300)
    if end_only:
        return np.array([t1]), tol, f"at the common end time t = {t1:g}"
    if dt is not None:
        k = np.arange(np.ceil(t0 / dt - 1e-9), np.floor(t1 / dt + 1e-9) + 1)
        return k * dt + 0.0, tol, f"at t = k·{dt:g} in [{t0:g}, {t1:g}]"
    inside = [r.time[(r.time >= t0 - tol) & (r.time <= t1 + tol)] for r in runs]
    shared = inside[0]
    for t in inside[1:]:
        shared = shared[np.any(np.abs(shared[:, None] - t[None, :]) <= tol, axis=1)]
    coarsest = min(range(len(runs)), key=lambda i: inside[i].size)
    if shared.size > 2 or shared.size == inside[coarsest].size:
        return shared, tol, "at the times every run has a series row (joined, not interpolated)"
    return inside[coarsest], tol, (f"at the series times of {runs[coarsest].label}; the runs "
                                   "share no more than their start and end")


def compare(dirs, dt=None, end_only=False):
    """(columns, rows, notes): rows are dicts over columns; notes are lines for the reader."""
    run_dirs, left_out = expand(dirs)
    runs = [RunSeries(d) for d in run_dirs]
    if not runs:
        raise CompareError("no runs given")
    label_runs(runs)
    times, tol, how = common_times(runs, dt, end_only)
    kinds = {r.kind for r in runs}
    cols = [c for c, for_kinds in QUANTITIES
            if (kinds & for_kinds or None in kinds) and any(r.column(c) is not None for r in runs)]
    if any(r.both for r in runs):
        cols += RRMSE[:max(r.dim for r in runs if r.both)]
    cols += [c for c in COSTS if any(r.column(c) is not None for r in runs)]
    rows, interpolated_runs = [], []
    for r in runs:
        show = [c for c, for_kinds in QUANTITIES if r.kind is None or r.kind in for_kinds]
        for t in times:
            row = {"run": r.label, "time": t, "interpolated": False}
            for c in cols:
                if c in RRMSE and not r.both or c in dict(QUANTITIES) and c not in show:
                    row[c] = None  # means nothing for this run
                    continue
                row[c], interp = r.at(t, c, tol)
                row["interpolated"] |= interp
            rows.append(row)
            if row["interpolated"] and r.label not in interpolated_runs:
                interpolated_runs.append(r.label)
    notes = [f"{len(runs)} run(s), {len(times)} common time(s), {how}"] + left_out
    if interpolated_runs:
        notes.append("interpolated linearly between series rows (interpolated = yes): "
                     + ", ".join(interpolated_runs))
    for r in runs:
        wall = r.end_wall_seconds()
        notes.append(f"{r.label}: {r.dir}, scene {r.kind or 'unknown'}, series to "
                     f"t = {r.time[-1]:g}" + (f", wall {wall:.3g} s" if wall is not None else ""))
    return ["run", "time"] + cols + ["interpolated"], rows, notes


def _fmt(v, digits=6):
    if v is None:
        return ""
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    if isinstance(v, str):
        return v
    return "nan" if np.isnan(v) else f"{v:.{digits}g}"


def to_csv(columns, rows):
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for row in rows:
        w.writerow([_fmt(row[c], 17) for c in columns])
    return buf.getvalue()


def to_text(columns, rows, notes):
    cells = [columns] + [[_fmt(row[c]) for c in columns] for row in rows]
    width = [max(len(line[i]) for line in cells) for i in range(len(columns))]
    lines = ["  ".join(s.ljust(w) if i == 0 else s.rjust(w) for i, (s, w) in
                       enumerate(zip(line, width))).rstrip() for line in cells]
    return "\n".join([f"# {n}" for n in notes] + lines) + "\n"
