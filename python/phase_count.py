"""How many grains share the cells of a frame: the histogram of the number of stored grains
with φ > 0 per cell (and with φ above a threshold), and the part of Σφ held by each cell's third
and further grains (the time series' phases_max and minor_fraction, from the fields). Reads the
stored (value, grain id) pairs (datasets phi and grain, N_max per cell). For 3D frames also
the phases (grains and the vapour) of runs of 8 cells along x with their face neighbours, over
the runs that hold two or more: what a kernel vectorised over 8 cells would carry per run.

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


def run_phase_counts(path, width=8):
    """Phases (grains with φ > 0, and the vapour where 1 − Σφ > 1e-14) of every run of `width`
    cells along x (3D frames: z, y, x order) together with the cells' face neighbours (the
    rows y ± 1 and z ± 1 and the cells before and after the run), for the runs that hold two
    or more phases. Returns an int array, one entry per such run."""
    with h5py.File(path, "r") as f:
        phi = np.asarray(f["phi"], dtype=float)
        ids = np.asarray(f["grain"])
    if phi.ndim != 4:
        raise ValueError(f"{path}: not a 3D frame")
    present = np.where((ids >= 0) & (phi > 0), ids, -1)
    vapour = (1.0 - np.where(ids >= 0, phi, 0.0).sum(axis=-1)) > 1e-14
    nz, ny, nx, nm = phi.shape
    starts = np.arange(0, nx - width + 1, width)
    out = []
    for z in range(nz):
        for y in range(ny):
            cols = []
            vap = np.zeros(len(starts), dtype=bool)
            for zz, yy, whole in ((z, y, True), (z - 1, y, False), (z + 1, y, False),
                                  (z, y - 1, False), (z, y + 1, False)):
                if not (0 <= zz < nz and 0 <= yy < ny):
                    continue
                lo = np.maximum(starts - 1, 0) if whole else starts
                hi = np.minimum(starts + width + 1, nx) if whole else starts + width
                span = width + 2 if whole else width
                idx = np.clip(lo[:, None] + np.arange(span)[None, :], 0, nx - 1)
                keep = (idx < hi[:, None])
                cols.append(np.where(keep[:, :, None], present[zz, yy][idx], -1).reshape(len(starts), -1))
                vap |= (vapour[zz, yy][idx] & keep).any(axis=1)
            allids = np.sort(np.concatenate(cols, axis=1), axis=1)
            new = (allids[:, 1:] != allids[:, :-1]) & (allids[:, 1:] >= 0)
            grains = new.sum(axis=1) + (allids[:, 0] >= 0)
            n = grains + vap
            out.append(n[n >= 2])
    return np.concatenate(out) if out else np.zeros(0, dtype=int)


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
    try:
        runs = run_phase_counts(path)
    except ValueError:
        return 0
    if len(runs):
        q = np.percentile(runs, [50, 90, 99])
        print(f"runs of 8 cells along x with their face neighbours, holding >= 2 phases: {len(runs)}; "
              f"phases per run mean {runs.mean():.2f}, median {q[0]:.0f}, 90 % {q[1]:.0f}, "
              f"99 % {q[2]:.0f}, max {runs.max()}; <= 8: {100 * (runs <= 8).mean():.1f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
