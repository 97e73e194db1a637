"""pfsinter-pack from the command line. The files it writes are checked here independently of
the generator's code (numpy/scipy): packing fraction in a central sphere, overlaps, one
component, coordination, radii, the same bytes for the same seed; bad input gives one line
naming the option, exit 1 and no file; pfsinter reads the file as a -scene packing.

    test_pack_cli.py PFSINTER-PACK SCRATCH PFSINTER
"""
import filecmp
import glob
import os
import subprocess
import sys

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "e2e"))
import common  # noqa: E402  (the e2e tests' expect/finish)
from common import expect  # noqa: E402

tool, scratch, pfsinter = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(scratch, exist_ok=True)


def pack(name, *opts):
    """Runs the tool; returns (path, CompletedProcess)."""
    path = os.path.join(scratch, name)
    if os.path.exists(path):
        os.remove(path)
    p = subprocess.run([tool, *map(str, opts), "-output", path], capture_output=True, text=True)
    print(p.stdout, end="")
    if p.returncode != 0:
        print(p.stderr)
        raise SystemExit(f"pfsinter-pack {' '.join(map(str, opts))} failed ({p.returncode})")
    return path, p


def read(path):
    with open(path) as f:
        lines = f.read().splitlines()
    a = np.loadtxt(path, delimiter=",", comments="#", ndmin=2)
    return lines, a[:, :3], a[:, 3], [ln.split(",")[3] for ln in lines[1:]]


def contacts(x, r):
    """Pairs (i, j) with centre distance ≤ r_i + r_j, and their relative overlaps."""
    pr = cKDTree(x).query_pairs(2 * r.max(), output_type="ndarray")
    d = np.linalg.norm(x[pr[:, 0]] - x[pr[:, 1]], axis=1)
    s = r[pr[:, 0]] + r[pr[:, 1]]
    touch = d <= s
    return pr[touch], (s - d)[touch] / (s[touch] / 2)


def lens(r, R, d):
    """Volume of balls (r, at distance d) inside the ball of radius R about the origin."""
    v = np.where(d + r <= R, 4 / 3 * np.pi * r**3, 0.0)
    part = (d < r + R) & (d + r > R)
    h = r + R - d
    with np.errstate(divide="ignore", invalid="ignore"):
        cap = np.pi * h**2 * (d**2 + 2 * d * (r + R) - 3 * (r - R) ** 2) / (12 * d)
    return np.where(part, cap, v)


def measure(x, r):
    """What a user measures: the fraction inside the sphere about the centres' bounding-box
    middle, two largest radii inside the half-width of the centres' box (the cut faces, where
    spheres whose centres fell outside are missing); contacts per sphere centred in it; the
    fraction N v / L³ over the centres' box; components; the largest overlap."""
    lo, hi = x.min(axis=0), x.max(axis=0)
    c, R = (lo + hi) / 2, (hi - lo).min() / 2 - 2 * r.max()
    dist = np.linalg.norm(x - c, axis=1)
    frac = lens(r, R, dist).sum() / (4 / 3 * np.pi * R**3)
    pairs, overlap = contacts(x, r)
    n = len(r)
    deg = np.bincount(pairs.ravel(), minlength=n)
    ncomp, _ = connected_components(coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])),
                                               shape=(n, n)), directed=False)
    return dict(fraction=frac, bulk=(4 / 3 * np.pi * r**3).sum() / np.prod(hi - lo),
                z_core=deg[dist <= R].mean(), z_all=deg.mean(), components=ncomp,
                isolated=int((deg == 0).sum()), overlap=overlap.max())


def check_packing(label, path, n, target):
    lines, x, r, _ = read(path)
    m = measure(x, r)
    print(f"{label}: " + ", ".join(f"{k} {v:.4g}" for k, v in m.items()))
    expect(lines[0].startswith("# x,y,z,r") and len(r) == n, f"{label}: '# x,y,z,r' header, {n} spheres")
    expect(m["components"] == 1 and m["isolated"] == 0, f"{label}: one component, no isolated sphere")
    expect(m["overlap"] <= 0.01, f"{label}: largest overlap {m['overlap']:.5f} ≤ 1 % of the pair's mean radius")
    if target is not None:
        expect(abs(m["bulk"] - target) <= 0.005, f"{label}: N v / L³ = {m['bulk']:.4f} within 0.005 of {target}")
        # Sampling error of the central sphere (≈ 600 spheres at N = 2000): 0.0035, over 12 seeds.
        expect(abs(m["fraction"] - target) <= 0.01,
               f"{label}: fraction {m['fraction']:.4f} in the central sphere within 0.01 of {target}")
    return m


# Equal spheres at the default fraction: a dense random packing (coordination about 6, like
# the DEM green bodies' 6.17 at 0.622 and German's 2 + 11 f² = 6.23).
p2000, _ = pack("n2000.cloud", "-n", 2000)
m = check_packing("n2000", p2000, 2000, 0.62)
expect(5.5 <= m["z_core"] <= 6.5, f"coordination {m['z_core']:.3f} in the central sphere is about 6")
expect(set(read(p2000)[3]) == {"1"}, "equal radii by default, all written as 1")
# The ends of the asked range.
for f in (0.60, 0.64):
    path, _ = pack(f"f{f}.cloud", "-n", 2000, "-fraction", f, "-seed", 3)
    check_packing(f"fraction {f}", path, 2000, f)

# Reproducible: the same options, the same bytes; another seed, another packing.
a, _ = pack("a.cloud", "-n", 300, "-seed", 5)
b, _ = pack("b.cloud", "-n", 300, "-seed", 5)
c, _ = pack("c.cloud", "-n", 300, "-seed", 6)
expect(filecmp.cmp(a, b, shallow=False), "same seed: the same file byte for byte")
expect(not filecmp.cmp(a, c, shallow=False), "another seed: another file")
check_packing("n300", a, 300, None)
expect(read(a)[0][0] == "# x,y,z,r  pfsinter-pack -n 300 -fraction 0.62 -cv 0 -radius 1 -seed 5",
       "the header names the options that remake the file")
expect(not glob.glob(os.path.join(scratch, "*.tmp")), "no temporary file left")

# Lognormal radii: the mean kept, the cv as asked. Standard error of a sample's cv at
# N = 2000, cv = 0.2: cv √((1 + 2cv²)/(2N)) = 0.0033; 4 of them allowed.
ln, _ = pack("ln.cloud", "-n", 2000, "-cv", 0.2, "-radius", 30, "-seed", 2)
_, _, r, _ = read(ln)
expect(abs(r.mean() / 30 - 1) < 1e-9, f"mean radius {r.mean():.12g} = -radius 30")
expect(abs(r.std() / r.mean() - 0.2) <= 0.013, f"cv {r.std() / r.mean():.4f} within 0.013 of 0.2")
check_packing("cv 0.2", ln, 2000, 0.62)

# Bad input: one line naming the option, exit 1, nothing on stdout, no file.
bad = [
    (["-n", 1], "-n"),
    (["-n", "ten"], "-n"),
    ([], "-n"),
    (["-n", 50, "-fraction", 0.75], "-fraction"),
    (["-n", 50, "-fraction", 0], "-fraction"),
    (["-n", 50, "-fraction", -0.3], "-fraction"),
    (["-n", 200, "-fraction", 0.72], "-fraction"),  # jams: above random close packing
    (["-n", 50, "-cv", -0.1], "-cv"),
    (["-n", 50, "-radius", 0], "-radius"),
    (["-n", 50, "-fractoin", 0.6], "-fractoin"),
]
for i, (opts, name) in enumerate(bad):
    out = os.path.join(scratch, f"bad_{i}.cloud")
    p = subprocess.run([tool, *map(str, opts), "-output", out], capture_output=True, text=True)
    err = p.stderr.strip().splitlines()
    expect(p.returncode == 1 and len(err) == 1 and err[0].startswith("pfsinter-pack: error:")
           and name in err[0] and not p.stdout and not glob.glob(out + "*"),
           f"{' '.join(map(str, opts))}: exit {p.returncode}, stderr {err!r}")
for opts, name in [(["-n", 50], "-output"),
                   (["-n", 50, "-output", os.path.join(scratch, "no", "such", "dir.cloud")], "-output")]:
    p = subprocess.run([tool, *map(str, opts)], capture_output=True, text=True)
    err = p.stderr.strip().splitlines()
    expect(p.returncode == 1 and len(err) == 1 and name in err[0] and not p.stdout,
           f"{' '.join(map(str, opts))}: exit {p.returncode}, stderr {err!r}")
p = subprocess.run([tool, "-help"], capture_output=True, text=True)
expect(p.returncode == 0 and all(f"-{o} " in p.stdout for o in ("n", "fraction", "cv", "radius", "seed", "output")),
       "-help lists the options")

# pfsinter reads the file as a green body: every sphere a grain, a start-up step 0.
p = subprocess.run([pfsinter, "-scene", "packing", "-packing", a, "-radius", "4",
                    "-ts_max_steps", "0"], capture_output=True, text=True)
print(p.stdout[-1500:], p.stderr[-1500:])
start = [ln for ln in p.stdout.splitlines() if ln.startswith("pfsinter: packing")]
expect(p.returncode == 0 and len(start) == 1 and " 300 grains" in start[0],
       "pfsinter -scene packing reads the file: 300 grains")

common.finish()
