#!/usr/bin/env python3
"""Copy a study run into the repository's data: its time series, interior density and log as
they are, its grain table thinned to every EVERY-th row time and the last (a 500-grain run's
full table is 30 MB; docs/data/rve_study keeps every 100 steps of a 25-step table).

usage: /usr/bin/python3 python/collect_study_run.py RUN_DIR DEST_DIR [EVERY]
RUN_DIR is OUT/<n>_r<R>_<model> of bench/rve_study.sh (its log is RUN_DIR.log); writes
DEST_DIR/<name>/{timeseries,interior,grains}.csv and DEST_DIR/<name>.log, each atomically.
"""
import os
import sys

from pfsinter import cli
from pfsinter.atomic import copy_file, write_text


def fail(msg):
    cli.fail("collect_study_run", msg)


def kept_times(times, every):
    """Every `every`-th distinct row time from the first, and the last."""
    distinct = list(dict.fromkeys(times))
    return set(distinct[::every]) | set(distinct[-1:])


def thin(lines, every):
    """The header and the rows whose time (first column) is kept."""
    header, rows = lines[0], lines[1:]
    keep = kept_times([r.split(",", 1)[0] for r in rows], every)
    return [header] + [r for r in rows if r.split(",", 1)[0] in keep]


def main(argv):
    if len(argv) not in (3, 4):
        fail("usage: collect_study_run.py RUN_DIR DEST_DIR [EVERY]")
    run, dest = os.path.normpath(argv[1]), argv[2]
    try:
        every = int(argv[3]) if len(argv) == 4 else 4
    except ValueError:
        every = 0
    if every < 1:
        fail(f"EVERY '{argv[3]}' must be an integer ≥ 1")
    for need in ("timeseries.csv", "grains.csv"):
        if not os.path.isfile(os.path.join(run, need)):
            fail(f"{os.path.join(run, need)} does not exist (not a study run?)")
    if not os.path.isfile(run + ".log"):
        fail(f"{run}.log does not exist (the run's log beside its directory)")
    name = os.path.basename(run)
    out = os.path.join(dest, name)
    try:
        os.makedirs(out, exist_ok=True)
        with open(os.path.join(run, "grains.csv")) as f:
            lines = f.read().splitlines()
        if not lines:
            fail(f"{os.path.join(run, 'grains.csv')} is empty")
        kept = thin(lines, every)
        write_text(os.path.join(out, "grains.csv"), "\n".join(kept) + "\n")
        copy_file(os.path.join(run, "timeseries.csv"), os.path.join(out, "timeseries.csv"))
        if os.path.isfile(os.path.join(run, "interior.csv")):
            copy_file(os.path.join(run, "interior.csv"), os.path.join(out, "interior.csv"))
        copy_file(run + ".log", os.path.join(dest, name + ".log"))
    except OSError as e:
        fail(cli.describe(e))
    print(f"{name}: grains.csv {len(lines) - 1} rows -> {len(kept) - 1}")


if __name__ == "__main__":
    main(sys.argv)
