// Projection onto the Gibbs simplex after every step and on every stage: the Euclidean
// projection over all phases of a cell, the derived vapour included (no phase is special, as in λ):
// φ' = max(φ − θ, 0), Σφ' = 1. The solid amount c is untouched, so μ = (c − h_S)/χ absorbs
// the change of h_S and ∫c stays exact (docs/model.md).
#pragma once
#include <petscvec.h>

#include "pfsinter/grid.hpp"

namespace pfs {

// Projects n grain values in place (a cell's N_max stored values, empty entries 0, or a list
// of its grains; vapour φ_V = 1 − Σ values). A cell already on the simplex is left bit for bit.
// Returns the violation found: the most negative phase's magnitude (0 when none).
double project_cell(double* values, int n);

PetscErrorCode project_simplex(const Grid& g, Vec U, double* max_violation);

}  // namespace pfs
