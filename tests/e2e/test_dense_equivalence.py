"""Issue 14's equivalence: the code gives the same time series and grain table as the dense
order-parameter storage did (data/dense_reference.json, written by make_dense_reference.py,
which names the commit and the exact options of each case) to <= 1e-10 relative.
Cases: {two_particle, chain of 8, block_chain, 51-sphere packing at R = 6} x {DO, ADV-mu, MDi};
every row (steps 0, 50, ..., 200) of step, time, strain, box_strain, density, free_energy,
solid_amount, contacts, coordination, coord_grains, and every grain's mass, barycentre and
contacts at those times. The packing's ADV-mu and MDi run to step 100 in CI (`ci_steps`;
its first rows are exactly those of the 200-step run).

    test_dense_equivalence.py EXE SCRATCH [--full] [--only REGEX] [--reference FILE]

--full: every case to step 200; --only: the cases whose name matches; --reference: another
reference file (e.g. one with perturbed options, to see the test fail)."""
import argparse
import json
import os
import re
import sys

import common
from common import expect
from dense_record import GRAINS, SERIES, run_all, with_steps

REL = 1e-10
# |x - ref| <= REL * max(|ref|, floor). The floor is the quantity's natural scale where its value
# can be ~0: a strain under 1e-6 occurs only at t = 0, where it is 0 by construction (L = L0), and
# 1e-16 is then the round-off of a ratio of O(1) lengths; density is a fraction (scale 1);
# coordination a number of neighbours (scale 1). time, free_energy and solid_amount are pure
# relative (time is 0 only at step 0, exactly). None = a count that must be equal exactly.
SERIES_FLOOR = {"step": None, "time": 0.0, "strain": 1e-6, "box_strain": 1e-6, "density": 1.0,
                "free_energy": 0.0, "solid_amount": 0.0, "contacts": None, "coordination": 1.0,
                "coord_grains": None}
# A grain's mass relative to itself, floored at 1e-6 of the row's largest grain (a grain that
# shrinks away keeps the scale of the others), barycentres relative to the domain's extent,
# contacts exactly.
GRAIN_SCALE = {"mass": "mass", "x": "extent", "y": "extent", "z": "extent", "contacts": None}

exe, scratch = common.args()
ap = argparse.ArgumentParser()
ap.add_argument("--full", action="store_true")
ap.add_argument("--only", default="")
ap.add_argument("--reference", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "data",
                                                    "dense_reference.json"))
cli = ap.parse_args(sys.argv[3:])
with open(cli.reference) as f:
    ref = json.load(f)
print(f"reference: dense storage at commit {ref['commit']}")
assert set(SERIES_FLOOR) == set(SERIES) and set(GRAIN_SCALE) == set(GRAINS)
os.nice(5)  # the runs inherit it


def differs(x, r, scale):
    """|x - r| / (REL scale), or None if equal; NaN (None in the JSON) equals only NaN; a count
    (scale None) must be equal exactly."""
    if x is None or r is None:
        return None if x is None and r is None else float("inf")
    if scale is None:
        return None if x == r else float("inf")
    tol = REL * scale
    d = abs(x - r)
    return None if d <= tol else d / tol if tol > 0 else float("inf")


def compare(case, rec, steps):
    """[(ratio of the difference to its tolerance, where)] of every value that differs."""
    rs, s = case["series"], rec["series"]
    n = sum(1 for st in rs["step"] if st <= steps)
    if s["step"] != rs["step"][:n]:
        return [(float("inf"), f"rows at steps {s['step']}, reference {rs['step'][:n]}")]
    bad = []
    for k, floor in SERIES_FLOOR.items():
        for i in range(n):
            r = rs[k][i]
            q = differs(s[k][i], r, None if floor is None or r is None else max(abs(r), floor))
            if q is not None:
                bad.append((q, f"{k} at step {rs['step'][i]:.0f}: {s[k][i]!r}, reference {r!r}"))
    for i in range(n):
        g, rg = rec["grains"][i], case["grains"][i]
        if g["id"] != rg["id"]:
            bad.append((float("inf"), f"grain ids at step {rs['step'][i]:.0f}: {g['id']}, reference {rg['id']}"))
            continue
        largest = max(abs(m) for m in rg["mass"] if m is not None)
        for k, how in GRAIN_SCALE.items():
            for j, gid in enumerate(rg["id"]):
                r = rg[k][j]
                scale = {"mass": max(abs(r or 0), 1e-6 * largest), "extent": case["extent"], None: None}[how]
                q = differs(g[k][j], r, scale)
                if q is not None:
                    bad.append((q, f"grain {gid} {k} at step {rs['step'][i]:.0f}: {g[k][j]!r}, reference {r!r}"))
    return sorted(bad, key=lambda b: -b[0])


cases = [c for c in ref["cases"] if re.search(cli.only, c["name"])]
steps = {c["name"]: c["steps"] if cli.full else c["ci_steps"] for c in cases}
records = run_all(exe, [(c["name"], with_steps(c["options"], steps[c["name"]])) for c in cases], scratch)
expect(len(cases) > 0, f"cases selected ({len(cases)})")
for c in cases:
    bad = compare(c, records[c["name"]], steps[c["name"]])
    what = "; ".join(w for _, w in bad[:4]) + (f"; ... {len(bad) - 4} more" if len(bad) > 4 else "")
    expect(not bad, f"{c['name']} to step {steps[c['name']]}: series and grain table equal the dense reference "
                    f"to {REL:g} relative" + (f" -- {len(bad)} differ: {what}" if bad else ""))
common.finish()
