"""Third-phase stability (docs/validation.md): on a generated 30-grain packing at R = 6 (DO, 30
steps) the default triple term γ_αβδ = 10 lets every slot onto the free surfaces (phases_max of
the time series reaches K by step 20) and the start-up note says the run is below the bound;
at γ_αβδ = 20 the surfaces keep at most 7 grains per cell and there is no note. The series'
phases_max agrees with the fields' count (python/phase_count.py) in the last frame."""
import os
import sys

import common
from common import Run, expect

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "python"))
from phase_count import phase_counts  # noqa: E402

exe, scratch = common.args()
cloud = f"{scratch}/mono_30.cloud"
common.run(os.path.join(os.path.dirname(exe), "pfsinter-pack"), ["-n", 30, "-seed", 1, "-output", cloud])
runs = {}
for gt in (10, 20):
    out = f"{scratch}/g{gt}"
    p = common.run(exe, ["-scene", "packing", "-packing", cloud, "-radius", 6, "-model", "do",
                         "-ts_max_steps", 30, "-series_interval", 10, "-output_interval", 30,
                         "-monitor_interval", 100000, "-gamma_triple", gt], out)
    runs[gt] = (Run(out), p.stdout)
r10, log10 = runs[10]
s10 = r10.series
K = next(int(w) for w, nxt in zip(log10.split(), log10.split()[1:]) if nxt.startswith("slots"))
steps = list(s10["step"].astype(int))
expect(int(s10["phases_max"][0]) == 2, f"γ 10: two grains at most per cell at t = 0 ({int(s10['phases_max'][0])})")
expect(int(s10["phases_max"][steps.index(20)]) == K,
       f"γ 10: every slot in some cell by step 20 ({int(s10['phases_max'][steps.index(20)])} of K = {K})")
expect("is below" in log10 and "third grain" in log10, "γ 10: the start-up note says the run is below the bound")
nonzero, _, minor = phase_counts(r10.frames[-1])
expect(int(max(i for i, n in enumerate(nonzero) if n)) == int(s10["phases_max"][-1]),
       "γ 10: the series' phases_max is the fields' count")
expect(abs(minor - s10["minor_fraction"][-1]) <= 1e-6 * max(minor, 1e-12) + 1e-12,
       f"γ 10: the series' minor_fraction is the fields' ({s10['minor_fraction'][-1]:.6g} vs {minor:.6g})")
r20, log20 = runs[20]
most = int(max(r20.series["phases_max"]))
expect(most <= 7, f"γ 20: at most 7 grains per cell ({most})")
expect("is below" not in log20, "γ 20: no note")
common.finish()
