"""Third-phase stability (docs/validation.md): on a generated 30-grain packing at R = 6 (DO, 30
steps). With the support rule off (-ghost_support 0, the paper's equations) the default triple
term γ_αβδ = 10 lets third grains onto the free surfaces until some cell's list is full
(phases_max of the time series reaches N_max, the frames' attribute nmax, by step 20) and the start-up note says the run is below the bound; γ_αβδ = 20 keeps at most 7
grains per cell, without a note. The default (support rule on, γ_αβδ = 10) keeps at most 7 too
and says nothing. The series' phases_max and minor_fraction agree with the fields'
(python/phase_count.py) in the last frame."""
import os
import sys

import h5py

import common
from common import Run, expect

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "python"))
from phase_count import phase_counts  # noqa: E402

exe, scratch = common.args()
cloud = f"{scratch}/mono_30.cloud"
common.run(os.path.join(os.path.dirname(exe), "pfsinter-pack"), ["-n", 30, "-seed", 1, "-output", cloud])
runs = {}
for name, extra in (("default", []), ("off_g10", ["-ghost_support", 0]),
                    ("off_g20", ["-ghost_support", 0, "-gamma_triple", 20])):
    out = f"{scratch}/{name}"
    p = common.run(exe, ["-scene", "packing", "-packing", cloud, "-radius", 6, "-model", "do",
                         "-ts_max_steps", 30, "-series_interval", 10, "-output_interval", 30,
                         "-monitor_interval", 100000] + extra, out)
    runs[name] = (Run(out), p.stdout)

r10, log10 = runs["off_g10"]
s10 = r10.series
with h5py.File(r10.frames[-1], "r") as f:
    K = int(f.attrs["nmax"])  # N_max: (value, grain) pairs per cell
steps = list(s10["step"].astype(int))
expect(int(s10["phases_max"][0]) == 2, f"off, γ 10: two grains at most per cell at t = 0 ({int(s10['phases_max'][0])})")
expect(int(s10["phases_max"][steps.index(20)]) == K,
       f"off, γ 10: some cell's list full by step 20 ({int(s10['phases_max'][steps.index(20)])} of N_max = {K})")
expect("is below" in log10 and "third grain" in log10, "off, γ 10: the start-up note says the run is below the bound")

r20, log20 = runs["off_g20"]
most = int(max(r20.series["phases_max"]))
expect(most <= 7, f"off, γ 20: at most 7 grains per cell ({most})")
expect("is below" not in log20, "off, γ 20: no note")

rd, logd = runs["default"]
sd = rd.series
most = int(max(sd["phases_max"]))
expect(most <= 7, f"default: at most 7 grains per cell, N_max = {K} ({most})")
expect("is below" not in logd, "default: no note (the support rule is on)")
expect(float(sd["minor_fraction"][-1]) < float(s10["minor_fraction"][-1]),
       f"default: less mass in third grains than with the rule off ({float(sd['minor_fraction'][-1]):.4g} "
       f"vs {float(s10['minor_fraction'][-1]):.4g})")
for name, (r, _) in runs.items():
    nonzero, _, minor = phase_counts(r.frames[-1])
    expect(int(max(i for i, n in enumerate(nonzero) if n)) == int(r.series["phases_max"][-1]),
           f"{name}: the series' phases_max is the fields' count")
    expect(abs(minor - r.series["minor_fraction"][-1]) <= 1e-6 * max(minor, 1e-12) + 1e-12,
           f"{name}: the series' minor_fraction is the fields' ({r.series['minor_fraction'][-1]:.6g} vs {minor:.6g})")
common.finish()
