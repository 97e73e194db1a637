"""The table of bench/third_phase.sh: per γ_t, the packing's phases_max after its first series
interval and at the end, minor_fraction, density gain, free energy and wall time at the end,
and (where run) the two particles' strain at t = 0.02.

    /usr/bin/python3 python/third_phase_table.py OUT_DIR
"""
import glob
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pfsinter.reader import read_series  # noqa: E402
from pfsinter import cli  # noqa: E402


def bound(log):
    """(bound, mu) of the start-up note, or None when the run was above the bound."""
    with open(log) as f:
        m = re.search(r"is below ([0-9.e+-]+), the least .* at mu = ([0-9.e+-]+)", f.read())
    return (float(m.group(1)), float(m.group(2))) if m else None


def fmt(b):
    return "above it" if b is None else f"{b[0]:.3g} ({b[1]:.3g})"


def main(out):
    runs = [d for d in glob.glob(os.path.join(out, "packing_g*")) if os.path.isdir(d)]
    cli.need("third_phase_table", runs, f"runs packing_g<gamma> in {out}")
    runs.sort(key=lambda d: float(d.split("_g")[-1]))
    rows = []
    for d in runs:
        gt = d.split("_g")[-1]
        s = read_series(os.path.join(d, "timeseries.csv"))
        first, last = int(s["step"][1]), int(s["step"][-1])
        tp = os.path.join(out, "two_particle_g" + gt)
        two = "not run | –"
        if os.path.isdir(tp):
            t = read_series(os.path.join(tp, "timeseries.csv"))
            two = f"{fmt(bound(tp + '.log'))} | {100 * t['strain'][-1]:+.3f} %"
        rows.append(f"| {gt} | {fmt(bound(d + '.log'))} | {int(s['phases_max'][1])} / {int(s['phases_max'][-1])} | "
                    f"{s['minor_fraction'][-1]:.4f} | {s['density'][-1] - s['density'][0]:+.4f} | "
                    f"{s['free_energy'][-1]:.1f} | {s['wall_seconds'][-1]:.0f} | {two} |")
    print(f"| γ_t | packing: bound (μ) | phases_max at step {first} / {last} | minor_fraction at {last} | "
          f"density gain | F at {last} | wall [s] | two particles: bound (μ) | strain at t = 0.02 |")
    print("|---|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        cli.fail("third_phase_table", "usage: third_phase_table.py OUT")
    cli.run("third_phase_table", main, sys.argv[1])
