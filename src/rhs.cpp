#include "pfsinter/rhs.hpp"

#include <vector>

#include "pfsinter/model.hpp"

namespace pfs {

void cell_forces(const CellCache& cc, PetscInt cell, const FaceNeighbours& f, const int* active,
                 int na, double dx, const ModelParams& m, double* force) {
  std::vector<double> vals(static_cast<size_t>(na) * (1 + f.count)), grad(na);
  const double* pn[6];
  for (int i = 0; i < na; ++i) vals[i] = cc.phases(cell)[active[i]];
  for (int q = 0; q < f.count; ++q) {
    double* v = &vals[static_cast<size_t>(q + 1) * na];
    for (int i = 0; i < na; ++i) v[i] = cc.phases(f.idx[q])[active[i]];
    pn[q] = v;
  }
  model::listed_forces(vals.data(), pn, f.count, active, na, cc.mu[cell], 1.0 / dx, m, grad.data(),
                       force);
}

PetscErrorCode rhs_evaluate(const Grid& g, const ModelParams& m, Vec Uloc, Vec F, RhsWork* w,
                            const AdvectionField* adv, bool diffusion) {
  PetscFunctionBeginUser;
  PetscCall(rhs_sweep(g, m, Uloc, F, &w->sweep, adv, diffusion));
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
