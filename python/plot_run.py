#!/usr/bin/env python3
"""Summary plot of one pfsinter run: fields of the last frame and the time series.

usage: /usr/bin/python3 python/plot_run.py OUTPUT_DIR [PNG]
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pfsinter import Run  # noqa: E402


def grain_map(fields):
    """Solid fraction coloured by the locally dominant slot (2D)."""
    slots = sorted(k for k in fields if k.startswith("phi_") and k != "phi_vapour")
    stack = np.array([fields[k] for k in slots])
    label = np.argmax(stack, axis=0) + 1.0
    return np.where(fields["phi_vapour"] > 0.5, 0.0, label)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    run = Run(sys.argv[1])
    png = sys.argv[2] if len(sys.argv) > 2 else os.path.join(sys.argv[1], "summary.png")
    first, t0 = run.fields(0)
    last, t1 = run.fields(-1)
    if first["phi_vapour"].ndim == 3:  # 3D: the mid-plane in z
        first = {k: v[v.shape[0] // 2] for k, v in first.items()}
        last = {k: v[v.shape[0] // 2] for k, v in last.items()}
    s = run.series
    fig, ax = plt.subplots(2, 3, figsize=(14, 7.5))
    for a, (f, t) in zip(ax[0, :2], ((first, t0), (last, t1))):
        a.imshow(grain_map(f), origin="lower", cmap="viridis", interpolation="nearest")
        a.contour(f["phi_vapour"], levels=[0.5], colors="r", linewidths=0.8)
        a.set_title(f"grains at t = {t:.4g}")
        a.set_xticks([])
        a.set_yticks([])
    im = ax[0, 2].imshow(last["mu"], origin="lower", cmap="magma")
    ax[0, 2].set_title(f"chemical potential at t = {t1:.4g}")
    fig.colorbar(im, ax=ax[0, 2], shrink=0.8)
    t = s["time"]
    if np.isfinite(s["neck"]).any():
        ax[1, 0].plot(t, s["neck"], "o-", ms=3)
        ax[1, 0].set_ylabel("neck radius")
    if "strain" in s and np.isfinite(s["strain"]).any():
        ax[1, 1].plot(t, s["strain"], "o-", ms=3, label="barycentres")
        if "rigid_strain" in s:
            ax[1, 1].plot(t, s["rigid_strain"], "s-", ms=3, label="rigid part (sum of v dt)")
        ax[1, 1].set_ylabel("strain of first-last grain distance")
        ax[1, 1].legend(fontsize=8)
    ax[1, 2].plot(t, s["free_energy"], "o-", ms=3, label="free energy")
    ax[1, 2].set_ylabel("free energy")
    axd = ax[1, 2].twinx()
    axd.plot(t, s["mass_drift"], "r.", ms=3)
    axd.set_ylabel("relative drift of the solid amount", color="r")
    for a in ax[1]:
        a.set_xlabel("time")
    fig.tight_layout()
    tmp = png + ".tmp.png"
    fig.savefig(tmp, dpi=90)
    os.replace(tmp, png)
    print(f"plot: {png}")


if __name__ == "__main__":
    main()
