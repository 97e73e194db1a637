"""Reading a pfsinter output directory into numpy."""
import csv
import glob
import os

import h5py
import numpy as np


def read_series(path):
    """timeseries.csv as a dict of numpy arrays (strings kept for text columns)."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    out = {}
    for key in rows[0].keys() if rows else []:
        vals = [r[key] for r in rows]
        try:
            out[key] = np.array([float(v) for v in vals])
        except ValueError:
            out[key] = np.array(vals)
    return out


class Run:
    """One output directory: frames (fields_*.h5) in step order and the time series."""

    def __init__(self, directory, dx=0.1):
        self.dir = directory
        self.dx = dx
        self.frames = sorted(glob.glob(os.path.join(directory, "fields_*.h5")))
        if not self.frames:
            raise FileNotFoundError(f"{directory}: no fields_*.h5 files")
        series = os.path.join(directory, "timeseries.csv")
        self.series = read_series(series) if os.path.exists(series) else None

    def fields(self, index=-1):
        """Dict of arrays (z, y, x order; 2D: y, x) and the frame's time."""
        with h5py.File(self.frames[index], "r") as f:
            data = {k: f[k][()] for k in f.keys()}
            t = float(f.attrs["time"])
        return data, t

    def times(self):
        out = []
        for fn in self.frames:
            with h5py.File(fn, "r") as f:
                out.append(float(f.attrs["time"]))
        return np.array(out)
