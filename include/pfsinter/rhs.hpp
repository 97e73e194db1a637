// The right-hand side of the φ–c system for given grain velocities (zero in the DO model).
#pragma once
#include <petscvec.h>

#include <functional>
#include <vector>

#include "pfsinter/advection.hpp"
#include "pfsinter/grid.hpp"
#include "pfsinter/params.hpp"
#include "pfsinter/stencil.hpp"
#include "pfsinter/sweep.hpp"

namespace pfs {

struct RhsWork {
  SweepWork sweep;              // the ring of the sweeps (sweep.hpp)
  std::vector<double> mu, mob;  // per ghosted cell: the implicit diffusion's coefficients (IMEX)
};

// Forces −δΩ/δφ_a (before the Lagrange multiplier) at one cell: the exact gradient of the
// discrete grand potential Ω = ΔV[Σ_faces ε a_f + Σ_cells (w/ε + Σ h_b ψ_b(μ))] at fixed μ.
// The cache's values gathered for model::listed_forces, the function the sweeps call (the unit
// tests' check of the forces on a small scene's full cache).
void cell_forces(const CellCache& cc, PetscInt cell, const FaceNeighbours& f, const int* active,
                 int nactive, double dx, const ModelParams& m, double* force);

// The μ diffusion of the solid at one cell, Σ_faces M_f (μ_n − μ_c)/Δx² with M_f the mean of
// the two cells' mobilities: a sum of face fluxes, so its sum over the cells is zero.
// Shared by the explicit RHS and the implicit part of the IMEX split (imex.hpp).
// mu, mob: per ghosted cell.
inline double solid_diffusion(const double* mu, const double* mob, PetscInt c, const FaceNeighbours& f,
                              double inv_dx2) {
  double dc = 0;
  for (int q = 0; q < f.count; ++q) {
    const PetscInt nb = f.idx[q];
    dc += 0.5 * (mob[c] + mob[nb]) * (mu[nb] - mu[c]);
  }
  return dc * inv_dx2;
}

// dU/dt from the ghosted local state Uloc into the global vector F (rhs_sweep). `adv` carries
// the grains' velocities (nullptr or inactive: no advection, the DO model). With
// `diffusion = false` the μ diffusion of c is left out (it is the implicit part of IMEX).
PetscErrorCode rhs_evaluate(const Grid& g, const ModelParams& m, Vec Uloc, Vec F, RhsWork* w,
                            const AdvectionField* adv = nullptr, bool diffusion = true);

// This rank's share of the two energies below, from a small scene's filled cache (tests).
void local_energies(const Grid& g, const Box& b, const ModelParams& m, const CellCache& cc,
                    double* grand_potential, double* free_energy);

// The same over the owned cells of a ghosted state with the sweep's ring (no cache); `also`
// (may be empty) is called for every owned cell with the ring filled around it, so that other
// per-cell sums share the pass.
PetscErrorCode ring_energies(const Grid& g, const ModelParams& m, const PetscScalar* u, const Box& b,
                             SweepWork* w, double* grand_potential, double* free_energy,
                             const std::function<void(PetscInt, PetscInt, PetscInt, PetscInt)>& also);

// The discrete grand potential Ω at fixed μ field (for tests of cell_forces) and the free
// energy F = ∫ [ε a + w/ε + χμ²/2] dV (MODEL.md §7) of a ghosted local state; both global.
PetscErrorCode discrete_energies(const Grid& g, const ModelParams& m, Vec Uloc,
                                 double* grand_potential, double* free_energy, RhsWork* w);

}  // namespace pfs
