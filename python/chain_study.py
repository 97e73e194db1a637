#!/usr/bin/env python3
"""The chain study (bench/chain_study.sh): does the strain stop changing with the chain length?

usage: /usr/bin/python3 python/chain_study.py OUT [IMG_DIR]
OUT holds runs <shape>_<n>_<variant> with timeseries rows at common times (-series_dt).
Prints per shape (markdown):
  - strain e at the end time per n and variant, the changes 8 -> 16 and 16 -> 32 (relative to
    the longer chain), a fit e(n) = e_inf + a/n, the R^2 of a straight line through the end
    velocity profile v_x(X_r), and the rigid end-to-end part of the strain;
  - the change 16 -> 32 (and 8 -> 16) over time for every variant.
Draws into IMG_DIR (default OUT): chain_<shape>_strain.png (e(t) per n, MDi's default and ADV-mu),
chain_<shape>_profile.png (v_x over X_r at the end), chain_<shape>_change.png (the changes over
time per variant).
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

VARIANTS = ["emission", "absorb", "advmu", "global", "linear", "linear_absorb"]
LABEL = {"emission": "MDi, the paper's choices (per-boundary mu_hat, emission, LSQR)",
         "absorb": "MDi default (per-boundary, absorb only, LSQR)", "advmu": "ADV-mu",
         "global": "MDi, global mu_hat (emission, LSQR)", "linear": "MDi, linear fit (emission)",
         "linear_absorb": "MDi, linear fit + absorb only"}


def load(out):
    runs = {}
    for d in glob.glob(os.path.join(out, "*_*_*")):
        m = re.fullmatch(r"(disc|block)_(\d+)_(\w+)", os.path.basename(d))
        if not m or not os.path.exists(os.path.join(d, "done")):
            continue
        s = read_series(os.path.join(d, "timeseries.csv"))
        runs[(m.group(1), int(m.group(2)), m.group(3))] = dict(dir=d, series=s)
    return runs


def end_profile(d):
    """X_r and v_x of the grains at the last grains.csv time, and R^2 of a straight line."""
    with open(os.path.join(d, "grains.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    t = max(float(r["time"]) for r in rows)
    last = sorted((r for r in rows if float(r["time"]) == t), key=lambda r: int(r["id"]))
    x = np.array([float(r["x"]) for r in last])
    vx = np.array([float(r["vx"]) for r in last])
    xr = (x - x[0]) / (x[-1] - x[0])
    coef = np.polyfit(xr, vx, 1)
    ss = np.sum((vx - vx.mean()) ** 2)
    r2 = 1 - np.sum((vx - np.polyval(coef, xr)) ** 2) / ss if ss > 0 else float("nan")
    return xr, vx, r2


def strain_at(s, t):
    i = int(np.argmin(np.abs(s["time"] - t)))
    return float(s["strain"][i]) if abs(s["time"][i] - t) < 1e-9 else float("nan")


def change(a, b):
    return abs(a - b) / abs(b) if b != 0 else float("nan")


def fit_inf(ns, es):
    """e(n) = e_inf + a/n by least squares."""
    A = np.vstack([np.ones(len(ns)), 1.0 / np.array(ns, float)]).T
    (e_inf, a), *_ = np.linalg.lstsq(A, np.array(es), rcond=None)
    return e_inf, a


def main():
    if len(sys.argv) < 2:
        cli.fail("chain_study", "usage: chain_study.py OUT [IMG]")
    out = sys.argv[1]
    img = sys.argv[2] if len(sys.argv) > 2 else out
    runs = cli.need("chain_study", load(out), f"finished runs (disc|block)_<n>_<variant>/done in {out}")
    for shape in ("disc", "block"):
        here = {k: v for k, v in runs.items() if k[0] == shape}
        if not here:
            continue
        t_end = min(float(v["series"]["time"][-1]) for v in here.values())
        print(f"\n### {shape} chains, t_e = {t_end:g}\n")
        print("| variant | " + " | ".join(f"n = {n}" for n in (2, 4, 8, 16, 32))
              + " | 8 → 16 | 16 → 32 | e∞ (fit) | R² v_x(X_r) n = 16 / 32 | rigid part n = 32 |")
        print("|---" * 11 + "|")
        for var in VARIANTS:
            ns = sorted(n for (sh, n, v) in here if v == var)
            if not ns:
                continue
            e = {n: strain_at(here[(shape, n, var)]["series"], t_end) for n in ns}
            cells = [f"{e[n]:+.4f}" if n in e else "" for n in (2, 4, 8, 16, 32)]
            c816 = f"{100 * change(e[8], e[16]):.1f} %" if 8 in e and 16 in e else ""
            c1632 = f"{100 * change(e[16], e[32]):.1f} %" if 16 in e and 32 in e else ""
            fit = f"{fit_inf(ns, [e[n] for n in ns])[0]:+.4f}" if len(ns) >= 3 else ""
            r2 = "/".join(f"{end_profile(here[(shape, n, var)]['dir'])[2]:.3f}" for n in (16, 32) if n in e)
            rig = ""
            if 32 in e:
                s = here[(shape, 32, var)]["series"]
                rig = f"{100 * strain_at({'time': s['time'], 'strain': s['rigid_strain']}, t_end) / e[32]:.0f} %"
            print(f"| {LABEL[var]} | " + " | ".join(cells) + f" | {c816} | {c1632} | {fit} | {r2} | {rig} |")
        # The changes over time.
        times = here[next(iter(here))]["series"]["time"]
        times = [t for t in times if t > 0 and t <= t_end + 1e-12]
        pick = [t for t in times if abs(t / 0.005 - round(t / 0.005)) < 1e-6]
        print(f"\nChange of the strain with n over time ({shape}; |e_16 − e_32|/|e_32|, in brackets "
              "|e_8 − e_16|/|e_16|):\n")
        print("| variant | " + " | ".join(f"t = {t:g}" for t in pick) + " |")
        print("|---" * (len(pick) + 1) + "|")
        fig, ax = plt.subplots(figsize=(6, 4))
        for var in VARIANTS:
            if not all((shape, n, var) in here for n in (8, 16, 32)):
                continue
            ser = {n: here[(shape, n, var)]["series"] for n in (8, 16, 32)}
            c1 = [change(strain_at(ser[16], t), strain_at(ser[32], t)) for t in times]
            c0 = [change(strain_at(ser[8], t), strain_at(ser[16], t)) for t in times]
            ax.plot(times, 100 * np.array(c1), label=LABEL[var])
            row = []
            for t in pick:
                i = times.index(t)
                row.append(f"{100 * c1[i]:.1f} % ({100 * c0[i]:.1f} %)")
            print(f"| {LABEL[var]} | " + " | ".join(row) + " |")
        ax.set_xlabel("t")
        ax.set_ylabel("|e16 − e32| / |e32|  [%]")
        ax.set_yscale("log")
        ax.set_title(f"{shape} chains: change of the strain from n = 16 to 32")
        ax.legend(fontsize=7)
        fig.tight_layout()
        save_figure(fig, os.path.join(img, f"chain_{shape}_change.png"), dpi=110)
        plt.close(fig)
        # Strain over time and the end velocity profiles, MDi default and ADV-mu.
        fig, axs = plt.subplots(1, 2, figsize=(10, 4))
        fig2, axs2 = plt.subplots(1, 2, figsize=(10, 4))
        for ax, ax2, var in zip(axs, axs2, ("absorb", "advmu")):
            for n in (2, 4, 8, 16, 32):
                if (shape, n, var) not in here:
                    continue
                s = here[(shape, n, var)]["series"]
                ax.plot(s["time"], s["strain"], label=f"n = {n}")
                xr, vx, r2 = end_profile(here[(shape, n, var)]["dir"])
                ax2.plot(xr, vx, "o-", ms=3, label=f"n = {n} (R² {r2:.3f})")
            ax.set_title(LABEL[var], fontsize=9)
            ax.set_xlabel("t")
            ax.set_ylabel("strain")
            ax.legend(fontsize=7)
            ax2.set_title(f"{LABEL[var]}, t = {t_end:g}", fontsize=9)
            ax2.set_xlabel("X_r")
            ax2.set_ylabel("v_x")
            ax2.legend(fontsize=7)
        fig.tight_layout()
        save_figure(fig, os.path.join(img, f"chain_{shape}_strain.png"), dpi=110)
        fig2.tight_layout()
        save_figure(fig2, os.path.join(img, f"chain_{shape}_profile.png"), dpi=110)
        plt.close(fig)
        plt.close(fig2)


if __name__ == "__main__":
    cli.run("chain_study", main)
