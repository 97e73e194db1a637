#!/usr/bin/env python3
"""Compares pfsinter runs in one table at common times (e.g. LSQR against the linear fit).

usage: /usr/bin/python3 python/compare.py [--dt T | --end] [--csv FILE] RUN_DIR [RUN_DIR ...]

  RUN_DIR    a run's output directory, or a sweep's (python/sweep.py OUT_DIR: all its runs)
  --dt T     the table at t = kT (default: the times every run has a series row, when they
             share more than start and end — e.g. runs with one -series_dt —, else the rows
             of the run with the fewest rows)
  --end      only the common end time
  --csv FILE also write the table as CSV (LF line endings)

One row per run and common time: the run's label (the options that differ between the runs,
from the sweep's record of each command; else the directory name), the time, and what the
scene makes meaningful: strain (chains, two particles), neck (two particles), density and
box_strain (packings), rrmse_x/y[/z] (runs with -displacement both; nan where undefined), and
solve_seconds, lsqr_iterations, wall_seconds (cumulative, where timeseries.csv has them).
A value at a time where the run has no row is interpolated linearly between its rows; such
rows say interpolated = yes and the header lists the runs. Lines starting with # say how
the times were chosen and, per run, its directory, scene, end time and wall time.
Exit 1 with one line on a directory that is not a run or runs without a common time.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pfsinter.atomic import write_text  # noqa: E402
from pfsinter.compare import CompareError, compare, to_csv, to_text  # noqa: E402


def fail(msg):
    print(f"compare: error: {msg}", file=sys.stderr)
    return 1


def main(argv):
    dt, end_only, csv_path = None, False, None
    while argv and argv[0].startswith("--"):
        flag = argv.pop(0)
        if flag == "--help":
            print(__doc__)
            return 0
        if flag == "--end":
            end_only = True
            continue
        if flag not in ("--dt", "--csv"):
            return fail(f"unknown flag {flag} (see --help)")
        if not argv:
            return fail(f"{flag} needs a value")
        value = argv.pop(0)
        if flag == "--csv":
            csv_path = value
            continue
        try:
            dt = float(value)
            if not dt > 0:
                raise ValueError
        except ValueError:
            return fail(f"--dt '{value}' is not a positive number")
    if not argv:
        return fail("no run directories given (see --help)")
    if dt is not None and end_only:
        return fail("--dt and --end exclude each other")
    try:
        columns, rows, notes = compare(argv, dt=dt, end_only=end_only)
    except (CompareError, ValueError, OSError) as e:
        return fail(str(e))
    if csv_path:
        try:
            write_text(csv_path, to_csv(columns, rows))
        except OSError as e:
            return fail(f"--csv {csv_path}: {e.strerror}")
    print(to_text(columns, rows, notes), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
