// TS set-up from options and the pre/post-step hooks: the only place that knows the order
// of things in a step.
//   pre-step : stable step from the current state (MODEL.md §4), clipped to the end time;
//              then the grain velocities for that step (and the advection limit)
//   RHS      : rhs_evaluate (explicit types integrate the whole right-hand side)
//   post-step: non-finite check, simplex projection, grain displacements, monitor, output
#pragma once
#include <petscts.h>

#include <string>

#include "pfsinter/diagnostics.hpp"
#include "pfsinter/output.hpp"
#include "pfsinter/stable_step.hpp"
#include "pfsinter/velocity.hpp"

namespace pfs {

struct Stepper {
  TS ts = nullptr;
  Grid* grid = nullptr;
  const Scene* scene = nullptr;
  Output* output = nullptr;
  ModelParams model;
  RunParams run;
  RhsWork work;
  Vec Uloc = nullptr;
  double t_end = 0;
  StableStep last;          // step of the current step and what limited it
  double solid0 = 0;        // ∫c at t = 0
  double max_mass_drift = 0;
  double max_violation = 0; // largest simplex violation fixed by the projection
  PetscInt last_output_step = -1;
  std::string failure;      // non-empty when a hook stopped the run
  Diagnostics diag;         // of the last output
  GrainMotion* motion = nullptr;  // grain velocities (DO: none move)
  MotionReport motion_report;     // of the last velocity update
  PetscInt limited_steps = 0;     // steps whose MDi displacement was scaled down
  double L0 = 0;                  // first–last grain distance at t = 0 (strain)
  Vec3 axis0 = {1, 0, 0};         // its direction
};

// Creates the TS on the grid's DMDA, applies -ts_* options (default: forward Euler with the
// computed step, no adaptivity) and installs the hooks.
PetscErrorCode stepper_setup(Stepper* s);
// Records the initial diagnostics and output, then runs TSSolve to the end time.
PetscErrorCode stepper_solve(Stepper* s, Vec U);
PetscErrorCode stepper_destroy(Stepper* s);

// Diagnostics and (if due or forced) output of the current state.
PetscErrorCode stepper_record(Stepper* s, Vec U, PetscInt step, double t, bool force);

}  // namespace pfs
