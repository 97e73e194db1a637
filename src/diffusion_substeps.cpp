#include "pfsinter/diffusion_substeps.hpp"

#include <petscdmda.h>

#include <cmath>

#include "pfsinter/stencil.hpp"
#include "pfsinter/sweep.hpp"

namespace pfs {

int diffusion_substep_count(double dt, double limit, double dt_factor) {
  const double h = limit * dt_factor;
  if (!(h > 0) || !std::isfinite(h) || !(dt > 0)) return 1;
  // A step at exactly N limits is N substeps, not N + 1 from the division's round-off.
  const double n = std::ceil(dt / h * (1 - 1e-12));
  return n < 1 ? 1 : n > 1e6 ? 1000000 : static_cast<int>(n);
}

PetscErrorCode DiffusionSubsteps::setup(const Grid& g) {
  PetscFunctionBeginUser;
  PetscCall(DMDACreateCompatibleDMDA(g.da, 2, &da_));
  PetscCall(DMCreateGlobalVector(da_, &A_));
  PetscCall(DMCreateLocalVector(da_, &Aloc_));
  PetscFunctionReturn(0);
}

PetscErrorCode DiffusionSubsteps::destroy() {
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&Aloc_));
  PetscCall(VecDestroy(&A_));
  PetscCall(DMDestroy(&da_));
  PetscFunctionReturn(0);
}

PetscErrorCode DiffusionSubsteps::apply(const Grid& g, const ModelParams& m, Vec U, double dt,
                                        int n, double* nonfinite) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const Stencil st(g, b);
  const int dof = g.dof();
  PetscScalar* u;
  PetscScalar* a;
  // (μ, M) of every owned cell from the state the phase step wrote.
  PetscCall(VecGetArray(U, &u));
  PetscCall(VecGetArray(A_, &a));
  const PetscInt owned = b.owned_cells();
  for (PetscInt o = 0; o < owned; ++o) {
    SweepWork::Derived d;
    derive_cell(g, m, u + o * dof, &d);
    a[2 * o] = d.mu;
    a[2 * o + 1] = d.mob;
  }
  PetscCall(VecRestoreArray(A_, &a));
  const double tau = dt / n, k = tau / (g.dx * g.dx), inv_chi = 1.0 / m.chi;
  double bad = 0;
  for (int s = 0; s < n; ++s) {
    PetscCall(DMGlobalToLocal(da_, A_, INSERT_VALUES, Aloc_));
    const PetscScalar* al;
    PetscCall(VecGetArrayRead(Aloc_, &al));
    PetscCall(VecGetArray(A_, &a));
    const bool last = s + 1 == n;
    for (PetscInt kk = b.xs[2]; kk < b.xs[2] + b.xm[2]; ++kk)
      for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
        for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
          const PetscInt c = b.gindex(i, j, kk), o = b.oindex(i, j, kk);
          const double mu = al[2 * c], mob = al[2 * c + 1];
          const FaceNeighbours f = st.faces(i, j, kk);
          double sum = 0;
          for (int q = 0; q < f.count; ++q)
            sum += diffusion_face_flux(mob, mu, al[2 * f.idx[q] + 1], al[2 * f.idx[q]]);
          const double dc = k * sum;
          double& cc = u[o * dof + g.conc()];
          cc += dc;
          a[2 * o] = mu + dc * inv_chi;  // h_S is fixed: dμ = dc/χ
          if (last && !std::isfinite(cc)) bad += 1;
        }
    PetscCall(VecRestoreArray(A_, &a));
    PetscCall(VecRestoreArrayRead(Aloc_, &al));
  }
  PetscCall(VecRestoreArray(U, &u));
  PetscCall(PetscLogFlops(6.0 * g.dim * static_cast<double>(owned) * n));
  PetscCallMPI(MPI_Allreduce(&bad, nonfinite, 1, MPI_DOUBLE, MPI_SUM, PetscObjectComm((PetscObject)g.da)));
  PetscFunctionReturn(0);
}

}  // namespace pfs
