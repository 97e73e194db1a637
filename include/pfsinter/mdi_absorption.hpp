// MDi's vacancy absorption per step (docs/model.md, "Grain motion"): how much of a grain
// boundary's deficit one step absorbs (the response to a jump is measured by gb_response,
// grain_sweep.hpp).
//
// Constraint form (default): the step's jump of boundary b removes the fraction
// a = min(1, f_Ω(1 − exp(−Δt/t_r))) of its deficit D_b = χ(μ̂_b + p_ext − μ̄_b):
// Δu_b = a D_b / R_b along the boundary's normal, where R_b (deficit removed per unit jump)
// is measured from the advection, which is linear in the grains' velocities.
#pragma once

#include <map>
#include <utility>
#include <vector>

namespace pfs {

// a = min(1, f_Ω (1 − exp(−Δt/t_r))): 1 once t_r ≪ Δt (the whole deficit, whatever Ω is),
// f_Ω Δt/t_r in the rate regime t_r ≫ Δt.
double absorbed_fraction(double dt, double t_r, double f_omega);

// R_b of each boundary from the trial jump: resp[q] the deficit it removed, jump[q] its
// realised normal jump, asked[q] = ±1 the direction asked for. Measured, R = resp/jump, where
// the solve realised at least 0.1 l0 of the asked direction and the response is positive; the
// others take the measured mean (the sharp GB's 1/l0 if none was measured). Then every R is at
// least floor × that mean: a fresh contact whose GB band lies in the neck's concave surface
// measures almost none (moving its grains hardly changes its mean μ) and would ask a jump of
// cells for a small deficit. Counts the boundaries that took the mean and the floor.
struct ResponseCounts {
  int unmeasured = 0, floored = 0;
  double mean = 0;  // the measured mean (what the unmeasured took)
};
std::vector<double> boundary_responses(const std::vector<double>& resp, const std::vector<double>& jump,
                                       const std::vector<double>& asked, double l0, double floor,
                                       ResponseCounts* counts);

// Between measurements (-gb_response_interval): boundary (a, b) keeps its last R, a boundary
// the last measurement did not see takes that measurement's mean (counted as unmeasured). The
// response changes with the neck's geometry, slowly against a step, and the constraint form
// corrects a stale R on the next update (the deficit it leaves is measured again).
using BoundaryKey = std::pair<long long, long long>;
std::vector<double> reused_responses(const std::vector<BoundaryKey>& boundaries,
                                     const std::map<BoundaryKey, double>& last, double mean,
                                     ResponseCounts* counts);

}  // namespace pfs
