// Projection onto the Gibbs simplex after every step: clip negatives (and the derived
// vapour) to 0, renormalise Σφ = 1. The solid amount c is untouched, so μ = (c − h_S)/χ
// absorbs the change of h_S and ∫c stays exact (MODEL.md §3, §9).
#pragma once
#include <petscvec.h>

#include "pfsinter/grid.hpp"

namespace pfs {

// Projects one cell's K slot values in place (vapour derived). Returns the largest
// violation found (how far outside the simplex the cell was).
double project_cell(double* slots, int K);

PetscErrorCode project_simplex(const Grid& g, Vec U, double* max_violation);

}  // namespace pfs
