// MDi's vacancy absorption per step (docs/model.md, "Grain motion"): how much of a grain
// boundary's deficit one step absorbs (the response to a jump is measured by gb_response,
// grain_sweep.hpp).
//
// Constraint form (default): the step's jump of boundary b removes the fraction
// a = min(1, f_Ω(1 − exp(−Δt/t_r))) of its deficit D_b = χ(μ̂_b + p_ext − μ̄_b):
// Δu_b = a D_b / R_b along the boundary's normal, where R_b (deficit removed per unit jump)
// is measured from the advection, which is linear in the grains' velocities.
#pragma once

namespace pfs {

// a = min(1, f_Ω (1 − exp(−Δt/t_r))): 1 once t_r ≪ Δt (the whole deficit, whatever Ω is),
// f_Ω Δt/t_r in the rate regime t_r ≫ Δt.
double absorbed_fraction(double dt, double t_r, double f_omega);

}  // namespace pfs
