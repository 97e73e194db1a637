// The DMDA and the field layout. Nobody else hard-codes a dof index.
//
// Per cell the state holds the phases present as up to N_max (value, grain id) pairs and the
// solid amount c (docs/model.md §12, "Storage"): values φ_0..φ_{N_max−1} (dof 0..N_max−1),
// then the ids packed three to a double (17 bits each, code = id + 1, 0 = empty entry), then c.
// Entries in use come first, with ascending ids; an empty entry has value 0 and code 0. The
// vapour φ_V = 1 − Σφ is derived. The paper's μ follows pointwise from c = h_S(φ) + χμ
// (MODEL.md §2, parabolic ψ), see model.hpp: storing the conserved c keeps ∫c dV a linear
// invariant of every Runge–Kutta / IMEX scheme, and the simplex projection never touches it.
// The ids' rate is exactly 0 (TS never changes them: u + Δt·0 = u); only the step's list update
// (the fused sweep, or the relist before each step of the other TS types) rewrites them.
#pragma once
#include <petscdmda.h>

#include <array>

namespace pfs {

constexpr int kIdBits = 17;                              // bits per packed id
constexpr int kIdsPerWord = 3;                           // 51 bits: exact in a double
constexpr PetscInt kMaxGrains = (PetscInt(1) << kIdBits) - 2;  // codes 1..2^17−1
constexpr int kMaxPhases = 32;                           // largest N_max (stack arrays)

struct Grid {
  DM da = nullptr;
  int dim = 2;
  int nmax = 0;          // N_max: (value, id) pairs per cell
  PetscInt n_grains = 0; // grains of the scene (ids 0..n_grains−1)
  PetscInt N[3] = {1, 1, 1};  // global cells per direction (N[2] = 1 in 2D)
  double dx = 0.1;
  int stencil_width = 1;

  int id_words() const { return (nmax + kIdsPerWord - 1) / kIdsPerWord; }
  int dof() const { return nmax + id_words() + 1; }
  int value(int k) const { return k; }           // dof of entry k's value
  int id_word(int w) const { return nmax + w; }  // dof of packed id word w
  int conc() const { return nmax + id_words(); }
  double cell_volume() const { return dim == 2 ? dx * dx : dx * dx * dx; }
  // Cell-centre coordinate of global index i along direction d.
  double x(int /*d*/, PetscInt i) const { return (static_cast<double>(i) + 0.5) * dx; }
  double extent(int d) const { return static_cast<double>(N[d]) * dx; }
};

// Creates the DMDA (zero-flux: faces at the domain boundary carry no flux) with the layout
// above for nmax pairs per cell and grain ids 0..n_grains−1.
PetscErrorCode grid_create(MPI_Comm comm, int dim, const PetscInt n[3], int nmax, PetscInt n_grains,
                           double dx, int stencil_width, Grid* g);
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
