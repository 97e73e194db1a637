// Pure pointwise terms of the grand-potential multi-phase-field model (MODEL.md §2).
// No PETSc, no grids. Phase vectors hold n values: index 0 is the vapour V, the others grains
// (lists: 1 + grain id). Each function is unit-tested against hand-derived values and
// finite differences of its own energy (tests/test_model.cpp).
#pragma once
#include <cmath>

#include "pfsinter/params.hpp"

namespace pfs::model {

constexpr int kVapour = 0;

inline bool is_vapour(int a) { return a == kVapour; }

inline double pair_gamma(const ModelParams& m, int a, int b) {
  return (is_vapour(a) || is_vapour(b)) ? m.gamma_s : m.gamma_gb;
}
inline double pair_tau(const ModelParams& m, int a, int b) {
  return (is_vapour(a) || is_vapour(b)) ? m.tau_s : m.tau_gb;
}

// Planar equilibrium profile of the obstacle potential, φ(x) = ½(1 + sin(4x/(πε))) for
// |x| ≤ π²ε/8; x is the signed distance into the phase.
inline double profile(double x, double eps) {
  const double half = M_PI * M_PI * eps / 8.0;
  if (x <= -half) return 0.0;
  if (x >= half) return 1.0;
  return 0.5 * (1.0 + std::sin(4.0 * x / (M_PI * eps)));
}

// Σφ and Σ_{a<b} φ_aφ_b, shared by h, w and their derivatives.
struct Sums {
  double s1 = 0, s2 = 0;
};
inline Sums sums(const double* phi, int n) {
  Sums s;
  double sq = 0;
  for (int a = 0; a < n; ++a) {
    s.s1 += phi[a];
    sq += phi[a] * phi[a];
  }
  s.s2 = 0.5 * (s.s1 * s.s1 - sq);
  return s;
}
// P_a = Σ_{b<c; b,c≠a} φ_bφ_c (independent of φ_a), from the sums s1, s2; T is double or a
// vector of lanes (interface_lanes.cpp), the same expression for both.
template <class T>
inline T pairs_without(T s1, T s2, T pa) {
  return s2 - pa * (s1 - pa);
}
inline double pairs_without(const Sums& s, double pa) { return pairs_without(s.s1, s.s2, pa); }

// Interpolation h_a = 3φ_a² − 2φ_a³ + 2φ_a P_a (Σ_a h_a = 1 on the simplex), from the sums.
template <class T>
inline T h_of_sums(T s1, T s2, T p) {
  return 3 * p * p - 2 * p * p * p + 2 * p * pairs_without(s1, s2, p);
}
inline double h_from_sums(const Sums& s, double p) { return h_of_sums(s.s1, s.s2, p); }
inline double h(const double* phi, int n, int a) { return h_from_sums(sums(phi, n), phi[a]); }
// ∂h_a/∂φ_g.
inline double dh(const double* phi, int n, int a, int g) {
  const Sums s = sums(phi, n);
  const double p = phi[a];
  if (a == g) return 6 * p - 6 * p * p + 2 * pairs_without(s, p);
  return 2 * p * (s.s1 - p - phi[g]);
}
// h_S = Σ_grains h_a = 1 − h_V on the simplex; written out for off-simplex consistency.
// One pass: the sums are shared by all grains (O(n), not O(n²)).
inline double h_solid(const double* phi, int n) {
  const Sums s = sums(phi, n);
  double hs = 0;
  for (int a = 1; a < n; ++a) hs += h_from_sums(s, phi[a]);
  return hs;
}
inline double dh_solid(const double* phi, int n, int g) {
  double d = 0;
  for (int a = 1; a < n; ++a) d += dh(phi, n, a, g);
  return d;
}
// Every dh_solid(phi, n, g) at once in O(n) (to round-off): with S, Q the grains' Σφ and Σφ²,
// Σ_{a≥1, a≠g} 2φ_a(s1 − φ_a − φ_g) = 2(s1 − φ_g)(S − [g≥1]φ_g) − 2(Q − [g≥1]φ_g²).
inline void dh_solid_all(const double* phi, int n, double* D) {
  const Sums s = sums(phi, n);
  double S = 0, Q = 0;
  for (int a = 1; a < n; ++a) S += phi[a], Q += phi[a] * phi[a];
  D[0] = 2 * (s.s1 - phi[0]) * S - 2 * Q;
  for (int g = 1; g < n; ++g) {
    const double p = phi[g];
    D[g] = 6 * p - 6 * p * p + 2 * pairs_without(s, p) + 2 * (s.s1 - p) * (S - p) - 2 * (Q - p * p);
  }
}

// Multi-obstacle w = (16/π²) Σ_{a<b} γ_ab φ_aφ_b + γ_t Σ_{a<b<c} φ_aφ_bφ_c.
inline double w(const double* phi, int n, const ModelParams& m) {
  double pair = 0, triple = 0;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      pair += pair_gamma(m, a, b) * phi[a] * phi[b];
      for (int c = b + 1; c < n; ++c) triple += phi[a] * phi[b] * phi[c];
    }
  return 16.0 / (M_PI * M_PI) * pair + m.gamma_triple * triple;
}
inline double dw(const double* phi, int n, const ModelParams& m, int a) {
  const Sums s = sums(phi, n);
  double lin = 0;
  for (int b = 0; b < n; ++b)
    if (b != a) lin += pair_gamma(m, a, b) * phi[b];
  return 16.0 / (M_PI * M_PI) * lin + m.gamma_triple * pairs_without(s, phi[a]);
}

// Parabolic grand potentials ψ_a(μ) = −χμ²/2 − c_a^eq μ and c_a(μ) = −∂ψ/∂μ.
inline double c_eq(const ModelParams& m, int a) { return is_vapour(a) ? 0.0 : m.c_solid_eq; }
inline double psi(const ModelParams& m, int a, double mu) {
  return -0.5 * m.chi * mu * mu - c_eq(m, a) * mu;
}
inline double conc(const ModelParams& m, int a, double mu) { return c_eq(m, a) + m.chi * mu; }

// c = Σ h_a c_a(μ) = c_S^eq h_S + χμ on the simplex, so μ follows from the stored c.
inline double mu_from_c(const ModelParams& m, double c, double hs) {
  return (c - m.c_solid_eq * hs) / m.chi;
}
inline double c_from_mu(const ModelParams& m, double mu, double hs) {
  return m.c_solid_eq * hs + m.chi * mu;
}

// Chemical driving force Σ_b ψ_b(μ) ∂h_b/∂φ_a, in one pass over the phases (O(n)):
// with ∂h_b/∂φ_a = 2φ_b(s1 − φ_b − φ_a) for b ≠ a, the sum over b ≠ a is
// (T − 2ψ_aφ_a(s1 − φ_a)) − φ_a(U − 2ψ_aφ_a), T = Σ 2ψ_bφ_b(s1 − φ_b), U = Σ 2ψ_bφ_b.
inline double chem_force(const double* phi, int n, const ModelParams& m, double mu, int a) {
  const Sums s = sums(phi, n);
  double T = 0, U = 0;
  for (int b = 0; b < n; ++b) {
    const double pb = 2.0 * psi(m, b, mu) * phi[b];
    T += pb * (s.s1 - phi[b]);
    U += pb;
  }
  const double pa = phi[a], psa = psi(m, a, mu);
  const double self = psa * (6 * pa - 6 * pa * pa + 2 * pairs_without(s, pa));
  return self + (T - 2 * psa * pa * (s.s1 - pa)) - pa * (U - 2 * psa * pa);
}

// Per-cell sums that make ∂w/∂φ_a and the chemical force O(1) per phase (the RHS calls them
// for every active phase of every interface cell). Equal to dw() and chem_force() to rounding.
struct CellSums {
  Sums s;
  double T = 0, U = 0;  // Σ_b 2ψ_bφ_b(s1 − φ_b), Σ_b 2ψ_bφ_b
  double psi_v = 0, psi_s = 0;
};
// Over the listed phases: every phase that is non-zero at the cell must be listed (the zero
// ones add exactly nothing, so the RHS lists the active set).
inline CellSums cell_sums_listed(const double* phi, const int* list, int nl, const ModelParams& m,
                                 double mu) {
  CellSums c;
  double sq = 0;
  for (int i = 0; i < nl; ++i) {
    const double p = phi[list[i]];
    c.s.s1 += p;
    sq += p * p;
  }
  c.s.s2 = 0.5 * (c.s.s1 * c.s.s1 - sq);
  c.psi_v = psi(m, kVapour, mu);
  c.psi_s = psi(m, 1, mu);
  for (int i = 0; i < nl; ++i) {
    const int b = list[i];
    const double pb = 2.0 * (is_vapour(b) ? c.psi_v : c.psi_s) * phi[b];
    c.T += pb * (c.s.s1 - phi[b]);
    c.U += pb;
  }
  return c;
}
inline double dw_fast(const double* phi, const CellSums& c, const ModelParams& m, int a) {
  const double lin = is_vapour(a) ? m.gamma_s * (c.s.s1 - phi[kVapour])
                                  : m.gamma_s * phi[kVapour] + m.gamma_gb * (c.s.s1 - phi[kVapour] - phi[a]);
  return 16.0 / (M_PI * M_PI) * lin + m.gamma_triple * pairs_without(c.s, phi[a]);
}
inline double chem_force_fast(const double* phi, const CellSums& c, int a) {
  const double pa = phi[a], psa = is_vapour(a) ? c.psi_v : c.psi_s;
  const double self = psa * (6 * pa - 6 * pa * pa + 2 * pairs_without(c.s, pa));
  return self + (c.T - 2 * psa * pa * (c.s.s1 - pa)) - pa * (c.U - 2 * psa * pa);
}

// Mobility M = χ [D_vol h_S + D_s Σ_a 4φ_aφ_V + D_gb Σ_{a<b grains} 4φ_aφ_b] (option A).
// From φ_V, the grains' Σφ (sg) and Σφ² (sq), and h_S.
inline double mobility_from_sums(const ModelParams& m, double phi_v, double sg, double sq, double hs) {
  const double surf = 4.0 * phi_v * sg;
  const double gb = 2.0 * (sg * sg - sq);  // 4 Σ_{a<b} φ_aφ_b
  return m.chi * (m.D_vol * hs + m.D_s * surf + m.D_gb * gb);
}
inline double mobility(const double* phi, int n, const ModelParams& m, double hs) {
  double sg = 0, sq = 0;
  for (int a = 1; a < n; ++a) {
    sg += phi[a];
    sq += phi[a] * phi[a];
  }
  return mobility_from_sums(m, phi[kVapour], sg, sq, hs);
}
inline double mobility(const double* phi, int n, const ModelParams& m) {
  return mobility(phi, n, m, h_solid(phi, n));
}

// τ(φ) = Σ τ_ab φ_aφ_b / Σ φ_aφ_b over pairs of the listed phases. Where the phases do not
// overlap at the cell (a bulk cell next to an interface, φφ = 0), the plain mean over the
// listed pairs is used [choice]: the limit is undefined there and any positive value keeps
// the update finite.
inline double tau(const double* phi, const int* list, int nlist, const ModelParams& m) {
  double num = 0, den = 0, plain = 0;
  int npairs = 0;
  for (int i = 0; i < nlist; ++i)
    for (int j = i + 1; j < nlist; ++j) {
      const int a = list[i], b = list[j];
      const double t = pair_tau(m, a, b), g = phi[a] * phi[b];
      num += t * g;
      den += g;
      plain += t;
      ++npairs;
    }
  if (npairs == 0) return m.tau_s;
  if (den > 1e-12) return num / den;
  return plain / npairs;
}

// Gradient energy of one cell face, a_f = Σ_{a<b} γ_ab q_ab², with the face-averaged φ̄ and
// the face-normal difference g = (φ_n − φ_c)/Δx; q_ab = φ̄_a g_b − φ̄_b g_a. Summed over all
// faces (each standing for one cell volume) it discretises ∫ Σ γ |q|² dV.
// With m.solid_surface the grain–vapour pairs are one term γ_s q_SV², S = Σ grains (§2.1).
inline double face_energy(const double* pc, const double* pn, int n, double dx,
                          const ModelParams& m) {
  double e = 0, mS = 0, gS = 0;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      if (m.solid_surface && is_vapour(a)) continue;
      const double q = 0.5 * (pc[a] + pn[a]) * (pn[b] - pc[b]) / dx -
                       0.5 * (pc[b] + pn[b]) * (pn[a] - pc[a]) / dx;
      e += pair_gamma(m, a, b) * q * q;
    }
  if (!m.solid_surface) return e;
  for (int a = 1; a < n; ++a) mS += 0.5 * (pc[a] + pn[a]), gS += (pn[a] - pc[a]) / dx;
  const double q = mS * (pn[0] - pc[0]) / dx - 0.5 * (pc[0] + pn[0]) * gS;
  return e + m.gamma_s * q * q;
}
// ∂a_f/∂φ_{c,a} for the phases in `list` (phases zero on both sides contribute nothing),
// added to grad[a]. Exact derivative of face_energy with respect to the cell-c values.
inline void face_energy_grad_add(const double* pc, const double* pn, const int* list, int nlist,
                                 double dx, const ModelParams& m, double* grad) {
  // The solid's face mean and difference (listed grains) for m.solid_surface.
  double mS = 0, gS = 0;
  for (int j = 0; j < nlist; ++j)
    if (!is_vapour(list[j])) mS += 0.5 * (pc[list[j]] + pn[list[j]]), gS += (pn[list[j]] - pc[list[j]]) / dx;
  const double mV = 0.5 * (pc[kVapour] + pn[kVapour]), gV = (pn[kVapour] - pc[kVapour]) / dx;
  for (int i = 0; i < nlist; ++i) {
    const int a = list[i];
    const double ma = 0.5 * (pc[a] + pn[a]), ga = (pn[a] - pc[a]) / dx;
    double d = 0;
    for (int j = 0; j < nlist; ++j) {
      if (j == i) continue;
      const int b = list[j];
      if (m.solid_surface && (is_vapour(a) || is_vapour(b))) continue;
      const double mb = 0.5 * (pc[b] + pn[b]), gb = (pn[b] - pc[b]) / dx;
      const double q = ma * gb - mb * ga;
      d += 2.0 * pair_gamma(m, a, b) * q * (0.5 * gb + mb / dx);
    }
    if (m.solid_surface) {
      const double q = mS * gV - mV * gS;  // q_SV
      d += is_vapour(a) ? -2.0 * m.gamma_s * q * (0.5 * gS + mS / dx)
                        : 2.0 * m.gamma_s * q * (0.5 * gV + mV / dx);
    }
    grad[a] += d;
  }
}

// ---- The same terms on value lists (the fused sweep, sweep.hpp) ---------------------------
// A cell's phases as a short list: list[i] is a phase index (ascending, so the vapour, index
// 0, comes first when present) and vals[i] its value. Phases off the list are zero, and a zero
// phase adds exactly nothing to any of these sums.

// Σ over pairs i<j of v_i v_j without the cancellation of ½((Σv)² − Σv²) (a bulk cell with
// a tiny second phase would lose 6 digits to it): a running suffix sum, all terms ≥ 0.
inline double pair_sum(const double* v, int n) {
  double pairs = 0, suffix = 0;
  for (int i = n - 1; i >= 0; --i) {
    pairs += v[i] * suffix;
    suffix += v[i];
  }
  return pairs;
}

// τ(φ) of tau() over the listed phases in O(n): γ and τ take two values (pairs with the
// vapour, grain pairs), so Σ τ_ab φ_aφ_b = τ_s φ_V Σ_grains φ + τ_gb Σ_{grain pairs} φφ.
inline double tau_listed(const double* vals, const int* list, int n, const ModelParams& m) {
  if (n < 2) return m.tau_s;
  const bool v = is_vapour(list[0]);
  const double* g = vals + (v ? 1 : 0);
  const int ng = n - (v ? 1 : 0);
  double sg = 0;
  for (int i = 0; i < ng; ++i) sg += g[i];
  const double vp = v ? vals[0] * sg : 0.0, gp = pair_sum(g, ng);
  const double den = vp + gp;
  if (den > 1e-12) return (m.tau_s * vp + m.tau_gb * gp) / den;
  // No overlapping pair at the cell: the plain mean over the listed pairs (tau()).
  const double npairs = 0.5 * n * (n - 1), nv = v ? n - 1 : 0;
  return (m.tau_s * nv + m.tau_gb * (npairs - nv)) / npairs;
}

// Largest γ over the listed pairs (n ≥ 2).
inline double gamma_max_listed(const int* list, int n, const ModelParams& m) {
  const bool v = is_vapour(list[0]);
  const double gs = v ? m.gamma_s : 0.0, gg = (n - (v ? 1 : 0)) >= 2 ? m.gamma_gb : 0.0;
  return gs > gg ? gs : gg;
}

// ∂a_f/∂φ_{c,a} of face_energy_grad_add for the listed phases in O(n): with m = face mean,
// g = face-normal difference and the grain sums S_gg = Σg², S_mg = Σmg, S_mm = Σm²,
// Σ_{b grain ≠ a} q_ab(½g_b + m_b/Δx) = m_a P − g_a Q (the b = a term is zero), with
// P = ½S_gg + S_mg/Δx, Q = ½S_mg + S_mm/Δx; the vapour pairs add γ_s q_aV(½g_V + m_V/Δx) and
// the vapour's own derivative is 2γ_s(m_V P − g_V Q). pc/pn: the two sides' values.
inline void face_grad_add_listed(const double* pc, const double* pn, const int* list, int n,
                                 double inv_dx, const ModelParams& m, double* grad) {
  const int g0 = is_vapour(list[0]) ? 1 : 0;
  double Sgg = 0, Smg = 0, Smm = 0;
  for (int i = g0; i < n; ++i) {
    const double mi = 0.5 * (pc[i] + pn[i]), gi = (pn[i] - pc[i]) * inv_dx;
    Sgg += gi * gi;
    Smg += mi * gi;
    Smm += mi * mi;
  }
  const double P = 0.5 * Sgg + Smg * inv_dx, Q = 0.5 * Smg + Smm * inv_dx;
  const double two_gb = 2.0 * m.gamma_gb, two_s = 2.0 * m.gamma_s;
  if (g0 == 0) {
    for (int i = 0; i < n; ++i) {
      const double mi = 0.5 * (pc[i] + pn[i]), gi = (pn[i] - pc[i]) * inv_dx;
      grad[i] += two_gb * (mi * P - gi * Q);
    }
    return;
  }
  const double mv = 0.5 * (pc[0] + pn[0]), gv = (pn[0] - pc[0]) * inv_dx;
  const double pv = 0.5 * gv + mv * inv_dx;
  if (m.solid_surface) {
    // One surface pair, the solid S = Σ grains and the vapour: q_SV = m_S g_V − m_V g_S.
    double mS = 0, gS = 0;
    for (int i = 1; i < n; ++i) mS += 0.5 * (pc[i] + pn[i]), gS += (pn[i] - pc[i]) * inv_dx;
    const double q = mS * gv - mv * gS;
    grad[0] -= two_s * q * (0.5 * gS + mS * inv_dx);
    for (int i = 1; i < n; ++i) {
      const double mi = 0.5 * (pc[i] + pn[i]), gi = (pn[i] - pc[i]) * inv_dx;
      grad[i] += two_gb * (mi * P - gi * Q) + two_s * q * pv;
    }
    return;
  }
  grad[0] += two_s * (mv * P - gv * Q);
  for (int i = 1; i < n; ++i) {
    const double mi = 0.5 * (pc[i] + pn[i]), gi = (pn[i] - pc[i]) * inv_dx;
    grad[i] += two_gb * (mi * P - gi * Q) + two_s * (mi * gv - mv * gi) * pv;
  }
}

// cell_sums_listed, dw_fast and chem_force_fast on value lists (vals aligned with list).
inline CellSums cell_sums_values(const double* vals, const int* list, int n, const ModelParams& m,
                                 double mu) {
  CellSums c;
  double sq = 0;
  for (int i = 0; i < n; ++i) {
    c.s.s1 += vals[i];
    sq += vals[i] * vals[i];
  }
  c.s.s2 = 0.5 * (c.s.s1 * c.s.s1 - sq);
  c.psi_v = psi(m, kVapour, mu);
  c.psi_s = psi(m, 1, mu);
  for (int i = 0; i < n; ++i) {
    const double pb = 2.0 * (is_vapour(list[i]) ? c.psi_v : c.psi_s) * vals[i];
    c.T += pb * (c.s.s1 - vals[i]);
    c.U += pb;
  }
  return c;
}
inline double dw_value(double pa, bool vapour, double phi_v, const CellSums& c, const ModelParams& m) {
  const double lin = vapour ? m.gamma_s * (c.s.s1 - phi_v)
                            : m.gamma_s * phi_v + m.gamma_gb * (c.s.s1 - phi_v - pa);
  return 16.0 / (M_PI * M_PI) * lin + m.gamma_triple * pairs_without(c.s, pa);
}
inline double chem_force_value(double pa, bool vapour, const CellSums& c) {
  const double psa = vapour ? c.psi_v : c.psi_s;
  const double self = psa * (6 * pa - 6 * pa * pa + 2 * pairs_without(c.s, pa));
  return self + (c.T - 2 * psa * pa * (c.s.s1 - pa)) - pa * (c.U - 2 * psa * pa);
}

// Forces −δΩ/δφ (before λ) of the listed phases at one cell: its values pc and the values of
// its nf face neighbours pn[q], all aligned with the list; μ the cell's chemical potential.
// `grad` is scratch of n doubles. The same forces as the pairwise cell_forces (rhs.hpp).
// With `chem` non-null its chemical part −Σ_b ψ_b ∂h_b/∂φ_a goes there too (listed_rates).
inline void listed_forces(const double* pc, const double* const* pn, int nf, const int* list, int n,
                          double mu, double inv_dx, const ModelParams& m, double* grad,
                          double* force, double* chem = nullptr) {
  for (int i = 0; i < n; ++i) grad[i] = 0.0;
  for (int q = 0; q < nf; ++q) face_grad_add_listed(pc, pn[q], list, n, inv_dx, m, grad);
  const CellSums sums = cell_sums_values(pc, list, n, m, mu);
  const bool v = is_vapour(list[0]);
  const double phi_v = v ? pc[0] : 0.0, inv_eps = 1.0 / m.eps;
  for (int i = 0; i < n; ++i) {
    const bool vi = is_vapour(list[i]);
    const double fc = -chem_force_value(pc[i], vi, sums);
    force[i] = -m.eps * grad[i] - dw_value(pc[i], vi, phi_v, sums, m) * inv_eps + fc;
    if (chem) chem[i] = fc;
  }
}

// The rates τε ∂φ/∂t = f − λ of the listed phases (vapour first when listed), λ the mean of f
// over the list (§3.2). With m.chem_by_presence the chemical part is shared differently
// (§3.2, [choice] -chem_share): the vapour keeps its chemical rate, so the solid as a whole
// forms or vanishes exactly as with λ, but the grains take the solid's part in proportion to
// their φ at the cell instead of equally. Every grain has the same ψ, so the chemistry only
// decides how much solid forms, not which grain: a grain absent from a surface (φ = 0) gets
// none of it and a faint one (a ghost) grows no faster, relatively, than the solid it sits on.
// The rates sum to zero either way. `chem` is the chemical part of `force` (listed_forces).
inline void listed_rates(const double* pc, const int* list, int n, const double* force,
                         const double* chem, const ModelParams& m, double* rate) {
  double lambda = 0;
  for (int i = 0; i < n; ++i) lambda += force[i];
  lambda /= n;
  if (!m.chem_by_presence) {
    for (int i = 0; i < n; ++i) rate[i] = force[i] - lambda;
    return;
  }
  double lc = 0, solid = 0;
  for (int i = 0; i < n; ++i) lc += chem[i];
  lc /= n;
  // The interface part as with λ; the grains' chemical total, and their Σφ at the cell.
  double total = 0;
  for (int i = 0; i < n; ++i) {
    rate[i] = (force[i] - chem[i]) - (lambda - lc);
    if (is_vapour(list[i])) {
      rate[i] += chem[i] - lc;
    } else {
      total += chem[i] - lc;
      solid += pc[i];
    }
  }
  // No grain at the cell: every chemical force vanishes there (∂h = 0 at a pure phase), so
  // `total` is 0 and nothing is lost by giving the grains none.
  if (solid <= 0) return;
  const double share = total / solid;
  for (int i = 0; i < n; ++i)
    if (!is_vapour(list[i])) rate[i] += share * pc[i];
}

// A listed phase's support at a cell: its largest φ over the cell (pc) and its nf face
// neighbours (pn[q]), all aligned with the list (-ghost_support, §3.2).
inline void listed_support(const double* pc, const double* const* pn, int nf, int n, double* sup) {
  for (int i = 0; i < n; ++i) {
    double v = pc[i];
    for (int q = 0; q < nf; ++q) v = pn[q][i] > v ? pn[q][i] : v;
    sup[i] = v;
  }
}

// listed_rates with -ghost_support Θ > 0 (§3.2, [choice]): a grain whose support `sup` is below
// Θ may not grow at the cell: where its rate would be positive it is held at 0 and λ is taken
// over the others (repeated until none is held anew). Where a grain's own profile can advance,
// its next cell inwards holds more than Θ (for Θ well below the profile's first cell, 0.025 at
// ε = 4Δx), so interfaces move as before; what cannot start is a faint haze of a grain far from
// where it is (a ghost). `scratch` holds 4n doubles, `iscratch` 2n ints.
inline void listed_rates_supported(const double* pc, const double* sup, const int* list, int n,
                                   const double* force, const double* chem,
                                   const ModelParams& m, double* rate, double* scratch,
                                   int* iscratch) {
  listed_rates(pc, list, n, force, chem, m, rate);
  if (m.ghost_support <= 0) return;
  double *kp = scratch, *kf = scratch + n, *kc = scratch + 2 * n, *kr = scratch + 3 * n;
  int *held = iscratch, *kl = iscratch + n;
  for (int i = 0; i < n; ++i) held[i] = 0;
  for (;;) {
    bool changed = false;
    for (int i = 0; i < n; ++i)
      if (!held[i] && !is_vapour(list[i]) && rate[i] > 0 && sup[i] < m.ghost_support)
        held[i] = 1, changed = true;
    if (!changed) return;
    int k = 0;
    for (int i = 0; i < n; ++i)
      if (!held[i]) kp[k] = pc[i], kf[k] = force[i], kc[k] = chem[i], kl[k++] = list[i];
    listed_rates(kp, kl, k, kf, kc, m, kr);
    k = 0;
    for (int i = 0; i < n; ++i) rate[i] = held[i] ? 0.0 : kr[k++];
  }
}

// The grains' advective rates −(A_a − Ā) of §3.4 (a_s: A_a = ∇·(v_aφ_a) of each listed grain;
// the vapour's entry is ignored): Ā = 0 where the vapour is listed (it takes the opposite), else
// the grains' mean so that Σφ stays 1. With -ghost_support the support rule holds here too: a
// grain below Θ receives no inflow (the leading edge of a moving grain has its foot cell behind
// it; what is held is the geometric haze an upwind flux spreads ahead of traces), and without
// vapour Ā is over the others. `held` is scratch of n ints.
inline void advective_rates_supported(const double* sup, const int* list, int n, const double* a_s,
                                      const ModelParams& m, double* out, int* held) {
  const bool vapour = n > 0 && is_vapour(list[0]);
  for (int i = 0; i < n; ++i) held[i] = is_vapour(list[i]);
  for (;;) {
    double mean = 0;
    int k = 0;
    if (!vapour) {
      for (int i = 0; i < n; ++i)
        if (!held[i]) mean += a_s[i], ++k;
      mean = k > 0 ? mean / k : 0.0;
    }
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      out[i] = held[i] ? 0.0 : -(a_s[i] - mean);
      if (!held[i] && m.ghost_support > 0 && out[i] > 0 && sup[i] < m.ghost_support)
        held[i] = 1, changed = true;
    }
    if (!changed) return;
  }
}

}  // namespace pfs::model
