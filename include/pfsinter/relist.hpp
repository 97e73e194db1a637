// The list update of the general path (rk, ssp, arkimex; the fused Euler step updates the lists
// in its own sweep). A TS stage can only change the values a cell stores, so before each step
// every cell also stores, at value 0, the grains a face neighbour holds: what may enter it
// within the step. Grains at 0 that no neighbour holds any more leave. A phase therefore moves
// at most one cell per step on this path (the stable steps move a front far less).
#pragma once
#include <petscvec.h>

#include "pfsinter/grid.hpp"

namespace pfs {

// Relists the owned cells of U (Uloc: a work vector of the grid, overwritten with U's ghosted
// copy). Where a cell's own grains and the candidates exceed N_max, the candidates with the
// largest neighbour value are kept; `*short_cells` (global) counts the cells that could not take
// them all. Collective.
PetscErrorCode relist_state(const Grid& g, Vec U, Vec Uloc, double* short_cells);

}  // namespace pfs
