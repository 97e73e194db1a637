#!/usr/bin/env python3
"""The paper's chain validation: strain over time per chain length and model, the velocity
profile over the relative barycentre X_r, and the numbers behind them.

usage: /usr/bin/python3 python/plot_chains.py OUT_DIR [IMG_DIR]
OUT_DIR holds runs named <shape>_chain_<n>_<model> (bench/validation_chains.sh).
Prints, per shape and model: strain at the end time per n, the change from n = 16 to 32,
a fit e(n) = e_inf + a/n, and the R² of a linear fit of v_x over X_r at the end.
"""
import csv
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
from pfsinter.atomic import save_figure  # noqa: E402
from pfsinter import cli  # noqa: E402


def grains_at_last_time(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    t_last = max(float(r["time"]) for r in rows)
    last = [r for r in rows if float(r["time"]) == t_last]
    x = np.array([float(r["x"]) for r in last])
    vx = np.array([float(r["vx"]) for r in last])
    return t_last, x, vx


def velocity_profile(x, vx):
    """X_r = (x − x_first)/(x_last − x_first), and R² of a straight line through v_x(X_r)."""
    xr = (x - x[0]) / (x[-1] - x[0])
    coef = np.polyfit(xr, vx, 1)
    resid = vx - np.polyval(coef, xr)
    ss = np.sum((vx - vx.mean()) ** 2)
    return xr, (1 - np.sum(resid ** 2) / ss) if ss > 0 else 1.0


def save(fig, path):
    save_figure(fig, path, dpi=90)
    print(f"plot: {path}")


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    img = sys.argv[2] if len(sys.argv) > 2 else os.path.join(out, "img")
    runs = {}
    for d in glob.glob(os.path.join(out, "*_chain_*_*")):
        m = re.match(r"(disc|block)_chain_(\d+)_(mdi|advmu)$", os.path.basename(d))
        if m and os.path.exists(os.path.join(d, "timeseries.csv")):
            runs[(m.group(1), int(m.group(2)), m.group(3))] = d
    cli.need("plot_chains", runs, f"chain runs (disc|block)_chain_<n>_<model>/timeseries.csv in {out}")
    os.makedirs(img, exist_ok=True)
    for shape in ("disc", "block"):
        keys = sorted(k for k in runs if k[0] == shape)
        if not keys:
            continue
        fig, ax = plt.subplots(1, 2, figsize=(13, 5))
        print(f"\n{shape} chains")
        print("| model | n | strain at t_e | rigid strain | R² of v_x(X_r) |")
        print("|---|---|---|---|---|")
        for model, marker in (("mdi", "x"), ("advmu", "o")):
            ends = {}
            for n in sorted(k[1] for k in keys if k[2] == model):
                s = read_series(os.path.join(runs[(shape, n, model)], "timeseries.csv"))
                ax[0].plot(s["time"], -s["strain"], marker + "-", ms=4, label=f"{model} n={n}")
                t_last, x, vx = grains_at_last_time(os.path.join(runs[(shape, n, model)], "grains.csv"))
                xr, r2 = velocity_profile(x, vx)
                ax[1].plot(xr, vx, marker + "-", ms=4, label=f"{model} n={n}")
                ends[n] = s["strain"][-1]
                print(f"| {model} | {n} | {s['strain'][-1]:+.5f} | {s['rigid_strain'][-1]:+.5f} | {r2:.4f} |")
            if 16 in ends and 32 in ends:
                ch = abs(ends[32] / ends[16] - 1)
                print(f"{model}: change of the end strain from n = 16 to 32: {100 * ch:.1f} %")
            ns = np.array(sorted(ends))
            if len(ns) >= 3:
                e = np.array([ends[n] for n in ns])
                a = np.column_stack([np.ones_like(ns, dtype=float), 1.0 / ns])
                (e_inf, slope), *_ = np.linalg.lstsq(a, e, rcond=None)
                print(f"{model}: fit e(n) = e_inf + a/n: e_inf = {e_inf:+.5f}, a = {slope:+.5f}")
        ax[0].set_xlabel("time")
        ax[0].set_ylabel("shrinkage −e(t) (barycentres of first and last grain)")
        ax[0].legend(fontsize=7, ncol=2)
        ax[1].set_xlabel("relative barycentre X_r")
        ax[1].set_ylabel("grain velocity v_x at t_e")
        ax[1].legend(fontsize=7, ncol=2)
        fig.suptitle(f"{shape} chains: MDi (x) and ADV-mu (o)")
        fig.tight_layout()
        save(fig, os.path.join(img, f"chain_{shape}.png"))


if __name__ == "__main__":
    cli.run("plot_chains", main)
