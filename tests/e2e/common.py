"""Shared helpers of the end-to-end tests: run pfsinter, read its output, check, report."""
import os
import shutil
import subprocess
import sys

import numpy as np

from pfsinter import Run  # noqa: F401  (PYTHONPATH points at python/)

FAILURES = []


def args():
    """(path of the pfsinter executable, scratch directory for this test)."""
    exe, scratch = sys.argv[1], sys.argv[2]
    os.makedirs(scratch, exist_ok=True)
    return exe, scratch


def run(exe, opts, outdir=None, nprocs=1, check=True):
    """Runs pfsinter with a list of options; returns the CompletedProcess."""
    if outdir is not None:
        shutil.rmtree(outdir, ignore_errors=True)
        opts = list(opts) + ["-output", outdir]
    cmd = [exe] + [str(o) for o in opts]
    if nprocs > 1:
        cmd = [os.environ.get("MPIEXEC", "mpiexec"), "--oversubscribe", "-n", str(nprocs)] + cmd
    p = subprocess.run(cmd, capture_output=True, text=True)
    if check and p.returncode != 0:
        print(p.stdout[-2000:], p.stderr[-2000:])
        raise SystemExit(f"pfsinter failed ({p.returncode}): {' '.join(cmd)}")
    return p


def expect(cond, what):
    print(("ok      " if cond else "FAILED  ") + what)
    if not cond:
        FAILURES.append(what)


def finish():
    """Prints the closing line and exits non-zero on any failure."""
    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed:")
        for f in FAILURES:
            print("  " + f)
        sys.exit(1)
    print("all checks passed")


def simplex_error(fields):
    """Largest |Σφ − 1| and the most negative φ / largest φ − 1 over all phases: the vapour
    and the stored (value, grain) entries (an empty entry holds 0)."""
    pv, phi = fields["phi_vapour"], np.where(fields["grain"] >= 0, fields["phi"], 0.0)
    total = pv + phi.sum(axis=-1)
    lo = min(float(pv.min()), float(phi.min()))
    hi = max(float(pv.max()), float(phi.max()))
    return float(np.abs(total - 1).max()), lo, hi


def read_grains(outdir, grain=0):
    """Rows of grains.csv for one grain id, as dicts of floats, in time order."""
    import csv

    with open(os.path.join(outdir, "grains.csv"), newline="") as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    return [r for r in rows if int(r["id"]) == grain]
