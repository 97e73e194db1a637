#include "pfsinter/imex.hpp"

#include <vector>

#include "pfsinter/sweep.hpp"

namespace pfs {

namespace {

// μ and M of every ghosted cell (the diffusion's coefficients), from the stored state.
void mu_and_mobility(const Grid& g, const Box& b, const ModelParams& m, const PetscScalar* u,
                     std::vector<double>* mu, std::vector<double>* mob) {
  const PetscInt cells = b.ghosted_cells();
  mu->resize(cells);
  mob->resize(cells);
  SweepWork::Derived d;
  for (PetscInt c = 0; c < cells; ++c) {
    derive_cell(g, m, u + c * g.dof(), &d);
    (*mu)[c] = d.mu;
    (*mob)[c] = d.mob;
  }
}

}  // namespace

PetscErrorCode imex_block_fills(const Grid& g) {
  PetscFunctionBeginUser;
  const int dof = g.dof();
  std::vector<PetscInt> dfill(dof * dof, 0), ofill(dof * dof, 0);
  for (int a = 0; a < dof; ++a) dfill[a * dof + a] = 1;  // every dof on itself
  ofill[g.conc() * dof + g.conc()] = 1;                   // c couples to the neighbours' c
  PetscCall(DMDASetBlockFills(g.da, dfill.data(), ofill.data()));
  PetscFunctionReturn(0);
}

PetscErrorCode imex_ifunction(const Grid& g, const ModelParams& m, Vec Uloc, Vec Udot, Vec F,
                              RhsWork* w) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const PetscScalar *u, *ud;
  PetscScalar* fa;
  PetscCall(VecGetArrayRead(Uloc, &u));
  mu_and_mobility(g, b, m, u, &w->mu, &w->mob);
  PetscCall(VecRestoreArrayRead(Uloc, &u));
  PetscCall(VecGetArrayRead(Udot, &ud));
  PetscCall(VecGetArray(F, &fa));
  const Stencil st(g, b);
  const int dof = g.dof();
  const double inv_dx2 = 1.0 / (g.dx * g.dx);
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const PetscInt o = b.oindex(i, j, k) * dof;
        for (int e = 0; e < g.conc(); ++e) fa[o + e] = ud[o + e];  // φ and ids: explicit (ids: rate 0)
        fa[o + g.conc()] = ud[o + g.conc()] - solid_diffusion(w->mu.data(), w->mob.data(), b.gindex(i, j, k),
                                                              st.faces(i, j, k), inv_dx2);
      }
  PetscCall(VecRestoreArrayRead(Udot, &ud));
  PetscCall(VecRestoreArray(F, &fa));
  PetscFunctionReturn(0);
}

PetscErrorCode imex_ijacobian(const Grid& g, const ModelParams& m, Vec Uloc, double shift, Mat J,
                              RhsWork* w) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const PetscScalar* u;
  PetscCall(VecGetArrayRead(Uloc, &u));
  mu_and_mobility(g, b, m, u, &w->mu, &w->mob);
  PetscCall(VecRestoreArrayRead(Uloc, &u));
  const std::vector<double>& mob = w->mob;
  const Stencil st(g, b);
  const double scale = 1.0 / (m.chi * g.dx * g.dx);  // ∂μ/∂c = 1/χ
  PetscCall(MatZeroEntries(J));
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        MatStencil row;
        row.i = i;
        row.j = j;
        row.k = k;
        for (int e = 0; e < g.conc(); ++e) {
          row.c = e;
          PetscCall(MatSetValuesStencil(J, 1, &row, 1, &row, &shift, INSERT_VALUES));
        }
        const PetscInt c = b.gindex(i, j, k);
        const FaceNeighbours f = st.faces(i, j, k);
        MatStencil cols[7];
        PetscScalar vals[7];
        row.c = g.conc();
        cols[0] = row;
        vals[0] = shift;
        for (int q = 0; q < f.count; ++q) {
          const double mf = 0.5 * (mob[c] + mob[f.idx[q]]) * scale;
          MatStencil nb = row;
          const int side = f.idx[q] > c ? 1 : -1;
          if (f.dir[q] == 0) nb.i += side;
          else if (f.dir[q] == 1) nb.j += side;
          else nb.k += side;
          cols[q + 1] = nb;
          vals[q + 1] = -mf;
          vals[0] += mf;
        }
        PetscCall(MatSetValuesStencil(J, 1, &row, f.count + 1, cols, vals, INSERT_VALUES));
      }
  PetscCall(MatAssemblyBegin(J, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(J, MAT_FINAL_ASSEMBLY));
  PetscFunctionReturn(0);
}

}  // namespace pfs
