"""The same run on 1 and 2 MPI ranks gives the same time series to <= 1e-10 relative,
in 2D and 3D."""
import numpy as np

import common
from common import Run, expect

exe, scratch = common.args()
cases = {
    "2d": ["-ts_max_time", 0.01, "-output_interval", 100, "-monitor_interval", 100000],
    "3d": ["-dim", 3, "-radius", 6, "-ts_max_steps", 60, "-output_interval", 20,
           "-monitor_interval", 100000],
}
for name, opts in cases.items():
    series = []
    fields = []
    for n in (1, 2):
        out = f"{scratch}/{name}_{n}"
        common.run(exe, opts, out, nprocs=n)
        r = Run(out)
        series.append(r.series)
        fields.append(r.fields()[0])
    for key in ("time", "dt", "solid_amount", "neck", "centre_distance", "free_energy"):
        a, b = series[0][key], series[1][key]
        rel = np.max(np.abs(a - b) / np.maximum(np.abs(a), 1e-300))
        expect(len(a) == len(b) and rel <= 1e-10, f"{name}: {key} on 1 and 2 ranks, max rel diff {rel:.1e}")
    diff = max(float(np.max(np.abs(fields[0][k] - fields[1][k]))) for k in fields[0])
    expect(diff <= 1e-10, f"{name}: final fields on 1 and 2 ranks, max abs diff {diff:.1e}")
common.finish()
