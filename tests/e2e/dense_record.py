"""What the dense-storage equivalence reference (issue 14) records of one run, and running its
cases: shared by make_dense_reference.py (writes data/dense_reference.json) and
test_dense_equivalence.py (compares a run of today's code with it)."""
import csv
import math
import os
from concurrent.futures import ThreadPoolExecutor

import common
from pfsinter.reader import read_series

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))

# Columns of timeseries.csv (every row) and of grains.csv (every grain at every row's time).
SERIES = ("step", "time", "strain", "box_strain", "density", "free_energy", "solid_amount",
          "contacts", "coordination", "coord_grains")
GRAINS = ("mass", "x", "y", "z", "contacts")


def command_options(options):
    """The case's option list as pfsinter gets it: a -packing file is relative to the repository."""
    opts = [str(o) for o in options]
    for i, o in enumerate(opts[:-1]):
        if o == "-packing":
            opts[i + 1] = os.path.join(REPO, opts[i + 1])
    return opts


def with_steps(options, steps):
    """The option list with -ts_max_steps replaced by steps."""
    opts = list(options)
    i = opts.index("-ts_max_steps")
    opts[i + 1] = str(steps)
    return opts


def number(v):
    """A float for JSON: NaN as None (strict JSON has no NaN)."""
    v = float(v)
    return None if math.isnan(v) else v


def read_record(outdir):
    """{"series": {column: [value per row]}, "grains": [{"id": [...], column: [...]} per row time]}."""
    s = read_series(os.path.join(outdir, "timeseries.csv"))
    series = {k: [number(v) for v in s[k]] for k in SERIES}
    with open(os.path.join(outdir, "grains.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    times = sorted({float(r["time"]) for r in rows})
    grains = []
    for t in times:
        at = sorted((r for r in rows if float(r["time"]) == t), key=lambda r: int(r["id"]))
        g = {"time": t, "id": [int(r["id"]) for r in at]}
        g.update({k: [number(r[k]) for r in at] for k in GRAINS})
        grains.append(g)
    return {"series": series, "grains": grains}


def run_all(exe, jobs, scratch):
    """Runs [(name, options)] two at a time (the CI machine has 2 cores); {name: record}.
    The caller lowers its own priority (os.nice): the runs inherit it."""
    def one(job):
        name, opts = job
        out = os.path.join(scratch, name)
        common.run(exe, command_options(opts), out)
        return name, read_record(out)

    with ThreadPoolExecutor(max_workers=2) as pool:
        return dict(pool.map(one, jobs))
