// Per-boundary integrals from the fields (MODEL.md §5.3): which grains touch, V_ab, A_ab,
// the GB area diagnostic and the displacement jump Δu_ab, on the DMDA of grid.hpp.
#pragma once
#include <petscdmda.h>

#include <vector>

#include "pfsinter/contacts.hpp"
#include "pfsinter/grid.hpp"

namespace pfs {

struct GbParams {
  double eps = 0.4;   // interface width parameter ε
  double g_T = 0.14;  // GB region: φ_aφ_b ≥ g_T
  double vapour_max = 1;  // only cells with φ_V ≤ vapour_max count (1: all, the paper)
};

// l0 = π²ε/8: V / l0 is the area of a planar GB integrated over its whole profile.
double gb_l0(double eps);
// l0,T = (πε/4)(θ + ½ sin 2θ), θ = arccos(2√g_T): the same, truncated at g ≥ g_T.
double gb_l0_truncated(double eps, double g_T);

// A dof-1 DMDA laid out like the grid, for the per-cell jump density s(x) = ΩΔn.
PetscErrorCode gb_jump_dm(const Grid& g, DM* dm1);

// All touching pairs (a < b by the stored grain ids) with V, A, area, Δu = (l0/V) Σ 4φ_aφ_b s n̂ ΔV,
// n̂ = −∇(φ_a − φ_b)/|∇(φ_a − φ_b)| (from a into b), and the weighted mean of the density,
// mean = Σ 4φ_aφ_b s ΔV / V. `jump` is the density s, a global Vec of gb_jump_dm
// (nullptr: s = 0). Partial sums are reduced over ranks; the result is sorted by (a, b)
// and the same on every rank. Collective.
PetscErrorCode gb_contacts(const Grid& g, Vec state, Vec jump, const GbParams& p,
                           std::vector<Contact>* all);

}  // namespace pfs
