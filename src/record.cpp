// Diagnostics, time-series and grain rows, progress lines and field output of the current state
// (stepper_record): what a step leaves behind, apart from the state itself.
#include <cmath>
#include <vector>

#include "pfsinter/coordination.hpp"
#include "pfsinter/gb_integrals.hpp"
#include "pfsinter/stepper.hpp"

namespace pfs {

namespace {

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

PetscErrorCode stepper_record_now(Stepper* s, Vec U, PetscInt step, double t, bool force) {
  PetscFunctionBeginUser;
  // Fields every -output_interval steps; time-series rows with them and every -series_interval.
  const PetscInt every = s->run.series_interval > 0 ? s->run.series_interval : s->run.output_interval;
  const bool fields_due = force || step % s->run.output_interval == 0;
  const bool out_due = fields_due || step % every == 0;
  const bool mon_due = force || step % s->run.monitor_interval == 0;
  if (!out_due && !mon_due) PetscFunctionReturn(0);
  if (force && step == s->last_output_step && step == s->last_fields_step) PetscFunctionReturn(0);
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
  if (mon_due) {
    // ETA from the wall time so far and the fraction of -ts_max_time done.
    const double elapsed = MPI_Wtime() - s->wall_start;
    const double eta = t > 0 ? elapsed * (s->t_end - t) / t : NAN;
    PetscCall(PetscPrintf(PetscObjectComm((PetscObject)s->ts),
                          "step %8lld  t %.6e  dt %.4e (%s)  strain %+.4e  density %.4f  "
                          "mass drift %+.3e  F %.6e  ETA %.0f s%s\n",
                          static_cast<long long>(step), t, dt, limit.c_str(), strain,
                          s->diag.density, drift, s->diag.free_energy, eta,
                          s->motion_report.limit_factor < 1 ? "  (displacement limited)" : ""));
  }
  if (out_due && s->output->enabled()) {
    if (fields_due && step != s->last_fields_step) {
      PetscCall(s->output->write_fields(*s->grid, s->model, step, t, U));
      s->last_fields_step = step;
    }
  }
  if (out_due && s->output->enabled() && step != s->last_output_step) {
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
    r.density = s->diag.density;
    r.strain = strain;
    r.rigid_strain = rigid;
    r.max_speed = s->motion_report.max_speed;
    r.rrmse = s->motion_report.rrmse;
    r.limited_steps = s->limited_steps;
    if (s->motion) {
      Coordination co;
      PetscCall(coordination_number(*s->grid, s->Uloc, s->motion->table(), s->diag.box_lo,
                                    s->diag.box_hi, s->run.coord_margin * s->run.radius * s->grid->dx,
                                    &co));
      r.grains = co.grains;
      r.contacts = co.contacts;
      r.coordination = co.mean;
      r.coord_grains = co.inner;
    }
    s->output->write_series(r);
    if (s->motion) PetscCall(write_grain_rows(s, U, t));
    s->last_output_step = step;
  }
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode stepper_record(Stepper* s, Vec U, PetscInt step, double t, bool force) {
  PetscFunctionBeginUser;
  const double t0 = MPI_Wtime();
  PetscCall(stepper_record_now(s, U, step, t, force));
  s->time_output += MPI_Wtime() - t0;
  PetscFunctionReturn(0);
}

}  // namespace pfs
