"""How many grains share the cells of a frame: the histogram of the number of slots with φ > 0
(and with φ above a threshold) per cell, and the part of Σφ held by each cell's third and further
grains (the time series' phases_max and minor_fraction, from the fields).

    /usr/bin/python3 python/phase_count.py FRAME.h5 [THRESHOLD]
"""
import sys

import h5py
import numpy as np


def phase_counts(path, threshold=1e-4):
    """(histogram of slots > 0 per cell, of slots > threshold, minor fraction) of one frame."""
    with h5py.File(path, "r") as f:
        keys = [k for k in f.keys() if k.startswith("phi_") and k != "phi_vapour"]
        phi = np.stack([np.asarray(f[k]) for k in keys])
    nonzero = np.bincount((phi > 0).sum(axis=0).ravel(), minlength=len(keys) + 1)
    above = np.bincount((phi > threshold).sum(axis=0).ravel(), minlength=len(keys) + 1)
    top2 = np.sort(phi, axis=0)[-2:].sum(axis=0) if len(keys) >= 2 else phi.sum(axis=0)
    total = phi.sum()
    minor = float((phi.sum(axis=0) - top2).sum() / total) if total > 0 else 0.0
    return nonzero, above, minor


def main(argv):
    path = argv[1]
    thr = float(argv[2]) if len(argv) > 2 else 1e-4
    nonzero, above, minor = phase_counts(path, thr)
    print(f"{path}: {len(nonzero) - 1} slots; grains per cell (phi > 0 | phi > {thr:g}):")
    for n in range(len(nonzero)):
        if nonzero[n] or above[n]:
            print(f"  {n:3d}: {nonzero[n]:10d} | {above[n]:10d}")
    print(f"most grains in one cell: {np.nonzero(nonzero)[0].max()} (phi > 0), "
          f"{np.nonzero(above)[0].max()} (phi > {thr:g}); minor fraction {minor:.4g}")


if __name__ == "__main__":
    main(sys.argv)
