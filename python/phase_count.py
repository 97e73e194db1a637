"""How many grains share the cells of a frame: the histogram of the number of stored grains
with φ > 0 per cell (and with φ above a threshold), and the part of Σφ held by each cell's third
and further grains (the time series' phases_max and minor_fraction, from the fields). Reads the
stored (value, grain id) pairs (datasets phi and grain, N_max per cell).

    /usr/bin/python3 python/phase_count.py FRAME.h5 [THRESHOLD]
"""
import sys

import h5py
import numpy as np


def phase_counts(path, threshold=1e-4):
    """(histogram of grains > 0 per cell, of grains > threshold, minor fraction) of one frame;
    the histograms have N_max + 1 bins (0 .. N_max grains)."""
    with h5py.File(path, "r") as f:
        if "phi" not in f or "grain" not in f:
            raise ValueError(f"{path}: no stored pairs (phi, grain): not a frame of the compact layout")
        phi = np.asarray(f["phi"], dtype=float)
        ids = np.asarray(f["grain"])
    nmax = phi.shape[-1]
    phi = np.where(ids >= 0, phi, 0.0).reshape(-1, nmax)  # cells x entries
    nonzero = np.bincount((phi > 0).sum(axis=1), minlength=nmax + 1)
    above = np.bincount((phi > threshold).sum(axis=1), minlength=nmax + 1)
    top2 = np.sort(phi, axis=1)[:, -2:].sum(axis=1) if nmax >= 2 else phi.sum(axis=1)
    total = phi.sum()
    minor = float((phi.sum(axis=1) - top2).sum() / total) if total > 0 else 0.0
    return nonzero, above, minor


def main(argv):
    if len(argv) < 2:
        print(__doc__.strip().splitlines()[-1].strip(), file=sys.stderr)
        return 1
    path = argv[1]
    thr = float(argv[2]) if len(argv) > 2 else 1e-4
    try:
        nonzero, above, minor = phase_counts(path, thr)
    except (OSError, ValueError) as err:
        print(f"phase_count: {err}", file=sys.stderr)
        return 1
    print(f"{path}: N_max {len(nonzero) - 1}; grains per cell (phi > 0 | phi > {thr:g}):")
    for n in range(len(nonzero)):
        if nonzero[n] or above[n]:
            print(f"  {n:3d}: {nonzero[n]:10d} | {above[n]:10d}")
    print(f"most grains in one cell: {np.nonzero(nonzero)[0].max()} (phi > 0), "
          f"{np.nonzero(above)[0].max()} (phi > {thr:g}); minor fraction {minor:.4g}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
