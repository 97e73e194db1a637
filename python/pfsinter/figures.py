"""Every figure a run supports (PNG): microstructure, μ, energy, neck, strain, density,
coordination vs density, velocity profile. Each figure function either draws into a
Figure or raises Skip with the reason the run does not support it."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import ndimage  # noqa: E402

from . import grains as gr  # noqa: E402
from .atomic import save_figure  # noqa: E402
from . import measures as ms  # noqa: E402
from .reader import Run  # noqa: E402
from .runinfo import scene_kind  # noqa: E402


class Skip(Exception):
    """The run lacks what a figure needs; the message says what."""


class RunData:
    """A run with its cell size and a bounded set of frames, fields read once each."""

    def __init__(self, run_dir, max_frames=40):
        self.dir = run_dir
        self.run = Run(run_dir)
        self.dx = ms.grid_spacing(run_dir)
        n = len(self.run.frames)
        self.frame_ids = sorted(set(np.linspace(0, n - 1, min(n, max_frames)).round().astype(int)))
        self._cache = {}
        gpath = os.path.join(run_dir, "grains.csv")
        self.grains = gr.read_grains(gpath) if os.path.exists(gpath) else None
        self.kind = scene_kind(run_dir, self.grains)

    def fields(self, i):
        if i not in self._cache:
            self._cache[i] = self.run.fields(i)
        return self._cache[i]

    def frames(self):
        return [self.fields(i) for i in self.frame_ids]

    def n_grains(self):
        labels = ms.label_map(self.fields(0)[0])
        return int(np.unique(labels[labels > 0]).size)


def _plane(a):
    return a[a.shape[0] // 2] if a.ndim == 3 else a


def _outline(ax, f, colour):
    """The free surface (φ_V = 0.5), where there is one."""
    pv = _plane(f["phi_vapour"])
    if pv.min() < 0.5 < pv.max():
        ax.contour(pv, levels=[0.5], colors=colour, linewidths=0.7)


def fig_grains(d):
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5))
    for ax, i in zip(axes, (0, -1)):
        f, t = d.fields(i)
        labels = ms.label_map(f)
        # Show every solid cell (1 − φ_V ≥ 0.5) in the colour of its nearest grain label.
        _, idx = ndimage.distance_transform_edt(labels == 0, return_indices=True)
        labels = np.where(f["phi_vapour"] <= 0.5, labels[tuple(idx)], 0)
        ax.imshow(_plane(labels), origin="lower", cmap="tab20", interpolation="nearest")
        _outline(ax, f, "k")
        ax.set_title(f"grains at t = {t:.4g}" + (" (mid-plane z)" if labels.ndim == 3 else ""))
        ax.set_xticks([])
        ax.set_yticks([])
    return fig


def fig_mu(d):
    f, t = d.fields(-1)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    im = ax.imshow(_plane(f["mu"]), origin="lower", cmap="magma")
    _outline(ax, f, "w")
    fig.colorbar(im, ax=ax, label="μ")
    ax.set_title(f"chemical potential at t = {t:.4g}")
    return fig


def fig_energy(d):
    s = d.run.series
    if s is None or len(s.get("time", [])) < 2:
        raise Skip("timeseries.csv missing or with fewer than two rows")
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    ax.plot(s["time"], s["free_energy"], "o-", ms=3)
    ax.set_xlabel("time")
    ax.set_ylabel("free energy")
    ax2 = ax.twinx()
    ax2.plot(s["time"], s["mass_drift"], "r.", ms=3)
    ax2.set_ylabel("relative drift of ∫c dV", color="r")
    return fig


def _need_contacts(d):
    if d.n_grains() < 2:
        raise Skip("fewer than two grains: no contact")


def fig_neck(d):
    _need_contacts(d)
    fr = d.frames()
    necks = [ms.neck_size(f, d.dx) for f, _ in fr]
    if not np.isfinite(necks).any():
        raise Skip("no contact with a neck (grains inside one another)")
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    ax.plot([t for _, t in fr], necks, "o-", ms=3,
            label="fields: 0.5 contour at the GB (mean over contacts)")
    s = d.run.series
    if s is not None and "neck" in s and np.isfinite(s["neck"]).any():
        ax.plot(s["time"], s["neck"], ".", ms=3, label="timeseries: ∫solid over the GB plane")
    ax.set_xlabel("time")
    ax.set_ylabel("neck radius")
    ax.legend()
    return fig


def _need_row(d, what):
    if d.kind == "packing":
        raise Skip(f"a packing has no first and last grain along a line: no {what} "
                   "(see density)")


def fig_strain(d):
    _need_contacts(d)
    _need_row(d, "strain of the first-last grain distance")
    if ms.end_distance(d.fields(0)[0], d.dx) < d.dx:
        raise Skip("the end grains' barycentres coincide (a grain inside another): no length")
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    t, e = ms.strain_frames(d.run, d.dx, d.frame_ids)
    ax.plot(t, 100 * e, "o-", ms=3, label="fields: barycentres of the end grains")
    es = ms.strain_series(d.run.series)
    if es is not None:
        ax.plot(d.run.series["time"], 100 * es, ".", ms=3, label="timeseries")
    if d.grains is not None:
        tg, eg = gr.end_strain(d.grains)
        ax.plot(tg, 100 * eg, "s", ms=3, mfc="none", label="grains.csv")
    ax.set_xlabel("time")
    ax.set_ylabel("strain e = (L − L0)/L0 [%]")
    ax.legend()
    return fig


def _need_free_solid(d):
    f, _ = d.fields(0)
    hs = ms.solid_weight(f)
    edge = max(float(np.take(hs, i, axis=a).max()) for a in range(hs.ndim) for i in (0, -1))
    if edge >= 0.5:
        raise Skip("the solid reaches the domain boundary: no bounding box")


def fig_density(d):
    _need_free_solid(d)
    fr = d.frames()
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    ax.plot([t for _, t in fr], [ms.density(f, d.dx) for f, _ in fr], "o-", ms=3)
    ax.set_xlabel("time")
    ax.set_ylabel("density ∫h_S dV / bounding box")
    return fig


def fig_coordination(d):
    _need_free_solid(d)
    if d.n_grains() < 3:
        raise Skip(f"{d.n_grains()} grain(s): coordination vs density needs three or more")
    fr = d.frames()
    rho = np.array([ms.density(f, d.dx) for f, _ in fr])
    nc = np.array([ms.coordination(f, d.dx)[0] for f, _ in fr])
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    ax.plot(rho, nc, "o-", ms=3, label="run (all grains)")
    rr = np.linspace(min(rho.min(), 0.5), 1.0, 50)
    ax.plot(rr, ms.german_coordination(rr), "k--", label="German: 2 + 11 f²")
    ax.set_xlabel("density f")
    ax.set_ylabel("coordination number")
    ax.legend()
    return fig


def fig_velocity_profile(d):
    _need_row(d, "velocity profile over X_r")
    if d.grains is None:
        raise Skip("no grains.csv in the run")
    ts = gr.times(d.grains)
    n = max(int((d.grains["time"] == t).sum()) for t in ts) if ts.size else 0
    if n < 2:
        raise Skip(f"grains.csv holds {n} grain(s): a profile needs two or more")
    _, first = gr.at_time(d.grains, ts[0])
    if first["x"][-1] - first["x"][0] < d.dx:
        raise Skip("the grains share one x position (a grain inside another): no X_r")
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for t in ts[np.unique(np.linspace(0, ts.size - 1, min(4, ts.size)).round().astype(int))]:
        tt, xr, v = gr.velocity_profile(d.grains, t)
        ax.plot(xr, v, "o-", ms=3, label=f"t = {tt:.4g}")
    ax.set_xlabel("X_r = (x − x_first)/(x_last − x_first)")
    ax.set_ylabel("grain velocity v_x")
    if not np.any(d.grains["vx"]):
        ax.set_title("all grain velocities are zero (no grain motion in this run)")
    ax.legend()
    return fig


FIGURES = [("grains", fig_grains), ("mu", fig_mu), ("energy", fig_energy), ("neck", fig_neck),
           ("strain", fig_strain), ("density", fig_density),
           ("coordination", fig_coordination), ("velocity_profile", fig_velocity_profile)]


def save(fig, path):
    fig.tight_layout()
    save_figure(fig, path, dpi=90)
    plt.close(fig)


def make_all(run_dir, out_dir, max_frames=40, log=print):
    """Draws every figure the run supports into out_dir; returns (made, skipped) where made
    is a list of paths and skipped a list of (name, reason)."""
    d = RunData(run_dir, max_frames)
    os.makedirs(out_dir, exist_ok=True)
    made, skipped = [], []
    for name, fn in FIGURES:
        try:
            fig = fn(d)
        except Skip as e:
            plt.close("all")
            skipped.append((name, str(e)))
            log(f"figures: skipped {name}: {e}")
            continue
        path = os.path.join(out_dir, f"{name}.png")
        save(fig, path)
        made.append(path)
        log(f"figures: {path}")
    return made, skipped
