#!/usr/bin/env python3
"""Summary plot of one pfsinter run: what the paper shows for its scene.

usage: /usr/bin/python3 python/plot_run.py OUTPUT_DIR [PNG]

Top row, every scene: the label field (grain of the largest φ; 3D: the mid-plane z slice)
at the first and last frame, μ at the last. Bottom row by scene (pfsinter.runinfo):
  two particles  neck, strain (barycentres and rigid part), free energy
  chain          strain, velocity profile v_x over X_r = (x − x_first)/(x_last − x_first)
                 at the last time (grains.csv), free energy
  packing        density (and box strain) over time, coordination number over density
                 beside German's 2 + 11 f², free energy
A panel the run has no data for says why. PNG defaults to OUTPUT_DIR/summary.png.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pfsinter import Run  # noqa: E402
from pfsinter.figures import save  # noqa: E402
from pfsinter import grains as gr  # noqa: E402
from pfsinter import measures as ms  # noqa: E402
from pfsinter.runinfo import scene_kind  # noqa: E402
from pfsinter import cli  # noqa: E402


def plane(a):
    return a[a.shape[0] // 2] if a.ndim == 3 else a


def finite(s, col):
    return s is not None and col in s and s[col].dtype.kind == "f" and np.isfinite(s[col]).any()


def say(ax, text):
    ax.text(0.5, 0.5, text, ha="center", va="center", wrap=True, transform=ax.transAxes)
    ax.set_xticks([])
    ax.set_yticks([])


def label_panel(ax, fields, t):
    labels = ms.label_map(fields)
    shown = np.ma.masked_equal(plane(labels), 0)
    ax.imshow(shown, origin="lower", cmap="tab20", interpolation="nearest")
    ax.contour(plane(fields["phi_vapour"]), levels=[0.5], colors="k", linewidths=0.6)
    ax.set_title(f"label field at t = {t:.4g}" + (" (mid-plane z)" if labels.ndim == 3 else "")
                 + f", {np.unique(labels[labels > 0]).size} grains", fontsize=9)
    ax.set_xticks([])
    ax.set_yticks([])


def neck_panel(ax, s):
    if not finite(s, "neck"):
        return say(ax, "no neck in timeseries.csv")
    ax.plot(s["time"], s["neck"], "o-", ms=3)
    ax.set_ylabel("neck radius")


def strain_panel(ax, s, table):
    if finite(s, "strain"):
        ax.plot(s["time"], s["strain"], "o-", ms=3, label="barycentres")
        if finite(s, "rigid_strain"):
            ax.plot(s["time"], s["rigid_strain"], "s-", ms=3, label="rigid part (sum of v dt)")
    elif table is not None:
        t, e = gr.end_strain(table)
        ax.plot(t, e, "o-", ms=3, label="grains.csv")
    else:
        return say(ax, "no strain in timeseries.csv and no grains.csv")
    ax.set_ylabel("strain of the first–last grain distance")
    ax.legend(fontsize=8)


def velocity_panel(ax, table):
    if table is None:
        return say(ax, "no grains.csv (no grain motion in this run)")
    t, xr, v = gr.velocity_profile(table)
    ax.plot(xr, v, "o-", ms=4)
    ax.axhline(0, color="0.6", lw=0.5)
    ax.set_xlabel("X_r = (x − x_first)/(x_last − x_first)")
    ax.set_ylabel("grain velocity v_x")
    ax.set_title(f"velocity profile at t = {t:.4g}", fontsize=9)


def density_panel(ax, s):
    if not finite(s, "density"):
        return say(ax, "no density in timeseries.csv")
    ax.plot(s["time"], s["density"], "o-", ms=3)
    ax.set_ylabel("density f")
    if finite(s, "box_strain"):
        ax2 = ax.twinx()
        ax2.plot(s["time"], s["box_strain"], "g.", ms=3)
        ax2.set_ylabel("strain of the density box", color="g")


def coordination_panel(ax, s):
    if not finite(s, "density") or not (finite(s, "coordination") or finite(s, "contacts")):
        return say(ax, "no density or coordination in timeseries.csv")
    f = s["density"]
    if finite(s, "coordination"):
        ax.plot(f, s["coordination"], "o-", ms=3, label="inner grains (timeseries)")
    if finite(s, "contacts") and finite(s, "grains"):
        ax.plot(f, 2 * s["contacts"] / s["grains"], "s", ms=3, mfc="none",
                label="all grains: 2 contacts / grains")
    ff = np.linspace(min(np.nanmin(f), 0.5), 1.0, 50)
    ax.plot(ff, ms.german_coordination(ff), "k--", label="German: 2 + 11 f²")
    ax.set_xlabel("density f")
    ax.set_ylabel("coordination number")
    ax.legend(fontsize=8)


def energy_panel(ax, s):
    ax.plot(s["time"], s["free_energy"], "o-", ms=3)
    ax.set_ylabel("free energy")
    if finite(s, "mass_drift"):
        axd = ax.twinx()
        axd.plot(s["time"], s["mass_drift"], "r.", ms=3)
        axd.set_ylabel("relative drift of the solid amount", color="r")


def summary(run_dir, png):
    """Draws the summary into png (atomically); returns the scene kind and the axes."""
    run = Run(run_dir)
    gpath = os.path.join(run_dir, "grains.csv")
    table = gr.read_grains(gpath) if os.path.exists(gpath) else None
    kind = scene_kind(run_dir, table)
    first, t0 = run.fields(0)
    last, t1 = run.fields(-1)
    s = run.series
    fig, ax = plt.subplots(2, 3, figsize=(14, 7.5))
    label_panel(ax[0, 0], first, t0)
    label_panel(ax[0, 1], last, t1)
    im = ax[0, 2].imshow(plane(last["mu"]), origin="lower", cmap="magma")
    ax[0, 2].set_title(f"chemical potential at t = {t1:.4g}", fontsize=9)
    fig.colorbar(im, ax=ax[0, 2], shrink=0.8)
    if kind == "chain":
        strain_panel(ax[1, 0], s, table)
        velocity_panel(ax[1, 1], table)
    elif kind == "packing":
        density_panel(ax[1, 0], s)
        coordination_panel(ax[1, 1], s)
    else:  # two particles, and what has no scene of its own
        neck_panel(ax[1, 0], s)
        strain_panel(ax[1, 1], s, table)
    energy_panel(ax[1, 2], s)
    for a in ax[1]:
        if a.has_data() and not a.get_xlabel():
            a.set_xlabel("time")
    fig.suptitle(f"{run_dir}: scene {kind or 'unknown'}", fontsize=10)
    save(fig, png)
    return kind, ax


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    png = sys.argv[2] if len(sys.argv) > 2 else os.path.join(sys.argv[1], "summary.png")
    kind, _ = summary(sys.argv[1], png)
    print(f"plot: {png} (scene {kind or 'unknown'})")


if __name__ == "__main__":
    cli.run("plot_run", main)
