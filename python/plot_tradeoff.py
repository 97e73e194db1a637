#!/usr/bin/python3
"""Table and Pareto plot of a bench/tradeoff run (issue 5).

    python/plot_tradeoff.py OUTDIR     (reads OUTDIR/runs.csv and OUTDIR/<scene>/<config>/)

For every configuration: the strain and the neck size at the end time, their relative
errors against the scene's reference (explicit, half the stable step, LSQR every step), and
the wall-time speed-up against the default explicit run measured in the same study.
Two particles: the neck of timeseries.csv (the solid cross-section on the bisector). The
chain: the solid cross-section through the middle contact (between grains 7 and 8), from the
final fields. Writes OUTDIR/tradeoff.md and OUTDIR/tradeoff.png and names the fastest
configuration whose strain error is below 1 %."""
import csv
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__))))
from pfsinter import Run  # noqa: E402
from pfsinter.atomic import save_figure, write_text  # noqa: E402
from pfsinter import cli  # noqa: E402


def middle_neck(directory, dx):
    """Half the solid cross-section through the middle contact of a chain (final fields)."""
    with open(os.path.join(directory, "grains.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    t = max(float(r["time"]) for r in rows)
    xs = sorted(float(r["x"]) for r in rows if float(r["time"]) == t)
    n = len(xs)
    X = 0.5 * (xs[n // 2 - 1] + xs[n // 2])
    fields, _ = Run(directory).fields()
    solid = 1.0 - fields["phi_vapour"]
    if solid.ndim == 3:
        solid = solid[0]
    i = X / dx - 0.5                       # cell-centre index, linear between two columns
    i0 = int(np.floor(i))
    w = i - i0
    col = (1 - w) * solid[:, i0] + w * solid[:, i0 + 1]
    return 0.5 * float(col.sum()) * dx


def main(out):
    with open(os.path.join(out, "runs.csv"), newline="") as f:
        runs = list(csv.DictReader(f))
    rows = []
    for r in runs:
        d = os.path.join(out, r["scene"], r["config"])
        ok = r["exit"] == "0" and os.path.exists(os.path.join(d, "timeseries.csv"))
        strain = neck = np.nan
        if ok:
            run = Run(d)
            strain = float(run.series["strain"][-1])
            dx = 0.2 if r["config"] == "radius_8" else 0.1
            neck = float(run.series["neck"][-1]) if r["scene"] == "two_particle" else middle_neck(d, dx)
        rows.append(dict(scene=r["scene"], config=r["config"], wall=float(r["wall_s"]), cpu=float(r["cpu_s"]),
                         steps=int(r["steps"]), ok=ok, strain=strain, neck=neck, exit=r["exit"]))
    table = ["| scene | configuration | steps | wall [s] | cpu [s] | speed-up (wall) | speed-up (cpu) | strain | strain error | neck | neck error |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    best = {}
    for scene in dict.fromkeys(r["scene"] for r in rows):
        ref = next(r for r in rows if r["scene"] == scene and r["config"] == "reference")
        base = next(r for r in rows if r["scene"] == scene and r["config"] == "explicit")
        for r in rows:
            if r["scene"] != scene:
                continue
            r["speedup"] = base["wall"] / r["wall"] if r["ok"] else np.nan
            r["speedup_cpu"] = base["cpu"] / r["cpu"] if r["ok"] else np.nan
            r["e_strain"] = abs(r["strain"] / ref["strain"] - 1) if r["ok"] else np.nan
            r["e_neck"] = abs(r["neck"] / ref["neck"] - 1) if r["ok"] else np.nan
            status = "" if r["ok"] else f" (stopped, exit {r['exit']})"
            table.append(f"| {scene} | {r['config']}{status} | {r['steps']} | {r['wall']:.2f} | {r['cpu']:.2f} | "
                         f"{r['speedup']:.2f} | {r['speedup_cpu']:.2f} | "
                         f"{r['strain']:+.5f} | {100 * r['e_strain']:.2f} % | {r['neck']:.4f} | {100 * r['e_neck']:.2f} % |")
            if r["config"] != "reference" and r["ok"] and r["e_strain"] < 0.01:
                if scene not in best or r["speedup"] > best[scene]["speedup"]:
                    best[scene] = r
    lines = ["# Trade-off study (bench/tradeoff)", "", *table, ""]
    for scene in dict.fromkeys(r["scene"] for r in rows):
        b = best.get(scene)
        lines.append(f"- {scene}: fastest configuration with strain error < 1 %: "
                     + (f"**{b['config']}** (speed-up {b['speedup']:.2f}, strain error {100 * b['e_strain']:.2f} %)"
                        if b else "none"))
    write_text(os.path.join(out, "tradeoff.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    fig, axes = plt.subplots(1, len(scenes), figsize=(6 * len(scenes), 4.5), squeeze=False)
    for ax, scene in zip(axes[0], scenes):
        pts = [r for r in rows if r["scene"] == scene and r["ok"] and r["config"] != "reference"]
        for r in pts:
            ax.scatter(r["speedup"], max(r["e_strain"], 1e-5), color="C0")
            ax.annotate(r["config"], (r["speedup"], max(r["e_strain"], 1e-5)), fontsize=8,
                        xytext=(4, 4), textcoords="offset points")
        # Pareto front: no other point is both faster and more accurate.
        front = sorted([r for r in pts if not any(q["speedup"] > r["speedup"] and q["e_strain"] < r["e_strain"]
                                                   for q in pts)], key=lambda r: r["speedup"])
        ax.plot([r["speedup"] for r in front], [max(r["e_strain"], 1e-5) for r in front], "C1--", label="Pareto front")
        ax.axhline(0.01, color="grey", lw=0.8, ls=":", label="1 % strain error")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall-time speed-up vs explicit at the stable step")
        ax.set_ylabel("relative strain error at the end time")
        ax.set_title(scene)
        ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, os.path.join(out, "tradeoff.png"), dpi=120)


if __name__ == "__main__":
    cli.run("plot_tradeoff", main, sys.argv[1] if len(sys.argv) > 1 else "out/tradeoff")
