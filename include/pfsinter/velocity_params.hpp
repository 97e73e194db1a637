// Parameters of the grain velocity models (MODEL.md §5); see velocity.hpp.
#pragma once
#include <array>
#include <string>

#include "pfsinter/contact_solver.hpp"

namespace pfs {

// Face reconstruction of the advective fluxes (advection.hpp).
enum class Limiter { Upwind, Minmod, VanLeer, MC };
Limiter parse_limiter(const std::string& s);  // upwind|minmod|vanleer|mc

enum class MotionModel { DO, AdvMu, MDi, Imposed };

// MDi's absorption per step (mdi_absorption.hpp): the constraint form removes the fraction
// min(1, f_Ω(1 − e^{−Δt/t_r})) of each boundary's deficit using its measured response; the
// relaxation form turns f_Ω(1 − e^{−Δt/t_r}) of the deficit into a jump of l0 per unit
// deficit (the paper's formula as printed), whatever the advection then fills.
enum class AbsorptionForm { Constraint, Relaxation };

struct MotionParams {
  MotionModel model = MotionModel::DO;
  double kappa = 3200;      // ADV-μ stiffness
  double t_r = 1e-8;        // MDi GB relaxation time
  double omega = 1.22e-5;   // atomic volume [l0³]: ΩΔn = (Ω N_A / V_m) Δc (paper's n = c N_A/V_m)
  double p_ext = 0;         // external isotropic pressure, a shift of μ̂
  DisplacementMethod displacement = DisplacementMethod::Lsqr;
  bool mu_hat_global = false;  // MDi: one surface μ̂ for all boundaries (default: per boundary)
  bool absorb_only = true;     // MDi: a boundary that would emit (push apart) does not move
  AbsorptionForm absorption = AbsorptionForm::Constraint;
  double gb_vapour_max = 1;    // MDi and ADV-μ: GB cells count only where φ_V ≤ this (1: all)
  double gb_response_floor = 0.25;  // MDi constraint form: R_b ≥ this × the mean measured R
  int gb_response_interval = 1;     // MDi constraint form: velocity updates between R_b measurements
  bool mu_hat_truncated = false;  // μ̂ over the surface region φ_Vφ_s ≥ g_T only (default: all cells)
  int interval = 1;            // steps between velocity updates
  double disp_limit = 0.5;     // |u_g| ≤ C Δx per step (MDi), CFL number (ADV-μ, imposed)
  double g_T = 0.14;           // GB region φ_aφ_b ≥ g_T
  Limiter limiter = Limiter::VanLeer;
  std::array<double, 3> imposed = {0, 0, 0};
};

}  // namespace pfs
