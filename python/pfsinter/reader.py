"""Reading a pfsinter output directory into numpy.

A frame (fields_<step>.h5) holds, per cell, arrays in (z,) y, x order:
  label       int32    grain id of the largest stored φ (−1 where no grain has φ > 0)
  phi_vapour  float64  φ_V = 1 − Σφ
  mu, c       float64  chemical potential and solid amount
  phi         float64  [..., N_max] the stored values (entries in use first, by ascending id)
  grain       int32    [..., N_max] their grain ids (−1: empty entry)
and the attributes time, nmax, n_grains, dx. The helpers below turn the stored pairs into
per-grain fields.
"""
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


def read_frame(path):
    """Dict of a frame's datasets, and its time."""
    with h5py.File(path, "r") as f:
        if "phi" not in f or "grain" not in f:
            raise ValueError(f"{path}: not a frame of the compact layout (no phi/grain datasets; "
                             "a frame of the dense layout has phi_0, phi_1, ...)")
        data = {k: f[k][()] for k in f.keys()}
        t = float(f.attrs["time"])
    return data, t


def read_attrs(path):
    """A frame's attributes: time, nmax, n_grains, dx."""
    with h5py.File(path, "r") as f:
        return {k: (v.item() if hasattr(v, "item") else v) for k, v in f.attrs.items()}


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
        """Dict of arrays (z, y, x order; 2D: y, x; phi and grain with N_max last) and the
        frame's time."""
        return read_frame(self.frames[index])

    def attrs(self, index=-1):
        return read_attrs(self.frames[index])

    def times(self):
        out = []
        for fn in self.frames:
            with h5py.File(fn, "r") as f:
                out.append(float(f.attrs["time"]))
        return np.array(out)


def cell_shape(fields):
    return fields["phi_vapour"].shape


def grain_ids(fields):
    """Sorted ids of the grains stored with φ > 0 somewhere."""
    return np.unique(fields["grain"][(fields["grain"] >= 0) & (fields["phi"] > 0)])


def grain_phi(fields, grain):
    """φ of one grain on the whole grid (0 where it is not stored)."""
    return np.where(fields["grain"] == grain, fields["phi"], 0.0).sum(axis=-1)


def grain_stack(fields, n_grains=None):
    """Array [n_grains, (z,) y, x]: φ of every grain id (n_grains: default the largest stored
    id + 1; a frame's attribute n_grains, Run.attrs, counts every grain of the scene)."""
    ids, phi = fields["grain"], fields["phi"]
    if n_grains is None:
        n_grains = int(ids.max()) + 1 if ids.size else 0
    shape = cell_shape(fields)
    out = np.zeros((n_grains,) + shape)
    used = ids >= 0
    cell = np.nonzero(used)[:-1]
    out[(ids[used],) + cell] = phi[used]
    return out


def dense_fields(fields):
    """The frame as per-grain fields: {"phi_<id>": φ of grain id} for every grain stored with
    φ > 0, and phi_vapour, mu, c: for comparing two runs cell by cell (their entry lists need
    not agree where a φ is 0)."""
    out = {k: fields[k] for k in ("phi_vapour", "mu", "c") if k in fields}
    stack = grain_stack(fields)
    for g in grain_ids(fields):
        out[f"phi_{int(g)}"] = stack[g]
    return out


def fields_from_grains(phis, vapour=None):
    """A frame dict (phi, grain, label, phi_vapour) from a list of per-grain arrays (grain id =
    position in the list), e.g. to test the measures on known shapes; N_max = the most grains
    with φ > 0 in a cell (at least 1)."""
    stack = np.array([np.asarray(p, dtype=float) for p in phis])
    shape = stack.shape[1:]
    present = stack > 0
    nmax = max(1, int(present.sum(axis=0).max()) if stack.size else 1)
    # Entries in use first, by ascending id: a stable sort of "absent" puts them in order.
    order = np.argsort(~present, axis=0, kind="stable")[:nmax]
    vals = np.take_along_axis(stack, order, axis=0)
    used = np.take_along_axis(present, order, axis=0)
    phi = np.moveaxis(np.where(used, vals, 0.0), 0, -1)
    grain = np.moveaxis(np.where(used, order, -1), 0, -1).astype(np.int32)
    best = np.where(phi > 0, phi, 0.0)
    arg = np.argmax(best, axis=-1)
    label = np.where(best.max(axis=-1) > 0, np.take_along_axis(grain, arg[..., None], -1)[..., 0], -1)
    pv = 1.0 - stack.sum(axis=0) if vapour is None else np.asarray(vapour, dtype=float)
    return {"phi": phi, "grain": grain, "label": label.astype(np.int32), "phi_vapour": pv}
