"""measures.necks against geometry, on the initial state of real packing runs (.cloud files
written here): two overlapping spheres of radii r1, r2 at distance d have the neck
(intersection circle) radius sqrt(r1² − ((d² + r1² − r2²)/(2d))²); in a tetrahedron of four
overlapping spheres every neck is cut by the other two, and the grain boundary of a pair is
its face in the power (Laguerre) diagram of the spheres — which is how the program builds
the initial state (solid = obstacle profile of the distance into the union of the spheres,
split between the two nearest spheres by power distance) — so each measured neck is
compared with the radius sqrt(A/π) of that face's area A, computed here by sampling.

Tolerance: at t = 0 the 0.5 level of the solid is the sharp union surface, and that of
φ_a + φ_b the sharp face, so the measure errs only by its sampling: linear interpolation of
the profile between cell centres and the area counted on a Δx/4 raster, both a fraction of
a cell. One cell (Δx) bounds each neck; the mean error over all necks, which the
raster's ± errors partly cancel, must stay below Δx/2."""
import os
import shutil
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "e2e"))
from common import expect, finish, run  # noqa: E402
from pfsinter import Run  # noqa: E402
from pfsinter import measures as ms  # noqa: E402

exe, scratch = sys.argv[1], sys.argv[2]
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)


def two_sphere_neck(r1, r2, d):
    return np.sqrt(r1**2 - ((d * d + r1**2 - r2**2) / (2 * d)) ** 2)


def laguerre_face_radius(c, r, i, j, h=0.01):
    """sqrt(A/π), A the area of the face of spheres i and j in the power diagram of all:
    their intersection disc without the points nearer (by power |x − c|² − r²) to another."""
    d = np.linalg.norm(c[j] - c[i])
    n = (c[j] - c[i]) / d
    a = (d * d + r[i] ** 2 - r[j] ** 2) / (2 * d)
    rho2 = r[i] ** 2 - a * a
    if rho2 <= 0:
        return 0.0
    t1 = np.cross(n, [1.0, 0, 0] if abs(n[0]) < 0.9 else [0, 1.0, 0])
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    s = np.arange(-np.sqrt(rho2), np.sqrt(rho2) + h, h)
    u, v = np.meshgrid(s, s)
    inside = u * u + v * v < rho2
    pts = c[i] + a * n + u[inside, None] * t1 + v[inside, None] * t2
    power = [((pts - c[k]) ** 2).sum(axis=1) - r[k] ** 2 for k in range(len(r))]
    keep = np.all([power[k] >= power[i] for k in range(len(r)) if k not in (i, j)], axis=0)
    return float(np.sqrt(keep.sum() * h * h / np.pi))


def measured_necks(name, spheres):
    """Writes the spheres (voxel units: -radius is their mean radius, so the scale is 1;
    -packing_neck 0 keeps their radii) as a .cloud, runs 0 steps, returns the file's centres
    and radii and {(i, j): neck in voxels} with i, j the spheres' lines."""
    sp = np.array(spheres, dtype=float)
    cloud = os.path.join(scratch, f"{name}.cloud")
    with open(cloud, "w") as f:
        f.write("# x,y,z,r\n" + "".join(f"{x},{y},{z},{r}\n" for x, y, z, r in sp))
    out = os.path.join(scratch, name)
    run(exe, ["-scene", "packing", "-packing", cloud, "-radius", sp[:, 3].mean(),
              "-packing_neck", 0, "-ts_max_steps", 0], out)
    fields, _ = Run(out).fields(0)
    dx = ms.grid_spacing(out)
    bary = {g: b / dx for g, b in ms.grain_barycentres(fields, dx).items()}
    # The scene shifts the packing into the grid; the barycentres' mean finds the shift.
    c = sp[:, :3] + np.mean(list(bary.values()), axis=0) - sp[:, :3].mean(axis=0)
    line = {g: int(np.argmin(np.linalg.norm(c - b, axis=1))) for g, b in bary.items()}
    expect(sorted(line.values()) == list(range(len(sp))),
           f"{name}: one grain per sphere ({len(bary)} grains, {len(sp)} spheres)")
    necks = {tuple(sorted((line[a], line[b]))): v / dx for (a, b), v in ms.necks(fields, dx).items()}
    return sp[:, :3], sp[:, 3], necks


# --- two unequal spheres: the intersection circle ---
r1, r2, d = 12.0, 8.0, 16.0
_, _, necks = measured_necks("pair", [(0, 0, 0, r1), (d, 0, 0, r2)])
want = two_sphere_neck(r1, r2, d)
got = necks.get((0, 1), np.nan)
expect(list(necks) == [(0, 1)], f"two spheres: one contact ({sorted(necks)})")
expect(abs(got - want) < 1.0,
       f"two spheres r {r1:g}, {r2:g} at d {d:g}: neck {got:.3f} voxels, circle {want:.3f}")

# --- a tetrahedron of unequal spheres: each pair's face is cut by the two others ---
side = 13.0
verts = side / np.sqrt(8) * np.array([(1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)])
c, r, necks = measured_necks("tetra", [(*v, rr) for v, rr in zip(verts, (9.0, 10.0, 11.0, 10.0))])
pairs = [(i, j) for i in range(4) for j in range(i + 1, 4)]
expect(sorted(necks) == pairs, f"tetrahedron: all six pairs in contact ({sorted(necks)})")
errs = []
for i, j in pairs:
    ref = laguerre_face_radius(c, r, i, j)
    full = two_sphere_neck(r[i], r[j], side)
    got = necks.get((i, j), np.nan)
    errs.append(got - ref)
    expect(ref < full - 1.0 and abs(got - ref) < 1.0,
           f"tetrahedron {i}-{j}: neck {got:.3f} voxels, face {ref:.3f} "
           f"(uncut circle {full:.3f}), radii {r[i]:g}, {r[j]:g}")
expect(abs(np.mean(errs)) < 0.5, f"tetrahedron: mean error {np.mean(errs):+.3f} voxels")
finish()
