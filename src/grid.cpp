#include "pfsinter/grid.hpp"

#include <string>

namespace pfs {

PetscErrorCode grid_create(MPI_Comm comm, int dim, const PetscInt n[3], int nmax, PetscInt n_grains,
                           double dx, int stencil_width, Grid* g) {
  PetscFunctionBeginUser;
  PetscCheck(nmax >= 1 && nmax <= kMaxPhases, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "N_max must lie in 1..%d", kMaxPhases);
  PetscCheck(n_grains <= kMaxGrains, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "grain ids are packed in 17 bits: at most %" PetscInt_FMT " grains", kMaxGrains);
  g->dim = dim;
  g->nmax = nmax;
  g->n_grains = n_grains;
  g->dx = dx;
  g->stencil_width = stencil_width;
  for (int d = 0; d < 3; ++d) g->N[d] = (d < dim) ? n[d] : 1;
  const DMBoundaryType bnd = DM_BOUNDARY_NONE;
  // A box stencil: the face-energy gradient needs only faces, but the grain-motion
  // stencils (limited advection, GB normals) need the diagonal neighbours too.
  if (dim == 2) {
    PetscCall(DMDACreate2d(comm, bnd, bnd, DMDA_STENCIL_BOX, n[0], n[1], PETSC_DECIDE,
                           PETSC_DECIDE, g->dof(), stencil_width, nullptr, nullptr, &g->da));
  } else {
    PetscCall(DMDACreate3d(comm, bnd, bnd, bnd, DMDA_STENCIL_BOX, n[0], n[1], n[2], PETSC_DECIDE,
                           PETSC_DECIDE, PETSC_DECIDE, g->dof(), stencil_width, nullptr, nullptr,
                           nullptr, &g->da));
  }
  PetscCall(DMSetFromOptions(g->da));
  PetscCall(DMSetUp(g->da));
  for (int k = 0; k < nmax; ++k)
    PetscCall(DMDASetFieldName(g->da, g->value(k), ("phi_" + std::to_string(k)).c_str()));
  for (int w = 0; w < g->id_words(); ++w)
    PetscCall(DMDASetFieldName(g->da, g->id_word(w), ("ids_" + std::to_string(w)).c_str()));
  PetscCall(DMDASetFieldName(g->da, g->conc(), "c"));
  // No DMDASetUniformCoordinates: nothing reads them (cell centres are Grid::x) and they cost
  // 24 B per cell, a third of a state vector at N_max 6.
  PetscFunctionReturn(0);
}

PetscErrorCode grid_destroy(Grid* g) {
  PetscFunctionBeginUser;
  PetscCall(DMDestroy(&g->da));
  PetscFunctionReturn(0);
}

PetscErrorCode grid_box(const Grid& g, Box* b) {
  PetscFunctionBeginUser;
  PetscInt xs[3] = {0, 0, 0}, xm[3] = {1, 1, 1}, gs[3] = {0, 0, 0}, gm[3] = {1, 1, 1};
  PetscCall(DMDAGetCorners(g.da, &xs[0], &xs[1], &xs[2], &xm[0], &xm[1], &xm[2]));
  PetscCall(DMDAGetGhostCorners(g.da, &gs[0], &gs[1], &gs[2], &gm[0], &gm[1], &gm[2]));
  if (g.dim == 2) {
    xs[2] = gs[2] = 0;
    xm[2] = gm[2] = 1;
  }
  for (int d = 0; d < 3; ++d) {
    b->xs[d] = xs[d];
    b->xm[d] = xm[d];
    b->gs[d] = gs[d];
    b->gm[d] = gm[d];
  }
  PetscFunctionReturn(0);
}

}  // namespace pfs
