#!/usr/bin/python3
"""The contact-system study (MODEL.md §5.4) over the packings of data/packings, with pfsinter-contacts.

Runs the tool, prints the markdown tables of docs/contacts.md and writes
docs/img/rrmse_sigma.png (RRMSE over σ) and docs/img/trend_quadratic.png (LSQR displacement
under a linear trend in ξ is quadratic in position).

usage: /usr/bin/python3 python/plot_contacts.py [TOOL] [PACKINGS_DIR] [--quick]
"""
import os
import re
import subprocess
import sys
import tempfile

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pfsinter.atomic import save_figure  # noqa: E402
from pfsinter import cli  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SIZES = [51, 102, 212, 316, 603, 1037, 3076, 6140, 10245]
SEEDS = [1, 2, 3]


def run(tool, *args):
    """One tool run: summary, partition lines and per-dimension records as dicts."""
    out = subprocess.run([tool, *map(str, args)], check=True, capture_output=True, text=True).stdout
    rec = {"dims": [], "partition": []}
    for line in out.splitlines():
        kv = dict(re.findall(r"(\w+)=(\S+)", line))
        if line.startswith("dim="):
            rec["dims"].append({k: float(v) for k, v in kv.items()})
        elif line.startswith("partition "):
            rec["partition"].append({k: int(v) for k, v in kv.items()})
        elif line.startswith("source="):
            rec.update(kv)
    return rec


def mean_rrmse(rec):
    return float(np.mean([d["rrmse"] for d in rec["dims"]]))


def table(tool, pdir):
    """RRMSE at σ = 0 and 1, iterations, timings, components; and the METIS numbers."""
    print("| grains | contacts | components | isolated | RRMSE σ=0 | RRMSE σ=1 (mean of 3 seeds) "
          "| LSQR its (σ=1, x/y/z) | LSQR s (3 dims) | linear s (3 dims) | ratio |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    parts = []
    for n in SIZES:
        f = f"{pdir}/{n}particles.cloud"
        r0 = run(tool, "-packing", f, "-xi_sigma", 0, "-partition_report", 8)
        r1 = [run(tool, "-packing", f, "-xi_sigma", 1, "-seed", s) for s in SEEDS]
        its = "/".join(str(int(d["lsqr_iterations"])) for d in r1[0]["dims"])
        ls = sum(d["lsqr_seconds"] for d in r1[0]["dims"])
        li = sum(d["linear_seconds"] for d in r1[0]["dims"])
        print(f"| {n} | {r0['contacts']} | {r0['components']} | {r0['isolated']} | "
              f"{100 * mean_rrmse(r0):.3f} % | {100 * np.mean([mean_rrmse(r) for r in r1]):.2f} % | "
              f"{its} | {ls:.4f} | {li:.6f} | {ls / li:.0f} |")
        parts.append((n, r0["partition"]))
    print("\n| grains | nnz(C) | parts | natural off-process | METIS off-process |")
    print("|---|---|---|---|---|")
    for n, pr in parts:
        for p in pr:
            print(f"| {n} | {p['nnz']} | {p['parts']} | {p['natural_offproc']} "
                  f"({100 * p['natural_offproc'] / p['nnz']:.1f} %) | {p['metis_offproc']} "
                  f"({100 * p['metis_offproc'] / p['nnz']:.1f} %) |")


def sigma_plot(tool, pdir, sizes, out):
    sig = np.linspace(0, 2, 11)
    fig, ax = plt.subplots(figsize=(6, 4))
    for n in sizes:
        f = f"{pdir}/{n}particles.cloud"
        y = [np.mean([mean_rrmse(run(tool, "-packing", f, "-xi_sigma", s, "-seed", k)) for k in SEEDS])
             for s in sig]
        ax.plot(sig, 100 * np.array(y), "o-", label=f"{n} grains")
    lat = [mean_rrmse(run(tool, "-lattice", "cubic", "-lattice_n", 12, "-xi_sigma", s)) for s in sig]
    ax.plot(sig, 100 * np.array(lat), "k^--", label="cubic lattice 12³")
    ax.set_xlabel("σ of ξ (mean ξ = 1)")
    ax.set_ylabel("RRMSE (LSQR vs linear fit) [%], mean of x, y, z")
    ax.set_title("Linear-fit error over the RHS spread")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save_figure(fig, out, dpi=120)


def trend_plot(tool, pdir, out):
    """ξ = 1 + 2 (x − x_m)/L: the LSQR u_x follows a parabola in x, the linear fit a line."""
    with tempfile.TemporaryDirectory() as tmp:
        csv = os.path.join(tmp, "trend.csv")
        run(tool, "-packing", f"{pdir}/3076particles.cloud", "-xi_sigma", 0, "-xi_trend", 2, "-output", csv)
        d = np.genfromtxt(csv, delimiter=",", names=True)
    x, u, ul = d["x"], d["u_lsqr_x"], d["u_lin_x"]
    c2 = np.polyfit(x, u, 2)
    c1 = np.polyfit(x, u, 1)
    r2 = lambda c: 1 - np.sum((u - np.polyval(c, x)) ** 2) / np.sum((u - u.mean()) ** 2)  # noqa: E731
    xs = np.linspace(x.min(), x.max(), 200)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(x, u, ".", ms=2, alpha=0.5, label="LSQR $u_x$ per grain")
    ax.plot(xs, np.polyval(c2, xs), "r-", label=f"quadratic fit, $R^2$ = {r2(c2):.4f}")
    ax.plot(xs, np.polyval(c1, xs), "g--", label=f"linear fit of LSQR, $R^2$ = {r2(c1):.4f}")
    ax.plot(x, ul, "k.", ms=1, label="linear-fit ansatz $u_x$")
    ax.set_xlabel("x [µm]")
    ax.set_ylabel("$u_x$ [µm]")
    ax.set_title("3076 grains, ξ = 1 + 2 (x − x_m)/L, σ = 0")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, out, dpi=120)
    print(f"\ntrend: quadratic R² = {r2(c2):.5f}, linear R² = {r2(c1):.5f}, curvature {c2[0]:.3e}")


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    tool = args[0] if args else os.path.join(ROOT, "build", "pfsinter-contacts")
    pdir = args[1] if len(args) > 1 else os.path.join(ROOT, "data", "packings")
    img = os.path.join(ROOT, "docs", "img")
    os.makedirs(img, exist_ok=True)
    quick = "--quick" in sys.argv
    if not quick:
        table(tool, pdir)
    trend_plot(tool, pdir, os.path.join(img, "trend_quadratic.png"))
    sigma_plot(tool, pdir, [212, 1037] if quick else [212, 1037, 3076, 10245],
               os.path.join(img, "rrmse_sigma.png"))


if __name__ == "__main__":
    cli.run("plot_contacts", main)
