"""Analysis of fields: particle sizes, surface chemical potential, dihedral angle."""
import numpy as np
from scipy import ndimage

from .reader import grain_phi


def solid_fraction(fields):
    return 1.0 - fields["phi_vapour"]


def equivalent_radius(volume, dim):
    return np.sqrt(volume / np.pi) if dim == 2 else (3.0 * volume / (4.0 * np.pi)) ** (1.0 / 3.0)


def surface_mu(fields):
    """μ̂: surface-weighted mean of μ, weight 4 φ_V (1 − φ_V) (MODEL.md §5)."""
    pv = fields["phi_vapour"]
    w = 4.0 * pv * (1.0 - pv)
    return float((w * fields["mu"]).sum() / w.sum())


def grain_barycentre(fields, grain, dx):
    """Barycentre (x, y) of one grain's φ (2D), length units."""
    p = grain_phi(fields, grain)
    ny, nx = p.shape
    x = (np.arange(nx) + 0.5) * dx
    y = (np.arange(ny) + 0.5) * dx
    m = p.sum()
    return np.array([(p.sum(axis=0) * x).sum() / m, (p.sum(axis=1) * y).sum() / m])


def surface_points(solid, centre, dx, n_rays=720):
    """0.5-crossings of the solid fraction along rays from `centre` (2D, length units)."""
    pts = []
    rmax = max(solid.shape) * dx
    radii = np.arange(0.0, rmax, 0.25 * dx)
    for th in np.linspace(0, 2 * np.pi, n_rays, endpoint=False):
        xs = centre[0] + radii * np.cos(th)
        ys = centre[1] + radii * np.sin(th)
        vals = ndimage.map_coordinates(solid, [ys / dx - 0.5, xs / dx - 0.5], order=1, cval=0.0)
        below = np.nonzero(vals < 0.5)[0]
        if below.size == 0 or below[0] == 0:
            continue
        i = below[0]
        f = (vals[i - 1] - 0.5) / (vals[i - 1] - vals[i])
        r = radii[i - 1] + f * (radii[i] - radii[i - 1])
        pts.append((centre[0] + r * np.cos(th), centre[1] + r * np.sin(th)))
    return np.array(pts)


def fit_circle(pts):
    """Algebraic least-squares circle: returns centre (2,) and radius."""
    x, y = pts[:, 0], pts[:, 1]
    a = np.column_stack([x, y, np.ones_like(x)])
    b = x * x + y * y
    c, *_ = np.linalg.lstsq(a, b, rcond=None)
    xc, yc = c[0] / 2, c[1] / 2
    return np.array([xc, yc]), float(np.sqrt(c[2] + xc * xc + yc * yc))


def dihedral_angle(fields, dx, margin):
    """Equilibrium dihedral angle of two particles along x (2D), degrees.

    Each particle's free surface away from the neck (farther than `margin` from the GB
    plane) is fitted with a circle; the circle meets the GB plane at distance d from its
    centre, and the tangents there enclose ψ = 2 arccos(d/ρ) (Young: γ_gb = 2γ_s cos(ψ/2)).
    Returns the mean over the two particles and the two values.
    """
    solid = solid_fraction(fields)
    b0 = grain_barycentre(fields, 0, dx)
    b1 = grain_barycentre(fields, 1, dx)
    x_gb = 0.5 * (b0[0] + b1[0])
    angles = []
    for b, side in ((b0, -1.0), (b1, 1.0)):
        pts = surface_points(solid, b, dx)
        keep = side * (pts[:, 0] - x_gb) > margin
        centre, rho = fit_circle(pts[keep])
        d = abs(x_gb - centre[0])
        angles.append(np.degrees(2.0 * np.arccos(min(d / rho, 1.0))))
    return float(np.mean(angles)), angles


def axial_extent(fields, dx):
    """Outer extent of the solid along x on the row through the solid's centre line (2D):
    the distance between the outermost 0.5-crossings of the solid fraction."""
    solid = solid_fraction(fields)
    if solid.ndim == 3:
        solid = solid[solid.shape[0] // 2]
    ny, nx = solid.shape
    col = solid.sum(axis=1)
    j = int(np.argmax(col))  # the row with the most solid: the axis of the pair
    row = solid[j]
    x = (np.arange(nx) + 0.5) * dx
    inside = np.nonzero(row >= 0.5)[0]
    i0, i1 = inside[0], inside[-1]
    left = x[i0 - 1] + (0.5 - row[i0 - 1]) / (row[i0] - row[i0 - 1]) * dx
    right = x[i1] + (row[i1] - 0.5) / (row[i1] - row[i1 + 1]) * dx
    return float(right - left)
