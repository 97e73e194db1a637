#!/usr/bin/env python3
"""The scaled-down size study (bench/size_study.sh): density over time for each packing size
and velocity model, and the coordination number over density beside German's relation
N_c = 2 + 11 f².

usage: /usr/bin/python3 python/plot_size_study.py OUT_DIR [IMG_DIR]
OUT_DIR holds runs named <n>_<model> (n grains; model mdi or advmu). Prints one markdown row
per run: how far it got (steps, time), density at the start and the end, its change, and the
label-field contacts and coordination at the start and the end.
"""
import glob
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pfsinter import read_series  # noqa: E402
from pfsinter.figures import save  # noqa: E402
from pfsinter.measures import german_coordination  # noqa: E402

LABEL = {"mdi": "MDi", "advmu": "ADV-μ"}
STYLE = {"mdi": "-", "advmu": "--"}


def runs(out_dir):
    """{(n, model): series} for every run directory with a time series."""
    found = {}
    for d in glob.glob(os.path.join(out_dir, "*_*")):
        m = re.fullmatch(r"(\d+)_(mdi|advmu)", os.path.basename(d))
        path = os.path.join(d, "timeseries.csv")
        if m and os.path.isfile(path):
            s = read_series(path)
            if s and len(s["time"]) > 0:
                found[(int(m.group(1)), m.group(2))] = s
    return dict(sorted(found.items()))


def table(found):
    print("| grains | model | steps | time reached | density t=0 | density end | change | "
          "contacts t=0 → end | coordination t=0 → end (inner grains) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for (n, model), s in found.items():
        d0, d1 = s["density"][0], s["density"][-1]
        print(f"| {n} | {LABEL[model]} | {int(s['step'][-1])} | {s['time'][-1]:.4g} | {d0:.4f} | "
              f"{d1:.4f} | {d1 - d0:+.4f} | {int(s['contacts'][0])} → {int(s['contacts'][-1])} | "
              f"{s['coordination'][0]:.2f} → {s['coordination'][-1]:.2f} ({int(s['coord_grains'][-1])}) |")


def finish(fig, ax, xlabel, ylabel, path):
    """Labels, legend, and the figure written atomically (pfsinter.figures.save)."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8)
    save(fig, path)


def plot(found, img_dir):
    os.makedirs(img_dir, exist_ok=True)
    colours = {}
    fig, ax = plt.subplots(figsize=(6, 4))
    for (n, model), s in found.items():
        c = colours.setdefault(n, f"C{len(colours)}")
        ax.plot(s["time"], s["density"], STYLE[model], color=c, label=f"{n} grains, {LABEL[model]}")
    finish(fig, ax, "time [t0]", "density (solid volume / bounding box)",
           os.path.join(img_dir, "size_study_density.png"))
    fig, ax = plt.subplots(figsize=(6, 4))
    dens = []
    for (n, model), s in found.items():
        ok = np.isfinite(s["coordination"])
        ax.plot(s["density"][ok], s["coordination"][ok], STYLE[model], marker=".", color=colours[n],
                label=f"{n} grains, {LABEL[model]}")
        dens += list(s["density"])
    if dens:
        f = np.linspace(min(dens) - 0.02, max(max(dens) + 0.02, 0.7), 50)
        ax.plot(f, german_coordination(f), ":", color="k", label="German: 2 + 11 f²")
    finish(fig, ax, "density f", "coordination number", os.path.join(img_dir, "size_study_coordination.png"))


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    out_dir = sys.argv[1]
    img_dir = sys.argv[2] if len(sys.argv) > 2 else out_dir
    found = runs(out_dir)
    if not found:
        sys.exit(f"plot_size_study: no runs <n>_<model>/timeseries.csv in {out_dir}")
    table(found)
    plot(found, img_dir)
    print(f"figures: {img_dir}/size_study_density.png, {img_dir}/size_study_coordination.png")


if __name__ == "__main__":
    main()
