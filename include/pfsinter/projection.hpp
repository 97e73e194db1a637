// Projection onto the Gibbs simplex after every step and on every stage: the Euclidean
// projection over all K+1 phases, the derived vapour included (no phase is special, as in λ):
// φ' = max(φ − θ, 0), Σφ' = 1. The solid amount c is untouched, so μ = (c − h_S)/χ absorbs
// the change of h_S and ∫c stays exact (docs/model.md).
#pragma once
#include <petscvec.h>

#include "pfsinter/grid.hpp"

namespace pfs {

// Projects one cell's K slot values in place (vapour φ_V = 1 − Σ slots). A cell already on
// the simplex is left bit for bit. Returns the violation found: the most negative phase's
// magnitude (0 when none).
double project_cell(double* slots, int K);

PetscErrorCode project_simplex(const Grid& g, Vec U, double* max_violation);

}  // namespace pfs
