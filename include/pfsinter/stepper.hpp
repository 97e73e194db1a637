// TS set-up from options and the pre/post-step hooks: the only place that knows the order
// of things in a step.
//   pre-step : keep the state (for a rejection); stable step from it (MODEL.md §4; with IMEX
//              without the diffusion limit), cut after rejections, min with the adaptive
//              proposal, clipped to the end time; then the grain velocities for that step
//              (and the advection limit)
//   RHS      : explicit types (euler, rk, ssp) integrate the whole rhs_evaluate; arkimex puts
//              the μ diffusion of c into the IFunction (imex.hpp), the rest into the RHS
//   stages   : rk/arkimex check every stage (finite, near the simplex); PETSc retries a
//              failed stage with a smaller step
//   post-step: the same check on the result: a failed step is rolled back (state, time, step
//              number) and retried with half the step; after -max_rejections the run stops
//              with the last good state written. Then simplex projection, TSRestartStep,
//              grain displacements, monitor, output
#pragma once
#include <petscts.h>

#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "pfsinter/diagnostics.hpp"
#include "pfsinter/diffusion_substeps.hpp"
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
  PetscInt last_output_step = -1;  // last time-series row
  PetscInt last_fields_step = -1;  // last field output
  std::string failure;      // non-empty when a hook stopped the run
  Diagnostics diag;         // of the last output
  GrainMotion* motion = nullptr;  // grain velocities (DO: none move)
  MotionReport motion_report;     // of the last velocity update
  PetscInt limited_steps = 0;     // steps whose MDi displacement was scaled down
  double L0 = 0;                  // first–last grain distance at t = 0 (strain)
  Vec3 axis0 = {1, 0, 0};         // its direction
  // Scheme and step control (issue 5).
  bool imex = false;              // -ts_type arkimex: diffusion implicit
  bool adaptive = false;          // a TSAdapt other than none proposes the step
  Mat J = nullptr;                // IMEX Jacobian (c–c coupling and the phases' diagonal)
  // -ts_type euler runs the fused step (ts_fused.hpp): one sweep, the start of the step kept
  // in Uloc for a rollback, and the next stable step from the sweep's reductions.
  bool fused = false;
  StepReductions red;             // of the state at the start of the step (the last accepted)
  bool have_red = false;          // false: compute them (first step, restart)
  StepReductions trial;           // of the step just swept
  DiffusionSubsteps substeps;     // -diffusion_substeps > 1: the sub-cycled μ diffusion
  double substeps_done = 0;       // diffusion substeps taken (all attempts of this run)
  long long floored = 0;          // MDi boundary updates held at -gb_response_floor (this run)
  long long calibrations = 0, measurements = 0;  // MDi updates, and those that measured R_b (this run)
  // Cells listing more than N_max grains (issue 14): the fused step drops the smallest (their
  // Σ φ dV in `dropped`), the general path's relist leaves candidates out (`relist_short`).
  double dropped = 0, overflow_cells = 0, relist_short = 0;
  Vec Ugood = nullptr;            // other types: state at the start of the step (rollback)
  double t_prev = 0;              // its time
  PetscInt step_prev = 0;         // its step number
  double reject_scale = 1;        // cut of the step after rejections, recovers by 1.1 a step
  PetscInt rejections = 0;        // consecutive rejected attempts of the current step
  PetscInt total_rejections = 0;  // all rejected attempts of the run (ours and PETSc's)
  PetscInt petsc_rejections = 0;  // TSGetStepRejections at the last post-step
  bool nan_injected = false;      // -test_nan_step done
  unsigned long long rhs_calls = 0;  // right-hand-side evaluations (seed of -test_noise)
  // Where the wall time goes (the end-of-run summary) and the ETA of the progress line.
  double wall_start = 0;           // MPI_Wtime at the start of the solve
  double time_fields = 0;          // right-hand side, IFunction and Jacobian evaluations
  double time_motion = 0;          // velocity updates (grain table, contacts, LSQR / fit)
  double time_output = 0;          // diagnostics and files
  bool restarted = false;          // continued from a checkpoint: t = 0 is not recorded again
  double box0 = 0;                 // volume (2D: area) of the density box at t = 0 (box strain)
  PetscInt last_monitor_step = -1; // last progress line
  // The contact solve (MDi), apart from the GB integrals: totals over the run, and for
  // -displacement both the largest RRMSE per dimension (NaN where it is undefined throughout).
  double time_lsqr = 0, time_linear = 0;
  PetscInt lsqr_iterations = 0;
  // The counters a checkpoint carries over, as this run found them (0, or a restart's): the
  // end-of-run summary reports this run's share, the time series the cumulative values.
  struct Counters {
    unsigned long long rhs_calls = 0;
    double time_lsqr = 0, time_linear = 0;
    PetscInt lsqr_iterations = 0;
  } at_start;
  std::array<double, 3> rrmse_max = {NAN, NAN, NAN};
  // Touching pairs at the last series row, to log contacts that open or close.
  std::vector<std::pair<PetscInt, PetscInt>> contact_pairs;
  bool have_contact_pairs = false;
  // The settings that made the run (option name, value as given or default): a restart
  // refuses a checkpoint written with other physics (checkpoint.hpp).
  std::vector<std::pair<std::string, std::string>> settings;
};

// Creates the TS on the grid's DMDA, applies -ts_* options (default: forward Euler with the
// computed step, no adaptivity) and installs the hooks.
PetscErrorCode stepper_setup(Stepper* s);
// Records the initial diagnostics and output, then runs TSSolve to the end time.
PetscErrorCode stepper_solve(Stepper* s, Vec U);
PetscErrorCode stepper_destroy(Stepper* s);

// Diagnostics and (if due or forced) output of the current state.
PetscErrorCode stepper_record(Stepper* s, Vec U, PetscInt step, double t, bool force);

// The time scheme's settings (TS type and the scheme options given) appended to s->settings,
// which a checkpoint stores (after stepper_setup).
PetscErrorCode stepper_scheme_settings(Stepper* s);

// End-of-run summary: where the wall time went (fields, grain velocities and, apart, the
// contact solve), and for -displacement both the RRMSE per dimension and each method's time.
PetscErrorCode stepper_summary(const Stepper& s, double wall);

}  // namespace pfs
