#!/usr/bin/env python3
"""Runs pfsinter over every combination of a grid of options; collects the end values.

usage: /usr/bin/python3 python/sweep.py [--jobs N] [--ranks N] [--timeout S]
           [--pfsinter EXE] [--csv FILE] BASE.opts OUT_DIR -name v1,v2 [-other w1,w2 ...]

  BASE.opts      options file every run starts from (the grid's values override it)
  OUT_DIR        one directory per run, named from its values (OUT_DIR/a=1__b=x), and
                 OUT_DIR/sweep.csv (or --csv FILE): one row per run with the swept values,
                 status (ok, skipped, failed), exit code, wall time, error (the run's one-line
                 `pfsinter: error: ...`, or the message of a PETSc error) and the last row
                 of the run's timeseries.csv
  --jobs N       runs at a time (default: cores / ranks)
  --ranks N      MPI ranks per run (default 1; uses $MPIEXEC or mpiexec)
  --timeout S    kill a run after S seconds (it counts as failed)
  --pfsinter EXE the program (default: $PFSINTER, else build/pfsinter of this checkout)

A run whose directory holds a completion marker for the same command and base file is
skipped, so an interrupted sweep continues where it stopped; failed runs are redone.
Exit status: 0 when every run succeeded, 1 when any failed, 2 on bad input to the sweep.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pfsinter.sweep import Sweep, SweepError, parse_grid  # noqa: E402

FLAGS = {"--jobs": int, "--ranks": int, "--timeout": float, "--pfsinter": str, "--csv": str}


def parse(argv):
    opts = {}
    i = 0
    while i < len(argv) and argv[i].startswith("--"):
        flag = argv[i]
        if flag in ("--help",):
            print(__doc__)
            sys.exit(0)
        if flag not in FLAGS:
            raise SweepError(f"unknown flag {flag} (see --help)")
        if i + 1 >= len(argv):
            raise SweepError(f"{flag} needs a value")
        try:
            opts[flag[2:]] = FLAGS[flag](argv[i + 1])
        except ValueError:
            raise SweepError(f"{flag}: '{argv[i + 1]}' is not a {FLAGS[flag].__name__}") from None
        i += 2
    rest = argv[i:]
    if len(rest) < 2 or rest[0].startswith("-") or rest[1].startswith("-"):
        raise SweepError("usage: sweep.py [flags] BASE.opts OUT_DIR -name v1,v2 ... (see --help)")
    return opts, rest[0], rest[1], parse_grid(rest[2:])


def default_exe():
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    return os.environ.get("PFSINTER", os.path.join(here, "build", "pfsinter"))


def main(argv):
    try:
        opts, base, out, grid = parse(argv)
        sweep = Sweep(opts.get("pfsinter", default_exe()), base, out, grid,
                      jobs=opts.get("jobs"), ranks=opts.get("ranks", 1),
                      timeout=opts.get("timeout"))
    except SweepError as e:
        print(f"sweep: error: {e}", file=sys.stderr)
        return 2
    rows = sweep.run(opts.get("csv"))
    return 1 if any(r["status"] == "failed" for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
