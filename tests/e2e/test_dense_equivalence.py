"""Issue 14's equivalence: the code gives the same time series and grain table as the dense
order-parameter storage did (data/dense_reference.json, written by make_dense_reference.py,
which names the commit and the exact options of each case) to <= 1e-10 relative.
Cases: {two_particle, chain of 8, block_chain, 51-sphere packing at R = 6} x {DO, ADV-mu, MDi};
every row (steps 0, 50, ..., 200) of step, time, strain, box_strain, density, free_energy,
solid_amount, contacts, coordination, coord_grains, and every grain's mass, barycentre and
contacts at those times. The packing's ADV-mu and MDi run to step 100 in CI (`ci_steps`;
its first rows are exactly those of the 200-step run).

One difference is the dense code's, and is checked as such: it counted a cell's value of slot s
for the slot's grain with the nearest barycentre, so a trace of one grain near a slot-mate was
counted for the slot-mate; the compact code stores the grain's id. Where grains' masses or
barycentres differ, the grains of each dense slot (`dense_slots`) together must still equal the
reference to 1e-10 (their total mass and mass-weighted barycentre), and no grain may have moved
more than ATTRIBUTION of its mass: a trace changed hands between slot-mates, nothing else.
Under ADV-mu and MDi the dense code also moved such a trace with the slot-mate's velocity, so
with --full their packing runs differ from step 150 by ~1e-6 relative (box strain 6e-7 at step
200): the dense code's attribution, not a storage error; CI's 100 steps are equal to 1e-10.

MDi runs with `-gb_response_floor 0` (SINCE): the floor came after the dense code and changes
the packing's MDi run (its fresh contacts) by ~3e-3 of the box strain at step 100.

The packing runs store N_max = 9 pairs (STORAGE): the 51 packing at R = 6 is coarser than the
default N_max (7 here) is sized for, and by step 200 a few hundred cell-steps hold 8 grains,
whose smallest the compact code drops (1.4e-8 of the solid, reported at the end of the run).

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
ATTRIBUTION = 1e-5  # the largest share of a grain's mass the dense attribution may have moved
STORAGE = {"packing51": ["-phases_max", "9"]}  # options of the storage alone, by case prefix
# Physics the dense code did not have, switched off so that the storage alone is compared, by
# case suffix: MDi's response floor (docs/model.md §5; it floors fresh contacts of the packing).
SINCE = {"_mdi": ["-gb_response_floor", "0"]}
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


def slot_groups_equal(case, g, rg, step):
    """[(ratio, where)] of the dense-slot groups whose total mass or barycentre differ, and of the
    grains whose mass moved by more than ATTRIBUTION; [] when the differences are attribution."""
    bad = []
    slots = case["dense_slots"]
    for s in sorted(set(slots)):
        members = [j for j, gid in enumerate(rg["id"]) if slots[gid] == s]
        mass = sum(g["mass"][j] for j in members)
        rmass = sum(rg["mass"][j] for j in members)
        q = differs(mass, rmass, abs(rmass))
        if q is not None:
            bad.append((q, f"slot {s} grains' mass at step {step:.0f}: {mass!r}, reference {rmass!r}"))
        for k in ("x", "y", "z"):
            x = sum(g["mass"][j] * g[k][j] for j in members) / mass
            rx = sum(rg["mass"][j] * rg[k][j] for j in members) / rmass
            q = differs(x, rx, case["extent"])
            if q is not None:
                bad.append((q, f"slot {s} grains' {k} at step {step:.0f}: {x!r}, reference {rx!r}"))
    for j, gid in enumerate(rg["id"]):
        moved = abs(g["mass"][j] - rg["mass"][j])
        if moved > ATTRIBUTION * abs(rg["mass"][j]):
            bad.append((moved / (ATTRIBUTION * abs(rg["mass"][j])),
                        f"grain {gid} mass at step {step:.0f} moved {moved:.3g}, more than attribution"))
    return bad


def compare(case, rec, steps):
    """[(ratio of the difference to its tolerance, where)] of every value that differs, and the
    slot-mate attributions accepted (see the docstring)."""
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
        moved = []
        for k, how in GRAIN_SCALE.items():
            for j, gid in enumerate(rg["id"]):
                r = rg[k][j]
                scale = {"mass": max(abs(r or 0), 1e-6 * largest), "extent": case["extent"], None: None}[how]
                q = differs(g[k][j], r, scale)
                if q is not None:
                    where = f"grain {gid} {k} at step {rs['step'][i]:.0f}: {g[k][j]!r}, reference {r!r}"
                    (moved if how != None and "dense_slots" in case else bad).append((q, where))
        if moved:
            group = slot_groups_equal(case, g, rg, rs["step"][i])
            if group:
                bad += moved + group
            else:
                attributed.append((case["name"], rs["step"][i], len(moved), moved[0][1]))
    return sorted(bad, key=lambda b: -b[0])


attributed = []  # (case, step, values, the largest) accepted as the dense code's attribution
cases = [c for c in ref["cases"] if re.search(cli.only, c["name"])]
steps = {c["name"]: c["steps"] if cli.full else c["ci_steps"] for c in cases}
def storage(name):
    return ([o for prefix, opts in STORAGE.items() if name.startswith(prefix) for o in opts]
            + [o for suffix, opts in SINCE.items() if name.endswith(suffix) for o in opts])


records = run_all(exe, [(c["name"], with_steps(c["options"], steps[c["name"]]) + storage(c["name"]))
                        for c in cases], scratch)
expect(len(cases) > 0, f"cases selected ({len(cases)})")
for c in cases:
    bad = compare(c, records[c["name"]], steps[c["name"]])
    what = "; ".join(w for _, w in bad[:4]) + (f"; ... {len(bad) - 4} more" if len(bad) > 4 else "")
    expect(not bad, f"{c['name']} to step {steps[c['name']]}: series and grain table equal the dense reference "
                    f"to {REL:g} relative" + (f" -- {len(bad)} differ: {what}" if bad else ""))
for name, step, n, where in attributed:
    print(f"note    {name} step {step:.0f}: {n} grain value(s) differ by the dense code's slot-mate "
          f"attribution (slot totals equal to {REL:g}); largest: {where}")
common.finish()
