#include "pfsinter/stepper.hpp"

#include <cmath>

#include "pfsinter/gb_integrals.hpp"
#include "pfsinter/projection.hpp"

namespace pfs {

namespace {

PetscErrorCode rhs_callback(TS, PetscReal, Vec U, Vec F, void* ctx) {
  PetscFunctionBeginUser;
  auto* s = static_cast<Stepper*>(ctx);
  PetscCall(DMGlobalToLocal(s->grid->da, U, INSERT_VALUES, s->Uloc));
  const AdvectionField* adv = (s->motion && s->motion->moves()) ? &s->motion->field() : nullptr;
  PetscCall(rhs_evaluate(*s->grid, s->model, s->Uloc, F, &s->work, adv));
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
  if (s->motion && s->motion->moves()) {
    PetscInt step;
    PetscCall(TSGetStepNumber(ts, &step));
    const MotionParams& mp = s->motion->params();
    if (step % mp.interval == 0) {
      PetscCall(s->motion->update(*s->grid, s->model, U, s->Uloc, dt, &s->motion_report));
      if (s->motion_report.limit_factor < 1) ++s->limited_steps;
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
  if (s->motion) s->motion->advance(s->last.dt);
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

// One row per grain for grains.csv; contacts counted from the fields (g ≥ g_T).
PetscErrorCode write_grain_rows(Stepper* s, Vec U, double t) {
  PetscFunctionBeginUser;
  std::vector<Contact> all;
  GbParams gp;
  gp.eps = s->model.eps;
  gp.g_T = s->motion->params().g_T;
  PetscCall(gb_contacts(*s->grid, U, nullptr, s->motion->table(), gp, &all));
  std::vector<PetscInt> count(s->motion->table().grains.size(), 0);
  for (const auto& c : all) {
    ++count[c.a];
    ++count[c.b];
  }
  std::vector<GrainRow> rows;
  for (const auto& g : s->motion->table().grains) {
    GrainRow r;
    r.time = t;
    r.id = g.id;
    r.x = g.x;
    r.v = g.v;
    r.mass = g.mass;
    r.contacts = count[g.id];
    rows.push_back(r);
  }
  s->output->write_grains(rows);
  PetscFunctionReturn(0);
}

PetscErrorCode stepper_record(Stepper* s, Vec U, PetscInt step, double t, bool force) {
  PetscFunctionBeginUser;
  const bool out_due = force || step % s->run.output_interval == 0;
  const bool mon_due = force || step % s->run.monitor_interval == 0;
  if (!out_due && !mon_due) PetscFunctionReturn(0);
  if (force && step == s->last_output_step) PetscFunctionReturn(0);
  PetscCall(DMGlobalToLocal(s->grid->da, U, INSERT_VALUES, s->Uloc));
  PetscCall(compute_diagnostics(*s->grid, *s->scene, s->model, s->Uloc, &s->work, &s->diag));
  if (step == 0) s->solid0 = s->diag.solid_amount;
  double strain = NAN, rigid = NAN;
  if (s->motion) {
    PetscCall(s->motion->refresh_table(*s->grid, U));
    const auto& gr = s->motion->table().grains;
    if (gr.size() >= 2) {
      const Vec3 &a = gr.front().x, &b = gr.back().x;
      const double L = std::sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) +
                                 (b[2] - a[2]) * (b[2] - a[2]));
      if (step == 0) {
        s->L0 = L;
        for (int d = 0; d < 3; ++d) s->axis0[d] = L > 0 ? (b[d] - a[d]) / L : 0.0;
      }
      const auto& U0 = s->motion->displacement();
      double du = 0;
      for (int d = 0; d < 3; ++d) du += (U0.back()[d] - U0.front()[d]) * s->axis0[d];
      strain = s->L0 > 0 ? (L - s->L0) / s->L0 : NAN;
      rigid = s->L0 > 0 ? du / s->L0 : NAN;
    }
  }
  const double drift = s->solid0 != 0 ? (s->diag.solid_amount - s->solid0) / s->solid0 : 0.0;
  s->max_mass_drift = std::max(s->max_mass_drift, std::fabs(drift));
  const double dt = step == 0 ? 0.0 : s->last.dt;
  const std::string limit = step == 0 ? "-" : s->last.limit;
  if (mon_due)
    PetscCall(PetscPrintf(PetscObjectComm((PetscObject)s->ts),
                          "step %8lld  t %.6e  dt %.4e (%s)  strain %+.4e  mass drift %+.3e  "
                          "F %.6e%s\n",
                          static_cast<long long>(step), t, dt, limit.c_str(), strain, drift,
                          s->diag.free_energy,
                          s->motion_report.limit_factor < 1 ? "  (displacement limited)" : ""));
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
    r.strain = strain;
    r.rigid_strain = rigid;
    r.max_speed = s->motion_report.max_speed;
    r.rrmse = s->motion_report.rrmse;
    r.limited_steps = s->limited_steps;
    s->output->write_series(r);
    if (s->motion) PetscCall(write_grain_rows(s, U, t));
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
  // The run may also stop on -ts_max_steps: record the final state once.
  PetscInt step;
  PetscReal t;
  PetscCall(TSGetStepNumber(s->ts, &step));
  PetscCall(TSGetTime(s->ts, &t));
  if (s->failure.empty()) PetscCall(stepper_record(s, U, step, t, true));
  PetscFunctionReturn(0);
}

PetscErrorCode stepper_destroy(Stepper* s) {
  PetscFunctionBeginUser;
  PetscCall(TSDestroy(&s->ts));
  PetscCall(VecDestroy(&s->Uloc));
  PetscFunctionReturn(0);
}

}  // namespace pfs
