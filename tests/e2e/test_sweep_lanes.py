"""The sweep's interface cells in vector lanes (-sweep_lanes, the default) give the run of the
cell-by-cell path to round-off: the 51-grain packing under MDi (3D, advected, on 1 and 2 ranks)
and two particles under MDi (2D). The run's closing lines say how many interface cells went
through the lanes (with FMA the two paths differ by round-off; without, they agree to the bit).
Runs of interface cells along x batched as strips (-sweep_strips, the default) fill the lanes with
what the cell-by-cell batching gathers; the batches differ in make-up, and the runs agree to
round-off."""

import os
import re

import numpy as np

import common
from common import Run, expect

exe, scratch = common.args()
packing = os.path.join(os.path.dirname(__file__), "..", "..", "data", "packings", "51particles.cloud")
cases = {
    "51 grains 3D": (["-scene", "packing", "-packing", packing, "-radius", 6, "-model", "mdi",
                      "-ts_max_steps", 30, "-series_interval", 10, "-output_interval", 30,
                      "-monitor_interval", 100000], ("density", "box_strain", "free_energy", "solid_amount")),
    "two particles 2D": (["-model", "mdi", "-radius", 12, "-ts_max_steps", 300, "-series_interval", 100,
                          "-output_interval", 300, "-monitor_interval", 100000],
                         ("strain", "neck", "free_energy", "solid_amount")),
}
for name, (opts, keys) in cases.items():
    runs = {}
    for lanes, n, strips in (("false", 1, "true"), ("true", 1, "true"), ("true", 2, "true"), ("true", 1, "false")):
        out = f"{scratch}/{name.replace(' ', '_')}_{lanes}_{n}_{strips}"
        p = common.run(exe, opts + ["-sweep_lanes", lanes, "-sweep_strips", strips], out, nprocs=n)
        runs[(lanes, n, strips)] = Run(out)
        share = re.search(r"interface cells, ([0-9.]+) % of them in vector lanes of \d+ \(-sweep_lanes\), "
                          r"([0-9.]+) % in strips", p.stdout)
        in_lanes = float(share.group(1)) if share else -1
        in_strips = float(share.group(2)) if share else -1
        expect(share is not None and (in_lanes > 50 if lanes == "true" else in_lanes == 0),
               f"{name}: -sweep_lanes {lanes} ({n} rank): {in_lanes} % of the interface cells in lanes")
        used = lanes == "true" and strips == "true"
        expect(in_strips > 20 if used else in_strips == 0,
               f"{name}: -sweep_lanes {lanes} -sweep_strips {strips} ({n} rank): {in_strips} % in strips")
    def agree(a_run, b_run, what):
        for key in keys:
            a, b = a_run.series[key], b_run.series[key]
            rel = np.max(np.abs(a - b) / np.maximum(np.abs(a), 1e-300))
            expect(len(a) == len(b) == 4 and rel <= 1e-10, f"{name}: {key} {what}, max rel diff {rel:.1e}")
        fa, fb = a_run.fields()[0], b_run.fields()[0]
        diff = max(float(np.max(np.abs(fa[k] - fb[k]))) for k in fa)
        expect(diff <= 1e-10, f"{name}: final fields {what}, max abs diff {diff:.1e}")
    agree(runs[("true", 1, "false")], runs[("true", 1, "true")], "with strips and cell by cell into the lanes")
    for n in (1, 2):
        agree(runs[("false", 1, "true")], runs[("true", n, "true")], f"with lanes ({n} rank) and one by one")
common.finish()
