"""Writes tests/e2e/data/dense_reference.json: what the dense order-parameter storage (K slots
per cell) gives, so that the switch to per-cell (value, grain id) lists (issue 14) can be
checked against it by test_dense_equivalence.py. Run by hand, from the repository root, with
the build of a clean checkout (the commit is recorded and must be what was built):

    cmake --build build -j2
    /usr/bin/python3 tests/e2e/make_dense_reference.py build/pfsinter /tmp/dense_ref

It takes about ten minutes on the shared 2-core machine (two runs at a time, nice 5). Cases:
{two_particle (2D default), chain of 8 discs (2D), block_chain (2D default), the 51-sphere
packing at R = 6 (3D, -coord_margin 2)} x {DO, ADV-mu, MDi}, 200 steps each, a row of
timeseries.csv / grains.csv every 50 steps, fields only at the first and the last step.
Recorded per row: step, time, strain, box_strain, density, free_energy, solid_amount, contacts,
coordination, coord_grains; per grain: mass, barycentre x, y, z and contacts.

The packing's ADV-mu and MDi runs cost about 0.4-0.5 CPU s per step, too much for CI: the
test runs them to step 100 only (`ci_steps`) and compares the rows up to there. This script
checks that such a shortened run gives exactly the first rows of the 200-step one (the step
count changes nothing before the end); the test's --full runs all 200 steps.
"""
import json
import os
import subprocess
import sys

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(REPO, "python"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import h5py  # noqa: E402

from dense_record import run_all, with_steps  # noqa: E402

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "dense_reference.json")
STEPS = 200
SCENES = {
    "two_particle": ["-scene", "two_particle"],
    "chain8": ["-scene", "chain", "-n_particles", "8"],
    "block_chain": ["-scene", "block_chain"],
    # -coord_margin 2: the coordination number over the 14 inner grains (the default 4 radii
    # leaves none in a packing this small, and a NaN would check nothing).
    "packing51": ["-scene", "packing", "-packing", "data/packings/51particles.cloud", "-radius", "6",
                  "-coord_margin", "2"],
}
COMMON = ["-ts_max_steps", str(STEPS), "-series_interval", "50", "-output_interval", "1000000",
          "-monitor_interval", "1000000"]
CI_STEPS = {("packing51", "advmu"): 100, ("packing51", "mdi"): 100}
DX = 0.1  # the default -dx; no case sets it


def cases():
    """[(name, options, ci_steps)], the dearest first so that two workers finish together."""
    out = []
    for scene, sopts in SCENES.items():
        for model in ("do", "advmu", "mdi"):
            out.append((f"{scene}_{model}", sopts + ["-model", model] + COMMON,
                        CI_STEPS.get((scene, model), STEPS)))
    return sorted(out, key=lambda c: (not c[0].startswith("packing"), c[0]))


def commit_of_build(exe):
    """HEAD, after checking that the sources are committed and the executable is newer than them."""
    dirty = subprocess.run(["git", "-C", REPO, "status", "--porcelain", "--", "src", "include", "cmake",
                            "CMakeLists.txt"], capture_output=True, text=True, check=True).stdout
    if dirty.strip():
        raise SystemExit(f"uncommitted source changes; commit them and rebuild first:\n{dirty}")
    newest = max(os.path.getmtime(os.path.join(d, f)) for top in ("src", "include")
                 for d, _, fs in os.walk(os.path.join(REPO, top)) for f in fs)
    if os.path.getmtime(exe) < newest:
        raise SystemExit(f"{exe} is older than the sources; rebuild first")
    return subprocess.run(["git", "-C", REPO, "rev-parse", "HEAD"], capture_output=True, text=True,
                          check=True).stdout.strip()


def prefix_of(short, full, steps):
    """The record of a run to `steps` is the full run's record up to that step (NaN == NaN)."""
    n = len(short["series"]["step"])
    rows = [i for i, s in enumerate(full["series"]["step"]) if s <= steps]
    return (n == len(rows) and all(short["series"][k] == full["series"][k][:n] for k in short["series"])
            and short["grains"] == full["grains"][:n])


def compact_json(obj, indent=""):
    """JSON with one line per list of numbers (a column of the series, a grain-table column)."""
    if isinstance(obj, dict):
        inner = indent + " "
        items = [f"{inner}{json.dumps(k)}: {compact_json(v, inner)}" for k, v in obj.items()]
        return "{\n" + ",\n".join(items) + "\n" + indent + "}"
    if isinstance(obj, list) and any(isinstance(v, (dict, list)) for v in obj):
        inner = indent + " "
        return "[\n" + ",\n".join(inner + compact_json(v, inner) for v in obj) + "\n" + indent + "]"
    return json.dumps(obj, allow_nan=False)


def main():
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    exe, scratch = os.path.abspath(sys.argv[1]), sys.argv[2]
    os.makedirs(scratch, exist_ok=True)
    commit = commit_of_build(exe)
    os.nice(5)
    todo = cases()
    jobs = [(name, opts) for name, opts, _ in todo]
    jobs += [(f"{name}_to{ci}", with_steps(opts, ci)) for name, opts, ci in todo if ci != STEPS]
    records = run_all(exe, jobs, scratch)
    out = []
    for name, opts, ci in todo:
        rec = records[name]
        if ci != STEPS and not prefix_of(records[f"{name}_to{ci}"], rec, ci):
            raise SystemExit(f"{name}: a run to step {ci} is not the first rows of the {STEPS}-step run")
        with h5py.File(os.path.join(scratch, name, "fields_00000000.h5"), "r") as f:
            extent = DX * max(f["c"].shape)
        out.append({"name": name, "options": opts, "steps": STEPS, "ci_steps": ci, "extent": extent, **rec})
        print(f"{name}: {len(rec['series']['step'])} rows, {len(rec['grains'][-1]['id'])} grains, "
              f"strain {rec['series']['strain'][-1]}, density {rec['series']['density'][-1]}")
    doc = {
        "about": "dense order-parameter storage (K slots per cell): reference of the issue-14 equivalence "
                 "test (tests/e2e/test_dense_equivalence.py); null = NaN; extent = the domain's largest "
                 "side (scale of the barycentres)",
        "commit": commit,
        "generator": "tests/e2e/make_dense_reference.py",
        "cases": out,
    }
    os.makedirs(os.path.dirname(OUT), exist_ok=True)
    tmp = OUT + ".tmp"
    with open(tmp, "w") as f:
        f.write(compact_json(doc) + "\n")
    os.replace(tmp, OUT)
    print(f"wrote {OUT} (commit {commit})")


if __name__ == "__main__":
    main()
