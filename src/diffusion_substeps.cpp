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
  PetscCall(DMDACreateCompatibleDMDA(g.da, 1, &da_));
  PetscCall(DMCreateGlobalVector(da_, &mu_));
  PetscCall(DMCreateLocalVector(da_, &muloc_));
  PetscCall(DMCreateLocalVector(da_, &mobloc_));
  PetscFunctionReturn(0);
}

PetscErrorCode DiffusionSubsteps::destroy() {
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&mobloc_));
  PetscCall(VecDestroy(&muloc_));
  PetscCall(VecDestroy(&mu_));
  PetscCall(DMDestroy(&da_));
  PetscFunctionReturn(0);
}

namespace {

// One substep of one x row of owned cells (n of them from ghosted index c, owned index o): the
// new μ from the six face fluxes, the faces in Stencil::faces' order (x−, x+, y−, y+, z−, z+),
// a face on the domain's boundary left out (zero flux). Template flags for the x ends and the
// y, z neighbours: the inner loop has no branch, so the compiler vectorises it.
template <bool XM, bool XP, bool YM, bool YP, bool ZM, bool ZP>
inline void substep_cells(const double* mu, const double* mob, PetscInt sy, PetscInt sz, PetscInt c,
                          PetscInt o, PetscInt n, double k, double inv_chi, double* out) {
  for (PetscInt q = 0; q < n; ++q) {
    const PetscInt x = c + q;
    const double m = mob[x], u = mu[x];
    double sum = 0;
    if (XM) sum += diffusion_face_flux(m, u, mob[x - 1], mu[x - 1]);
    if (XP) sum += diffusion_face_flux(m, u, mob[x + 1], mu[x + 1]);
    if (YM) sum += diffusion_face_flux(m, u, mob[x - sy], mu[x - sy]);
    if (YP) sum += diffusion_face_flux(m, u, mob[x + sy], mu[x + sy]);
    if (ZM) sum += diffusion_face_flux(m, u, mob[x - sz], mu[x - sz]);
    if (ZP) sum += diffusion_face_flux(m, u, mob[x + sz], mu[x + sz]);
    out[o + q] = u + k * sum * inv_chi;  // h_S is fixed: dμ = dc/χ
  }
}

// A row with its y, z flags fixed: the first and last cells (on the x boundary or not), the
// inner ones with both x neighbours.
template <bool YM, bool YP, bool ZM, bool ZP>
void substep_row(const double* mu, const double* mob, PetscInt sy, PetscInt sz, PetscInt c, PetscInt o,
                 PetscInt i0, PetscInt n, PetscInt nx, double k, double inv_chi, double* out) {
  PetscInt q0 = 0, q1 = n;  // [q0, q1): cells with both x neighbours in the domain
  if (i0 == 0) {
    if (nx == 1) {
      substep_cells<false, false, YM, YP, ZM, ZP>(mu, mob, sy, sz, c, o, 1, k, inv_chi, out);
      return;
    }
    substep_cells<false, true, YM, YP, ZM, ZP>(mu, mob, sy, sz, c, o, 1, k, inv_chi, out);
    q0 = 1;
  }
  const bool last = i0 + n == nx && q1 > q0;
  if (last) --q1;
  if (q1 > q0) substep_cells<true, true, YM, YP, ZM, ZP>(mu, mob, sy, sz, c + q0, o + q0, q1 - q0, k, inv_chi, out);
  if (last) substep_cells<true, false, YM, YP, ZM, ZP>(mu, mob, sy, sz, c + q1, o + q1, 1, k, inv_chi, out);
}

using RowKernel = void (*)(const double*, const double*, PetscInt, PetscInt, PetscInt, PetscInt, PetscInt,
                           PetscInt, PetscInt, double, double, double*);

// The row kernel of the flags ym | yp << 1 | zm << 2 | zp << 3.
RowKernel row_kernel(int flags) {
  static const RowKernel k[16] = {
      substep_row<0, 0, 0, 0>, substep_row<1, 0, 0, 0>, substep_row<0, 1, 0, 0>, substep_row<1, 1, 0, 0>,
      substep_row<0, 0, 1, 0>, substep_row<1, 0, 1, 0>, substep_row<0, 1, 1, 0>, substep_row<1, 1, 1, 0>,
      substep_row<0, 0, 0, 1>, substep_row<1, 0, 0, 1>, substep_row<0, 1, 0, 1>, substep_row<1, 1, 0, 1>,
      substep_row<0, 0, 1, 1>, substep_row<1, 0, 1, 1>, substep_row<0, 1, 1, 1>, substep_row<1, 1, 1, 1>};
  return k[flags];
}

}  // namespace

PetscErrorCode DiffusionSubsteps::open_start(const Grid& g, double** mob, double** mu) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  mu0_.resize(static_cast<size_t>(b.owned_cells()));
  PetscCall(VecGetArray(mu_, &open_));
  *mob = open_;
  *mu = mu0_.data();
  PetscFunctionReturn(0);
}

PetscErrorCode DiffusionSubsteps::close_start() {
  PetscFunctionBeginUser;
  PetscCall(VecRestoreArray(mu_, &open_));
  open_ = nullptr;
  PetscFunctionReturn(0);
}

PetscErrorCode DiffusionSubsteps::fill_start(const Grid& g, const ModelParams& m, Vec U) {
  PetscFunctionBeginUser;
  double *mob, *mu;
  PetscCall(open_start(g, &mob, &mu));
  const PetscScalar* u;
  PetscCall(VecGetArrayRead(U, &u));
  const int dof = g.dof();
  const PetscInt owned = static_cast<PetscInt>(mu0_.size());
  for (PetscInt o = 0; o < owned; ++o) {
    SweepWork::Derived d;
    derive_stored(g, m, u + o * dof, &d);
    mob[o] = d.mob;
    mu[o] = d.mu;
  }
  PetscCall(VecRestoreArrayRead(U, &u));
  PetscCall(close_start());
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
  // M of the start (φ is fixed over the substeps, so M is) ghosted once; then μ, the one field
  // a substep changes and exchanges.
  const PetscInt owned = b.owned_cells();
  PetscCheck(static_cast<PetscInt>(mu0_.size()) == owned && !open_, PetscObjectComm((PetscObject)g.da),
             PETSC_ERR_ORDER, "DiffusionSubsteps::apply without a closed start");
  PetscCall(DMGlobalToLocal(da_, mu_, INSERT_VALUES, mobloc_));
  PetscCall(VecGetArray(mu_, &a));
  for (PetscInt o = 0; o < owned; ++o) a[o] = mu0_[static_cast<size_t>(o)];
  PetscCall(VecRestoreArray(mu_, &a));
  const double tau = dt / n, k = tau / (g.dx * g.dx), inv_chi = 1.0 / m.chi;
  double bad = 0;
  const PetscInt sy = b.gm[0], sz = b.gm[0] * b.gm[1];
  const PetscScalar* mob;
  PetscCall(VecGetArrayRead(mobloc_, &mob));
  for (int s = 0; s < n; ++s) {
    PetscCall(DMGlobalToLocal(da_, mu_, INSERT_VALUES, muloc_));
    const PetscScalar* ml;
    PetscCall(VecGetArrayRead(muloc_, &ml));
    PetscCall(VecGetArray(mu_, &a));
    for (PetscInt kk = b.xs[2]; kk < b.xs[2] + b.xm[2]; ++kk)
      for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j) {
        const int flags = (j > 0) | (j < g.N[1] - 1) << 1 | (g.dim == 3 && kk > 0) << 2 |
                          (g.dim == 3 && kk < g.N[2] - 1) << 3;
        row_kernel(flags)(ml, mob, sy, sz, b.gindex(b.xs[0], j, kk), b.oindex(b.xs[0], j, kk), b.xs[0],
                          b.xm[0], g.N[0], k, inv_chi, a);
      }
    PetscCall(VecRestoreArray(mu_, &a));
    PetscCall(VecRestoreArrayRead(muloc_, &ml));
  }
  PetscCall(VecRestoreArrayRead(mobloc_, &mob));
  // c moves with μ (h_S fixed): one write of the state per step, not per substep.
  PetscCall(VecGetArray(U, &u));
  PetscCall(VecGetArray(mu_, &a));
  for (PetscInt o = 0; o < owned; ++o) {
    double& cc = u[o * dof + g.conc()];
    cc += m.chi * (a[o] - mu0_[static_cast<size_t>(o)]);
    if (!std::isfinite(cc)) bad += 1;
  }
  PetscCall(VecRestoreArray(mu_, &a));
  PetscCall(VecRestoreArray(U, &u));
  PetscCall(PetscLogFlops(6.0 * g.dim * static_cast<double>(owned) * n));
  PetscCallMPI(MPI_Allreduce(&bad, nonfinite, 1, MPI_DOUBLE, MPI_SUM, PetscObjectComm((PetscObject)g.da)));
  PetscFunctionReturn(0);
}

}  // namespace pfs
