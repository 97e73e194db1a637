"""Planar interface (1D-like 2D): excess energy γ and width π²ε/4 (MODEL.md §8).

Energy: ε = 4Δx (the default) within 1 %. Width: the discrete obstacle profile clips its
feet by about one cell, so at ε = 4Δx it is ~2 % narrow; the width is checked within 1 % at
ε = 8Δx, and its error must shrink at least 3× from 4Δx to 8Δx (second order).
"""
import numpy as np
from scipy.optimize import curve_fit

import common
from common import Run, expect
from pfsinter import grain_phi

exe, scratch = common.args()


def relaxed(kind, eps_cells, dx):
    out = f"{scratch}/{kind}_{eps_cells}"
    opts = ["-scene", "planar", "-eps_cells", eps_cells, "-dx", dx, "-ts_max_time", 0.1,
            "-output_interval", 100000, "-monitor_interval", 100000]
    common.run(exe, opts, out)
    r = Run(out, dx=dx)
    f, _ = r.fields()
    return f, r.series


def width(p, dx):
    return 2 * np.sum(4 * p * (1 - p)) * dx


dx = 0.1
for ec in (4, 8):
    eps = ec * dx
    f, s = relaxed("surface", ec, dx)
    phi0 = grain_phi(f, 0)  # the slab (grain 0)
    p = phi0[0, :]
    gamma = s["free_energy"][-1] / (phi0.shape[0] * dx)  # per unit length of interface
    w_rel = width(p, dx) / (np.pi ** 2 * eps / 4) - 1
    print(f"eps = {ec} dx: excess energy {gamma:.5f} (gamma_s = 2), width error {w_rel:+.4f}")
    if ec == 4:
        expect(abs(gamma / 2.0 - 1) < 0.01, f"excess energy within 1 % at eps = 4 dx ({gamma/2-1:+.4f})")
        w4 = w_rel
    else:
        expect(abs(gamma / 2.0 - 1) < 0.01, f"excess energy within 1 % at eps = 8 dx ({gamma/2-1:+.4f})")
        expect(abs(w_rel) < 0.01, f"width within 1 % at eps = 8 dx ({w_rel:+.4f})")
        expect(abs(w_rel) < abs(w4) / 3, f"width error converges ({w4:+.4f} -> {w_rel:+.4f})")
    err, lo, hi = common.simplex_error(f)
    expect(err < 1e-12 and lo >= 0 and hi <= 1, f"simplex holds (|sum-1| {err:.1e}, min {lo}, max {hi})")
common.finish()
