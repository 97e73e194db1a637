#!/usr/bin/env python3
"""The 50-grain resolution study (bench/rve_resolution.sh): one green body at several grids,
interface widths and -diffusion_substeps, against the reference R = 8, ε = 4Δx.

usage: /usr/bin/python3 python/plot_resolution_study.py OUT_DIR [IMG_DIR [PREFIX]]
OUT_DIR holds runs named 50_r<R>_e<eps_cells>_s<substeps>_mdi (each a timeseries.csv and a
.log beside it). Prints one markdown row per run: R, ε/Δx, R/ε, Δx (= 0.8/R: the study keeps
the physical radius 0.8), substeps, cells, steps,
wall time (summed over restarts), density at the start and the end and its change, the
largest box shrinkage and when, the box strain at the end; then each run against the
reference (8, 4, 1) at common times: the largest difference in density change and in box
strain over the time both reached. Figures: IMG_DIR/PREFIX_density.png and
PREFIX_box_strain.png (PREFIX default rve_resolution).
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
from plot_size_study import cells_of, total_wall  # noqa: E402

NAME = re.compile(r"50_r(\d+)_e(\d+)_s(\d+)_mdi$")
REFERENCE = (8, 4, 1)


def runs(out):
    found = []
    for d in sorted(glob.glob(os.path.join(out, "50_r*_e*_s*_mdi"))):
        m = NAME.search(os.path.basename(d))
        if not m or not os.path.isfile(os.path.join(d, "timeseries.csv")):
            continue
        key = tuple(int(x) for x in m.groups())
        found.append((key, d, read_series(os.path.join(d, "timeseries.csv"))))
    return found


def label(key):
    R, e, n = key
    return f"R = {R}, ε = {e}Δx" + (f", substeps {n}" if n > 1 else "")


def main():
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    out = sys.argv[1]
    img = sys.argv[2] if len(sys.argv) > 2 else None
    prefix = sys.argv[3] if len(sys.argv) > 3 else "rve_resolution"
    rs = runs(out)
    if not rs:
        raise SystemExit(f"plot_resolution_study: no runs 50_r*_e*_s*_mdi in {out}")
    print("| R | ε/Δx | R/ε | Δx | substeps | cells | steps | t reached | wall [s] | density | Δ density "
          "| largest box shrinkage (t) | box strain at the end |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for key, d, s in rs:
        R, e, n = key
        t, dens, box = s["time"], s["density"], s["box_strain"]
        k = int(np.argmin(box))
        print(f"| {R} | {e} | {R / e:.2f} | {0.8 / R:.4g} | {n} | {cells_of(d + '.log') or '?'} | "
              f"{int(s['step'][-1])} | {t[-1]:.4f} | {total_wall(s['wall_seconds']):.0f} | {dens[0]:.4f} → {dens[-1]:.4f} | "
              f"{dens[-1] - dens[0]:+.4f} | {100 * box[k]:.2f} % ({t[k]:.4f}) | {100 * box[-1]:.2f} % |")
    ref = [r for r in rs if r[0] == REFERENCE]
    if ref:
        _, _, sr = ref[0]
        print("\nagainst the reference (R = 8, ε = 4Δx), over the times both reached:")
        for key, d, s in rs:
            if key == REFERENCE:
                continue
            t1 = min(s["time"][-1], sr["time"][-1])
            grid = np.linspace(0, t1, 201)
            dd = np.interp(grid, s["time"], s["density"] - s["density"][0]) - \
                np.interp(grid, sr["time"], sr["density"] - sr["density"][0])
            db = np.interp(grid, s["time"], s["box_strain"]) - np.interp(grid, sr["time"], sr["box_strain"])
            ia, ib = int(np.argmax(np.abs(dd))), int(np.argmax(np.abs(db)))
            print(f"- {label(key)}: Δ density differs by at most {dd[ia]:+.4f} (t = {grid[ia]:.4f}), "
                  f"box strain by at most {100 * db[ib]:+.2f} % (t = {grid[ib]:.4f}), to t = {t1:.4f}")
    if img:
        os.makedirs(img, exist_ok=True)
        for col, ylabel, scale, suffix in (("density", "density change", 1.0, "density"),
                                           ("box_strain", "box strain [%]", 100.0, "box_strain")):
            fig, ax = plt.subplots(figsize=(6.4, 4.2))
            for key, d, s in rs:
                y = s[col] - (s[col][0] if col == "density" else 0.0)
                ax.plot(s["time"], scale * y, "--" if key[2] > 1 else "-", label=label(key),
                        lw=2.2 if key == REFERENCE else 1.4)
            ax.set_xlabel("t")
            ax.set_ylabel(ylabel)
            ax.set_title("50 grains, MDi: grid, interface width, substeps")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
            save(fig, os.path.join(img, f"{prefix}_{suffix}.png"))


if __name__ == "__main__":
    main()
