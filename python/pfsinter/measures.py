"""Measures of a microstructure (MODEL.md §7): grains, strain, neck, density, coordination.

Fields are dicts as `Run.fields()` returns them (reader.py): the stored pairs `phi` and `grain`
([..., N_max]: values and grain ids per cell), `label`, `phi_vapour`, `mu`, `c`, arrays in
(y, x) or (z, y, x) order; lengths are in the run's units (cell size `dx`,
`grid_spacing(run_dir)` reads it from fields.xmf).

Grains are the stored ids. The label map (label_map) is the grain of each cell's largest phase,
vapour included (vapour = background, 0; grain id g has label g + 1): the program's label field
for contacts and coordination (src/coordination.cpp). Each grain's own diffuse field φ_g is
read from the pairs.
"""
import xml.etree.ElementTree as ET

import numpy as np
from scipy import ndimage


def grid_spacing(run_dir):
    """Cell size Δx from the run's fields.xmf (its Geometry's DXDY(DZ) item)."""
    root = ET.parse(f"{run_dir}/fields.xmf").getroot()
    geo = root.find(".//Geometry")
    if geo is None or len(geo.findall("DataItem")) < 2:
        raise ValueError(f"{run_dir}/fields.xmf: no Geometry with origin and spacing")
    return float(geo.findall("DataItem")[1].text.split()[0])


def phase_stack(fields):
    """φ of the vapour, then of each stored entry (the N_max of every cell; empty entries 0):
    array [1 + N_max, (z,) y, x]."""
    return np.concatenate([fields["phi_vapour"][None], np.moveaxis(fields["phi"], -1, 0)])


def interpolation_weights(fields):
    """h_α of every phase present, vapour first, then per stored entry (an empty entry's is 0):
    3φ² − 2φ³ + 2φ Σ_{β<δ; β,δ≠α} φ_βφ_δ (MODEL.md §2)."""
    phis = phase_stack(fields)
    s = phis.sum(axis=0)
    q = (phis * phis).sum(axis=0)
    pairs_without = 0.5 * ((s - phis) ** 2 - (q - phis * phis))
    return 3 * phis**2 - 2 * phis**3 + 2 * phis * pairs_without


def solid_weight(fields):
    """h_S = Σ over grains of h_α (the solid's share of each cell)."""
    return interpolation_weights(fields)[1:].sum(axis=0)


def label_map(fields):
    """Integer grain labels: 0 where the vapour's φ is the largest (ties go to the vapour),
    else 1 + the id of the grain with the largest φ (the lowest id on a tie)."""
    phi, ids = fields["phi"], fields["grain"]
    vals = np.where(ids >= 0, phi, -np.inf)
    arg = np.argmax(vals, axis=-1)
    best = np.take_along_axis(vals, arg[..., None], -1)[..., 0]
    grain = np.take_along_axis(ids, arg[..., None], -1)[..., 0]
    return np.where(best > fields["phi_vapour"], grain.astype(int) + 1, 0)


def cell_centres(shape, dx):
    """Coordinates (x, y[, z]) of the cell centres, each an array of `shape`."""
    axes = [(np.arange(n) + 0.5) * dx for n in shape]
    grids = np.meshgrid(*axes, indexing="ij")
    return grids[::-1]  # arrays are (z,) y, x: coordinate x is the last axis


def grain_fields(fields, labels=None):
    """{label: (box, φ_g)}: each grain's own diffuse field, read from the stored pairs, cut to
    the bounding box of its cells with φ_g > 0 (a tuple of slices into the arrays); only the
    grains of the label map (grains that are the largest phase somewhere)."""
    if labels is None:
        labels = label_map(fields)
    phi, ids = fields["phi"], fields["grain"]
    used = (ids >= 0) & (phi > 0)
    where = np.nonzero(used)
    gid, val = ids[used], phi[used]
    order = np.argsort(gid, kind="stable")
    gid, val = gid[order], val[order]
    coords = [w[order] for w in where[:-1]]
    starts = np.flatnonzero(np.r_[True, gid[1:] != gid[:-1]]) if gid.size else np.array([], int)
    ends = np.r_[starts[1:], gid.size]
    wanted = set(np.unique(labels[labels > 0]).tolist())
    out = {}
    for s, e in zip(starts, ends):
        g = int(gid[s]) + 1
        if g not in wanted:
            continue
        cs = [c[s:e] for c in coords]
        box = tuple(slice(int(c.min()), int(c.max()) + 1) for c in cs)
        part = np.zeros(tuple(sl.stop - sl.start for sl in box))
        part[tuple(c - sl.start for c, sl in zip(cs, box))] = val[s:e]
        out[g] = (box, part)
    return out


def _box_origin(box, dx):
    """Length coordinates (x, y[, z]) of index 0 of a box: arrays are (z,) y, x."""
    return np.array([sl.start for sl in box][::-1], dtype=float) * dx


def _barycentre(box, w, dx):
    coords = cell_centres(w.shape, dx)
    return _box_origin(box, dx) + np.array([(c * w).sum() / w.sum() for c in coords])


def grain_barycentres(fields, dx):
    """{label: (x, y[, z])}: barycentre of each grain weighted with its own φ (grain_fields),
    so diffuse interfaces are included."""
    return {g: _barycentre(box, phi, dx) for g, (box, phi) in grain_fields(fields).items()}


def end_grains(bary):
    """Labels of the first and last grain along x."""
    order = sorted(bary, key=lambda g: bary[g][0])
    return order[0], order[-1]


def end_distance(fields, dx):
    """L: distance of the barycentres of the first and last grain along x (MODEL.md §7)."""
    bary = grain_barycentres(fields, dx)
    if len(bary) < 2:
        raise ValueError("fewer than two grains: no strain")
    a, b = end_grains(bary)
    return float(np.linalg.norm(bary[b] - bary[a]))


def strain_series(series):
    """e(t) = (L(t) − L(0))/L(0) from the time series: its `strain` column when it has one,
    else from `centre_distance` (two particles). None when neither is usable."""
    if series is None:
        return None
    if "strain" in series and np.isfinite(series["strain"]).any():
        return np.asarray(series["strain"], dtype=float)
    if "centre_distance" in series:
        L = np.asarray(series["centre_distance"], dtype=float)
        if np.isfinite(L).all() and L[0] > 0:
            return L / L[0] - 1.0
    return None


def strain_frames(run, dx, frames=None):
    """(times, e) from the fields: barycentre distance of the first and last grain."""
    idx = list(range(len(run.frames))) if frames is None else list(frames)
    times, L = [], []
    for i in idx:
        f, t = run.fields(i)
        times.append(t)
        L.append(end_distance(f, dx))
    L = np.array(L)
    return np.array(times), L / L[0] - 1.0


def contact_pairs(labels):
    """Set of (a, b), a < b, of grain labels that share a cell face (vapour excluded)."""
    pairs = set()
    for axis in range(labels.ndim):
        lo = np.take(labels, range(labels.shape[axis] - 1), axis=axis).ravel()
        hi = np.take(labels, range(1, labels.shape[axis]), axis=axis).ravel()
        m = (lo != hi) & (lo > 0) & (hi > 0)
        for a, b in set(zip(lo[m].tolist(), hi[m].tolist())):
            pairs.add((min(a, b), max(a, b)))
    return pairs


def solid_bounding_box(fields, dx, level=0.5):
    """(lower, upper) corners (x, y[, z]) of the solid: per axis, the outermost `level`
    crossings of the largest h_S over the other axes, interpolated between cell centres."""
    hs = solid_weight(fields)
    lo, hi = [], []
    for axis in reversed(range(hs.ndim)):  # x first
        prof = hs.max(axis=tuple(a for a in range(hs.ndim) if a != axis))
        inside = np.nonzero(prof >= level)[0]
        if inside.size == 0:
            raise ValueError("no solid in the fields")
        i, j = inside[0], inside[-1]
        x = (np.arange(prof.size) + 0.5) * dx
        if i > 0:
            lo.append(x[i - 1] + (level - prof[i - 1]) / (prof[i] - prof[i - 1]) * dx)
        else:
            lo.append(0.0)
        if j < prof.size - 1:
            hi.append(x[j] + (prof[j] - level) / (prof[j] - prof[j + 1]) * dx)
        else:
            hi.append(prof.size * dx)
    return np.array(lo), np.array(hi)


def density(fields, dx):
    """Solid volume ∫h_S dV over the volume of the solid's bounding box (MODEL.md §7)."""
    lo, hi = solid_bounding_box(fields, dx)
    vol = solid_weight(fields).sum() * dx ** fields["phi_vapour"].ndim
    return float(vol / np.prod(hi - lo))


def interior_density(fields, dx, margin):
    """Solid fraction (mean h_S) of the cells whose centres lie inside the solid's bounding box
    shrunk by `margin` (length units) on every side: the density of a packing's inside, which
    the pore space of the outer layer leaves out. nan when the shrunk box holds no cell."""
    lo, hi = solid_bounding_box(fields, dx)
    hs = solid_weight(fields)
    keep = np.ones(hs.shape, dtype=bool)
    for axis in range(hs.ndim):  # array axis 0 is the last coordinate (z, or y in 2D)
        k = hs.ndim - 1 - axis
        x = (np.arange(hs.shape[axis]) + 0.5) * dx
        inside = (x > lo[k] + margin) & (x < hi[k] - margin)
        shape = [1] * hs.ndim
        shape[axis] = -1
        keep &= inside.reshape(shape)
    return float(hs[keep].mean()) if keep.any() else float("nan")


def coordination(fields, dx, margin=0.0):
    """Mean coordination number: contacts per grain, over the grains whose barycentre lies
    inside the solid's bounding box shrunk by `margin` (length units) on every side (MODEL.md
    §7 uses 32 Δx·(R/8)). Returns (mean, {label: contacts}); mean is nan with no grain."""
    labels = label_map(fields)
    pairs = contact_pairs(labels)
    bary = grain_barycentres(fields, dx)
    lo, hi = solid_bounding_box(fields, dx)
    counts = {g: 0 for g in bary}
    for a, b in pairs:
        counts[a] = counts.get(a, 0) + 1
        counts[b] = counts.get(b, 0) + 1
    inner = {g: n for g, n in counts.items()
             if g in bary and np.all(bary[g] > lo + margin) and np.all(bary[g] < hi - margin)}
    mean = float(np.mean(list(inner.values()))) if inner else float("nan")
    return mean, inner


def german_coordination(f):
    """German's relation N_c = 2 + 11 f² (f = density), for comparison."""
    return 2.0 + 11.0 * np.asarray(f) ** 2


def _sample(field, pts, dx):
    """Linear interpolation of a cell-centred field at points (x, y[, z]) in length units
    relative to the field's index 0; 0 outside."""
    # map_coordinates wants array-index order: (z,) y, x, at cell centres (i + ½)Δx.
    idx = [pts[:, k] / dx - 0.5 for k in reversed(range(field.ndim))]
    return ndimage.map_coordinates(field, idx, order=1, cval=0.0)


def _section_size(field, centre, normal, dx, half_width):
    """Size of the connected section through `centre` normal to `normal` of the part where
    `field` ≥ 0.5: length (2D, between the interpolated 0.5 crossings) or area (3D, sampled
    at Δx/4)."""
    d = field.ndim
    h = 0.25 * dx
    n = int(np.ceil(half_width / h))
    s = np.arange(-n, n + 1) * h
    normal = normal / np.linalg.norm(normal)
    if d == 2:
        t = np.array([-normal[1], normal[0]])
        pts = centre + s[:, None] * t
        shape = (s.size,)
    else:
        a = np.array([1.0, 0, 0]) if abs(normal[0]) < 0.9 else np.array([0, 1.0, 0])
        t1 = np.cross(normal, a)
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(normal, t1)
        si, sj = np.meshgrid(s, s, indexing="ij")
        pts = centre + si.reshape(-1, 1) * t1 + sj.reshape(-1, 1) * t2
        shape = (s.size, s.size)
    vals = _sample(field, pts, dx).reshape(shape)
    mid = tuple(x // 2 for x in shape)
    if vals[mid] < 0.5:
        return 0.0
    if d == 2:  # the two 0.5 crossings either side of the centre, interpolated
        ends = []
        for step in (1, -1):
            i = n
            while 0 <= i + step < s.size and vals[i + step] >= 0.5:
                i += step
            j = i + step
            if not 0 <= j < s.size:
                ends.append(s[i])
                continue
            ends.append(s[i] + step * h * (vals[i] - 0.5) / (vals[i] - vals[j]))
        return float(ends[0] - ends[1])
    comp, _ = ndimage.label(vals >= 0.5)
    return float((comp == comp[mid]).sum()) * h ** (d - 1)


def _embed(box, part, into):
    """`part` (of `box`) as an array over the box `into` that contains it."""
    out = np.zeros(tuple(sl.stop - sl.start for sl in into))
    out[tuple(slice(b.start - i.start, b.stop - i.start) for b, i in zip(box, into))] = part
    return out


def _gb_point(phi_a, phi_b, centre, normal, dx, reach):
    """The point where φ_a = φ_b on the line through `centre` along `normal` (a → b), nearest
    to `centre`; `centre` itself where the line has no such crossing."""
    h = 0.25 * dx
    t = np.arange(-np.ceil(reach / h), np.ceil(reach / h) + 1) * h
    pts = centre + t[:, None] * normal
    f = _sample(phi_a, pts, dx) - _sample(phi_b, pts, dx)
    cross = np.nonzero((f[:-1] > 0) & (f[1:] <= 0))[0]
    if cross.size == 0:
        return centre
    i = cross[np.argmin(np.abs(t[cross]))]
    return centre + (t[i] + h * f[i] / (f[i] - f[i + 1])) * normal


def necks(fields, dx):
    """{(a, b): neck radius} of every contact: the section of the two grains' own fields
    φ_a + φ_b ≥ ½ (grain_fields; no other grain counts) by the plane through their grain
    boundary normal to the line of their barycentres; 2D: half its length, 3D: radius of the
    circle of its area. The plane passes through the point of φ_a = φ_b on the normal line
    through the barycentre of φ_aφ_b. Pairs whose barycentres lie within a cell of each
    other (one grain inside the other) have no neck and are left out."""
    labels = label_map(fields)
    own = grain_fields(fields, labels)
    bary = {g: _barycentre(box, phi, dx) for g, (box, phi) in own.items()}
    out = {}
    for a, b in sorted(contact_pairs(labels)):
        ab = bary[b] - bary[a]
        if np.linalg.norm(ab) < dx:  # concentric (a grain inside another): no neck
            continue
        box = tuple(slice(min(p.start, q.start), max(p.stop, q.stop))
                    for p, q in zip(own[a][0], own[b][0]))
        phi_a, phi_b = _embed(*own[a], box), _embed(*own[b], box)
        w = phi_a * phi_b
        if w.sum() <= 0:
            continue
        origin = _box_origin(box, dx)
        reach = 0.5 * dx * np.linalg.norm(phi_a.shape)  # no part of the pair lies farther
        normal = ab / np.linalg.norm(ab)
        centre = _gb_point(phi_a, phi_b, _barycentre(box, w, dx) - origin, normal, dx, reach)
        size = _section_size(phi_a + phi_b, centre, normal, dx, reach)
        out[(a, b)] = 0.5 * size if phi_a.ndim == 2 else float(np.sqrt(size / np.pi))
    return out


def neck_size(fields, dx):
    """Mean neck radius over all contacts (the one neck of two particles); nan if none."""
    n = necks(fields, dx)
    return float(np.mean(list(n.values()))) if n else float("nan")
