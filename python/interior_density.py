#!/usr/bin/env python3
"""The interior density of a packing run's frames: the solid fraction of the cells 2 grain
radii or more inside the solid's bounding box (pfsinter.measures.interior_density), beside the
bounding-box density (MODEL.md §7), which the outer layer's pore space lowers. The radius is the
mean volume-equivalent one of the first frame, (3 ∫h_S / (4π n))^(1/3) (3D).

usage: /usr/bin/python3 python/interior_density.py RUN_DIR [MARGIN_RADII [DX]]
Writes RUN_DIR/interior.csv (time, interior density, bounding-box density, margin [length]) for
every fields_*.h5 of the run (a packing study writes the first and the last), atomically;
python/plot_size_study.py reads it.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pfsinter import Run  # noqa: E402
from pfsinter.atomic import write_text  # noqa: E402
from pfsinter.measures import density, interior_density, solid_weight  # noqa: E402


def solid_radius(fields, n_grains, dx):
    """Mean volume-equivalent grain radius from the solid volume ∫h_S of a 3D frame."""
    volume = float(solid_weight(fields).sum()) * dx ** 3
    return (3 * volume / (4 * np.pi * n_grains)) ** (1 / 3)


def number(arg, what, default, lowest, inclusive):
    """A command-line number ≥ (or >) lowest; exits with one line naming it otherwise."""
    if arg is None:
        return default
    try:
        v = float(arg)
    except ValueError:
        v = float("nan")
    if not np.isfinite(v) or v < lowest or (v == lowest and not inclusive):
        sys.exit(f"interior_density: {what} '{arg}' must be a number {'≥' if inclusive else '>'} {lowest:g}")
    return v


def main():
    if len(sys.argv) < 2 or len(sys.argv) > 4:
        sys.exit(__doc__)
    run_dir = sys.argv[1]
    margin_radii = number(sys.argv[2] if len(sys.argv) > 2 else None, "MARGIN_RADII", 2.0, 0.0, True)
    dx = number(sys.argv[3] if len(sys.argv) > 3 else None, "DX", 0.1, 0.0, False)
    try:
        run = Run(run_dir, dx)
    except FileNotFoundError as err:
        sys.exit(f"interior_density: {err}")
    first, _ = run.fields(0)
    if first["phi_vapour"].ndim != 3:
        sys.exit(f"interior_density: {run_dir}: a 3D packing run is needed")
    margin = margin_radii * solid_radius(first, int(run.attrs(0)["n_grains"]), dx)
    rows = []
    for i, t in enumerate(run.times()):
        f = first if i == 0 else run.fields(i)[0]
        rows.append(f"{t:.17g},{interior_density(f, dx, margin):.17g},{density(f, dx):.17g},{margin:.17g}")
    path = os.path.join(run_dir, "interior.csv")
    try:
        write_text(path, "time,interior_density,box_density,margin\n" + "\n".join(rows) + "\n")
    except OSError as e:
        sys.exit(f"interior_density: {path}: {e.strerror}")
    print(f"{path}: " + "; ".join(r.split(",")[1][:6] + " at t = " + r.split(",")[0][:6] for r in rows))


if __name__ == "__main__":
    main()
