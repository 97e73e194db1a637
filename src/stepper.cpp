#include "pfsinter/stepper.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "pfsinter/checkpoint.hpp"
#include "pfsinter/imex.hpp"
#include "pfsinter/options.hpp"
#include "pfsinter/phases.hpp"
#include "pfsinter/projection.hpp"
#include "pfsinter/relist.hpp"
#include "pfsinter/ts_fused.hpp"

namespace pfs {

namespace {

// -test_nan_step: whether this evaluation gets the NaN (once, or at every attempt and later).
PetscErrorCode nan_due(Stepper* s, TS ts, bool* due) {
  PetscFunctionBeginUser;
  *due = false;
  if (s->run.test_nan_step < 0) PetscFunctionReturn(0);
  PetscInt step;
  PetscCall(TSGetStepNumber(ts, &step));
  if (step < s->run.test_nan_step || (step > s->run.test_nan_step && !s->run.test_nan_repeat) ||
      (s->nan_injected && !s->run.test_nan_repeat))
    PetscFunctionReturn(0);
  s->nan_injected = true;
  *due = true;
  PetscFunctionReturn(0);
}

// -test_nan_step: a NaN in the right-hand side of the middle cell (on its owner rank).
PetscErrorCode inject_nan(Stepper* s, TS ts, Vec F) {
  PetscFunctionBeginUser;
  bool due;
  PetscCall(nan_due(s, ts, &due));
  if (!due) PetscFunctionReturn(0);
  Box b;
  PetscCall(grid_box(*s->grid, &b));
  const PetscInt mid[3] = {s->grid->N[0] / 2, s->grid->N[1] / 2, s->grid->N[2] / 2};
  bool mine = true;
  for (int d = 0; d < 3; ++d) mine = mine && mid[d] >= b.xs[d] && mid[d] < b.xs[d] + b.xm[d];
  if (s->grid->dim == 2) mine = mid[0] >= b.xs[0] && mid[0] < b.xs[0] + b.xm[0] &&
                                mid[1] >= b.xs[1] && mid[1] < b.xs[1] + b.xm[1];
  PetscScalar* f;
  PetscCall(VecGetArray(F, &f));
  if (mine) f[b.oindex(mid[0], mid[1], s->grid->dim == 2 ? 0 : mid[2]) * s->grid->dof() + s->grid->conc()] = NAN;
  PetscCall(VecRestoreArray(F, &f));
  PetscFunctionReturn(0);
}

// The ghosted state on which the callbacks evaluate: U, projected onto the simplex cell by
// cell. The state after a step is projected anyway, so explicit Euler sees no change; the
// stages of rk/arkimex are not, and off the simplex τ(φ) = Σ τφφ/Σ φφ can change sign or
// vanish (a 2-stage RK then overshoots to φ ≈ −0.3 at triple junctions). Evaluating on the
// projected stage keeps the right-hand side Lipschitz. c is untouched, so ∫c stays exact.
PetscErrorCode local_state(Stepper* s, Vec U) {
  PetscFunctionBeginUser;
  PetscCall(DMGlobalToLocal(s->grid->da, U, INSERT_VALUES, s->Uloc));
  PetscInt n;
  PetscScalar* u;
  PetscCall(VecGetLocalSize(s->Uloc, &n));
  PetscCall(VecGetArray(s->Uloc, &u));
  const int dof = s->grid->dof();
  for (PetscInt c = 0; c < n / dof; ++c) project_cell(u + c * dof, s->grid->nmax);
  PetscCall(VecRestoreArray(s->Uloc, &u));
  PetscFunctionReturn(0);
}

// -test_noise: A ξ on the rate of every grain a cell stores, ξ uniform in [−1, 1] from a hash of
// (global cell, grain, evaluation count), so the noise is the same on any number of ranks.
PetscErrorCode add_noise(Stepper* s, Vec U, Vec F) {
  PetscFunctionBeginUser;
  const double A = s->run.test_noise;
  ++s->rhs_calls;
  if (A <= 0) PetscFunctionReturn(0);
  const Grid& g = *s->grid;
  Box b;
  PetscCall(grid_box(g, &b));
  PetscScalar* f;
  const PetscScalar* u;
  PetscCall(VecGetArray(F, &f));
  PetscCall(VecGetArrayRead(U, &u));
  const int dof = g.dof();
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const unsigned long long cell = static_cast<unsigned long long>((k * g.N[1] + j) * g.N[0] + i);
        const PetscInt o = b.oindex(i, j, k) * dof;
        int ids[kMaxPhases];
        const int n = read_ids(g, u + o, ids);
        for (int e = 0; e < n; ++e) {
          unsigned long long z = ((cell << kIdBits) + ids[e]) * 0x9E3779B97F4A7C15ULL + s->rhs_calls * 0xBF58476D1CE4E5B9ULL;
          z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;  // splitmix64 finaliser
          z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
          z ^= z >> 31;
          const double xi = 2.0 * (static_cast<double>(z >> 11) * 0x1.0p-53) - 1.0;
          f[o + g.value(e)] += A * xi;
        }
      }
  PetscCall(VecRestoreArrayRead(U, &u));
  PetscCall(VecRestoreArray(F, &f));
  PetscFunctionReturn(0);
}

// The whole right-hand side (explicit types) or its explicit part (IMEX: no μ diffusion).
PetscErrorCode rhs_callback(TS ts, PetscReal, Vec U, Vec F, void* ctx) {
  PetscFunctionBeginUser;
  auto* s = static_cast<Stepper*>(ctx);
  const double t0 = MPI_Wtime();
  PetscCall(local_state(s, U));
  const AdvectionField* adv = (s->motion && s->motion->moves()) ? &s->motion->field() : nullptr;
  PetscCall(rhs_evaluate(*s->grid, s->model, s->Uloc, F, &s->work, adv, !s->imex));
  PetscCall(add_noise(s, U, F));
  PetscCall(inject_nan(s, ts, F));
  s->time_fields += MPI_Wtime() - t0;
  PetscFunctionReturn(0);
}

// The fused step (ts_fused.hpp): one sweep from the ghosted start of the step into U.
PetscErrorCode fused_step_callback(TS ts, Vec U, double dt, void* ctx) {
  PetscFunctionBeginUser;
  auto* s = static_cast<Stepper*>(ctx);
  if (!s->failure.empty()) PetscFunctionReturn(0);  // the pre-step stopped the run
  const double t0 = MPI_Wtime();
  SweepExtras x;
  bool due;
  PetscCall(nan_due(s, ts, &due));
  if (due) {
    x.nan_cell = true;
    for (int d = 0; d < 3; ++d) x.nan_ijk[d] = d < s->grid->dim ? s->grid->N[d] / 2 : 0;
  }
  const AdvectionField* adv = (s->motion && s->motion->moves()) ? &s->motion->field() : nullptr;
  const bool split = s->substeps.active();
  NewStateFields start;  // the substeps' M and μ, from the step's own cells
  if (split) PetscCall(s->substeps.open_start(*s->grid, &start.mob, &start.mu));
  PetscCall(fused_euler_step(*s->grid, s->model, s->Uloc, U, dt, &s->work.sweep, adv, x, &s->trial,
                             !split, start));
  if (split) PetscCall(s->substeps.close_start());
  if (split && s->trial.nonfinite == 0) {
    // The diffusion over the same step, in substeps within the new state's limit.
    const int n = diffusion_substep_count(dt, diffusion_limit(*s->grid, s->trial.max_mob_over_chi),
                                          s->run.dt_factor);
    double bad = 0;
    PetscCall(s->substeps.apply(*s->grid, s->model, U, dt, n, &bad));
    s->trial.nonfinite += bad;
    s->substeps_done += n;
  }
  ++s->rhs_calls;
  s->time_fields += MPI_Wtime() - t0;
  PetscFunctionReturn(0);
}

PetscErrorCode ifunction_callback(TS, PetscReal, Vec U, Vec Udot, Vec F, void* ctx) {
  PetscFunctionBeginUser;
  auto* s = static_cast<Stepper*>(ctx);
  const double t0 = MPI_Wtime();
  PetscCall(local_state(s, U));
  PetscCall(imex_ifunction(*s->grid, s->model, s->Uloc, Udot, F, &s->work));
  s->time_fields += MPI_Wtime() - t0;
  PetscFunctionReturn(0);
}

PetscErrorCode ijacobian_callback(TS, PetscReal, Vec U, Vec, PetscReal shift, Mat A, Mat P,
                                  void* ctx) {
  PetscFunctionBeginUser;
  auto* s = static_cast<Stepper*>(ctx);
  const double t0 = MPI_Wtime();
  PetscCall(local_state(s, U));
  PetscCall(imex_ijacobian(*s->grid, s->model, s->Uloc, shift, P, &s->work));
  s->time_fields += MPI_Wtime() - t0;
  if (A != P) {
    PetscCall(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY));
  }
  PetscFunctionReturn(0);
}

// What is wrong with a state, or "" : a non-finite value anywhere, or values that leave the
// simplex by more than -reject_violation (the projection fixes ~2e-3 at profile feet).
PetscErrorCode check_state(Stepper* s, Vec U, std::string* what) {
  PetscFunctionBeginUser;
  PetscInt n;
  const PetscScalar* u;
  PetscCall(VecGetLocalSize(U, &n));
  PetscCall(VecGetArrayRead(U, &u));
  const int dof = s->grid->dof(), K = s->grid->nmax;
  double loc[2] = {0, 0};  // [non-finite count, largest violation]
  for (PetscInt c = 0; c < n / dof; ++c) {
    const PetscScalar* v = u + c * dof;
    double sum = 0;
    for (int a = 0; a < dof; ++a)
      if (!std::isfinite(v[a])) loc[0] += 1;
    for (int a = 0; a < K; ++a) {
      loc[1] = std::max(loc[1], -v[a]);
      loc[1] = std::max(loc[1], v[a] - 1);
      sum += v[a];
    }
    loc[1] = std::max(loc[1], sum - 1);
  }
  PetscCall(VecRestoreArrayRead(U, &u));
  double glob[2];
  PetscCallMPI(MPI_Allreduce(loc, glob, 2, MPI_DOUBLE, MPI_MAX, PetscObjectComm((PetscObject)U)));
  char buf[160];
  what->clear();
  if (glob[0] > 0) {
    *what = "non-finite values";
  } else if (glob[1] > s->run.reject_violation) {
    std::snprintf(buf, sizeof buf, "simplex left by %.3g > -reject_violation %g", glob[1],
                  s->run.reject_violation);
    *what = buf;
  }
  PetscFunctionReturn(0);
}

// The same verdict for a fused step, from its sweep's reductions.
void sweep_problem(const Stepper* s, std::string* what) {
  what->clear();
  char buf[160];
  if (s->trial.nonfinite > 0) {
    *what = "non-finite values";
  } else if (s->trial.max_violation > s->run.reject_violation) {
    std::snprintf(buf, sizeof buf, "simplex left by %.3g > -reject_violation %g",
                  s->trial.max_violation, s->run.reject_violation);
    *what = buf;
  }
}

// Stage check of rk / arkimex: a bad stage makes PETSc retry the step with a smaller one.
PetscErrorCode stage_check(TS ts, PetscReal, Vec Y, PetscBool* accept) {
  PetscFunctionBeginUser;
  void* ctx;
  PetscCall(TSGetApplicationContext(ts, &ctx));
  auto* s = static_cast<Stepper*>(ctx);
  std::string what;
  PetscCall(check_state(s, Y, &what));
  *accept = what.empty() ? PETSC_TRUE : PETSC_FALSE;
  PetscFunctionReturn(0);
}

// A failure found before the step (pre-step): the state at its start is the last good one;
// write it now. TSStep still takes the step; the post-step rolls it back and stops the run.
PetscErrorCode stop_before_step(Stepper* s, Vec U, const std::string& why) {
  PetscFunctionBeginUser;
  std::string bad;
  PetscCall(check_state(s, U, &bad));
  char buf[512];
  std::snprintf(buf, sizeof buf, "step %lld (t = %.6g): %s; stopped, %s%s",
                static_cast<long long>(s->step_prev + 1), s->t_prev, why.c_str(),
                bad.empty() ? "the last good state is written" : "nothing written: the state has ",
                bad.c_str());
  s->failure = buf;
  if (!bad.empty()) PetscFunctionReturn(0);  // never write a bad state as a good one
  try {
    PetscCall(stepper_record(s, U, s->step_prev, s->t_prev, true));
  } catch (const std::exception& e) {
    s->failure = e.what();
  }
  PetscFunctionReturn(0);
}

PetscErrorCode pre_step(TS ts) {
  PetscFunctionBeginUser;
  void* ctx;
  PetscCall(TSGetApplicationContext(ts, &ctx));
  auto* s = static_cast<Stepper*>(ctx);
  Vec U;
  PetscReal t, proposed;
  PetscCall(TSGetSolution(ts, &U));
  PetscCall(TSGetTime(ts, &t));
  PetscCall(TSGetTimeStep(ts, &proposed));
  PetscCall(TSGetStepNumber(ts, &s->step_prev));
  if (!s->fused) {
    // The general path's list update (relist.hpp): the grains that may enter a cell this step.
    double short_cells;
    PetscCall(relist_state(*s->grid, U, s->Uloc, &short_cells));
    s->relist_short += short_cells;
    PetscCall(VecCopy(U, s->Ugood));
  }
  s->t_prev = t;
  // The fused step's sweep reduced the state it wrote: its stable step costs no pass.
  bool scattered = false;
  if (s->fused && s->have_red) {
    s->last = stable_step_from(*s->grid, s->red, s->run.dt_factor, s->run.ts_max_dt, false, 0,
                               s->run.diffusion_substeps);
  } else {
    PetscCall(DMGlobalToLocal(s->grid->da, U, INSERT_VALUES, s->Uloc));
    scattered = true;
    PetscCall(stable_step(*s->grid, s->model, s->Uloc, s->run.dt_factor, s->run.ts_max_dt, &s->work,
                          &s->last, s->imex, s->run.imex_diffusion_factor,
                          s->fused ? s->run.diffusion_substeps : 1));
  }
  double dt = s->last.dt;
  if (!(dt > 0) || !std::isfinite(dt)) {
    PetscCall(stop_before_step(s, U, "the computed stable step is not positive and finite (state corrupted?)"));
    PetscFunctionReturn(0);
  }
  if (s->reject_scale < 1) {
    dt *= s->reject_scale;
    s->last.limit = "rejected";
  }
  // The adaptive controller's proposal, with the explicit criteria as caps.
  if (s->adaptive && s->step_prev > 0 && proposed < dt) {
    dt = proposed;
    s->last.limit = "adapt";
  }
  // The step the velocities are computed for: the one before it is shortened to land on the
  // end time or a -series_dt row. MDi's jump absorbs the deficit gathered over about one such
  // step, so its rate is jump/Δt of that step, and a shortened step moves the grains by rate ×
  // its own length (a jump computed for the short step moved them a whole step's jump: max
  // speed × Δt/Δt_short).
  const double dt_motion = dt;
  const double left = s->t_end - t;
  if (left <= dt * (1 + 1e-9)) {
    dt = left;
    s->last.limit = "end";
  }
  // -series_dt: land on the next row time kT, so that runs can be compared at common times.
  if (s->run.series_dt > 0) {
    const double T = s->run.series_dt;
    const double to_next = (std::floor(t / T + 1e-9) + 1) * T - t;
    if (to_next < left && to_next <= dt * (1 + 1e-9)) {
      dt = to_next;
      s->last.limit = "series";
    }
  }
  if (s->motion && s->motion->moves()) {
    const MotionParams& mp = s->motion->params();
    if (s->step_prev % mp.interval == 0 || s->rejections > 0) {
      // The velocities are held for -velocity_interval steps: MDi's jump u is the one of that
      // whole interval (v = u/(interval·Δt)), not of one step repeated interval times (which
      // moved the grains interval × too far and turned the chain's shrinkage into growth).
      const double t0 = MPI_Wtime();
      PetscCall(s->motion->update(*s->grid, s->model, U, s->Uloc, dt_motion * mp.interval,
                                  &s->motion_report));
      scattered = true;  // the update leaves U in Uloc
      s->time_motion += MPI_Wtime() - t0;
      if (!s->motion_report.failure.empty()) {
        PetscCall(stop_before_step(s, U, s->motion_report.failure));
        PetscFunctionReturn(0);
      }
      if (s->motion_report.limit_factor < 1) ++s->limited_steps;
      s->floored += s->motion_report.floored;
      s->calibrations += s->motion_report.calibrated;
      s->measurements += s->motion_report.measured;
      s->time_lsqr += s->motion_report.lsqr_seconds;
      s->time_linear += s->motion_report.linear_seconds;
      s->lsqr_iterations += s->motion_report.lsqr_iterations;
      if (mp.displacement == DisplacementMethod::Both)
        for (int d = 0; d < 3; ++d)
          if (std::isfinite(s->motion_report.rrmse[d]) &&
              !(s->motion_report.rrmse[d] <= s->rrmse_max[d]))
            s->rrmse_max[d] = s->motion_report.rrmse[d];
    }
    // ADV-μ and imposed velocities do not depend on Δt: the ordinary CFL limit applies.
    // (MDi's displacement per step is limited inside the update instead, MODEL.md §4.)
    if (mp.model != MotionModel::MDi) {
      const double cfl = s->motion->cfl_step(*s->grid);
      if (cfl < dt) {
        dt = cfl;
        s->last.limit = "advection";
      }
    }
  }
  s->last.dt = dt;
  PetscCall(TSSetTimeStep(ts, dt));
  // The fused step sweeps from Uloc and keeps it for a rollback.
  if (s->fused && !scattered) PetscCall(DMGlobalToLocal(s->grid->da, U, INSERT_VALUES, s->Uloc));
  PetscFunctionReturn(0);
}

// Restores the state of the start of the step: a rejected step leaves no trace.
PetscErrorCode roll_back(Stepper* s, TS ts, Vec U) {
  PetscFunctionBeginUser;
  if (s->fused) PetscCall(fused_restore(*s->grid, s->Uloc, U));
  else PetscCall(VecCopy(s->Ugood, U));
  PetscCall(TSSetTime(ts, s->t_prev));
  PetscCall(TSSetStepNumber(ts, s->step_prev));
  PetscCall(TSRestartStep(ts));
  PetscFunctionReturn(0);
}

PetscErrorCode stop_with_last_good(Stepper* s, TS ts, Vec U, const std::string& why) {
  PetscFunctionBeginUser;
  PetscCall(roll_back(s, ts, U));
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "step %lld (t = %.6g) rejected %lld times (%s); stopped, the last good state "
                "(t = %.6g) is written",
                static_cast<long long>(s->step_prev + 1), s->t_prev,
                static_cast<long long>(s->rejections), why.c_str(), s->t_prev);
  try {
    PetscCall(stepper_record(s, U, s->step_prev, s->t_prev, true));
  } catch (const std::exception& e) {
    std::snprintf(buf, sizeof buf, "%s", e.what());
  }
  s->failure = buf;
  PetscCall(TSSetConvergedReason(ts, TS_CONVERGED_USER));
  PetscFunctionReturn(0);
}

PetscErrorCode post_step(TS ts) {
  PetscFunctionBeginUser;
  void* ctx;
  PetscCall(TSGetApplicationContext(ts, &ctx));
  auto* s = static_cast<Stepper*>(ctx);
  if (!s->failure.empty()) {
    // A failure found in the pre-step (its state is written there): TSStep resets the
    // converged reason the pre-step set, so set it again, or the run went on stepping.
    PetscCall(TSSetConvergedReason(ts, TS_CONVERGED_USER));
    PetscFunctionReturn(0);
  }
  Vec U;
  PetscCall(TSGetSolution(ts, &U));
  if (!s->failure.empty()) {  // the pre-step stopped the run: undo the step TSStep took
    // (the fused step skips its sweep then: U is untouched, only time and step go back)
    if (s->fused) {
      PetscCall(TSSetTime(ts, s->t_prev));
      PetscCall(TSSetStepNumber(ts, s->step_prev));
    } else {
      PetscCall(roll_back(s, ts, U));
    }
    PetscCall(TSSetConvergedReason(ts, TS_CONVERGED_USER));
    PetscFunctionReturn(0);
  }
  PetscReal t;
  PetscInt step;
  TSConvergedReason reason;
  PetscCall(TSGetTime(ts, &t));
  PetscCall(TSGetStepNumber(ts, &step));
  PetscCall(TSGetConvergedReason(ts, &reason));
  if (reason < 0) {
    // PETSc gave up inside the step (stage rejections, non-converging implicit solves).
    s->rejections = s->run.max_rejections + 1;
    PetscCall(stop_with_last_good(s, ts, U, TSConvergedReasons[reason]));
    PetscFunctionReturn(0);
  }
  // Retries PETSc made inside the step (failed stage checks, implicit solves that failed).
  PetscInt inner;
  PetscCall(TSGetStepRejections(ts, &inner));
  if (inner > s->petsc_rejections) {
    PetscCall(PetscPrintf(PetscObjectComm((PetscObject)ts),
                          "pfsinter: step %lld (t = %.6g): %lld attempt(s) rejected inside the "
                          "step (bad stage or failed implicit solve), retried with a smaller "
                          "step\n",
                          static_cast<long long>(s->step_prev + 1), s->t_prev,
                          static_cast<long long>(inner - s->petsc_rejections)));
    s->total_rejections += inner - s->petsc_rejections;
    s->petsc_rejections = inner;
  }
  std::string what;
  if (s->fused) sweep_problem(s, &what);  // found by the sweep, no pass
  else PetscCall(check_state(s, U, &what));
  if (!what.empty()) {
    ++s->rejections;
    ++s->total_rejections;
    if (s->rejections > s->run.max_rejections) {
      PetscCall(stop_with_last_good(s, ts, U, what));
      PetscFunctionReturn(0);
    }
    PetscCall(PetscPrintf(PetscObjectComm((PetscObject)ts),
                          "pfsinter: step %lld (t = %.6g, dt %.4e) rejected: %s; retrying with "
                          "half the step\n",
                          static_cast<long long>(s->step_prev + 1), s->t_prev, t - s->t_prev,
                          what.c_str()));
    PetscCall(roll_back(s, ts, U));
    s->reject_scale *= 0.5;
    // The end-time check of TSStep may have fired on the rejected step.
    PetscCall(TSSetConvergedReason(ts, TS_CONVERGED_ITERATING));
    PetscFunctionReturn(0);
  }
  s->rejections = 0;
  s->reject_scale = std::min(1.0, s->reject_scale * 1.1);
  s->last.dt = t - s->t_prev;  // the step taken (PETSc may have cut it inside the step)
  double viol;
  if (s->fused) {  // projected in the sweep, which also reduced the new state
    viol = s->trial.max_violation;
    s->dropped += s->trial.dropped;
    s->overflow_cells += s->trial.overflow_cells;
    s->red = s->trial;
    s->have_red = true;
  } else {
    PetscCall(project_simplex(*s->grid, U, &viol));
  }
  if (s->motion) s->motion->advance(s->last.dt);
  s->max_violation = std::max(s->max_violation, viol);
  // The projection changed the solution: multistep or FSAL schemes must not reuse stages.
  PetscCall(TSRestartStep(ts));
  const bool at_end = t >= s->t_end * (1 - 1e-12);
  try {
    PetscCall(stepper_record(s, U, step, t, at_end));
    if (s->run.checkpoint_interval > 0 && step % s->run.checkpoint_interval == 0)
      PetscCall(checkpoint_write(s, U, step, t));
  } catch (const std::exception& e) {
    s->failure = e.what();
    PetscCall(TSSetConvergedReason(ts, TS_CONVERGED_USER));
  }
  PetscFunctionReturn(0);
}

// -ts_rk_type, -ts_ssp_type, -ts_ssp_nstages, -ts_arkimex_type of a type other than the run's:
// set on a throw-away TS of their type, so that a bad value is an error with any -ts_type.
PetscErrorCode check_other_scheme_options(MPI_Comm comm, const char* run_type) {
  PetscFunctionBeginUser;
  struct Scheme {
    const char* type;
    const char* option;
    PetscErrorCode (*set)(TS, const char*);
  };
  const Scheme schemes[] = {{TSRK, "-ts_rk_type", TSRKSetType},
                            {TSSSP, "-ts_ssp_type", TSSSPSetType},
                            {TSARKIMEX, "-ts_arkimex_type", TSARKIMEXSetType}};
  for (const Scheme& sc : schemes) {
    char value[256];
    PetscBool set = PETSC_FALSE;
    PetscCall(PetscOptionsGetString(nullptr, nullptr, sc.option, value, sizeof value, &set));
    if (!set || !std::strcmp(run_type, sc.type)) continue;
    TS probe;
    PetscCall(TSCreate(comm, &probe));
    PetscCall(TSSetType(probe, sc.type));
    std::string err;
    try {
      parse_petsc_options([&] { return sc.set(probe, value); });
    } catch (const InputError& e) {
      err = e.what();
    }
    PetscCall(TSDestroy(&probe));
    if (!err.empty()) throw InputError(err);
  }
  PetscInt nstages;
  PetscBool set = PETSC_FALSE;
  PetscCall(PetscOptionsGetInt(nullptr, nullptr, "-ts_ssp_nstages", &nstages, &set));
  if (set && nstages < 1)
    throw InputError("option -ts_ssp_nstages = " + std::to_string(nstages) + " must be >= 1");
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode stepper_setup(Stepper* s) {
  PetscFunctionBeginUser;
  MPI_Comm comm = PetscObjectComm((PetscObject)s->grid->da);
  PetscCall(DMCreateLocalVector(s->grid->da, &s->Uloc));
  PetscCall(ts_fused_register());
  PetscCall(TSCreate(comm, &s->ts));
  PetscCall(TSSetDM(s->ts, s->grid->da));
  PetscCall(TSSetProblemType(s->ts, TS_NONLINEAR));
  PetscCall(TSSetType(s->ts, TSEULER));
  PetscCall(TSSetApplicationContext(s->ts, s));
  PetscCall(TSSetMaxTime(s->ts, s->t_end));
  PetscCall(TSSetMaxSteps(s->ts, PETSC_MAX_INT));
  PetscCall(TSSetExactFinalTime(s->ts, TS_EXACTFINALTIME_MATCHSTEP));
  PetscCall(TSSetTimeStep(s->ts, 1e-6));
  TSAdapt adapt;
  PetscCall(TSGetAdapt(s->ts, &adapt));
  PetscCall(TSAdaptSetType(adapt, TSADAPTNONE));
  parse_petsc_options([&] { return TSSetFromOptions(s->ts); });
  PetscReal tmax;
  PetscInt max_steps;
  PetscCall(TSGetMaxTime(s->ts, &tmax));
  PetscCall(TSGetMaxSteps(s->ts, &max_steps));
  // 0 steps is allowed (it writes the initial state); no time or negative steps is not.
  if (!(tmax > 0))
    throw InputError("option -ts_max_time = " + format_number(tmax) + " must be > 0 (the end time)");
  if (max_steps < 0)
    throw InputError("option -ts_max_steps = " + std::to_string(max_steps) +
                     " must be >= 0 (0 writes the initial state only)");
  s->t_end = tmax;
  // The callbacks follow the scheme chosen at run time.
  TSType type;
  PetscCall(TSGetType(s->ts, &type));
  const bool explicit_type = !std::strcmp(type, TSEULER) || !std::strcmp(type, TSRK) ||
                             !std::strcmp(type, TSSSP);
  s->imex = !std::strcmp(type, TSARKIMEX);
  if (!explicit_type && !s->imex)
    throw InputError(std::string("option -ts_type: '") + type +
                     "' is not supported (euler, rk, ssp: explicit; arkimex: IMEX)");
  PetscBool fully = PETSC_FALSE;
  PetscCall(PetscOptionsGetBool(nullptr, nullptr, "-ts_arkimex_fully_implicit", &fully, nullptr));
  if (s->imex && fully)
    throw InputError("option -ts_arkimex_fully_implicit: not supported (the implicit part is "
                     "the diffusion only)");
  // Scheme options of the other types are not errors: one options file serves every type.
  // Their values are checked all the same, on a TS of their type that is thrown away.
  PetscCall(check_other_scheme_options(comm, type));
  // Forward Euler is the fused step, unless -test_noise asks for noise on every stored grain's
  // rate (the general path).
  if (!std::strcmp(type, TSEULER) && s->run.test_noise <= 0) {
    PetscCall(TSSetType(s->ts, kTSFusedEuler));
    PetscCall(ts_fused_set_step(s->ts, fused_step_callback, s));
    s->fused = true;
    if (s->run.diffusion_substeps > 1) PetscCall(s->substeps.setup(*s->grid));
  } else {
    if (s->run.diffusion_substeps > 1)
      throw InputError(std::string("option -diffusion_substeps = ") +
                       std::to_string(s->run.diffusion_substeps) +
                       " needs -ts_type euler (the fused explicit step; this run has -ts_type " +
                       type + (s->run.test_noise > 0 ? " with -test_noise" : "") + ")");
    PetscCall(DMCreateGlobalVector(s->grid->da, &s->Ugood));
  }
  PetscCall(TSSetRHSFunction(s->ts, nullptr, rhs_callback, s));
  if (s->imex) {
    PetscCall(imex_block_fills(*s->grid));
    PetscCall(DMCreateMatrix(s->grid->da, &s->J));
    PetscCall(TSSetIFunction(s->ts, nullptr, ifunction_callback, s));
    PetscCall(TSSetIJacobian(s->ts, s->J, s->J, ijacobian_callback, s));
    // Defaults of the implicit solve (the system is SPD and linear in c for the stage's φ):
    // CG + Jacobi (rank-independent); |F| <= max(1e-8, 1e-9 |F0|) (Newton reaches it in two
    // iterations: the first settles the stage's phases, the second c) and a Krylov
    // residual <= 1e-10 relative keep ∫c to ~1e-13 per step (measured). The options
    // database is read again afterwards, so -snes_*/-ksp_*/-pc_* and -snes_fd_color win.
    SNES snes;
    KSP ksp;
    PC pc;
    SNESLineSearch ls;
    PetscCall(TSGetSNES(s->ts, &snes));
    PetscCall(SNESSetType(snes, SNESNEWTONLS));
    PetscCall(SNESGetLineSearch(snes, &ls));
    PetscCall(SNESLineSearchSetType(ls, SNESLINESEARCHBASIC));
    PetscCall(SNESSetTolerances(snes, 1e-8, 1e-9, 1e-12, 50, 10000));
    PetscCall(SNESGetKSP(snes, &ksp));
    PetscCall(KSPSetType(ksp, KSPCG));
    PetscCall(KSPGetPC(ksp, &pc));
    PetscCall(PCSetType(pc, PCJACOBI));
    PetscCall(KSPSetTolerances(ksp, 1e-10, 1e-11, PETSC_DEFAULT, 1000));
    parse_petsc_options([&] { return SNESSetFromOptions(snes); });
    // Viewers PETSc reads only inside the solves: known, so not "unused".
    for (const char* o : {"-snes_converged_reason", "-ksp_converged_reason", "-snes_view",
                          "-ksp_view", "-ts_view"}) {
      PetscBool has;
      PetscCall(PetscOptionsHasName(nullptr, nullptr, o, &has));
    }
  }
  PetscCall(TSGetAdapt(s->ts, &adapt));
  TSAdaptType atype;
  PetscCall(TSAdaptGetType(adapt, &atype));
  s->adaptive = std::strcmp(atype, TSADAPTNONE) != 0;
  // Rejections: PETSc retries failed stages inside rk/arkimex steps; the post-step rolls back
  // a bad result of any scheme. Neither is an error of PETSc's: the stepper reports it.
  PetscCall(TSSetMaxStepRejections(s->ts, s->run.max_rejections));
  PetscCall(TSSetMaxSNESFailures(s->ts, -1));
  PetscCall(TSSetErrorIfStepFails(s->ts, PETSC_FALSE));
  if (std::strcmp(type, TSEULER) != 0) PetscCall(TSSetFunctionDomainError(s->ts, stage_check));
  PetscCall(TSSetPreStep(s->ts, pre_step));
  PetscCall(TSSetPostStep(s->ts, post_step));
  PetscFunctionReturn(0);
}

PetscErrorCode stepper_solve(Stepper* s, Vec U) {
  PetscFunctionBeginUser;
  PetscCall(TSSetSolution(s->ts, U));
  s->wall_start = MPI_Wtime();
  if (!s->restarted) PetscCall(stepper_record(s, U, 0, 0.0, true));
  PetscCall(TSSolve(s->ts, U));
  // The run may also stop on -ts_max_steps: record the final state once.
  PetscInt step;
  PetscReal t;
  PetscCall(TSGetStepNumber(s->ts, &step));
  PetscCall(TSGetTime(s->ts, &t));
  if (s->failure.empty()) PetscCall(stepper_record(s, U, step, t, true));
  if (s->total_rejections > 0)
    PetscCall(PetscPrintf(PetscObjectComm((PetscObject)s->ts),
                          "pfsinter: %lld step attempt%s rejected and retried\n",
                          static_cast<long long>(s->total_rejections), s->total_rejections == 1 ? "" : "s"));
  PetscFunctionReturn(0);
}

PetscErrorCode stepper_scheme_settings(Stepper* s) {
  PetscFunctionBeginUser;
  TSType type;
  PetscCall(TSGetType(s->ts, &type));
  s->settings.emplace_back("ts_type", s->fused ? TSEULER : type);  // the fused step is Euler
  for (const char* o : {"-ts_rk_type", "-ts_ssp_type", "-ts_ssp_nstages", "-ts_arkimex_type",
                        "-ts_adapt_type"}) {
    char buf[256] = {0};
    PetscBool set = PETSC_FALSE;
    PetscCall(PetscOptionsGetString(nullptr, nullptr, o, buf, sizeof buf, &set));
    if (set) s->settings.emplace_back(o + 1, buf);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode stepper_destroy(Stepper* s) {
  PetscFunctionBeginUser;
  PetscCall(TSDestroy(&s->ts));
  PetscCall(MatDestroy(&s->J));
  PetscCall(VecDestroy(&s->Ugood));
  PetscCall(VecDestroy(&s->Uloc));
  PetscCall(s->substeps.destroy());
  PetscFunctionReturn(0);
}

}  // namespace pfs
