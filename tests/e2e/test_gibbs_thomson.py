"""Isolated particle: the surface chemical potential relaxes to γ_s(d−1)/R (MODEL.md §8).

Started from μ = 0 (not the Gibbs–Thomson value), the disc shrinks slightly until its
surface μ̂ reaches γ_s/R; R is the equivalent radius of the solid volume at that time.
Bulk diffusion (D_vol = 1e-3) is far slower, so μ̂ is taken on the surface, where it is set.
With the default Gibbs–Thomson start the 2D state must stay put; in 3D (R = 12 voxels, about as
wide as the interface) the sphere first grows by ~4 % in radius to its diffuse equilibrium.
"""
import numpy as np

import common
from common import Run, expect
from pfsinter.analysis import equivalent_radius, solid_fraction, surface_mu

exe, scratch = common.args()
dx = 0.1


def measure(out, dim):
    f, t = Run(out).fields()
    vol = solid_fraction(f).sum() * dx ** dim
    R = equivalent_radius(vol, dim)
    return surface_mu(f), 2.0 * (dim - 1) / R, t


# 2D from μ = 0; 3D from the Gibbs–Thomson value of the initial radius, after which the
# sphere exchanges solid with the vapour until μ̂ matches its (new) radius.
cases = [(2, 20, 0.2, "zero"), (3, 12, 0.02, "gibbs_thomson")]
for dim, radius, t_end, start in cases:
    out = f"{scratch}/relax_{dim}d"
    common.run(exe, ["-scene", "single", "-dim", dim, "-radius", radius, "-mu_init", start,
                     "-ts_max_time", t_end, "-output_interval", 100000, "-monitor_interval", 100000], out)
    mu, expected, t = measure(out, dim)
    print(f"{dim}D R={radius}: mu_hat {mu:.5f}, gamma_s (d-1)/R {expected:.5f}, t {t}")
    expect(abs(mu / expected - 1) < 0.03, f"{dim}D: mu relaxes to (d-1) gamma_s/R within 3 % ({mu/expected-1:+.4f})")

out = f"{scratch}/steady_2d"
common.run(exe, ["-scene", "single", "-radius", 20, "-ts_max_time", 0.02,
                 "-output_interval", 100000, "-monitor_interval", 100000], out)
mu, expected, _ = measure(out, 2)
expect(abs(mu / expected - 1) < 0.003, f"2D: the Gibbs-Thomson start stays in equilibrium ({mu/expected-1:+.5f})")
# Density (MODEL.md §7): a disc fills π/4 of its bounding box.
dens = Run(out).series["density"][0]
expect(abs(dens / (np.pi / 4) - 1) < 0.01, f"density of a disc R = 20: {dens:.4f} vs pi/4 (within 1 %)")
common.finish()
