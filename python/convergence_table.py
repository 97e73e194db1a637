#!/usr/bin/env python3
"""Markdown tables of the end strain of convergence runs and the observed order.

usage: /usr/bin/python3 python/convergence_table.py dt OUT SERIES...
       (runs OUT/<series>_f<dt_factor>: columns dt_factor 1, 0.5, 0.25, 0.125)
       Extrapolated: Richardson from the finest two levels with the order of the finest three.
       /usr/bin/python3 python/convergence_table.py resolution OUT SERIES...
       (runs OUT/<series>_R<radius>: columns R = 10, 20, 40 voxels)
A run that did not finish shows the first words of its error line."""
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pfsinter import read_series  # noqa: E402
from pfsinter import cli  # noqa: E402


def end_strain(run):
    done = os.path.join(run, "done")
    if not os.path.exists(done):
        log = run + ".log"
        err = "did not finish"
        if os.path.exists(log):
            line = next((l.strip() for l in open(log) if "error" in l), "")
            m = re.search(r"\(t = ([0-9.e+-]+)\): ([^:;(]*)", line)
            good = re.search(r"last good state \(t = ([0-9.e+-]+)\)", line)
            what = re.search(r"error: ([^:;(]*)", line)
            if m:
                err = f"stopped at t = {float(m.group(1)):.3g}: {m.group(2).strip()}"
            elif good and what:
                err = f"stopped at t = {float(good.group(1)):.3g}: {what.group(1).strip()}"
            elif line:
                err = line[:80]
        return None, err
    s = read_series(os.path.join(run, "timeseries.csv"))
    return float(s["strain"][-1]), ""


def order(e):
    """log2 of the ratio of successive differences (three finer levels: two orders)."""
    out = []
    for a, b, c in zip(e, e[1:], e[2:]):
        if None in (a, b, c) or b == c or a == b:
            out.append("–")
        else:
            out.append(f"{math.log2(abs(a - b) / abs(b - c)):.2f}")
    return out


def main():
    if len(sys.argv) < 4 or sys.argv[1] not in ("dt", "resolution"):
        cli.fail("convergence_table", "usage: convergence_table.py dt|resolution OUT SERIES...")
    kind, out, series = sys.argv[1], sys.argv[2], sys.argv[3:]
    if not os.path.isdir(out):
        cli.fail("convergence_table", f"{out}: no such directory")
    levels = ["1", "0.5", "0.25", "0.125"] if kind == "dt" else ["10", "20", "40"]
    tag = "f" if kind == "dt" else "R"
    head = "dt_factor" if kind == "dt" else "R [voxels]"
    print(f"| {head} | " + " | ".join(levels) + " | observed order | extrapolated | error of the coarsest |")
    print("|---" * (len(levels) + 4) + "|")
    for name in series:
        vals, cells = [], []
        for lv in levels:
            e, err = end_strain(os.path.join(out, f"{name}_{tag}{lv}"))
            vals.append(e)
            cells.append(f"{100 * e:+.3f} %" if e is not None else err)
        o = order(vals)
        # Richardson from the finest two with the order of the finest three (1 if unknown).
        ext, err0 = "–", "–"
        if None not in vals[-3:]:
            a, b, c = vals[-3:]
            p = math.log2(abs(a - b) / abs(b - c)) if (a != b and b != c) else 1.0
            p = p if p > 0.3 else 1.0
            e_inf = c + (c - b) / (2 ** p - 1)
            ext = f"{100 * e_inf:+.3f} %"
            if vals[0] is not None:
                err0 = f"{100 * abs(vals[0] / e_inf - 1):.2f} %"
        print(f"| {name} | " + " | ".join(cells) + f" | {', '.join(o)} | {ext} | {err0} |")


if __name__ == "__main__":
    cli.run("convergence_table", main)
