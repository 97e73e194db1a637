// The DMDA and the field layout. Nobody else hard-codes a dof index.
//
// Per cell the state holds the K grain slots φ_0..φ_{K-1} and the solid amount c
// (dof K). The vapour φ_V = 1 − Σφ_slot is derived. The paper's μ follows pointwise from
// c = h_S(φ) + χμ (MODEL.md §2, parabolic ψ), see model.hpp: storing the conserved c keeps
// ∫c dV a linear invariant of every Runge–Kutta / IMEX scheme, so it is conserved to
// round-off, and the simplex projection never touches it.
#pragma once
#include <petscdmda.h>

#include <array>

namespace pfs {

struct Grid {
  DM da = nullptr;
  int dim = 2;
  int K = 0;            // grain slots
  PetscInt N[3] = {1, 1, 1};  // global cells per direction (N[2] = 1 in 2D)
  double dx = 0.1;
  int stencil_width = 1;

  int dof() const { return K + 1; }
  int slot(int s) const { return s; }
  int conc() const { return K; }
  double cell_volume() const { return dim == 2 ? dx * dx : dx * dx * dx; }
  // Cell-centre coordinate of global index i along direction d.
  double x(int /*d*/, PetscInt i) const { return (static_cast<double>(i) + 0.5) * dx; }
  double extent(int d) const { return static_cast<double>(N[d]) * dx; }
};

// Creates the DMDA (zero-flux: faces at the domain boundary carry no flux) with K+1 dof.
PetscErrorCode grid_create(MPI_Comm comm, int dim, const PetscInt n[3], int K, double dx,
                           int stencil_width, Grid* g);
PetscErrorCode grid_destroy(Grid* g);

// Owned and ghosted boxes of this rank, with z collapsed to one layer in 2D, so that one
// flat-index loop serves 2D and 3D: index = ((k-gz)*gny + (j-gy))*gnx + (i-gx).
struct Box {
  PetscInt xs[3], xm[3];   // owned start / size
  PetscInt gs[3], gm[3];   // ghosted start / size
  PetscInt ghosted_cells() const { return gm[0] * gm[1] * gm[2]; }
  PetscInt owned_cells() const { return xm[0] * xm[1] * xm[2]; }
  PetscInt gindex(PetscInt i, PetscInt j, PetscInt k) const {
    return ((k - gs[2]) * gm[1] + (j - gs[1])) * gm[0] + (i - gs[0]);
  }
  PetscInt oindex(PetscInt i, PetscInt j, PetscInt k) const {
    return ((k - xs[2]) * xm[1] + (j - xs[1])) * xm[0] + (i - xs[0]);
  }
};
PetscErrorCode grid_box(const Grid& g, Box* b);

}  // namespace pfs
