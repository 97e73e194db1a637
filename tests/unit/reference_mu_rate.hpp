// The unit tests' cell-by-cell reference of gb_response's rate (grain_sweep.hpp): the GB
// response written the plain way, on a full CellCache, so the one-pass sweep is checked
// against an independent implementation.
#pragma once
#include <petscvec.h>

#include "pfsinter/advection.hpp"
#include "pfsinter/grid.hpp"
#include "pfsinter/stencil.hpp"

namespace pfs {

// χ ∂μ/∂t at every owned cell from the advection alone, for the velocities of `adv`:
// ∂c/∂t − ∂h_S/∂t with ∂φ_g/∂t = −A_g (the RHS's advection of the grains, the derived vapour
// taking −ΣA_g) and ∂c/∂t = −∇·Σ h_g v_g. Linear in the velocities for fixed upwind
// directions. `cc` is filled from the ghosted state with want_h; `rate` is a global Vec of
// the dof-1 DMDA `dm1` (gb_jump_dm).
PetscErrorCode advection_mu_rate(const Grid& g, const CellCache& cc, const AdvectionField& adv,
                                 Vec rate);

}  // namespace pfs
