"""python/pfsinter measures (MODEL.md §7) on fields with known answers, against the program's
own time series on small real runs, python/figures.py (which figures each run supports,
valid PNGs, atomic writes, reasons for skipped ones, one-line errors), the scene detection
of pfsinter.runinfo, and python/plot_run.py's summary per scene: two particles (neck,
strain), a chain (strain, velocity profile over X_r) and a packing (density, coordination
over density beside German's relation, the mid-plane label field); plot_size_study.py's wall
and ranks of restarted runs; plot_resolution_study.py's table and differences."""
import contextlib
import glob
import io
import itertools
import os
import shutil
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "e2e"))
from common import expect, finish, run  # noqa: E402
from pfsinter import Run, fields_from_grains  # noqa: E402
from pfsinter import grains as gr  # noqa: E402
from pfsinter import measures as ms  # noqa: E402
from pfsinter import runinfo  # noqa: E402

FIGURES = os.path.join(HERE, "..", "..", "python", "figures.py")
exe, scratch = sys.argv[1], sys.argv[2]
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)
rng = np.random.default_rng(7)


def sharp(grains):
    """Sharp fields: one 0/1 array per grain (grain id = position), vapour the rest, stored as
    the program stores them ((value, grain id) pairs per cell)."""
    return fields_from_grains([g.astype(float) for g in grains])


# --- h_α: Σ h = 1 on the simplex, and the formula against a brute-force pair sum ---
pts = rng.dirichlet(np.ones(4), size=(50,)).T  # vapour + 3 grains at 50 cells
f = fields_from_grains(pts[1:], vapour=pts[0])
expect(f["phi"].shape == (50, 3) and np.array_equal(f["grain"], np.tile([0, 1, 2], (50, 1))),
       "stored pairs: three grains in every cell, ascending ids")
h = ms.interpolation_weights(f)
expect(np.abs(h.sum(axis=0) - 1).max() < 1e-12, "interpolation weights sum to 1 on the simplex")
brute = np.array([3 * pts[a] ** 2 - 2 * pts[a] ** 3 + 2 * pts[a] * sum(
    pts[b] * pts[c] for b, c in itertools.combinations(range(4), 2) if a not in (b, c))
    for a in range(4)])
expect(np.abs(h - brute).max() < 1e-14, "h_α = 3φ² − 2φ³ + 2φ Σ_{β<δ≠α} φ_βφ_δ")

# --- density on sharp shapes: rectangle 1, two squares with a gap, a disc π/4 ---
dx = 0.1
ny, nx = 60, 80
rect = np.zeros((ny, nx), bool)
rect[10:30, 5:45] = True
expect(abs(ms.density(sharp([rect]), dx) - 1) < 1e-12, "density of a rectangle = 1")
a, gap = 12, 6
sq0 = np.zeros((ny, nx), bool)
sq1 = np.zeros((ny, nx), bool)
sq0[20:20 + a, 10:10 + a] = True
sq1[20:20 + a, 10 + a + gap:10 + 2 * a + gap] = True
two = sharp([sq0, sq1])
rho = ms.density(two, dx)
expect(abs(rho - 2 * a / (2 * a + gap)) < 1e-12, f"density of two squares with a gap {rho:.6f}")
yy, xx = np.mgrid[0:200, 0:200] + 0.5
disc = (xx - 100) ** 2 + (yy - 100) ** 2 < 60**2
rho = ms.density(sharp([disc]), dx)
expect(abs(rho / (np.pi / 4) - 1) < 0.01, f"density of a sharp disc {rho:.4f} (π/4 = 0.7854)")
bary = ms.grain_barycentres(two, dx)
expect(np.allclose(sorted(b[0] for b in bary.values()),
                   [(10 + a / 2) * dx, (10 + 1.5 * a + gap) * dx]), "barycentres of two squares")
expect(abs(ms.end_distance(two, dx) - (a + gap) * dx) < 1e-12, "end-grain distance")
expect(ms.coordination(two, dx)[0] == 0, "separated squares: no contacts")

# --- coordination on a 3x3 block lattice of nine grains ---
n, w = 3, 10
blocks = [np.zeros((n * w + 10, n * w + 10), bool) for _ in range(n * n)]
for i, j in itertools.product(range(n), range(n)):
    blocks[n * i + j][5 + i * w:5 + (i + 1) * w, 5 + j * w:5 + (j + 1) * w] = True
lat = sharp(blocks)
labels = ms.label_map(lat)
expect(sorted(np.unique(labels[labels > 0])) == list(range(1, 10)) and labels[0, 0] == 0,
       f"label map: grain ids 0..8 as labels 1..9, vapour 0 (got {np.unique(labels)})")
expect(np.array_equal(np.where(labels > 0, labels - 1, -1), lat["label"]),
       "label map = the stored label field on sharp fields")
expect(len(ms.contact_pairs(labels)) == 12, "3x3 lattice: 12 contacts")
mean, per = ms.coordination(lat, dx)
expect(abs(mean - 24 / 9) < 1e-12 and sorted(per.values()) == [2] * 4 + [3] * 4 + [4],
       f"3x3 lattice: N_c 2 (corners), 3 (edges), 4 (centre), mean {mean:.4f}")
mean, per = ms.coordination(lat, dx, margin=1.2 * w * dx)
expect(mean == 4 and len(per) == 1, "shrunk box keeps only the centre grain: N_c = 4")
expect(abs(ms.german_coordination(0.5) - 4.75) < 1e-12, "German's relation 2 + 11 f²")
# Interior density: a solid cube (cells 5..14 of 20 per axis) with a vapour hole (cells 9, 10);
# its box is [5, 15) Δx; 2 Δx inside it the cells 7..12 per axis: 216 cells, 8 of them the hole.
cube = np.zeros((20, 20, 20), bool)
cube[5:15, 5:15, 5:15] = True
cube[9:11, 9:11, 9:11] = False
cf = sharp([cube])
expect(abs(ms.interior_density(cf, dx, 2 * dx) - 208 / 216) < 1e-12
       and abs(ms.interior_density(cf, dx, 1.5 * dx) - 208 / 216) < 1e-12,
       f"interior density of a holed cube 2 cells in: 208/216 ({ms.interior_density(cf, dx, 2 * dx)})")
expect(abs(ms.interior_density(cf, dx, 3.2 * dx) - 56 / 64) < 1e-12,
       f"3.2 cells in: cells 9..10 hole in 8..11: 56/64 ({ms.interior_density(cf, dx, 3.2 * dx)})")
expect(np.isnan(ms.interior_density(cf, dx, 6 * dx)), "nothing 6 cells inside a 10-cell cube: nan")
for bad, word in ((["x"], "MARGIN_RADII 'x'"), (["-1"], "MARGIN_RADII '-1'"), (["2", "0"], "DX '0'")):
    p = subprocess.run([sys.executable, os.path.join(HERE, "..", "..", "python", "interior_density.py"), scratch] + bad,
                       capture_output=True, text=True)
    expect(p.returncode != 0 and word in p.stderr and len(p.stderr.strip().splitlines()) == 1,
           f"interior_density.py {' '.join(bad)}: one line naming {word} ({p.stderr.strip()})")

# --- grains.csv: velocity profile over X_r and the end-grain strain ---
gpath = os.path.join(scratch, "grains.csv")
x0 = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
lines = ["time,id,x,y,z,vx,vy,vz,mass,contacts"]
for t, scale in ((0.0, 1.0), (1.0, 0.9)):
    for gid, x in zip((4, 2, 0, 1, 3), x0):  # ids not in x order
        xs = 3 + (x - 3) * scale
        lines.append(f"{t},{gid},{xs},1,0,{-0.5 * (xs - 3)},0,0,1,2")
with open(gpath, "w") as fh:
    fh.write("\n".join(lines) + "\n")
table = gr.read_grains(gpath)
t, xr, v = gr.velocity_profile(table)
expect(t == 1.0 and np.allclose(xr, [0, 0.25, 0.5, 0.75, 1]), "X_r of five grains at the last time")
expect(np.allclose(v, -0.5 * 0.9 * (x0 - 3)), "velocity profile carries each grain's v_x")
ts, e = gr.end_strain(table)
expect(np.allclose(e, [0, -0.1]), f"end-grain strain from grains.csv {e}")
with open(os.path.join(scratch, "bad_grains.csv"), "w") as fh:
    fh.write(lines[0] + "\n" + lines[1] + "\n0,1,oops,1,0,0,0,0,1,2\n")
try:
    gr.read_grains(os.path.join(scratch, "bad_grains.csv"))
    expect(False, "malformed grains.csv rejected")
except ValueError as err:
    expect("bad_grains.csv:3" in str(err) and "oops" in str(err), f"malformed grains.csv: {err}")

# Interior strain: a 5x5x5 lattice of unit-volume grains at spacing 2 about (5, 5, 5), its
# 3x3x3 core scaled by 1 + s(t), the outer layer pushed out by 0.3 instead (the surface effect
# the measure leaves out); one core grain vanishes at the last time. At margin 2 radii
# (r = (3/(4π))^(1/3) = 0.62) the core's 27 grains are inside (centres 2 from the lattice's
# faces ≥ (2 − 1)·r), the outer 98 are not.
r_eq = (3 / (4 * np.pi)) ** (1 / 3)
lines = ["time,id,x,y,z,vx,vy,vz,mass,contacts"]
for t, s in ((0.0, 0.0), (0.5, -0.02), (1.0, -0.05)):
    for gid, (i, j, k) in enumerate(np.ndindex(5, 5, 5)):
        p = 5 + 2 * (np.array([i, j, k]) - 2.0)
        core = max(abs(i - 2), abs(j - 2), abs(k - 2)) < 2
        if t == 1.0 and gid == 31:  # a core grain (1, 1, 1) gone
            continue
        q = 5 + (p - 5) * (1 + s) if core else p + 0.3 * t * np.sign(p - 5)
        lines.append(f"{t},{gid}," + ",".join(f"{v:.15g}" for v in q) + ",0,0,0,1,6")
lattice = os.path.join(scratch, "lattice_grains.csv")
with open(lattice, "w") as fh:
    fh.write("\n".join(lines) + "\n")
table = gr.read_grains(lattice)
expect(abs(gr.equivalent_radius(table) - r_eq) < 1e-12, "volume-equivalent radius of unit-volume grains")
ts, e, n = gr.interior_strain(table, margin=2.0)
expect(np.allclose(e, [0, -0.02, -0.05], atol=1e-12) and list(n) == [27, 27, 26],
       f"interior strain of the scaled core, outer layer left out: {e}, {n}")
_, e_all, n_all = gr.interior_strain(table, margin=0.0)
expect(list(n_all) == [125, 125, 124] and e_all[-1] > -0.05 + 1e-3,
       f"margin 0 takes the outer layer in, which moves the measure: {e_all}, {n_all}")
_, e_none, n_none = gr.interior_strain(table, margin=10.0)
expect(list(n_none) == [0, 0, 0] and np.all(np.isnan(e_none)), "no grain that far inside: nan")

# --- real runs: measures against the program's own diagnostics ---
small = ["-monitor_interval", "100", "-output_interval", "100"]
tp = os.path.join(scratch, "tp")
run(exe, ["-scene", "two_particle", "-radius", "8", "-ts_max_steps", "400"] + small, tp)
r = Run(tp)
dx = ms.grid_spacing(tp)
expect(dx == 0.1, f"cell size from fields.xmf: {dx}")
expect(len(r.frames) == len(r.series["time"]) == 5, "two_particle: 5 frames, 5 series rows")
tf, ef = ms.strain_frames(r, dx)
es = ms.strain_series(r.series)
expect(np.allclose(tf, r.series["time"]) and np.abs(ef - es).max() < 1e-9,
       f"strain from field barycentres = series strain (max diff {np.abs(ef - es).max():.1e}; "
       f"end {ef[-1]:.3e})")
neck = np.array([ms.neck_size(r.fields(i)[0], dx) for i in range(len(r.frames))])
diff = np.abs(neck - r.series["neck"]).max()
expect(diff < dx, f"neck (0.5 contour) within one cell of the series' integral neck ({diff:.3f})")
expect(np.all(np.diff(neck) > 0), f"neck grows: {np.round(neck, 4)}")

ch = os.path.join(scratch, "chain")
run(exe, ["-scene", "chain", "-n_particles", "4", "-radius", "6", "-ts_max_steps", "100",
          "-coord_margin", "0"] + small, ch)
fc, _ = Run(ch).fields(-1)
sc = Run(ch).series
mean, per = ms.coordination(fc, dx)
expect(len(per) == 4 and abs(mean - 1.5) < 1e-12, f"chain of 4: N_c 1,2,2,1, mean {mean}")
expect(len(ms.necks(fc, dx)) == 3, "chain of 4: 3 necks")
rho_c = ms.density(fc, dx)
expect(0.5 < rho_c < 1.0, f"chain density {rho_c:.4f} in (0.5, 1)")
# The program's own diagnostics (src/diagnostics.cpp, src/coordination.cpp) against these.
expect(abs(sc["density"][-1] / rho_c - 1) < 1e-10,
       f"series density {sc['density'][-1]:.10f} = python's {rho_c:.10f}")
expect(sc["grains"][-1] == 4 and sc["contacts"][-1] == 3 and sc["coordination"][-1] == mean,
       f"series grains/contacts/coordination {sc['grains'][-1]:.0f}/{sc['contacts'][-1]:.0f}/"
       f"{sc['coordination'][-1]} = python's 4/3/{mean}")

one = os.path.join(scratch, "single")
run(exe, ["-scene", "single", "-radius", "8", "-ts_max_steps", "100"] + small, one)


# --- figures.py ---
def figures(run_dir, out):
    p = subprocess.run([sys.executable, FIGURES, run_dir, out], capture_output=True, text=True)
    return p, {os.path.basename(x)[:-4] for x in glob.glob(os.path.join(out, "*.png"))}


def png_ok(path):
    import matplotlib.image as mpimg
    img = mpimg.imread(path)
    return img.shape[0] > 100 and img.shape[1] > 100 and float(img[..., :3].std()) > 0.01


has_grains = os.path.exists(os.path.join(tp, "grains.csv"))
p, made = figures(tp, os.path.join(scratch, "fig_tp"))
print(p.stdout, p.stderr)
want = {"grains", "mu", "energy", "neck", "strain", "density"} | (
    {"velocity_profile"} if has_grains else set())
expect(p.returncode == 0 and made == want, f"two particles: figures {sorted(made)}")
expect("skipped coordination:" in p.stdout and "grain" in p.stdout,
       "two particles: coordination skipped with its reason")
expect(all(png_ok(os.path.join(scratch, "fig_tp", f"{m}.png")) for m in made),
       "every PNG loads and is not blank")
expect(not [x for x in os.listdir(os.path.join(scratch, "fig_tp")) if "tmp" in x],
       "no temporary files left")

p, made = figures(ch, os.path.join(scratch, "fig_chain"))
expect(p.returncode == 0 and "coordination" in made, "chain of 4: coordination figure made")

p, made = figures(one, os.path.join(scratch, "fig_single"))
expect(p.returncode == 0 and not made & {"neck", "strain", "coordination"}
       and "skipped neck: fewer than two grains" in p.stdout, "single grain: contact figures skipped")

emb = os.path.join(scratch, "embedded")
run(exe, ["-scene", "embedded", "-ts_max_steps", "20", "-monitor_interval", "10",
          "-output_interval", "10"], emb)
p, made = figures(emb, os.path.join(scratch, "fig_embedded"))
expect(p.returncode == 0 and made == {"grains", "mu", "energy"} and "Warning" not in p.stderr
       and "skipped density: the solid reaches the domain boundary" in p.stdout
       and "skipped strain: the end grains' barycentres coincide" in p.stdout,
       f"grain inside a grain: only grains, mu, energy; the rest skipped with reasons {p.stderr}")

# A run with moving grains: the velocity profile is drawn from its grains.csv.
moving = os.path.join(scratch, "tp_moving")
shutil.copytree(tp, moving)
shutil.copy(gpath, os.path.join(moving, "grains.csv"))
p, made = figures(moving, os.path.join(scratch, "fig_moving"))
expect(p.returncode == 0 and "velocity_profile" in made, "grains.csv present: velocity profile drawn")

for bad, needle in ((os.path.join(scratch, "nope"), "does not exist"),
                    (scratch, "no fields.xmf")):
    p, _ = figures(bad, os.path.join(scratch, "fig_bad"))
    line = p.stderr.strip()
    expect(p.returncode == 1 and needle in line and "\n" not in line, f"bad run dir: {line!r}")
# --- scene detection: the program's word first, else the options, else the grains ---
kp = runinfo.kind_from_positions
expect(kp([[0, 0, 0], [1, 0, 0]]) == "pair" and kp([[0, 0, 0]]) == "single"
       and kp([[0, 0, 0], [1, 0.05, 0], [2, 0, 0.05], [3, 0, 0]]) == "chain"
       and kp([[0, 0, 0], [1, 0, 0], [0.5, 0.8, 0]]) == "packing"
       and kp([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]) == "packing",
       "kind from positions: pair, single, chain (a row along x), packing (a cluster, a grid)")
expect(runinfo.scene_kind(tp) == "pair" and runinfo.scene_kind(ch) == "chain",
       "two_particle run: pair; chain run: chain (from grains.csv)")
said = os.path.join(scratch, "said")
shutil.copytree(ch, said)
with open(os.path.join(said, "run_info.json"), "w") as fh:
    fh.write('{"scene": "grid"}\n')
expect(runinfo.scene_kind(said) == "packing", "a run-info file's scene wins over the grains")
os.remove(os.path.join(said, "run_info.json"))
with open(os.path.join(ch, "timeseries.csv")) as fh:
    rows_ = fh.read().splitlines()
with open(os.path.join(said, "timeseries.csv"), "w") as fh:
    fh.write("\n".join([rows_[0] + ",scene"] + [r_ + ",block_chain" for r_ in rows_[1:]]) + "\n")
expect(runinfo.scene_kind(said) == "chain", "a scene column in timeseries.csv is read")
bare = os.path.join(scratch, "bare")
shutil.copytree(tp, bare)
os.remove(os.path.join(bare, "grains.csv")) if os.path.exists(os.path.join(bare, "grains.csv")) \
    else None
expect(runinfo.scene_kind(bare) == "pair", "no grains.csv: the first frame's grains tell")

# --- plot_run.py: what the paper shows, per scene ---
import plot_run  # noqa: E402

mdi = os.path.join(scratch, "chain_mdi")
run(exe, ["-scene", "chain", "-n_particles", "4", "-radius", "6", "-model", "mdi",
          "-ts_max_steps", "60", "-monitor_interval", "20", "-output_interval", "20"], mdi)
cloud = os.path.join(scratch, "four.cloud")
with open(cloud, "w") as fh:
    fh.write("# x,y,z,r\n0,0,0,6\n11,0,0,6\n5,9,0,5\n5,4,9,5\n")
pk = os.path.join(scratch, "packing")
run(exe, ["-scene", "packing", "-packing", cloud, "-radius", "6", "-ts_max_steps", "6",
          "-output_interval", "3"], pk)


def ydata(ax):
    return [np.asarray(ln.get_ydata(), float) for ln in ax.get_lines()]


def summary(run_dir):
    png = os.path.join(scratch, os.path.basename(run_dir) + "_summary.png")
    kind, ax = plot_run.summary(run_dir, png)
    expect(png_ok(png) and not [x for x in os.listdir(scratch) if x.endswith(".tmp.png")],
           f"{os.path.basename(run_dir)}: summary.png written, not blank")
    return kind, ax


kind, ax = summary(tp)
s_tp = Run(tp).series
expect(kind == "pair", f"two particles: scene {kind}")
expect(any(np.array_equal(y, s_tp["neck"]) for y in ydata(ax[1, 0])), "two particles: neck panel")
expect(any(np.array_equal(y, s_tp["strain"]) for y in ydata(ax[1, 1])),
       "two particles: strain panel")

kind, ax = summary(mdi)
s_mdi = Run(mdi).series
table = gr.read_grains(os.path.join(mdi, "grains.csv"))
last = table["time"] == table["time"].max()
order = np.argsort(table["x"][last])
x_last, v_last = table["x"][last][order], table["vx"][last][order]
xr = (x_last - x_last[0]) / (x_last[-1] - x_last[0])
line = ax[1, 1].get_lines()[0]
expect(kind == "chain", f"MDi chain of 4: scene {kind}")
expect(any(np.array_equal(y, s_mdi["strain"]) for y in ydata(ax[1, 0])),
       "chain: strain panel = the series' strain")
expect(np.allclose(line.get_xdata(), xr) and np.allclose(line.get_ydata(), v_last)
       and "X_r" in ax[1, 1].get_xlabel(),
       f"chain: v_x over X_r at the last time {np.round(v_last, 3)}")
expect(v_last[0] > 0 > v_last[-1] and np.all(np.diff(v_last) < 0),
       "chain: the grains move toward the centre, v_x falling along the chain")

kind, ax = summary(pk)
s_pk = Run(pk).series
f_last, _ = Run(pk).fields(-1)
labels = ms.label_map(f_last)
mid = labels[labels.shape[0] // 2]
img = np.ma.filled(ax[0, 1].get_images()[0].get_array(), 0)
expect(kind == "packing", f"4-sphere packing: scene {kind}")
expect(any(np.array_equal(y, s_pk["density"]) for y in ydata(ax[1, 0])),
       "packing: density panel = the series' density")
german = [ln for ln in ax[1, 1].get_lines() if "German" in ln.get_label()]
expect(german and np.allclose(german[0].get_ydata(), 2 + 11 * german[0].get_xdata() ** 2)
       and len(ax[1, 1].get_lines()) >= 2 and ax[1, 1].get_xlabel() == "density f",
       "packing: coordination over density beside German's 2 + 11 f²")
p, made = figures(pk, os.path.join(scratch, "fig_packing"))
expect(p.returncode == 0 and {"density", "coordination", "neck"} <= made
       and not made & {"strain", "velocity_profile"}
       and "skipped strain: a packing has no first and last grain" in p.stdout,
       f"figures.py on a packing: density, coordination, neck; no chain strain ({sorted(made)})")
expect(np.array_equal(img, mid) and len(np.unique(mid[mid > 0])) >= 2,
       f"packing: the mid-plane z slice of the label field ({len(np.unique(mid[mid > 0]))} "
       "grains in it)")
# --- plot_size_study.py: a run restarted (its clock starts again) on another rank count ---
import plot_size_study  # noqa: E402
expect(plot_size_study.total_wall([0, 10, 20, 30, 5, 15, 2, 4]) == 30 + 15 + 4,
       "size study: the wall time adds the segments of a restarted run")
expect(plot_size_study.total_wall([0, 1.5, 3.0]) == 3.0, "size study: one segment's wall is its last value")
log = os.path.join(scratch, "restarted.log")
with open(log, "w") as f:
    f.write("pfsinter: memory: about 834 MB estimated (244 B per cell, 9 doubles of state)\n"
            "pfsinter: restarted from x at step 1400\n"
            "pfsinter: memory: about 884 MB estimated for 2 ranks (244 B per cell)\n")
expect(plot_size_study.ranks_of(log) == "1, 2", f"size study: ranks of the segments {plot_size_study.ranks_of(log)}")
# Size dependence: two sizes of one model with known linear curves (Δρ = a t, strain = −b t),
# one run alone (no comparison), times up to the longer run's end: past the shorter run's end
# it has no values and there is no spread.
def fake(a, b, t_end, rho0=0.4, c=None):
    t = np.linspace(0, t_end, 21)
    s = {"time": t, "density": rho0 + a * t, "box_strain": -b * t}
    if c is not None:  # an interior strain −c t, sampled on its own (grains.csv) times
        ti = np.linspace(0, t_end, 11)
        s["interior"] = (ti, -c * ti, np.full(ti.size, 10))
    return s
sd = plot_size_study.size_dependence({(50, 8, "mdi"): fake(2.0, 1.0, 0.04, c=1.0),
                                      (100, 8, "mdi"): fake(3.0, 1.0, 0.02, 0.45, c=3.0),
                                      (50, 8, "do"): fake(1.0, 0.0, 0.04)}, times=4)
rows = sd.get((8, "mdi"), [])
expect(list(sd) == [(8, "mdi")] and len(rows) == 4 and abs(rows[1][0] - 0.02) < 1e-12
       and abs(rows[1][1][50][0] - 0.04) < 1e-12 and abs(rows[1][1][100][0] - 0.06) < 1e-12
       and abs(rows[1][2] - 0.4) < 1e-12 and rows[1][3] == 0.0 and abs(rows[0][0] - 0.01) < 1e-12,
       f"size study: density change 0.04 / 0.06 at t = 0.02 (the shorter run's end), spread 0.02 / 0.05 = 40 %, "
       f"equal strains spread 0 ({rows[1] if rows else None})")
expect(abs(rows[1][1][50][2] + 0.02) < 1e-12 and abs(rows[1][1][100][2] + 0.06) < 1e-12
       and abs(rows[1][4] - 1.0) < 1e-12,
       f"size study: interior strains -0.02 / -0.06 at t = 0.02, spread 0.04 / 0.04 = 100 % ({rows[1] if rows else None})")
expect(len(rows) == 4 and abs(rows[-1][0] - 0.04) < 1e-12 and rows[2][1][100] is None
       and abs(rows[-1][1][50][0] - 0.08) < 1e-12 and all(np.isnan(v) for v in rows[-1][2:]),
       f"size study: at t = 0.03, 0.04 the shorter run has no values, the longer its own, no spread "
       f"({rows[-1] if rows else None})")
sd = plot_size_study.size_dependence({(50, 8, "mdi"): fake(2.0, 1.0, 0.04, c=1.0),
                                      (100, 8, "mdi"): fake(3.0, 1.0, 0.02, 0.45)}, times=2)
expect(np.isnan(sd[(8, "mdi")][0][4]) and np.isnan(sd[(8, "mdi")][0][1][100][2]),
       "size study: a size without grains.csv has no interior strain, and no spread of it")
# A size short of the end (the 10 245 cut by a session's end): a second table up to the time
# every size reached, at the short run's grain-table times (not interpolated between them).
short_pair = {(50, 8, "mdi"): fake(2.0, 1.0, 0.04, c=1.0), (100, 8, "mdi"): fake(3.0, 1.0, 0.02, 0.45, c=3.0)}
ce = plot_size_study.size_dependence(short_pair, times=3, common=True)[(8, "mdi")]
expect([round(r[0], 12) for r in ce] == [0.016, 0.018, 0.02] and all(v is not None for r in ce for v in r[1].values())
       and abs(ce[-1][1][100][2] + 0.06) < 1e-12 and abs(ce[-1][4] - 1.0) < 1e-12,
       f"size study: up to the common time, at the short run's last grain-table times, every size there ({ce})")
ce = plot_size_study.size_dependence({k: {kk: vv for kk, vv in v.items() if kk != "interior"}
                                      for k, v in short_pair.items()}, times=2, common=True)[(8, "mdi")]
expect([round(r[0], 12) for r in ce] == [0.01, 0.02],
       f"size study: without grain tables the common table is at fractions of the common time ({ce})")
buf = io.StringIO()
with contextlib.redirect_stdout(buf):
    plot_size_study.print_size_dependence(short_pair)
expect("by packing size, up to t = 0.02 (the time every size reached)" in buf.getvalue()
       and "| 0.02 | +0.0400 / -2.00 % / -2.00 % | +0.0600 / -2.00 % / -6.00 % | 40 % | 0 % | 100 % |" in buf.getvalue(),
       f"size study: the common-time table printed when a size is short of the end ({buf.getvalue()[-600:]!r})")
buf = io.StringIO()
with contextlib.redirect_stdout(buf):
    plot_size_study.print_size_dependence({k: fake(2.0, 1.0, 0.04, c=1.0) for k in short_pair})
expect("every size reached" not in buf.getvalue(), "size study: no common-time table when every size got to the end")
buf = io.StringIO()
with contextlib.redirect_stdout(buf):
    plot_size_study.print_size_dependence({(50, 8, "mdi"): fake(2.0, 1.0, 0.04, c=1.0),
                                           (100, 8, "mdi"): fake(3.0, 1.0, 0.005, 0.45, c=3.0)})
expect("(100 grains: at none of these times)" in buf.getvalue() and "up to t = 0.005 (the time every size reached)" in buf.getvalue(),
       f"size study: a size short of the first time is said to be at none of them, not 'compared to t = 0' ({buf.getvalue()[-400:]!r})")
# Particle size: one packing size at two radii, the larger radius shrinking half as fast; the
# other model, at one radius only, is no comparison.
rd = plot_size_study.radius_dependence({(50, 8, "mdi"): fake(2.0, 2.0, 0.04), (50, 12, "mdi"): fake(1.0, 1.0, 0.03),
                                        (100, 8, "mdi"): fake(2.0, 2.0, 0.04), (50, 8, "do"): fake(1.0, 0.0, 0.04)},
                                       fractions=(0.1, 0.75, 1.0))
rows = rd.get((50, "mdi"), [])
expect(list(rd) == [(50, "mdi")] and len(rows) == 3 and abs(rows[0][0] - 0.004) < 1e-12
       and abs(rows[1][0] - 0.03) < 1e-12
       and list(rows[1][1]) == [8, 12] and abs(rows[1][1][8][1] + 0.06) < 1e-12
       and abs(rows[1][1][12][1] + 0.03) < 1e-12 and abs(rows[1][3] - 0.03 / 0.045) < 1e-12
       and abs(rows[-1][0] - 0.04) < 1e-12 and rows[-1][1][12] is None,
       f"size study: box strains -6 % / -3 % at R = 8 / 12 at t = 0.03 (R = 12's end), spread 0.03 / 0.045; "
       f"none for R = 12 at 0.04 ({rows[1] if rows else None})")
tg = [plot_size_study.time_to_gain([0, 1, 2], [0.5, 0.55, 0.65]),
      plot_size_study.time_to_gain([0, 1, 2], [0.5, 0.55, 0.59])]
expect(abs(tg[0] - 1.5) < 1e-12 and np.isnan(tg[1]),
       f"size study: the time a run gained 0.10 (between rows, linearly), nan if never {tg}")
# Three sizes: the two largest alone, and each successive pair's largest spread over the times.
at1 = {50: (0.1, -0.01, -0.02), 100: (0.2, -0.02, -0.02), 250: (0.2, -0.03, float("nan"))}
at2 = {50: (0.1, -0.01, -0.01), 100: (0.3, -0.02, -0.03), 250: (0.3, -0.02, float("nan"))}
lt = plot_size_study.largest_two(at1)
expect(lt[0] == 0 and abs(lt[1] - 0.4) < 1e-12 and np.isnan(lt[2]),
       f"size study: the spread of the two largest sizes alone {lt}")
sc = plot_size_study.successive([(0.1, at1), (0.2, at2)])
expect(list(sc) == [(50, 100), (100, 250)] and abs(sc[(50, 100)][0] - 1.0) < 1e-12
       and abs(sc[(50, 100)][2] - 1.0) < 1e-12 and abs(sc[(100, 250)][1] - 0.4) < 1e-12
       and np.isnan(sc[(100, 250)][2]) and sc[(50, 100)][3] == 0.2 and sc[(100, 250)][3] == 0.2,
       f"size study: successive sizes, the largest spread over the times {sc}")
# The largest size had not reached the second time: its pair compares the first time alone.
at2_short = {**at2, 250: None}
sc = plot_size_study.successive([(0.1, at1), (0.2, at2_short)])
lt = plot_size_study.largest_two(at2_short)
expect(abs(sc[(100, 250)][1] - 0.4) < 1e-12 and sc[(100, 250)][0] == 0 and sc[(100, 250)][3] == 0.1
       and sc[(50, 100)][3] == 0.2 and all(np.isnan(v) for v in lt),
       f"size study: a size short of a time is left out of its pairs there {sc} {lt}")
expect(plot_size_study.num2(float("nan")) == "–" and plot_size_study.num2(8.004) == "8.00",
       "size study: a coordination without inner grains is –, not nan")
expect(abs(plot_size_study.fixed_solid_change(0.5, -0.1) - 0.5 * (1 / 0.729 - 1)) < 1e-15
       and plot_size_study.fixed_solid_change(0.5, 0.0) == 0.0,
       "size study: the density change at fixed solid volume of a 10 % linear shrinkage, ρ0 (1/0.9³ − 1)")
# The end-time table: at the latest end of all runs; a run short of it has no values there
# (it used to cut every run's table to the shortest run's end).
te, er = plot_size_study.at_end_time({(50, 8, "mdi"): fake(2.0, 1.0, 0.04), (100, 8, "mdi"): fake(3.0, 1.0, 0.02, 0.45)})
expect(abs(te - 0.04) < 1e-15 and er[(100, 8, "mdi")] is None and abs(er[(50, 8, "mdi")][0] - 0.08) < 1e-12
       and abs(er[(50, 8, "mdi")][2] + 0.04) < 1e-12 and np.isnan(er[(50, 8, "mdi")][3]),
       f"size study: the end-time table at t = 0.04, the shorter run left out there ({te}, {er})")
sc = plot_size_study.successive([(0.1, {50: (0.1, -0.01, -0.01), 100: None})])
expect(np.isnan(sc[(50, 100)][3]) and all(np.isnan(v) for v in sc[(50, 100)][:3]),
       f"size study: a pair never both reached has no spreads and no last time {sc}")
# The script on a study directory: 50 grains at R = 8 and 12, 100 at R = 8 (MDi; box strain
# −b t) and shared DEM packings of 60 and 120 grains at R = 8: the radius table, the density
# change at fixed solid volume, the DEM packings labelled "(DEM)" and compared by size among
# themselves only, the figures.
study = os.path.join(scratch, "size_study")
for run, b in (("50_r8_mdi", 1.0), ("50_r12_mdi", 0.5), ("100_r8_mdi", 1.0), ("60s_r8_mdi", 2.0),
               ("120s_r8_mdi", 3.0)):
    os.makedirs(os.path.join(study, run), exist_ok=True)
    with open(os.path.join(study, run, "timeseries.csv"), "w") as f:
        f.write("step,time,density,box_strain,contacts,coordination,coord_grains,wall_seconds\n")
        for k, tk in enumerate(np.linspace(0, 0.1, 11)):
            f.write(f"{25 * k},{tk},{0.5 + tk},{-b * tk},{10 + k},{6 + 0.1 * k},3,{2.0 * k}\n")
p = subprocess.run([sys.executable, os.path.join(HERE, "..", "..", "python", "plot_size_study.py"), study,
                    os.path.join(study, "img"), "st"], capture_output=True, text=True)
fixed = 0.5 * ((1 - 0.1) ** -3 - 1)  # 50 grains R = 8 at t = 0.1: box strain −10 %
expect(p.returncode == 0 and "MDi, 50 grains, by particle radius" in p.stdout
       and f"| 50 | 8 | MDi | +0.1000 | {fixed:+.4f} | -10.00 % | – |" in p.stdout
       and "| 0.1 | +0.1000 / -10.00 % / – | +0.1000 / -5.00 % / – | 0 % | 67 % | – |" in p.stdout
       and "| 60 (DEM) | 8 | MDi | +0.1000 |" in p.stdout and "| -20.00 % | – |" in p.stdout
       and "MDi, R = 8, by packing size" in p.stdout and "| t | 50 grains | 100 grains | spread Δρ |" in p.stdout
       and "MDi, R = 8, shared DEM packings, by packing size" in p.stdout
       and "| 0.1 | +0.1000 / -20.00 % / – | +0.1000 / -30.00 % / – | 0 % | 40 % | – |" in p.stdout
       and "60s" not in p.stdout,
       f"size study script: the radius table, the fixed-solid change, the shared packing apart ({p.stdout[-900:]!r} {p.stderr[-300:]!r})")
expect(all(png_ok(os.path.join(study, "img", f"st_{k}.png")) for k in
           ("density", "density_change", "fixed_solid", "box_strain", "coordination", "radius")),
       "size study script: its figures, the radius one included")
# collect_study_run.py: a run's grain table (10 row times of 2 grains) thinned to every 4th
# time and the last, the series and log copied; a missing run is one line and writes nothing.
COLLECT = os.path.join(HERE, "..", "..", "python", "collect_study_run.py")
crun = os.path.join(study, "50_r8_mdi")
with open(os.path.join(crun, "grains.csv"), "w") as f:
    f.write("time,id,x\n" + "".join(f"{0.01 * k},{g},{k + g}\n" for k in range(10) for g in (0, 1)))
with open(crun + ".log", "w") as f:
    f.write("pfsinter: scene packing\n")
cdest = os.path.join(scratch, "collected")
p = subprocess.run([sys.executable, COLLECT, crun, cdest], capture_output=True, text=True)
with open(os.path.join(cdest, "50_r8_mdi", "grains.csv")) as f:
    kept = [line.split(",")[0] for line in f.read().splitlines()[1:]]
with open(os.path.join(cdest, "50_r8_mdi", "timeseries.csv")) as f, \
        open(os.path.join(crun, "timeseries.csv")) as g:
    same_series = f.read() == g.read()
expect(p.returncode == 0 and kept == ["0.0", "0.0", "0.04", "0.04", "0.08", "0.08", "0.09", "0.09"]
       and same_series and os.path.isfile(os.path.join(cdest, "50_r8_mdi.log")),
       f"collect_study_run: every 4th row time and the last, the series and log as they are ({kept} {p.stderr!r})")
p = subprocess.run([sys.executable, COLLECT, os.path.join(study, "nope"), os.path.join(scratch, "collect2")],
                   capture_output=True, text=True)
expect(p.returncode != 0 and len(p.stderr.strip().splitlines()) == 1 and "nope" in p.stderr
       and not os.path.exists(os.path.join(scratch, "collect2")),
       f"collect_study_run: a missing run is one line naming it, nothing written ({p.stderr!r})")
# A destination that cannot take the file (its grains.csv a folder): one line naming that
# target, not the hidden temporary the write went through, and no temporary left.
blocked = os.path.join(scratch, "collect3")
os.makedirs(os.path.join(blocked, "50_r8_mdi", "grains.csv"))
p = subprocess.run([sys.executable, COLLECT, crun, blocked], capture_output=True, text=True)
line = p.stderr.strip()
expect(p.returncode != 0 and "\n" not in line and "50_r8_mdi/grains.csv:" in line and ".tmp" not in line
       and os.listdir(os.path.join(blocked, "50_r8_mdi")) == ["grains.csv"],
       f"collect_study_run: an unusable target is one line naming it, no temporary left ({line!r})")
# --- plot_resolution_study.py: the table and the differences against the reference ---
res = os.path.join(scratch, "resolution")
t = np.linspace(0, 0.01, 11)
for name, d0, rate, box in (("50_r8_e4_s1_mdi", 0.40, 1.0, -1.0), ("50_r6_e3_s1_mdi", 0.41, 1.1, -1.2)):
    os.makedirs(os.path.join(res, name), exist_ok=True)
    with open(os.path.join(res, name, "timeseries.csv"), "w") as f:
        f.write("step,time,density,box_strain,wall_seconds\n")
        for k, tk in enumerate(t):
            f.write(f"{25 * k},{tk},{d0 + rate * tk},{box * tk},{2.0 * k}\n")
    with open(os.path.join(res, name + ".log"), "w") as f:
        f.write("pfsinter: scene packing, 3D grid 10 x 20 x 30, N_max 6\n")
p = subprocess.run([sys.executable, os.path.join(HERE, "..", "..", "python", "plot_resolution_study.py"), res,
                    os.path.join(scratch, "resolution_img")], capture_output=True, text=True)
expect(p.returncode == 0 and "| 6 | 3 | 2.00 | 0.1333 | 1 | 6000 | 250 | 0.0100 | 20 | 0.4100 → 0.4210 | +0.0110 |"
       in p.stdout, f"resolution study: the row of R = 6, eps = 3 ({p.stdout[:600]!r} {p.stderr[-300:]!r})")
expect("Δ density differs by at most +0.0010 (t = 0.0100), box strain by at most -0.20 % (t = 0.0100)"
       in p.stdout, "resolution study: the largest differences against the reference")
expect(png_ok(os.path.join(scratch, "resolution_img", "rve_resolution_box_strain.png")),
       "resolution study: the box strain figure")
# --- phase_count.py: the phases of runs of 8 cells along x with their face neighbours ---
import h5py  # noqa: E402
sys.path.insert(0, os.path.join(HERE, "..", "..", "python"))
from phase_count import run_phase_counts  # noqa: E402
frame = os.path.join(scratch, "runs.h5")
phi = np.zeros((3, 3, 16, 2))
grain = -np.ones((3, 3, 16, 2), dtype=np.int32)
phi[:, :, :8, 0], grain[:, :, :8, 0] = 1.0, 0   # grain 0 for x < 8, grain 1 beyond: every
phi[:, :, 8:, 0], grain[:, :, 8:, 0] = 1.0, 1   # run sees both across x = 7 | 8
phi[1, 1, 3, 0] = 0.6                           # one cell with vapour, in run 0 of row (1, 1)
with h5py.File(frame, "w") as f:
    f["phi"], f["grain"] = phi, grain
n = run_phase_counts(frame)
expect(len(n) == 18 and (n == 3).sum() == 5 and (n == 2).sum() == 13,
       f"phase_count: 18 runs of 2 phases, 5 of them (the vapour's run and its 4 face-neighbour "
       f"runs) with 3 ({sorted(n.tolist())})")
finish()
