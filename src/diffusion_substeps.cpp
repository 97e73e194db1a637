#include "pfsinter/diffusion_substeps.hpp"

#include <petscdmda.h>

#include <cmath>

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
  const int dof = g.dof();
  PetscScalar* u;
  PetscScalar* a;
  // (μ, M) of every owned cell from the state the phase step wrote.
  PetscCall(VecGetArray(U, &u));
  PetscCall(VecGetArray(A_, &a));
  const PetscInt owned = b.owned_cells();
  mu0_.resize(static_cast<size_t>(owned));
  for (PetscInt o = 0; o < owned; ++o) {
    SweepWork::Derived d;
    derive_stored(g, m, u + o * dof, &d);
    a[2 * o] = mu0_[static_cast<size_t>(o)] = d.mu;
    a[2 * o + 1] = d.mob;
  }
  PetscCall(VecRestoreArray(A_, &a));
  const double tau = dt / n, k = tau / (g.dx * g.dx), inv_chi = 1.0 / m.chi;
  double bad = 0;
  // Plane and row strides of the ghosted (μ, M) array; the faces in Stencil::faces' order
  // (x−, x+, y−, y+, z−, z+), the boundary ones left out (zero flux).
  const PetscInt sy = b.gm[0], sz = b.gm[0] * b.gm[1];
  for (int s = 0; s < n; ++s) {
    PetscCall(DMGlobalToLocal(da_, A_, INSERT_VALUES, Aloc_));
    const PetscScalar* al;
    PetscCall(VecGetArrayRead(Aloc_, &al));
    PetscCall(VecGetArray(A_, &a));
    for (PetscInt kk = b.xs[2]; kk < b.xs[2] + b.xm[2]; ++kk)
      for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j) {
        const bool ym = j > 0, yp = j < g.N[1] - 1;
        const bool zm = g.dim == 3 && kk > 0, zp = g.dim == 3 && kk < g.N[2] - 1;
        const PetscInt c0 = b.gindex(b.xs[0], j, kk), o0 = b.oindex(b.xs[0], j, kk);
        for (PetscInt i = b.xs[0], c = c0, o = o0; i < b.xs[0] + b.xm[0]; ++i, ++c, ++o) {
          const double* p = al + 2 * c;
          const double mu = p[0], mob = p[1];
          double sum = 0;
          if (i > 0) sum += diffusion_face_flux(mob, mu, p[-1], p[-2]);
          if (i < g.N[0] - 1) sum += diffusion_face_flux(mob, mu, p[3], p[2]);
          if (ym) sum += diffusion_face_flux(mob, mu, p[1 - 2 * sy], p[-2 * sy]);
          if (yp) sum += diffusion_face_flux(mob, mu, p[1 + 2 * sy], p[2 * sy]);
          if (zm) sum += diffusion_face_flux(mob, mu, p[1 - 2 * sz], p[-2 * sz]);
          if (zp) sum += diffusion_face_flux(mob, mu, p[1 + 2 * sz], p[2 * sz]);
          a[2 * o] = mu + k * sum * inv_chi;  // h_S is fixed: dμ = dc/χ
        }
      }
    PetscCall(VecRestoreArray(A_, &a));
    PetscCall(VecRestoreArrayRead(Aloc_, &al));
  }
  // c moves with μ (h_S fixed): one write of the state per step, not per substep.
  PetscCall(VecGetArray(A_, &a));
  for (PetscInt o = 0; o < owned; ++o) {
    double& cc = u[o * dof + g.conc()];
    cc += m.chi * (a[2 * o] - mu0_[static_cast<size_t>(o)]);
    if (!std::isfinite(cc)) bad += 1;
  }
  PetscCall(VecRestoreArray(A_, &a));
  PetscCall(VecRestoreArray(U, &u));
  PetscCall(PetscLogFlops(6.0 * g.dim * static_cast<double>(owned) * n));
  PetscCallMPI(MPI_Allreduce(&bad, nonfinite, 1, MPI_DOUBLE, MPI_SUM, PetscObjectComm((PetscObject)g.da)));
  PetscFunctionReturn(0);
}

}  // namespace pfs
