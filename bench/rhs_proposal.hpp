// A proposal for src/stencil.cpp / src/rhs.cpp / model.hpp (issue 6), kept in the benchmark so
// it can be timed and compared against the real rhs_evaluate in the same run. DO model only
// (no advection): the advective terms are unchanged by it.
//
// What changes, and why (docs/performance.md has the profile):
//  1. fill_cell_cache computed h_S with model::h_solid (n calls of h, each recomputing the
//     O(n) sums: O(n²)) and again inside model::mobility: 2n² per ghosted cell, bulk cells
//     included. Here the sums are taken once: O(n) per cell, and h only for non-zero phases.
//  2. active_phases compared n phases at 7 cells. Here each cell stores a bit mask of its
//     non-zero phases (filled with the cache); the active set is the OR of 7 masks.
//  3. chem_force(a) summed ψ_b ∂h_b/∂φ_a over all b, each ∂h recomputing the sums: O(n²) per
//     active phase. With two per-cell sums T = Σ_b 2ψ_bφ_b(s1 − φ_b), U = Σ_b 2ψ_bφ_b it is
//     O(1): Σ_b ψ_b ∂h_b/∂φ_a = ψ_a(6φ_a − 6φ_a² + 2P_a) + (T − 2ψ_aφ_a(s1 − φ_a)) − φ_a(U − 2ψ_aφ_a).
//  4. dw(a): Σ_{b≠a} γ_ab φ_b = γ_s S_g (vapour) or γ_s φ_V + γ_gb (S_g − φ_a) (grain): O(1).
// Results equal the current code to rounding (checked by `pfsinter-bench proposal`).
#pragma once
#include <petscvec.h>

#include <cstdint>
#include <vector>

#include "pfsinter/grid.hpp"
#include "pfsinter/model.hpp"
#include "pfsinter/stencil.hpp"

namespace pfs::proposal {

struct Cache {
  int n = 0, words = 1;                 // phases per cell; 64-bit words per mask
  std::vector<double> phase, mu, mob;   // as CellCache
  std::vector<std::uint64_t> mask;      // [cell*words + w]: bit a = (φ_a > 0)
  const double* phases(PetscInt c) const { return &phase[static_cast<size_t>(c) * n]; }
};

inline void fill_cache(const Grid& g, const Box& b, const ModelParams& m, const PetscScalar* u, Cache* cc) {
  const int K = g.K, n = K + 1, dof = g.dof();
  const PetscInt cells = b.ghosted_cells();
  cc->n = n;
  cc->words = (n + 63) / 64;
  cc->phase.resize(static_cast<size_t>(cells) * n);
  cc->mu.resize(cells);
  cc->mob.resize(cells);
  cc->mask.assign(static_cast<size_t>(cells) * cc->words, 0);
  for (PetscInt c = 0; c < cells; ++c) {
    const PetscScalar* uc = u + c * dof;
    double* p = &cc->phase[static_cast<size_t>(c) * n];
    std::uint64_t* mk = &cc->mask[static_cast<size_t>(c) * cc->words];
    p[0] = vapour_fraction(uc, K);
    for (int s = 0; s < K; ++s) p[1 + s] = uc[g.slot(s)];
    double s1 = 0, sq = 0;
    for (int a = 0; a < n; ++a) {
      s1 += p[a];
      sq += p[a] * p[a];
      if (p[a] > 0) mk[a >> 6] |= std::uint64_t(1) << (a & 63);
    }
    const double s2 = 0.5 * (s1 * s1 - sq);
    double hs = 0, sg = 0, sgq = 0;
    for (int a = 1; a < n; ++a) {
      const double q = p[a];
      if (q == 0.0) continue;
      hs += 3 * q * q - 2 * q * q * q + 2 * q * (s2 - q * (s1 - q));
      sg += q;
      sgq += q * q;
    }
    cc->mu[c] = model::mu_from_c(m, uc[g.conc()], hs);
    cc->mob[c] = m.chi * (m.D_vol * hs + m.D_s * 4.0 * p[0] * sg + m.D_gb * 2.0 * (sg * sg - sgq));
  }
}

inline int active(const Cache& cc, PetscInt c, const FaceNeighbours& f, int* list) {
  int na = 0;
  for (int w = 0; w < cc.words; ++w) {
    std::uint64_t bits = cc.mask[static_cast<size_t>(c) * cc.words + w];
    for (int q = 0; q < f.count; ++q) bits |= cc.mask[static_cast<size_t>(f.idx[q]) * cc.words + w];
    while (bits) {
      list[na++] = 64 * w + __builtin_ctzll(bits);
      bits &= bits - 1;
    }
  }
  return na;
}

// −δΩ/δφ_a at one cell for the active phases, O(n + faces · na²).
inline void forces(const Cache& cc, PetscInt cell, const FaceNeighbours& f, const int* act, int na,
                   double dx, const ModelParams& m, double* grad, double* force) {
  const int n = cc.n;
  const double* pc = cc.phases(cell);
  for (int i = 0; i < na; ++i) grad[act[i]] = 0.0;
  for (int q = 0; q < f.count; ++q) model::face_energy_grad_add(pc, cc.phases(f.idx[q]), act, na, dx, m, grad);
  const double mu = cc.mu[cell];
  const double psiV = model::psi(m, model::kVapour, mu), psiS = model::psi(m, 1, mu);
  double s1 = 0, sq = 0, T = 0, U = 0;
  for (int b = 0; b < n; ++b) s1 += pc[b], sq += pc[b] * pc[b];
  for (int b = 0; b < n; ++b) {
    const double ps = b == 0 ? psiV : psiS;
    T += 2 * ps * pc[b] * (s1 - pc[b]);
    U += 2 * ps * pc[b];
  }
  const double s2 = 0.5 * (s1 * s1 - sq), k16 = 16.0 / (M_PI * M_PI);
  for (int i = 0; i < na; ++i) {
    const int a = act[i];
    const double p = pc[a], Pa = s2 - p * (s1 - p), ps = a == 0 ? psiV : psiS;
    const double chem = ps * (6 * p - 6 * p * p + 2 * Pa) + (T - 2 * ps * p * (s1 - p)) - p * (U - 2 * ps * p);
    const double lin = a == 0 ? m.gamma_s * (s1 - pc[0]) : m.gamma_s * pc[0] + m.gamma_gb * (s1 - pc[0] - p);
    const double dw = k16 * lin + m.gamma_triple * Pa;
    force[i] = -m.eps * grad[a] - dw / m.eps - chem;
  }
}

// rhs_evaluate without advection, on the cache above.
inline PetscErrorCode rhs_evaluate(const Grid& g, const ModelParams& m, Vec Uloc, Vec F, Cache* cc) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const PetscScalar* u;
  PetscScalar* fa;
  PetscCall(VecGetArrayRead(Uloc, &u));
  PetscCall(VecGetArray(F, &fa));
  fill_cache(g, b, m, u, cc);
  const Stencil st(g, b);
  const int K = g.K, n = K + 1, dof = g.dof();
  std::vector<int> act(n);
  std::vector<double> force(n), grad(n);
  const double inv_dx2 = 1.0 / (g.dx * g.dx);
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const PetscInt c = b.gindex(i, j, k);
        PetscScalar* out = fa + b.oindex(i, j, k) * dof;
        const FaceNeighbours f = st.faces(i, j, k);
        for (int s = 0; s < K; ++s) out[g.slot(s)] = 0.0;
        const int na = active(*cc, c, f, act.data());
        if (na > 1) {
          forces(*cc, c, f, act.data(), na, g.dx, m, grad.data(), force.data());
          double lambda = 0;
          for (int q = 0; q < na; ++q) lambda += force[q];
          lambda /= na;
          const double inv_te = 1.0 / (model::tau(cc->phases(c), act.data(), na, m) * m.eps);
          for (int q = 0; q < na; ++q)
            if (!model::is_vapour(act[q])) out[g.slot(act[q] - 1)] = (force[q] - lambda) * inv_te;
        }
        double dc = 0;
        for (int q = 0; q < f.count; ++q) {
          const PetscInt nb = f.idx[q];
          dc += 0.5 * (cc->mob[c] + cc->mob[nb]) * (cc->mu[nb] - cc->mu[c]);
        }
        out[g.conc()] = dc * inv_dx2;
      }
  PetscCall(VecRestoreArrayRead(Uloc, &u));
  PetscCall(VecRestoreArray(F, &fa));
  PetscFunctionReturn(0);
}

}  // namespace pfs::proposal
