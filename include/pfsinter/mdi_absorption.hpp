// MDi's vacancy absorption per step (docs/model.md, "Grain motion"): how much of a grain
// boundary's deficit one step absorbs, and the boundary's measured response to a jump.
//
// Constraint form (default): the step's jump of boundary b removes the fraction
// a = min(1, f_Ω(1 − exp(−Δt/t_r))) of its deficit D_b = χ(μ̂_b + p_ext − μ̄_b):
// Δu_b = a D_b / R_b along the boundary's normal, where R_b (deficit removed per unit jump)
// is measured from the advection, which is linear in the grains' velocities.
#pragma once
#include <petscvec.h>

#include "pfsinter/advection.hpp"
#include "pfsinter/grid.hpp"
#include "pfsinter/params.hpp"
#include "pfsinter/stencil.hpp"

namespace pfs {

// a = min(1, f_Ω (1 − exp(−Δt/t_r))): 1 once t_r ≪ Δt (the whole deficit, whatever Ω is),
// f_Ω Δt/t_r in the rate regime t_r ≫ Δt.
double absorbed_fraction(double dt, double t_r, double f_omega);

// χ ∂μ/∂t at every owned cell from the advection alone, for the velocities of `adv`:
// ∂c/∂t − ∂h_S/∂t with ∂φ_s/∂t = −A_s (the RHS's advection of the slots, the derived vapour
// taking −ΣA_s) and ∂c/∂t = −∇·Σ h_s v_s. Linear in the velocities for fixed upwind
// directions. `cc` is filled from the ghosted state with want_h; `rate` is a global Vec of
// the dof-1 DMDA `dm1` (gb_jump_dm).
PetscErrorCode advection_mu_rate(const Grid& g, const CellCache& cc, const AdvectionField& adv,
                                 Vec rate);

}  // namespace pfs
