"""The per-grain table grains.csv (columns time,id,x,y,z,vx,vy,vz,mass,contacts; one row per
grain and output time, written once grain motion is on): velocity profile, the strain of
the end grains and the linear shrinkage of a packing's interior."""
import csv

import numpy as np

COLUMNS = ("time", "id", "x", "y", "z", "vx", "vy", "vz", "mass", "contacts")


def read_grains(path):
    """grains.csv as a dict of float arrays, one entry per column. ValueError (naming the
    file and line) on a missing column or a non-number."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in COLUMNS if c not in (reader.fieldnames or [])]
        if missing:
            raise ValueError(f"{path}: missing column(s) {', '.join(missing)}")
        cols = {c: [] for c in reader.fieldnames}
        for row in reader:
            for c in cols:
                try:
                    cols[c].append(float(row[c]))
                except (TypeError, ValueError):
                    raise ValueError(f"{path}:{reader.line_num}: column {c}: "
                                     f"'{row[c]}' is not a number") from None
    return {c: np.array(v) for c, v in cols.items()}


def times(table):
    return np.unique(table["time"])


def at_time(table, t=None):
    """Rows of the output time nearest to t (default: the last), sorted by x."""
    ts = times(table)
    if ts.size == 0:
        raise ValueError("grains table is empty")
    tt = ts[-1] if t is None else ts[np.argmin(np.abs(ts - t))]
    m = table["time"] == tt
    order = np.argsort(table["x"][m])
    return float(tt), {c: v[m][order] for c, v in table.items()}


def velocity_profile(table, t=None, component="vx"):
    """(time, X_r, v) at one output time: X_r = (x_g − x_first)/(x_last − x_first) with
    first/last the grains of smallest/largest x (MODEL.md §7), v the grains' `component`."""
    tt, rows = at_time(table, t)
    x = rows["x"]
    if x.size < 2 or x[-1] == x[0]:
        raise ValueError("velocity profile needs two grains at different x")
    return tt, (x - x[0]) / (x[-1] - x[0]), rows[component]


def end_strain(table):
    """(times, e): e = (L − L0)/L0, L = distance of the first and last grain (by x at the first
    output time), from the positions in the table."""
    ts = times(table)
    _, first = at_time(table, ts[0])
    a, b = first["id"][0], first["id"][-1]
    L = []
    for t in ts:
        m = table["time"] == t
        pa = [table[c][m & (table["id"] == a)] for c in ("x", "y", "z")]
        pb = [table[c][m & (table["id"] == b)] for c in ("x", "y", "z")]
        if any(v.size != 1 for v in pa + pb):
            raise ValueError(f"grains {a:g} and {b:g} are not both present at t = {t:g}")
        L.append(np.sqrt(sum((q[0] - p[0]) ** 2 for p, q in zip(pa, pb))))
    L = np.array(L)
    return ts, L / L[0] - 1.0


def equivalent_radius(table):
    """Mean volume-equivalent radius of the grains at the first output time (3D: the mass is a
    volume; 2D, all z equal: an area)."""
    ts = times(table)
    m = table["time"] == ts[0]
    v = float(np.mean(table["mass"][m]))
    flat = np.ptp(table["z"][m]) == 0
    return float(np.sqrt(v / np.pi)) if flat else float((3 * v / (4 * np.pi)) ** (1 / 3))


def interior_strain(table, margin=2.0):
    """(times, e, n): the linear shrinkage of a packing's interior from its grain centres. The
    interior grains are those whose first barycentre lies `margin` mean radii (equivalent_radius)
    or more inside the green body's box (the barycentres' box grown by one radius), so the outer
    layer, which the bounding-box density and strain feel, is left out. e is the isotropic
    least-squares scale of their barycentres about their mean against the first time, less 1;
    n the interior grains present (e is nan below 2)."""
    ts = times(table)
    r = equivalent_radius(table)
    m0 = table["time"] == ts[0]
    x0 = np.stack([table[c][m0] for c in ("x", "y", "z")], axis=1)
    lo, hi = x0.min(axis=0) + (margin - 1) * r, x0.max(axis=0) - (margin - 1) * r
    flat = np.ptp(x0[:, 2]) == 0
    dims = slice(0, 2) if flat else slice(0, 3)
    inside = np.all((x0[:, dims] >= lo[dims]) & (x0[:, dims] <= hi[dims]), axis=1)
    start = {int(i): p for i, p in zip(table["id"][m0][inside], x0[inside])}
    e, n = [], []
    for t in ts:
        m = table["time"] == t
        xyz = np.stack([table[c][m] for c in ("x", "y", "z")], axis=1)
        now = {int(i): p for i, p in zip(table["id"][m], xyz) if int(i) in start}
        n.append(len(now))
        if len(now) < 2:
            e.append(np.nan)
            continue
        a = np.array([start[i] for i in now])
        b = np.array([now[i] for i in now])
        a -= a.mean(axis=0)
        b -= b.mean(axis=0)
        e.append(float(np.sum(a * b) / np.sum(a * a)) - 1.0)
    return ts, np.array(e), np.array(n)
