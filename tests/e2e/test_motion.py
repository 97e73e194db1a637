"""Grain motion with two particles (R = 10 voxels) and short chains (MODEL.md §5, §8).

- Two particles shrink under MDi and ADV-μ; in the early stage (neck ≤ 0.8 R) the outer
  extent of the pair shrinks ≥ 3× less under DO than under MDi, and MDi's barycentre strain
  exceeds DO's. MDi and ADV-μ agree for two particles (the paper) within 5 % at R = 20 voxels.
- MDi never raises the free energy (p_ext = 0), checked every 20 steps.
- Two grains: LSQR and the linear fit give the same time series (1e-8 relative, tight LSQR).
- A symmetric 3-disc chain (its two spacings stay equal): both give the same end-to-end
  displacement at every velocity update, to round-off (the telescoping sum), so the same
  strain curve.
- 1 and 2 MPI ranks: the same MDi strain curve (≤ 1e-8 relative).
"""
import numpy as np

import common
from common import Run, expect
from pfsinter.analysis import axial_extent

exe, scratch = common.args()
base = ["-radius", 10, "-ts_max_time", 0.02, "-monitor_interval", 100000]
runs = {}
for model in ("do", "mdi", "advmu"):
    out = f"{scratch}/pair_{model}"
    common.run(exe, base + ["-model", model, "-output_interval", 20], out)
    r = Run(out)
    f0, f1 = r.fields(0)[0], r.fields(-1)[0]
    runs[model] = dict(strain=r.series["strain"][-1], extent=axial_extent(f1, 0.1) / axial_extent(f0, 0.1) - 1,
                       neck=r.series["neck"][-1], F=r.series["free_energy"], series=r.series)
    print(f"{model}: strain {runs[model]['strain']:+.5f}, outer extent {runs[model]['extent']:+.5f}, "
          f"neck {runs[model]['neck']:.4f}")
do, mdi, adv = runs["do"], runs["mdi"], runs["advmu"]
expect(mdi["neck"] <= 0.8 * 1.0, f"early stage: MDi neck {mdi['neck']:.3f} <= 0.8 R")
expect(mdi["strain"] < 0 and adv["strain"] < 0, "the pair shrinks under MDi and ADV-mu")
expect(abs(do["extent"]) * 3 <= abs(mdi["extent"]) and mdi["extent"] < 0,
       f"outer extent: DO {do['extent']:+.5f} shrinks >= 3x less than MDi {mdi['extent']:+.5f}")
expect(mdi["strain"] < do["strain"], f"MDi barycentre strain {mdi['strain']:+.5f} exceeds DO's {do['strain']:+.5f}")
# MDi and ADV-mu agree (the paper) once the interface is thin against the particle: at the
# default R = 10 voxels (eps/R = 0.4) they differ by 10 %, at R = 20 (eps/R = 0.2, the same
# particles) by 1.7 %, at R = 40 by 1.3 % (docs/validation.md, bench/resolution_convergence.sh).
pair20 = ["-radius", 20, "-dx", 0.05, "-distance", 33.42, "-ts_max_time", 0.02,
          "-output_interval", 100000, "-monitor_interval", 100000]
fine = {}
for model in ("mdi", "advmu"):
    out = f"{scratch}/pair20_{model}"
    common.run(exe, pair20 + ["-model", model], out)
    fine[model] = Run(out).series["strain"][-1]
rel = fine["mdi"] / fine["advmu"] - 1
expect(abs(rel) < 0.05, f"R = 20: MDi {fine['mdi']:+.5f} and ADV-mu {fine['advmu']:+.5f} agree within 5 % ({rel:+.3f})")
rise = np.max(np.diff(mdi["F"]))
expect(rise <= 1e-12 * abs(mdi["F"][0]), f"MDi never raises the free energy (largest change {rise:+.2e})")

series = {}
for method in ("lsqr", "linear"):
    out = f"{scratch}/pair_{method}"
    common.run(exe, base + ["-model", "mdi", "-displacement", method, "-contact_ksp_rtol", "1e-14",
                            "-contact_ksp_atol", "1e-30", "-output_interval", 100], out)
    series[method] = Run(out).series
for key in ("strain", "neck", "free_energy"):
    a, b = series["lsqr"][key][1:], series["linear"][key][1:]  # strain(0) = 0
    rel = np.max(np.abs(a - b) / np.abs(a))
    expect(rel <= 1e-8, f"two grains: LSQR and linear fit give the same {key} (max rel diff {rel:.1e})")

ends = {}
for method in ("lsqr", "linear"):
    out = f"{scratch}/chain3_{method}"
    common.run(exe, ["-scene", "chain", "-n_particles", 3, "-radius", 8, "-distance", 12, "-model", "mdi",
                     "-displacement", method, "-contact_ksp_rtol", "1e-14", "-contact_ksp_atol", "1e-30",
                     "-ts_max_time", 0.005, "-output_interval", 50, "-monitor_interval", 100000], out)
    ends[method] = Run(out).series["rigid_strain"][1:]
rel = np.max(np.abs(ends["lsqr"] - ends["linear"]) / np.abs(ends["lsqr"]))
expect(abs(ends["lsqr"][-1]) > 1e-3 and rel < 1e-8,
       f"3-disc chain: rigid end-to-end strain LSQR {ends['lsqr'][-1]:+.6e} = linear "
       f"{ends['linear'][-1]:+.6e} at every output (max rel diff {rel:.1e})")

curves = []
for n in (1, 2):
    out = f"{scratch}/ranks_{n}"
    common.run(exe, base + ["-model", "mdi", "-output_interval", 100, "-contact_ksp_rtol", "1e-14",
                            "-contact_ksp_atol", "1e-30"], out, nprocs=n)
    curves.append(Run(out).series["strain"])
rel = np.max(np.abs(curves[0][1:] - curves[1][1:]) / np.abs(curves[0][1:]))
expect(len(curves[0]) == len(curves[1]) and rel <= 1e-8, f"MDi strain on 1 and 2 ranks (max rel diff {rel:.1e})")
common.finish()
