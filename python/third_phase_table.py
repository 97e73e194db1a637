"""The table of bench/third_phase.sh: per γ_t, the packing's phases_max and minor_fraction over
300 MDi steps, its density gain and wall time, and the two particles' strain at t = 0.02.

    /usr/bin/python3 python/third_phase_table.py OUT_DIR
"""
import glob
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pfsinter.reader import read_series  # noqa: E402


def bound(log):
    """(bound, mu) of the start-up note, or None when the run was above the bound."""
    with open(log) as f:
        m = re.search(r"is below ([0-9.e+-]+), the least .* at mu = ([0-9.e+-]+)", f.read())
    return (float(m.group(1)), float(m.group(2))) if m else None


def main(out):
    runs = sorted(glob.glob(os.path.join(out, "packing_g*")), key=lambda d: float(d.split("_g")[-1].split(".log")[0]))
    print("| γ_t | packing: bound (μ) | phases_max at step 50 / 300 | minor_fraction at 300 | density gain | F at 300 | wall [s] | two particles: bound (μ) | strain at t = 0.02 |")
    print("|---|---|---|---|---|---|---|---|---|")
    for d in runs:
        if d.endswith(".log") or not os.path.isdir(d):
            continue
        gt = d.split("_g")[-1]
        s = read_series(os.path.join(d, "timeseries.csv"))
        row = {int(k): i for i, k in enumerate(s["step"])}
        tp = os.path.join(out, "two_particle_g" + gt)
        t = read_series(os.path.join(tp, "timeseries.csv"))
        b, bt = bound(d + ".log"), bound(tp + ".log")
        fmt = lambda x: "above it" if x is None else f"{x[0]:.3g} ({x[1]:.3g})"  # noqa: E731
        print(f"| {gt} | {fmt(b)} | {int(s['phases_max'][row[50]])} / {int(s['phases_max'][row[300]])} | "
              f"{s['minor_fraction'][row[300]]:.4f} | {s['density'][row[300]] - s['density'][0]:+.4f} | "
              f"{s['free_energy'][row[300]]:.1f} | {s['wall_seconds'][row[300]]:.0f} | {fmt(bt)} | "
              f"{100 * t['strain'][-1]:+.3f} % |")


if __name__ == "__main__":
    main(sys.argv[1])
