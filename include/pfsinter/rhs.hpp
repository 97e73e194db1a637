// The right-hand side of the φ–c system for given grain velocities (zero in the DO model).
#pragma once
#include <petscvec.h>

#include "pfsinter/advection.hpp"
#include "pfsinter/grid.hpp"
#include "pfsinter/params.hpp"
#include "pfsinter/stencil.hpp"

namespace pfs {

struct RhsWork {
  CellCache cache;
};

// Forces −δΩ/δφ_a (before the Lagrange multiplier) at one cell: the exact gradient of the
// discrete grand potential Ω = ΔV[Σ_faces ε a_f + Σ_cells (w/ε + Σ h_b ψ_b(μ))] at fixed μ.
void cell_forces(const CellCache& cc, PetscInt cell, const FaceNeighbours& f, const int* active,
                 int nactive, double dx, const ModelParams& m, double* force);

// dU/dt from the ghosted local state Uloc into the global vector F. `adv` carries the
// grains' velocities (nullptr or inactive: no advection, the DO model).
PetscErrorCode rhs_evaluate(const Grid& g, const ModelParams& m, Vec Uloc, Vec F, RhsWork* w,
                            const AdvectionField* adv = nullptr);

// This rank's share of the two energies below, from a filled cache.
void local_energies(const Grid& g, const Box& b, const ModelParams& m, const CellCache& cc,
                    double* grand_potential, double* free_energy);

// The discrete grand potential Ω at fixed μ field (for tests of cell_forces) and the free
// energy F = ∫ [ε a + w/ε + χμ²/2] dV (MODEL.md §7) of a ghosted local state; both global.
PetscErrorCode discrete_energies(const Grid& g, const ModelParams& m, Vec Uloc,
                                 double* grand_potential, double* free_energy, RhsWork* w);

}  // namespace pfs
