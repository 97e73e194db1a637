#include "pfsinter/stepper.hpp"

#include <cmath>

#include "pfsinter/projection.hpp"

namespace pfs {

namespace {

PetscErrorCode rhs_callback(TS, PetscReal, Vec U, Vec F, void* ctx) {
  PetscFunctionBeginUser;
  auto* s = static_cast<Stepper*>(ctx);
  PetscCall(DMGlobalToLocal(s->grid->da, U, INSERT_VALUES, s->Uloc));
  PetscCall(rhs_evaluate(*s->grid, s->model, s->Uloc, F, &s->work));
  PetscFunctionReturn(0);
}

PetscErrorCode pre_step(TS ts) {
  PetscFunctionBeginUser;
  void* ctx;
  PetscCall(TSGetApplicationContext(ts, &ctx));
  auto* s = static_cast<Stepper*>(ctx);
  Vec U;
  PetscReal t;
  PetscCall(TSGetSolution(ts, &U));
  PetscCall(TSGetTime(ts, &t));
  PetscCall(DMGlobalToLocal(s->grid->da, U, INSERT_VALUES, s->Uloc));
  PetscCall(stable_step(*s->grid, s->model, s->Uloc, s->run.dt_factor, s->run.ts_max_dt, &s->work,
                        &s->last));
  double dt = s->last.dt;
  if (!(dt > 0) || !std::isfinite(dt)) {
    s->failure = "the computed stable step is not positive and finite (state corrupted?)";
    PetscCall(TSSetConvergedReason(ts, TS_CONVERGED_USER));
    PetscFunctionReturn(0);
  }
  const double left = s->t_end - t;
  if (left <= dt * (1 + 1e-9)) {
    dt = left;
    s->last.limit = "end";
  }
  PetscCall(TSSetTimeStep(ts, dt));
  PetscFunctionReturn(0);
}

PetscErrorCode post_step(TS ts) {
  PetscFunctionBeginUser;
  void* ctx;
  PetscCall(TSGetApplicationContext(ts, &ctx));
  auto* s = static_cast<Stepper*>(ctx);
  Vec U;
  PetscReal t;
  PetscInt step;
  PetscCall(TSGetSolution(ts, &U));
  PetscCall(TSGetTime(ts, &t));
  PetscCall(TSGetStepNumber(ts, &step));
  PetscReal norm;
  PetscCall(VecNorm(U, NORM_INFINITY, &norm));
  if (!std::isfinite(norm)) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "non-finite value in the solution at step %lld (t = %.6g); "
                  "nothing of it was written", static_cast<long long>(step), t);
    s->failure = buf;
    PetscCall(TSSetConvergedReason(ts, TS_CONVERGED_USER));
    PetscFunctionReturn(0);
  }
  double viol;
  PetscCall(project_simplex(*s->grid, U, &viol));
  s->max_violation = std::max(s->max_violation, viol);
  // The projection changed the solution: multistep or FSAL schemes must not reuse stages.
  PetscCall(TSRestartStep(ts));
  const bool at_end = t >= s->t_end * (1 - 1e-12);
  try {
    PetscCall(stepper_record(s, U, step, t, at_end));
  } catch (const std::exception& e) {
    s->failure = e.what();
    PetscCall(TSSetConvergedReason(ts, TS_CONVERGED_USER));
  }
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode stepper_record(Stepper* s, Vec U, PetscInt step, double t, bool force) {
  PetscFunctionBeginUser;
  const bool out_due = force || step % s->run.output_interval == 0;
  const bool mon_due = force || step % s->run.monitor_interval == 0;
  if (!out_due && !mon_due) PetscFunctionReturn(0);
  if (force && step == s->last_output_step) PetscFunctionReturn(0);
  PetscCall(DMGlobalToLocal(s->grid->da, U, INSERT_VALUES, s->Uloc));
  PetscCall(compute_diagnostics(*s->grid, *s->scene, s->model, s->Uloc, &s->work, &s->diag));
  if (step == 0) s->solid0 = s->diag.solid_amount;
  const double drift = s->solid0 != 0 ? (s->diag.solid_amount - s->solid0) / s->solid0 : 0.0;
  s->max_mass_drift = std::max(s->max_mass_drift, std::fabs(drift));
  const double dt = step == 0 ? 0.0 : s->last.dt;
  const std::string limit = step == 0 ? "-" : s->last.limit;
  if (mon_due)
    PetscCall(PetscPrintf(PetscObjectComm((PetscObject)s->ts),
                          "step %8lld  t %.6e  dt %.4e (%s)  mass drift %+.3e  F %.6e\n",
                          static_cast<long long>(step), t, dt, limit.c_str(), drift,
                          s->diag.free_energy));
  if (out_due && s->output->enabled()) {
    PetscCall(s->output->write_fields(*s->grid, s->model, step, t, U));
    SeriesRow r;
    r.step = step;
    r.time = t;
    r.dt = dt;
    r.limit = limit;
    r.solid_amount = s->diag.solid_amount;
    r.mass_drift = drift;
    r.neck = s->diag.neck;
    r.centre_distance = s->diag.centre_distance;
    r.free_energy = s->diag.free_energy;
    s->output->write_series(r);
    s->last_output_step = step;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode stepper_setup(Stepper* s) {
  PetscFunctionBeginUser;
  MPI_Comm comm = PetscObjectComm((PetscObject)s->grid->da);
  PetscCall(DMCreateLocalVector(s->grid->da, &s->Uloc));
  PetscCall(TSCreate(comm, &s->ts));
  PetscCall(TSSetDM(s->ts, s->grid->da));
  PetscCall(TSSetProblemType(s->ts, TS_NONLINEAR));
  PetscCall(TSSetType(s->ts, TSEULER));
  PetscCall(TSSetApplicationContext(s->ts, s));
  PetscCall(TSSetRHSFunction(s->ts, nullptr, rhs_callback, s));
  PetscCall(TSSetMaxTime(s->ts, s->t_end));
  PetscCall(TSSetMaxSteps(s->ts, PETSC_MAX_INT));
  PetscCall(TSSetExactFinalTime(s->ts, TS_EXACTFINALTIME_MATCHSTEP));
  PetscCall(TSSetTimeStep(s->ts, 1e-6));
  TSAdapt adapt;
  PetscCall(TSGetAdapt(s->ts, &adapt));
  PetscCall(TSAdaptSetType(adapt, TSADAPTNONE));
  PetscCall(TSSetFromOptions(s->ts));
  PetscReal tmax;
  PetscCall(TSGetMaxTime(s->ts, &tmax));
  s->t_end = tmax;
  PetscCall(TSSetPreStep(s->ts, pre_step));
  PetscCall(TSSetPostStep(s->ts, post_step));
  PetscFunctionReturn(0);
}

PetscErrorCode stepper_solve(Stepper* s, Vec U) {
  PetscFunctionBeginUser;
  PetscCall(TSSetSolution(s->ts, U));
  PetscCall(stepper_record(s, U, 0, 0.0, true));
  PetscCall(TSSolve(s->ts, U));
  PetscFunctionReturn(0);
}

PetscErrorCode stepper_destroy(Stepper* s) {
  PetscFunctionBeginUser;
  PetscCall(TSDestroy(&s->ts));
  PetscCall(VecDestroy(&s->Uloc));
  PetscFunctionReturn(0);
}

}  // namespace pfs
