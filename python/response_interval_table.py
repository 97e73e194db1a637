"""docs/tradeoff.md's -gb_response_interval error table: runs of one packing that differ only
in -gb_response_interval, each against the first (the reference, N = 1), at the common end
and as the largest difference over the common series rows (grain table: the interior strain).

usage: /usr/bin/python3 python/response_interval_table.py REFERENCE_RUN RUN [RUN ...]
(e.g. docs/data/gb_response_interval/100_k1 .../100_k5 .../100_k20)"""
import re
import sys

import numpy as np

from pfsinter import cli
from pfsinter.grains import interior_strain, read_grains
from pfsinter.reader import read_series

NAME = "response_interval_table"


def measured(run_dir):
    """'M of U' from the run's log (DIR.log), or 'every update' without the line."""
    try:
        with open(run_dir.rstrip("/") + ".log") as f:
            m = re.search(r"response measured on (\d+) of (\d+) velocity updates", f.read())
    except OSError:
        m = None
    return f"{m.group(1)} of {m.group(2)}" if m else "every update"


def load(run_dir):
    s = read_series(f"{run_dir}/timeseries.csv")
    _, e, n = interior_strain(read_grains(f"{run_dir}/grains.csv"))
    return s, e, int(n[0])


def main(ref_dir, *dirs):
    ref, e_ref, n_in = load(ref_dir)
    rho0 = ref["density"][0]
    print(f"| run | R_b measured | box strain at the end | its error | largest box-strain difference "
          f"| density change error | largest relative density / F difference | interior strain ({n_in} grains) error |")
    print("|---|---|---|---|---|---|---|---|")
    print(f"| {ref_dir} | {measured(ref_dir)} | {100 * ref['box_strain'][-1]:.4f} % | — | — | — | — | "
          f"— ({100 * e_ref[-1]:.4f} %) |")
    for d in dirs:
        s, e, _ = load(d)
        k = min(len(s["time"]), len(ref["time"]))
        if not np.allclose(s["time"][:k], ref["time"][:k], rtol=1e-12, atol=0):
            cli.fail(NAME, f"{d}: its series rows are not at the reference's times")
        box_err = abs(s["box_strain"][k - 1] / ref["box_strain"][k - 1] - 1)
        box_max = np.max(np.abs(s["box_strain"][:k] - ref["box_strain"][:k]))
        drho = abs((s["density"][k - 1] - rho0) / (ref["density"][k - 1] - rho0) - 1)
        rel = {c: np.max(np.abs(s[c][:k] - ref[c][:k]) / np.abs(ref[c][:k])) for c in ("density", "free_energy")}
        e_err = abs(e[-1] / e_ref[-1] - 1) if len(e) == len(e_ref) else float("nan")
        print(f"| {d} | {measured(d)} | {100 * s['box_strain'][k - 1]:.4f} % | {100 * box_err:.2f} % | "
              f"{100 * box_max:.4f} points | {100 * drho:.3f} % | {rel['density']:.1e} / {rel['free_energy']:.1e} | "
              f"{100 * e_err:.2f} % |")


if __name__ == "__main__":
    if len(sys.argv) < 3:
        cli.fail(NAME, "usage: response_interval_table.py REFERENCE_RUN RUN [RUN ...]")
    cli.run(NAME, main, *sys.argv[1:])
