// Diagnostics, time-series and grain rows, progress lines and field output of the current state
// (stepper_record): what a step leaves behind, apart from the state itself.
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <string>
#include <vector>

#include "pfsinter/coordination.hpp"
#include "pfsinter/gb_integrals.hpp"
#include "pfsinter/grain_sweep.hpp"
#include "pfsinter/interface_lanes.hpp"
#include "pfsinter/stepper.hpp"

namespace pfs {

namespace {

// Strain of the first and last grain's barycentres (MODEL.md §7) and its rigid part from the
// accumulated displacements; NaN where the grains form no row (packings, grids).
void row_strain(Stepper* s, PetscInt step, double* strain, double* rigid) {
  *strain = *rigid = NAN;
  const auto& gr = s->motion->table().grains;
  if (!s->scene->is_row() || gr.size() < 2) return;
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
  if (s->L0 > 0) *strain = (L - s->L0) / s->L0, *rigid = du / s->L0;
}

// Linear strain of the density's bounding box, (V/V0)^(1/d) − 1: what a packing's outer
// shape did (the paper reports density; this is its length-scale counterpart).
double box_strain(Stepper* s, PetscInt step) {
  if (!s->diag.box_found) return NAN;
  double v = 1;
  for (int d = 0; d < s->grid->dim; ++d) v *= s->diag.box_hi[d] - s->diag.box_lo[d];
  if (step == 0) s->box0 = v;
  return s->box0 > 0 ? std::pow(v / s->box0, 1.0 / s->grid->dim) - 1.0 : NAN;
}

// A contact that opened or closed since the last series row is logged (a breaking GB is
// physics the user should hear about, not read off a column).
void log_contact_changes(Stepper* s, const std::vector<Contact>& all, PetscInt step, double t) {
  std::vector<std::pair<PetscInt, PetscInt>> now;
  now.reserve(all.size());
  for (const auto& c : all) now.emplace_back(c.a, c.b);  // sorted by (a, b)
  if (s->have_contact_pairs && now != s->contact_pairs) {
    std::vector<std::pair<PetscInt, PetscInt>> opened, closed;
    std::set_difference(now.begin(), now.end(), s->contact_pairs.begin(), s->contact_pairs.end(),
                        std::back_inserter(opened));
    std::set_difference(s->contact_pairs.begin(), s->contact_pairs.end(), now.begin(), now.end(),
                        std::back_inserter(closed));
    auto list = [](const std::vector<std::pair<PetscInt, PetscInt>>& v) {
      std::string o;
      for (size_t i = 0; i < v.size() && i < 8; ++i)
        o += (i ? ", " : "") + std::to_string(v[i].first) + "-" + std::to_string(v[i].second);
      if (v.size() > 8) o += ", ... (" + std::to_string(v.size()) + " in all)";
      return o;
    };
    std::string msg;
    if (!opened.empty()) msg += " opened " + list(opened) + ";";
    if (!closed.empty()) msg += " closed " + list(closed) + ";";
    PetscPrintf(PetscObjectComm((PetscObject)s->ts),
                "pfsinter: step %lld (t = %.6g): contacts%s now %zu\n", static_cast<long long>(step),
                t, msg.c_str(), now.size());
  }
  s->contact_pairs = std::move(now);
  s->have_contact_pairs = true;
}

// One row per grain for grains.csv; contacts counted from the fields (g ≥ g_T).
PetscErrorCode write_grain_rows(Stepper* s, Vec U, PetscInt step, double t) {
  PetscFunctionBeginUser;
  // The GB contacts from the ghosted state the record just filled (no second local vector).
  GrainSweepSpec spec;
  spec.gb = true;
  spec.gbp.eps = s->model.eps;
  spec.gbp.g_T = s->motion->params().g_T;
  GrainSweepSums sums;
  PetscCall(grain_sweep(*s->grid, s->model, s->Uloc, &s->work.sweep, spec, &sums));
  const std::vector<Contact>& all = sums.contacts;
  (void)U;
  log_contact_changes(s, all, step, t);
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

// -series_dt: the step landed on t = kT (the pre-step shortens steps to do so).
bool at_series_time(const RunParams& r, double t) {
  if (r.series_dt <= 0 || t <= 0) return false;
  const double k = std::round(t / r.series_dt);
  return k >= 1 && std::fabs(t - k * r.series_dt) <= 1e-9 * t;
}

// The state must be finite before anything is written from it: a non-finite state is never
// written as a good one (it would be read back as "the last good state").
PetscErrorCode require_finite(Vec U, PetscInt step, double t) {
  PetscFunctionBeginUser;
  PetscInt n;
  const PetscScalar* u;
  PetscCall(VecGetLocalSize(U, &n));
  PetscCall(VecGetArrayRead(U, &u));
  int bad = 0;
  for (PetscInt i = 0; i < n && !bad; ++i) bad = !std::isfinite(u[i]);
  PetscCall(VecRestoreArrayRead(U, &u));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPI_INT, MPI_MAX, PetscObjectComm((PetscObject)U)));
  if (bad) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "the state at step %lld (t = %.6g) is not finite; nothing of it "
                  "is written", static_cast<long long>(step), t);
    throw InputError(buf);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode stepper_record_now(Stepper* s, Vec U, PetscInt step, double t, bool force) {
  PetscFunctionBeginUser;
  // Fields every -output_interval steps; time-series rows with them and every -series_interval
  // steps, or at every multiple of -series_dt.
  const RunParams& run = s->run;
  const PetscInt every = run.series_interval > 0 ? run.series_interval : run.output_interval;
  const bool fields_due = (force || step % run.output_interval == 0) && step != s->last_fields_step;
  const bool row_due = (force || at_series_time(run, t) ||
                        (run.series_dt <= 0 && (fields_due || step % every == 0))) &&
                       step != s->last_output_step;
  const bool mon_due = (force || step % run.monitor_interval == 0) && step != s->last_monitor_step;
  const bool out = s->output->enabled();
  if (!mon_due && !((fields_due || row_due) && out)) PetscFunctionReturn(0);
  PetscCall(require_finite(U, step, t));
  PetscCall(DMGlobalToLocal(s->grid->da, U, INSERT_VALUES, s->Uloc));
  PetscCall(compute_diagnostics(*s->grid, *s->scene, s->model, s->Uloc, &s->work, &s->diag));
  if (step == 0) s->solid0 = s->diag.solid_amount;
  double strain = NAN, rigid = NAN;
  if (s->motion) {
    PetscCall(s->motion->refresh_table(*s->grid, U));
    row_strain(s, step, &strain, &rigid);
  }
  const double bstrain = box_strain(s, step);
  const double drift = s->solid0 != 0 ? (s->diag.solid_amount - s->solid0) / s->solid0 : 0.0;
  s->max_mass_drift = std::max(s->max_mass_drift, std::fabs(drift));
  const double dt = step == 0 ? 0.0 : s->last.dt;
  const std::string limit = step == 0 ? "-" : s->last.limit;
  if (mon_due) {
    // ETA from the wall time so far and the fraction of -ts_max_time done.
    const double elapsed = MPI_Wtime() - s->wall_start;
    char eta[32] = "-";  // none before the first step
    if (t > 0) std::snprintf(eta, sizeof eta, "%.0f s", elapsed * (s->t_end - t) / t);
    char shape[64];  // what the scene's shape did: a row's strain, a packing's density
    if (s->scene->is_row()) std::snprintf(shape, sizeof shape, "strain %+.4e", strain);
    else std::snprintf(shape, sizeof shape, "box strain %+.4e", bstrain);
    PetscCall(PetscPrintf(PetscObjectComm((PetscObject)s->ts),
                          "step %8lld  t %.6e  dt %.4e (%s)  %s  density %.4f  "
                          "mass drift %+.3e  F %.6e  ETA %s%s\n",
                          static_cast<long long>(step), t, dt, limit.c_str(), shape,
                          s->diag.density, drift, s->diag.free_energy, eta,
                          s->motion_report.limit_factor < 1 ? "  (displacement limited)" : ""));
    s->last_monitor_step = step;
  }
  if (!out) PetscFunctionReturn(0);
  if (fields_due) {
    PetscCall(s->output->write_fields(*s->grid, s->model, step, t, U));
    s->last_fields_step = step;
  }
  if (row_due) {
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
    r.box_strain = bstrain;
    r.max_speed = s->motion_report.max_speed;
    r.rrmse = s->motion_report.rrmse;
    r.limited_steps = s->limited_steps;
    r.solve_seconds = s->time_lsqr + s->time_linear;
    r.lsqr_iterations = s->lsqr_iterations;
    r.wall_seconds = MPI_Wtime() - s->wall_start;
    r.phases_max = s->diag.phases_max;
    r.minor_fraction = s->diag.minor_fraction;
    if (s->motion) {
      Coordination co;
      PetscCall(coordination_number(*s->grid, s->Uloc, s->motion->table(), s->diag.box_lo,
                                    s->diag.box_hi, run.coord_margin * run.radius * s->grid->dx, &co));
      r.grains = co.grains;
      r.contacts = co.contacts;
      r.coordination = co.mean;
      r.coord_grains = co.inner;
    }
    s->output->write_series(r);
    if (s->motion) PetscCall(write_grain_rows(s, U, step, t));
    s->last_output_step = step;
  }
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode stepper_summary(const Stepper& s, double wall) {
  PetscFunctionBeginUser;
  MPI_Comm comm = PetscObjectComm((PetscObject)s.ts);
  // This run's share of the counters a restart carries over (Stepper::at_start).
  const double lsqr = s.time_lsqr - s.at_start.time_lsqr, linear = s.time_linear - s.at_start.time_linear;
  const long long iterations = static_cast<long long>(s.lsqr_iterations - s.at_start.lsqr_iterations);
  const double solve = lsqr + linear, gb = s.time_motion - solve;
  auto pct = [&](double x) { return wall > 0 ? 100 * x / wall : 0.0; };
  PetscCall(PetscPrintf(comm,
                        "pfsinter: wall time %.2f s: fields %.2f s (%.0f %%), grain velocities "
                        "%.2f s (%.0f %%: GB integrals %.3g s, contact solve %.3g s), output "
                        "%.2f s (%.0f %%)\n",
                        wall, s.time_fields, pct(s.time_fields), s.time_motion, pct(s.time_motion),
                        gb, solve, s.time_output, pct(s.time_output)));
  double visited[3] = {s.work.sweep.interface_cells, s.work.sweep.lane_cells, s.work.sweep.strip_cells};
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, visited, 3, MPI_DOUBLE, MPI_SUM, comm));
  if (visited[0] > 0)
    PetscCall(PetscPrintf(comm,
                          "pfsinter: field sweeps: %.3g interface cells, %.1f %% of them in "
                          "vector lanes of %d (-sweep_lanes), %.1f %% in strips along x "
                          "(-sweep_strips)\n",
                          visited[0], 100 * visited[1] / visited[0], kLanes, 100 * visited[2] / visited[0]));
  if (s.substeps.active()) {
    const unsigned long long attempts = s.rhs_calls - s.at_start.rhs_calls;
    PetscCall(PetscPrintf(comm,
                          "pfsinter: -diffusion_substeps %d: %.0f diffusion substeps in %llu step "
                          "attempts (%.2f each)\n",
                          s.run.diffusion_substeps, s.substeps_done, attempts,
                          attempts ? s.substeps_done / static_cast<double>(attempts) : 0.0));
  }
  if (s.floored > 0)
    PetscCall(PetscPrintf(comm,
                          "pfsinter: -gb_response_floor %g: %lld boundary updates measured a response "
                          "below it and took it (fresh contacts)\n",
                          s.motion->params().gb_response_floor, s.floored));
  if (s.motion && s.motion->params().gb_response_interval > 1)
    PetscCall(PetscPrintf(comm,
                          "pfsinter: -gb_response_interval %d: the boundaries' response measured on "
                          "%lld of %lld velocity updates\n",
                          s.motion->params().gb_response_interval, s.measurements, s.calibrations));
  // Grains that did not fit a cell's N_max entries (issue 14's overflow): said, not hidden.
  if (s.overflow_cells > 0 || s.relist_short > 0)
    PetscCall(PetscPrintf(comm,
                          "pfsinter: N_max = %d overflowed: %.0f cell-steps dropped their smallest "
                          "grain (%.3g of the solid in all), %.0f cell-steps could not list every "
                          "neighbour's grain (general path); raise -phases_max to avoid it\n",
                          s.grid->nmax, s.overflow_cells, s.solid0 > 0 ? s.dropped / s.solid0 : 0.0,
                          s.relist_short));
  // Peak resident memory of all ranks together, per cell and in state vectors of this layout.
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  double mine = 1024.0 * static_cast<double>(ru.ru_maxrss), peak = 0;  // ru_maxrss in KiB
  PetscCallMPI(MPI_Allreduce(&mine, &peak, 1, MPI_DOUBLE, MPI_SUM, comm));
  const double cells = static_cast<double>(s.grid->N[0]) * s.grid->N[1] * s.grid->N[2];
  PetscCall(PetscPrintf(comm, "pfsinter: peak memory %.3g GiB (all ranks) = %.0f B/cell = %.2f state vectors\n",
                        peak / 1073741824.0, peak / cells, peak / cells / (8.0 * s.grid->dof())));
  if (!s.motion || s.motion->params().model != MotionModel::MDi) PetscFunctionReturn(0);
  const DisplacementMethod m = s.motion->params().displacement;
  if (m == DisplacementMethod::Lsqr)
    PetscCall(PetscPrintf(comm, "pfsinter: contact solve: LSQR %.3g s, %lld iterations\n",
                          lsqr, iterations));
  else if (m == DisplacementMethod::Linear)
    PetscCall(PetscPrintf(comm, "pfsinter: contact solve: linear fit %.3g s\n", linear));
  else {
    // One line to paste: the RRMSE of the linear fit against LSQR per dimension, max over the
    // run and at the last update ("undefined" where LSQR's range is round-off), and both times.
    std::string dims;
    const char* axis = "xyz";
    for (int d = 0; d < s.grid->dim; ++d) {
      auto fmt = [](double v) {
        char b[32];
        if (std::isnan(v)) return std::string("undefined");
        std::snprintf(b, sizeof b, "%.3g", v);
        return std::string(b);
      };
      dims += std::string(d ? "; " : "") + axis[d] + " max " + fmt(s.rrmse_max[d]) + " last " +
              fmt(s.motion_report.rrmse[d]);
    }
    PetscCall(PetscPrintf(comm,
                          "pfsinter: LSQR vs linear fit: RRMSE %s; LSQR %.3g s (%lld iterations), "
                          "linear fit %.3g s\n",
                          dims.c_str(), lsqr, iterations, linear));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode stepper_record(Stepper* s, Vec U, PetscInt step, double t, bool force) {
  PetscFunctionBeginUser;
  const double t0 = MPI_Wtime();
  PetscCall(stepper_record_now(s, U, step, t, force));
  s->time_output += MPI_Wtime() - t0;
  PetscFunctionReturn(0);
}

}  // namespace pfs
