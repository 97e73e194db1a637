#!/usr/bin/env python3
"""A size study (bench/size_study.sh, bench/rve_study.sh): density over time for each packing
size and velocity model, and the coordination number over density beside German's relation
N_c = 2 + 11 f².

usage: /usr/bin/python3 python/plot_size_study.py OUT_DIR [IMG_DIR [PREFIX]]
OUT_DIR holds runs named <n>_<model> or <n>_r<R>_<model> (n grains, R the radius in voxels;
model mdi, advmu or do); <n>s_... is a shared DEM packing (polydisperse, denser), labelled
"(DEM)": the DEM packings are compared by size among themselves, not with the generated
monodisperse bodies. Prints one markdown row per run: how far it got (steps, time), its
cells, ranks and wall time (summed over restarts), density at the start and the end, its
change, the time it had gained 0.10, the linear shrinkage of the density's bounding box (box_strain), the solid volume
∫h_S at the end over the start (density ratio times box volume ratio: with c = h_S + χμ conserved
it grows as μ falls, the vapour's χμ condensing), the interior strain
(from the run's grains.csv, where it has one: the grain centres 2 radii or more inside the
green body, pfsinter.grains.interior_strain, with their count), the interior density at the
start and the end (from the run's interior.csv, where python/interior_density.py wrote one), and
the label-field contacts
and coordination at the start and the end; then, at the earliest time every run reached, each
run's density change, box strain and interior strain (the sizes compared at one time); then,
per model and radius with two or more sizes, the three of each size at five times up to the
latest time any of its sizes reached ("–" for a run that had not reached a time), and their
spread (largest less smallest, over the mean's magnitude): the size dependence, with three or more sizes also the spread of the two largest
alone and a table of each successive pair's largest spread over the times both reached (does
the dependence shrink as the body grows?); then, per model and packing size run at two or more radii,
the same three of each radius (larger grains densify more slowly?). The common-time table also
gives the density change at fixed solid volume, ρ₀((1 + box strain)⁻³ − 1): the shrinkage alone,
without the vapour's condensation. Figures: IMG_DIR/PREFIX_density.png,
PREFIX_density_change.png, PREFIX_fixed_solid.png, PREFIX_box_strain.png, PREFIX_interior_strain.png,
PREFIX_coordination.png and, with two radii, PREFIX_radius.png (PREFIX default size_study).
"""
import glob
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pfsinter import read_series  # noqa: E402
from pfsinter.figures import save  # noqa: E402
from pfsinter.grains import interior_strain, read_grains  # noqa: E402
from pfsinter.measures import german_coordination  # noqa: E402

INTERIOR_MARGIN = 2.0  # radii: the outer particle layer is left out
GAIN = 0.10  # density gain of the end-time criterion (the run table says when)
LABEL = {"mdi": "MDi", "advmu": "ADV-μ", "do": "DO"}
STYLE = {"mdi": "-", "advmu": "--", "do": ":"}


def cells_of(log):
    """Grid cells from a run's log (its '3D grid nx x ny x nz' line), or None."""
    if not os.path.isfile(log):
        return None
    for line in open(log):
        m = re.search(r"3D grid (\d+) x (\d+) x (\d+)", line)
        if m:
            return int(m.group(1)) * int(m.group(2)) * int(m.group(3))
    return None


def ranks_of(log):
    """The rank counts of a run's segments (its start and each restart), from the log's
    'memory: ... estimated for N ranks' lines (no 'for N ranks': 1), e.g. '1' or '1, 2'."""
    if not os.path.isfile(log):
        return "?"
    seen = []
    for line in open(log):
        if line.startswith("pfsinter: memory: about"):
            m = re.search(r"estimated for (\d+) ranks", line)
            n = int(m.group(1)) if m else 1
            if n not in seen:
                seen.append(n)
    return ", ".join(map(str, seen)) or "?"


def total_wall(wall):
    """Wall seconds of the steps a run kept: each restart's series starts its clock from 0
    again (the rows after the checkpoint are rewritten), so the segments' last values add."""
    total, prev = 0.0, 0.0
    for v in wall:
        if v < prev:
            total += prev
        prev = v
    return total + prev


def shared(n):
    """Whether a run key's packing is a shared DEM packing (its n is then the string "<n>s")."""
    return isinstance(n, str)


def grains_label(n):
    """A packing's label: its grain count, "(DEM)" for a shared packing."""
    return f"{n[:-1]} (DEM)" if shared(n) else f"{n}"


def runs(out_dir):
    """{(n, R, model): series} for every run directory with a time series (R None: not named;
    n the string "<n>s" for a shared DEM packing, else the int grain count)."""
    found = {}
    for d in glob.glob(os.path.join(out_dir, "*_*")):
        m = re.fullmatch(r"(\d+)s?(?:_r(\d+))?_(mdi|advmu|do)", os.path.basename(d))
        path = os.path.join(d, "timeseries.csv")
        if m and os.path.isdir(d) and os.path.isfile(path):
            s = read_series(path)
            if s and len(s["time"]) > 0:
                s["cells"] = cells_of(d + ".log")
                s["ranks"] = ranks_of(d + ".log")
                g = os.path.join(d, "grains.csv")
                if os.path.isfile(g):
                    s["interior"] = interior_strain(read_grains(g), INTERIOR_MARGIN)
                dens = os.path.join(d, "interior.csv")
                if os.path.isfile(dens):
                    s["interior_density"] = read_series(dens)
                base = os.path.basename(d).split("_")[0]
                n = base if base.endswith("s") else int(base)
                found[(n, int(m.group(2)) if m.group(2) else None, m.group(3))] = s
    return dict(sorted(found.items(), key=lambda kv: (kv[0][1] or 0, int(str(kv[0][0]).rstrip("s")),
                                                      shared(kv[0][0]), kv[0][2])))


def interior_at(s, t):
    """A run's interior strain at time t (interpolated; nan without grains.csv)."""
    if "interior" not in s:
        return float("nan")
    ts, e, _ = s["interior"]
    return float(np.interp(t, ts, e))


def num2(v):
    """A value to two decimals, '–' where undefined (no grain inside the coordination margin)."""
    return "–" if not np.isfinite(v) else f"{v:.2f}"


def pct(v):
    return "–" if not np.isfinite(v) else f"{100 * v:+.2f} %"


def name(n, r, model):
    return f"{grains_label(n)} grains{f', R = {r}' if r else ''}, {LABEL[model]}"


def time_to_gain(time, density, gain=GAIN):
    """The first time the density has gained `gain` since t = 0 (linear between series rows;
    nan if it never does): the issue's end-time criterion, per run."""
    d = np.asarray(density, dtype=float) - density[0]
    k = np.nonzero(d >= gain)[0]
    if len(k) == 0:
        return float("nan")
    i = int(k[0])
    if i == 0:
        return float(time[0])
    return float(time[i - 1] + (gain - d[i - 1]) / (d[i] - d[i - 1]) * (time[i] - time[i - 1]))


def table(found):
    print("| grains | R | model | cells | steps | time reached | ranks | wall [s] | density t=0 | density end | "
          f"change | t at {GAIN:+.2f} | box strain end | solid volume end / t=0 | interior strain end (grains) | interior density t=0 → end | "
          "contacts t=0 → end | coordination t=0 → end (inner grains) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (n, r, model), s in found.items():
        d0, d1 = s["density"][0], s["density"][-1]
        cells = f"{s['cells']:.3g}" if s["cells"] else "?"
        wall = total_wall(s["wall_seconds"]) if "wall_seconds" in s else float("nan")
        solid = d1 / d0 * (1 + s["box_strain"][-1]) ** 3
        inner = f"{pct(s['interior'][1][-1])} ({int(s['interior'][2][-1])})" if "interior" in s else "–"
        di = s.get("interior_density")
        # the last frame is the run's end only when the run got there (a stopped run has none)
        ends = di is not None and len(di["time"]) > 1 and abs(di["time"][-1] - s["time"][-1]) < 1e-9
        tg = time_to_gain(s["time"], s["density"])
        gain_t = "–" if not np.isfinite(tg) else f"{tg:.3g}"
        idens = (f"{di['interior_density'][0]:.4f} → {di['interior_density'][-1]:.4f}" if ends
                 else f"{di['interior_density'][0]:.4f} → –" if di is not None else "–")
        print(f"| {grains_label(n)} | {r or '?'} | {LABEL[model]} | {cells} | {int(s['step'][-1])} | {s['time'][-1]:.4g} | "
              f"{s['ranks']} | {wall:.0f} | {d0:.4f} | {d1:.4f} | {d1 - d0:+.4f} | {gain_t} | {100 * s['box_strain'][-1]:+.2f} % | "
              f"{solid:.4f} | {inner} | {idens} | "
              f"{int(s['contacts'][0])} → "
              f"{int(s['contacts'][-1])} | {num2(s['coordination'][0])} → {num2(s['coordination'][-1])} "
              f"({int(s['coord_grains'][-1])}) |")


def fixed_solid_change(rho0, box_strain):
    """The density change of a body whose solid volume stays at its start while its bounding box
    shrinks by box_strain: ρ₀((1 + ε)⁻³ − 1), the dilatometer's density (no condensation)."""
    return rho0 * ((1.0 + np.asarray(box_strain, dtype=float)) ** -3 - 1.0)


def at_end_time(found):
    """The study's end time (the latest a run reached) and, per run, its density change, the
    change at fixed solid volume, box strain and interior strain there; None for a run that had
    not got there (still going or cut short: the main table says how far it got)."""
    te = max(s["time"][-1] for s in found.values())
    rows = {}
    for key, s in found.items():
        if not reached(s, te):
            rows[key] = None
            continue
        d = np.interp(te, s["time"], s["density"]) - s["density"][0]
        e = np.interp(te, s["time"], s["box_strain"])
        rows[key] = (d, fixed_solid_change(s["density"][0], e), e, interior_at(s, te))
    return te, rows


def print_end_time(found):
    te, rows = at_end_time(found)
    short = [k for k, v in rows.items() if v is None]
    print(f"\nAt t = {te:.4g}, the end time" + (" (– : the run had not got there; the table above says how far it got)"
                                              if short else ", which every run reached") + ":\n")
    print("| grains | R | model | density change | at fixed solid volume | box strain | interior strain |")
    print("|---|---|---|---|---|---|---|")
    for (n, r, model), v in rows.items():
        cells = ["–"] * 4 if v is None else [f"{v[0]:+.4f}", f"{v[1]:+.4f}", f"{100 * v[2]:+.2f} %", pct(v[3])]
        print(f"| {grains_label(n)} | {r or '?'} | {LABEL[model]} | " + " | ".join(cells) + " |")


def spread(values):
    """(max − min) / |mean| of a list: how far the sizes disagree (nan for a zero mean)."""
    v = np.asarray(values, dtype=float)
    m = abs(float(np.mean(v)))
    return float(np.max(v) - np.min(v)) / m if m > 0 else float("nan")


def reached(s, t):
    """Whether a run's series got to time t (its last row, to round-off)."""
    return s["time"][-1] >= t * (1 - 1e-9)


def dependence(found, group, fractions, common=False):
    """Runs grouped by group(n, R, model) -> (key, member) or None (in no group): per key with two or more members,
    the density change, box strain and interior strain (nan without grains.csv) of every member
    at the given fractions of the latest time any of them reached (common: of the earliest, the
    time every member reached, or the last as many times of that run's grain table; None for a member that had
    not reached that time: a run still going or cut short), and their spread (nan unless every
    member reached the time). Returns {key: [(t, {member: (density change, box strain,
    interior strain) or None}, spread Δρ, spread box strain, spread interior strain)]}."""
    groups = {}
    for (n, r, model), s in found.items():
        g = group(n, r, model)
        if g is None:
            continue
        key, member = g
        groups.setdefault(key, {})[member] = s
    out = {}
    for key, members in groups.items():
        if len(members) < 2:
            continue
        t_end = (min if common else max)(s["time"][-1] for s in members.values())
        times = t_end * np.asarray(fractions, dtype=float)
        if common:  # the shortest run's grain-table times: the interior strains there are not interpolated
            short = min(members.values(), key=lambda s: s["time"][-1])
            if "interior" in short:
                ti = np.asarray(short["interior"][0], dtype=float)
                times = ti[ti > 0][-len(fractions):] if (ti > 0).any() else times
        rows = []
        for t in times:
            at = {m: (float(np.interp(t, s["time"], s["density"]) - s["density"][0]),
                      float(np.interp(t, s["time"], s["box_strain"])), interior_at(s, t)) if reached(s, t) else None
                  for m, s in sorted(members.items())}
            full = all(v is not None for v in at.values())
            rows.append((float(t), at, *(spread([v[k] for v in at.values()]) if full else float("nan")
                                          for k in range(3))))
        out[key] = rows
    return out


def size_dependence(found, times=5, common=False):
    """Per (radius, model) with two or more packing sizes: {(R, model): rows by size n} at
    `times` times evenly up to the latest end (common: up to the time every size reached). The shared DEM packings are a family of their own,
    {(R, model, "DEM"): rows by grain count}: not more sizes of the generated bodies (another
    packing fraction and size distribution)."""
    return dependence(found, lambda n, r, model: ((r, model, "DEM"), int(n[:-1])) if shared(n) else ((r, model), n),
                      np.arange(1, times + 1) / times, common)


def radius_dependence(found, fractions=(0.05, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0)):
    """Per (packing size, model) run at two or more radii: {(n, model): rows by radius R}, at
    these fractions of the latest end (the early ones: larger grains start slower)."""
    return dependence(found, lambda n, r, model: ((n, model), r or 0), fractions)


def pair_spread(at, a, b):
    """The spread of members a and b's (density change, box strain, interior strain); nan
    where either had not reached the time."""
    if at[a] is None or at[b] is None:
        return (float("nan"),) * 3
    return tuple(spread([at[a][k], at[b][k]]) for k in range(3))


def largest_two(at):
    """The spread of the two largest members: does the curve stop changing from the second
    largest size to the largest?"""
    a, b = sorted(at)[-2:]
    return pair_spread(at, a, b)


def successive(rows):
    """Per pair of successive members (a, b): the largest spread of the two over the rows'
    times both reached, for the density change, box strain and interior strain (nan-free
    maxima; nan where undefined at every time), and the last of those times (nan if none).
    How the size dependence shrinks as the body grows."""
    members = sorted(rows[0][1])
    out = {}
    for a, b in zip(members, members[1:]):
        per = np.array([pair_spread(at, a, b) for _, at, *_ in rows], dtype=float)
        both = [t for t, at, *_ in rows if at[a] is not None and at[b] is not None]
        out[(a, b)] = tuple(float(np.nanmax(c)) if np.isfinite(c).any() else float("nan") for c in per.T) + (
            both[-1] if both else float("nan"),)
    return out


def print_dependence(title, column, rows):
    members = list(rows[0][1])
    three = len(members) >= 3  # then also the two largest members alone
    print(f"\n{title}: density change / box strain / interior strain, and the spread "
          "((max − min) / |mean|)" + (f", of all and of the two largest ({column(members[-2])}, "
                                      f"{column(members[-1])})" if three else "") + ":\n")
    print("| t | " + " | ".join(column(m) for m in members) + " | spread Δρ | spread box | spread interior |"
          + (" two largest: Δρ / box / interior |" if three else ""))
    print("|---|" + "---|" * (len(members) + 3 + three))
    for t, at, sd, se, si in rows:
        top = (" " + " / ".join(whole_pct(v) for v in largest_two(at)) + " |") if three else ""
        print(f"| {t:.4g} | " + " | ".join("–" if v is None else f"{v[0]:+.4f} / {100 * v[1]:+.2f} % / {pct(v[2])}"
                                           for v in at.values())
              + " | " + " | ".join(whole_pct(v) for v in (sd, se, si)) + " |" + top)
    short = [m for m in members if rows[-1][1][m] is None]
    if short:
        last = {m: max((t for t, at, *_ in rows if at[m] is not None), default=0.0) for m in short}
        print("\n– in a column: that run had not reached the time (" +
              "; ".join(f"{column(m)}: compared to t = {last[m]:.4g}" if last[m] > 0 else
                        f"{column(m)}: at none of these times" for m in short) +
              "); the spreads that need it are – from there.")
    if three:
        print(f"\n{title}, successive sizes: the largest spread of the two over the times both reached\n")
        print("| sizes | Δρ | box strain | interior strain | to t |")
        print("|---|---|---|---|---|")
        for (a, b), v in successive(rows).items():
            to_t = f"{v[3]:.4g}" if np.isfinite(v[3]) else "–"
            print(f"| {column(a)} / {column(b)} | " + " | ".join(whole_pct(x) for x in v[:3]) + f" | {to_t} |")


def whole_pct(v):
    """A spread as a whole percentage ('–' where undefined)."""
    return "–" if not np.isfinite(v) else f"{100 * v:.0f} %"


def print_size_dependence(found):
    early = size_dependence(found, common=True)
    for key, rows in size_dependence(found).items():
        r, model, *dem = key
        title = f"{LABEL[model]}, R = {r or '?'}, {'shared DEM packings, ' if dem else ''}by packing size"
        print_dependence(title, lambda n: f"{n} grains", rows)
        if any(v is None for v in rows[-1][1].values()):  # a size short of the end: compare where all got
            print_dependence(f"{title}, up to t = {early[key][-1][0]:.4g} (the time every size reached)",
                             lambda n: f"{n} grains", early[key])
    for (n, model), rows in radius_dependence(found).items():
        print_dependence(f"{LABEL[model]}, {grains_label(n)} grains, by particle radius", lambda r: f"R = {r}", rows)


def finish(fig, ax, xlabel, ylabel, path):
    """Labels, legend, and the figure written atomically (pfsinter.figures.save)."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8)
    save(fig, path)


def plot(found, img_dir, prefix):
    os.makedirs(img_dir, exist_ok=True)
    colours = {}
    fig, ax = plt.subplots(figsize=(6, 4))
    for (n, r, model), s in found.items():
        c = colours.setdefault((n, r), f"C{len(colours)}")
        ax.plot(s["time"], s["density"], STYLE[model], color=c, label=name(n, r, model))
    finish(fig, ax, "time [t0]", "density (solid volume / bounding box)",
           os.path.join(img_dir, f"{prefix}_density.png"))
    fig, ax = plt.subplots(figsize=(6, 4))
    for (n, r, model), s in found.items():
        ax.plot(s["time"], s["density"] - s["density"][0], STYLE[model], color=colours[(n, r)],
                label=name(n, r, model))
    finish(fig, ax, "time [t0]", "density change since t = 0",
           os.path.join(img_dir, f"{prefix}_density_change.png"))
    fig, ax = plt.subplots(figsize=(6, 4))
    for (n, r, model), s in found.items():
        ax.plot(s["time"], fixed_solid_change(s["density"][0], s["box_strain"]), STYLE[model],
                color=colours[(n, r)], label=name(n, r, model))
    finish(fig, ax, "time [t0]", "Δ density at fixed solid volume",
           os.path.join(img_dir, f"{prefix}_fixed_solid.png"))
    fig, ax = plt.subplots(figsize=(6, 4))
    for (n, r, model), s in found.items():
        ax.plot(s["time"], 100 * s["box_strain"], STYLE[model], color=colours[(n, r)], label=name(n, r, model))
    finish(fig, ax, "time [t0]", "bounding-box strain (V/V0)^(1/3) - 1 [%]",
           os.path.join(img_dir, f"{prefix}_box_strain.png"))
    fig, ax = plt.subplots(figsize=(6, 4))
    for (n, r, model), s in found.items():
        if "interior" in s:
            ts, e, _ = s["interior"]
            ax.plot(ts, 100 * e, STYLE[model], color=colours[(n, r)], label=name(n, r, model))
    finish(fig, ax, "time [t0]", f"interior strain (centres ≥ {INTERIOR_MARGIN:g} radii inside) [%]",
           os.path.join(img_dir, f"{prefix}_interior_strain.png"))
    fig, ax = plt.subplots(figsize=(6, 4))
    dens = []
    for (n, r, model), s in found.items():
        ok = np.isfinite(s["coordination"])
        ax.plot(s["density"][ok], s["coordination"][ok], STYLE[model], marker=".", color=colours[(n, r)],
                label=name(n, r, model))
        dens += list(s["density"])
    if dens:
        f = np.linspace(min(dens) - 0.02, max(max(dens) + 0.02, 0.7), 50)
        ax.plot(f, german_coordination(f), ":", color="k", label="German: 2 + 11 f²")
    finish(fig, ax, "density f", "coordination number", os.path.join(img_dir, f"{prefix}_coordination.png"))
    radii = {(n, model) for n, model in radius_dependence(found)}
    if radii:  # the packing sizes run at two or more radii: box strain and density change
        fig, ax = plt.subplots(1, 2, figsize=(11, 4))
        for (n, r, model), s in found.items():
            if (n, model) in radii:
                ax[0].plot(s["time"], 100 * s["box_strain"], STYLE[model], color=colours[(n, r)],
                           label=name(n, r, model))
                ax[1].plot(s["time"], s["density"] - s["density"][0], STYLE[model], color=colours[(n, r)],
                           label=name(n, r, model))
        ax[1].set_xlabel("time [t0]")
        ax[1].set_ylabel("density change since t = 0")
        finish(fig, ax[0], "time [t0]", "bounding-box strain [%]", os.path.join(img_dir, f"{prefix}_radius.png"))


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    out_dir = sys.argv[1]
    img_dir = sys.argv[2] if len(sys.argv) > 2 else out_dir
    prefix = sys.argv[3] if len(sys.argv) > 3 else "size_study"
    found = runs(out_dir)
    if not found:
        sys.exit(f"plot_size_study: no runs <n>[_r<R>]_<model>/timeseries.csv in {out_dir}")
    table(found)
    print_end_time(found)
    print_size_dependence(found)
    plot(found, img_dir, prefix)
    print(f"figures: {img_dir}/{prefix}_density.png, {img_dir}/{prefix}_density_change.png, "
          f"{img_dir}/{prefix}_fixed_solid.png, "
          f"{img_dir}/{prefix}_box_strain.png, {img_dir}/{prefix}_interior_strain.png, "
          f"{img_dir}/{prefix}_coordination.png"
          + (f", {img_dir}/{prefix}_radius.png" if radius_dependence(found) else ""))


if __name__ == "__main__":
    main()
