#!/usr/bin/env python3
"""Strain at the end time against t_r (runs OUT/tr_<t_r>, reference OUT/do).

usage: /usr/bin/python3 python/plot_relaxation.py OUT [PNG]"""
import glob
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pfsinter import read_series  # noqa: E402
from pfsinter.atomic import save_figure  # noqa: E402
from pfsinter import cli  # noqa: E402


def main():
    if len(sys.argv) < 2:
        cli.fail("plot_relaxation", "usage: plot_relaxation.py OUT [PNG]")
    out = sys.argv[1]
    png = sys.argv[2] if len(sys.argv) > 2 else os.path.join(out, "relaxation_time.png")
    pts = []
    for d in glob.glob(os.path.join(out, "tr_*")):
        s = read_series(os.path.join(d, "timeseries.csv"))
        pts.append((float(os.path.basename(d)[3:]), s["strain"][-1], s["dt"][1:].mean()))
    cli.need("plot_relaxation", pts, f"runs tr_<t_r>/timeseries.csv in {out}")
    pts.sort()
    tr, e, dt = (np.array(v) for v in zip(*pts))
    do = read_series(os.path.join(out, "do", "timeseries.csv"))["strain"][-1]
    print("| t_r | strain at t = 0.02 |\n|---|---|")
    for a, b in zip(tr, e):
        print(f"| {a:.0e} | {b:+.5f} |")
    print(f"| DO | {do:+.5f} |  (mean dt {dt.mean():.2e})")
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.semilogx(tr, -e, "x-", label="MDi")
    ax.axhline(-do, color="k", ls="--", label="DO")
    ax.axvline(dt.mean(), color="r", ls=":", label="mean time step")
    ax.set_xlabel("GB relaxation time t_r")
    ax.set_ylabel("shrinkage −e at t = 0.02")
    ax.legend()
    fig.tight_layout()
    save_figure(fig, png, dpi=90)
    print(f"plot: {png}")


if __name__ == "__main__":
    cli.run("plot_relaxation", main)
