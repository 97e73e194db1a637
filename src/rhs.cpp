#include "pfsinter/rhs.hpp"

#include <vector>

#include "pfsinter/model.hpp"

namespace pfs {

void cell_forces(const CellCache& cc, PetscInt cell, const FaceNeighbours& f, const int* active,
                 int na, double dx, const ModelParams& m, double* force) {
  const int n = cc.n;
  const double* pc = cc.phases(cell);
  double grad[64];
  std::vector<double> big;
  double* gr = grad;
  if (n > 64) {
    big.assign(n, 0.0);
    gr = big.data();
  }
  for (int i = 0; i < na; ++i) gr[active[i]] = 0.0;
  for (int q = 0; q < f.count; ++q)
    model::face_energy_grad_add(pc, cc.phases(f.idx[q]), active, na, dx, m, gr);
  const model::CellSums sums = model::cell_sums_listed(pc, active, na, m, cc.mu[cell]);
  for (int i = 0; i < na; ++i) {
    const int a = active[i];
    force[i] = -m.eps * gr[a] - model::dw_fast(pc, sums, m, a) / m.eps -
               model::chem_force_fast(pc, sums, a);
  }
}

// Advection of the slots at one cell, outside λ (MODEL.md §3): where the vapour is active it
// takes the opposite of the grains' sum (it is derived, so that happens by itself); where it
// is not, the grains' mean is removed so that Σφ stays 1.
void advect_cell(const Grid& g, const Box& b, const Stencil& st, const AdvectionField& adv,
                 const CellCache& cc, PetscInt c, const int* active, int na, PetscInt i,
                 PetscInt j, PetscInt k, double* a_s) {
  const int K = g.K, n = K + 1;
  // A slot zero at the cell and its face neighbours has zero face values (the limiters vanish
  // at a zero slope), so only the active slots are computed.
  for (int s = 0; s < K; ++s) a_s[s] = 0.0;
  for (int q = 0; q < na; ++q)
    if (!model::is_vapour(active[q])) {
      const int s = active[q] - 1;
      a_s[s] = advective_divergence(g, b, st, adv, s, &cc.phase[1 + s], n, i, j, k);
    }
  (void)c;
  bool vapour_active = false;
  double mean = 0;
  int grains = 0;
  for (int q = 0; q < na; ++q) {
    if (model::is_vapour(active[q])) vapour_active = true;
    else {
      mean += a_s[active[q] - 1];
      ++grains;
    }
  }
  if (vapour_active || grains == 0) return;
  mean /= grains;
  for (int q = 0; q < na; ++q) a_s[active[q] - 1] -= mean;
}

PetscErrorCode rhs_evaluate(const Grid& g, const ModelParams& m, Vec Uloc, Vec F, RhsWork* w,
                            const AdvectionField* adv, bool diffusion) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const PetscScalar* u;
  PetscScalar* fa;
  PetscCall(VecGetArrayRead(Uloc, &u));
  PetscCall(VecGetArray(F, &fa));
  const bool advect = adv && adv->active;
  w->cache.want_h = advect;
  fill_cell_cache(g, b, m, u, &w->cache);
  const CellCache& cc = w->cache;
  const Stencil st(g, b);
  const int K = g.K, n = K + 1, dof = g.dof();
  std::vector<int> active(n);
  std::vector<double> force(n), adv_phi(K);
  const double inv_dx2 = 1.0 / (g.dx * g.dx);
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const PetscInt c = b.gindex(i, j, k);
        PetscScalar* out = fa + b.oindex(i, j, k) * dof;
        const FaceNeighbours f = st.faces(i, j, k);
        for (int s = 0; s < K; ++s) out[g.slot(s)] = 0.0;
        // Phase fields: forces, minus their mean over the active phases (λ), over τε.
        const int na = active_phases(cc, c, f, active.data());
        if (na > 1) {
          cell_forces(cc, c, f, active.data(), na, g.dx, m, force.data());
          double lambda = 0;
          for (int q = 0; q < na; ++q) lambda += force[q];
          lambda /= na;
          const double inv_te = 1.0 / (model::tau(cc.phases(c), active.data(), na, m) * m.eps);
          for (int q = 0; q < na; ++q)
            if (!model::is_vapour(active[q]))
              out[g.slot(active[q] - 1)] = (force[q] - lambda) * inv_te;
        }
        // Solid amount: ∂c/∂t = ∇·(M∇μ) as a sum of face fluxes, so ∫c is exact.
        out[g.conc()] = diffusion ? solid_diffusion(cc, c, f, inv_dx2) : 0.0;
        if (advect) {
          advect_cell(g, b, st, *adv, cc, c, active.data(), na, i, j, k, adv_phi.data());
          for (int s = 0; s < K; ++s) out[g.slot(s)] -= adv_phi[s];
          // The solid moves with its grains: J = Σ h_s v_s (the excess form, MODEL.md §3).
          // h_s is zero wherever φ_s is: the same active slots.
          for (int q = 0; q < na; ++q)
            if (!model::is_vapour(active[q])) {
              const int s = active[q] - 1;
              out[g.conc()] -= advective_divergence(g, b, st, *adv, s, &cc.hslot[s], K, i, j, k);
            }
        }
      }
  PetscCall(VecRestoreArrayRead(Uloc, &u));
  PetscCall(VecRestoreArray(F, &fa));
  PetscFunctionReturn(0);
}

// Gathers the listed phases of one cell into a compact vector (vapour always at 0, so that
// the model's pair rules still apply): zero phases add nothing to w, ψ or a face's energy.
static int compact(const double* p, const int* list, int nl, double* out) {
  int nc = 1;
  out[0] = p[model::kVapour];
  for (int i = 0; i < nl; ++i)
    if (!model::is_vapour(list[i])) out[nc++] = p[list[i]];
  return nc;
}

void local_energies(const Grid& g, const Box& b, const ModelParams& m, const CellCache& cc,
                    double* grand_potential, double* free_energy) {
  const Stencil st(g, b);
  const int n = cc.n;
  std::vector<int> list(n);
  std::vector<double> pc(n), pn(n);
  double grad_e = 0, bulk_w = 0, bulk_psi = 0, bulk_f = 0;
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const PetscInt c = b.gindex(i, j, k), ijk[3] = {i, j, k};
        const double* p = cc.phases(c);
        // Each face once: the one towards +x, +y, +z, over the phases non-zero on either side.
        for (int d = 0; d < g.dim; ++d)
          if (ijk[d] < g.N[d] - 1) {
            const PetscInt two[2] = {c, c + st.stride(d)};
            const int nl = phases_in_masks(cc, two, 2, list.data());
            if (nl < 2) continue;  // one phase on both sides: no gradient energy
            const int nc = compact(p, list.data(), nl, pc.data());
            compact(cc.phases(two[1]), list.data(), nl, pn.data());
            grad_e += model::face_energy(pc.data(), pn.data(), nc, g.dx, m);
          }
        const int nl = nonzero_phases(cc, c, list.data());
        const int nc = compact(p, list.data(), nl, pc.data());
        bulk_w += model::w(pc.data(), nc, m);
        const double mu = cc.mu[c];
        for (int a = 0; a < nc; ++a) bulk_psi += model::h(pc.data(), nc, a) * model::psi(m, a, mu);
        bulk_f += 0.5 * m.chi * mu * mu;
      }
  const double dv = g.cell_volume();
  *grand_potential = dv * (m.eps * grad_e + bulk_w / m.eps + bulk_psi);
  *free_energy = dv * (m.eps * grad_e + bulk_w / m.eps + bulk_f);
}

PetscErrorCode discrete_energies(const Grid& g, const ModelParams& m, Vec Uloc,
                                 double* grand_potential, double* free_energy, RhsWork* w) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const PetscScalar* u;
  PetscCall(VecGetArrayRead(Uloc, &u));
  fill_cell_cache(g, b, m, u, &w->cache);
  PetscCall(VecRestoreArrayRead(Uloc, &u));
  double loc[2], glob[2];
  local_energies(g, b, m, w->cache, &loc[0], &loc[1]);
  PetscCallMPI(MPI_Allreduce(loc, glob, 2, MPI_DOUBLE, MPI_SUM, PetscObjectComm((PetscObject)g.da)));
  *grand_potential = glob[0];
  *free_energy = glob[1];
  PetscFunctionReturn(0);
}

}  // namespace pfs
