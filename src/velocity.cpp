#include "pfsinter/velocity.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "pfsinter/gb_integrals.hpp"
#include "pfsinter/grain_sweep.hpp"
#include "pfsinter/mdi_absorption.hpp"
#include "pfsinter/model.hpp"

namespace pfs {

double surface_weight(double phi_v, double phi_g, bool truncated, double g_T) {
  const double pp = phi_v * phi_g;
  return (truncated && pp < g_T) ? 0.0 : 4.0 * pp;
}

double vacancy_volume_factor(double omega) {
  const double l0_cubed = 1e-24, avogadro = 6.02214076e23, molar_volume = 7.1e-6;
  return omega * l0_cubed * avogadro / molar_volume;
}

GrainMotion::~GrainMotion() = default;

PetscErrorCode GrainMotion::init(const Grid& g, const Scene& s, Vec U) {
  PetscFunctionBeginUser;
  table_.dim = g.dim;
  table_.grains.clear();
  for (size_t i = 0; i < s.grains.size(); ++i) {
    Grain gr;
    gr.id = static_cast<PetscInt>(i);
    for (int d = 0; d < 3; ++d) gr.x[d] = s.grains[i].centre[d];
    table_.grains.push_back(gr);
  }
  PetscCall(grain_table_update(g, U, &table_));
  total_u_.assign(table_.grains.size(), Vec3{0, 0, 0});
  ncontacts_.assign(table_.grains.size(), 0);
  field_.active = moves();
  field_.limiter = p_.limiter;
  field_.velocity.assign(table_.grains.size(), Vec3{0, 0, 0});
  if (p_.model == MotionModel::MDi) {
    // The contact KSP is built at the first velocity update; configuring one now reads the
    // -contact_* options before set-up checks for unused options, and fails early on bad ones.
    check_contact_ksp_options(comm_);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode GrainMotion::refresh_table(const Grid& g, Vec U) {
  PetscFunctionBeginUser;
  PetscCall(grain_table_update(g, U, &table_));
  PetscFunctionReturn(0);
}

std::string GrainMotion::save_state() const {
  std::ostringstream o;
  o.precision(17);
  o << "grain_table " << table_.grains.size() << "\n";
  for (size_t i = 0; i < table_.grains.size(); ++i) {
    const Grain& g = table_.grains[i];
    o << g.id << " " << g.mass << " " << g.component;
    for (int d = 0; d < 3; ++d) o << " " << g.x[d];
    for (int d = 0; d < 3; ++d) o << " " << field_.velocity[i][d];
    for (int d = 0; d < 3; ++d) o << " " << total_u_[i][d];
    o << "\n";
  }
  // The oscillation check's memory, so that a restart stops exactly where the run would.
  o << "boundary_jumps " << last_jumps_.size() << "\n";
  for (const auto& [key, jmp] : last_jumps_)
    o << key.first << " " << key.second << " " << jmp.j << " " << jmp.growing_flips << "\n";
  if (has_responses_) {
    o << "boundary_responses " << last_responses_.size() << " " << updates_since_response_ << " "
      << response_mean_ << "\n";
    for (const auto& [key, r] : last_responses_) o << key.first << " " << key.second << " " << r << "\n";
  }
  return o.str();
}

PetscErrorCode GrainMotion::load_state(std::istream& in, const std::string& file) {
  PetscFunctionBeginUser;
  std::string key;
  size_t n = 0;
  if (!(in >> key >> n) || key != "grain_table")
    throw InputError("checkpoint " + file + ": no 'grain_table' block");
  if (n != table_.grains.size())
    throw InputError("checkpoint " + file + ": " + std::to_string(n) + " grains, this scene has " +
                     std::to_string(table_.grains.size()));
  for (size_t i = 0; i < n; ++i) {
    Grain& gr = table_.grains[i];
    if (!(in >> gr.id >> gr.mass >> gr.component) || gr.id != static_cast<PetscInt>(i))
      throw InputError("checkpoint " + file + ": grain record " + std::to_string(i) + " is malformed");
    for (int d = 0; d < 3; ++d) in >> gr.x[d];
    for (int d = 0; d < 3; ++d) in >> field_.velocity[i][d];
    for (int d = 0; d < 3; ++d) in >> total_u_[i][d];
    if (!in) throw InputError("checkpoint " + file + ": grain record " + std::to_string(i) + " is truncated");
    gr.v = field_.velocity[i];
  }
  size_t nj = 0;
  if (!(in >> key >> nj) || key != "boundary_jumps")
    throw InputError("checkpoint " + file + ": no 'boundary_jumps' block");
  last_jumps_.clear();
  for (size_t q = 0; q < nj; ++q) {
    PetscInt a, b;
    Jump jmp;
    if (!(in >> a >> b >> jmp.j >> jmp.growing_flips))
      throw InputError("checkpoint " + file + ": boundary jump " + std::to_string(q) + " is malformed");
    last_jumps_[{a, b}] = jmp;
  }
  // Optional (written with -gb_response_interval > 1); without it the next update measures.
  last_responses_.clear();
  has_responses_ = false;
  updates_since_response_ = 0;
  const std::streampos here = in.tellg();
  size_t nr = 0;
  if (in >> key && key == "boundary_responses") {
    if (!(in >> nr >> updates_since_response_ >> response_mean_))
      throw InputError("checkpoint " + file + ": the 'boundary_responses' block is malformed");
    for (size_t q = 0; q < nr; ++q) {
      long long a, b;
      double r;
      if (!(in >> a >> b >> r))
        throw InputError("checkpoint " + file + ": boundary response " + std::to_string(q) + " is malformed");
      last_responses_[{a, b}] = r;
    }
    has_responses_ = true;
  } else {
    in.clear();
    in.seekg(here);
  }
  has_pending_ = false;
  PetscFunctionReturn(0);
}

double GrainMotion::cfl_step(const Grid& g) const {
  double vmax = 0;
  for (const auto& v : field_.velocity) vmax = std::max(vmax, std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
  return vmax > 0 ? p_.disp_limit * g.dx / vmax : 1e300;
}

void GrainMotion::advance(double dt) {
  for (size_t i = 0; i < total_u_.size(); ++i)
    for (int d = 0; d < 3; ++d) total_u_[i][d] += field_.velocity[i][d] * dt;
  // The jumps of an accepted update are the ones the next update compares with.
  if (has_pending_) last_jumps_ = pending_jumps_, has_pending_ = false;
}

void GrainMotion::count_contacts(const std::vector<Contact>& all) {
  ncontacts_.assign(table_.grains.size(), 0);
  for (const auto& c : all) {
    ++ncontacts_[c.a];
    ++ncontacts_[c.b];
  }
}

PetscErrorCode GrainMotion::update(const Grid& g, const ModelParams& m, Vec U, Vec Uloc, double dt,
                                   MotionReport* rep) {
  PetscFunctionBeginUser;
  *rep = MotionReport{};
  rep->updated = true;
  PetscCall(DMGlobalToLocal(g.da, U, INSERT_VALUES, Uloc));
  // One pass for everything the model needs (grain_sweep.hpp): the grains' masses and
  // barycentres (ADV-μ's F/m, the contact solve's barycentres), the surface sums and the GB
  // integrals (MDi) or ADV-μ's force sums.
  GrainSweepSpec spec;
  spec.moments = true;
  spec.surface = p_.model == MotionModel::MDi || p_.model == MotionModel::AdvMu;
  spec.surface_truncated = p_.mu_hat_truncated;
  spec.gb = p_.model == MotionModel::MDi;
  spec.advmu = p_.model == MotionModel::AdvMu;
  spec.gbp.eps = m.eps;
  spec.gbp.g_T = p_.g_T;
  spec.gbp.vapour_max = p_.gb_vapour_max;
  // The response terms on the updates that measure (calibrate_jumps' rule).
  spec.response = spec.gb && p_.absorption == AbsorptionForm::Constraint &&
                  (!has_responses_ || updates_since_response_ + 1 >= p_.gb_response_interval);
  spec.limiter = field_.limiter;
  PetscCall(grain_sweep(g, m, Uloc, &sweep_, spec, &sums_));
  grain_table_set_moments(&table_, sums_.moments);
  switch (p_.model) {
    case MotionModel::DO:
      break;
    case MotionModel::Imposed:
      for (auto& v : field_.velocity) v = p_.imposed;
      break;
    case MotionModel::AdvMu:
      advmu_velocities(m);
      break;
    case MotionModel::MDi:
      PetscCall(mdi_velocities(g, m, dt, rep));
      break;
  }
  for (size_t i = 0; i < table_.grains.size(); ++i) {
    table_.grains[i].v = field_.velocity[i];
    const auto& v = field_.velocity[i];
    rep->max_speed = std::max(rep->max_speed, std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
  }
  PetscFunctionReturn(0);
}

void GrainMotion::advmu_velocities(const ModelParams& m) {
  // F_g = κ Σ χ(μ − μ̂ − p_ext)(∇φ_g − ∇φ_β) dV = κχ(Σ μ Δ∇ dV − (μ̂ + p_ext) Σ Δ∇ dV), μ̂ the
  // global surface mean (c_S(μ) − c_eq: the solid's excess, not the mixture's).
  const size_t N = table_.grains.size();
  const double mu_hat = sums_.surface[2 * N + 1] > 0 ? sums_.surface[2 * N] / sums_.surface[2 * N + 1] : 0.0;
  for (size_t q = 0; q < N; ++q)
    for (int d = 0; d < 3; ++d) {
      const double F = p_.kappa * m.chi *
                       (sums_.advmu[6 * q + d] - (mu_hat + p_.p_ext) * sums_.advmu[6 * q + 3 + d]);
      field_.velocity[q][d] = table_.grains[q].mass > 0 ? F / table_.grains[q].mass : 0.0;
    }
}

namespace {

double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// The boundary's unit mean normal n̄/|n̄| (from a into b); zero where it has no direction.
Vec3 unit_normal(const Contact& c) {
  const double len = std::sqrt(dot3(c.nbar, c.nbar));
  if (len == 0) return {0, 0, 0};
  return {c.nbar[0] / len, c.nbar[1] / len, c.nbar[2] / len};
}

// Normal component of the relative displacement u_a − u_b realised across boundary c.
double normal_jump(const Contact& c, const std::vector<Vec3>& u) {
  const Vec3 n = unit_normal(c);
  const Vec3& a = u[static_cast<size_t>(c.a)];
  const Vec3& b = u[static_cast<size_t>(c.b)];
  return (a[0] - b[0]) * n[0] + (a[1] - b[1]) * n[1] + (a[2] - b[2]) * n[2];
}

}  // namespace

PetscErrorCode GrainMotion::solve_contacts(const Grid& g, const std::vector<Contact>& all,
                                           std::vector<Vec3>* u, MotionReport* rep) {
  PetscFunctionBeginUser;
  const ContactSet rows = distribute(comm_, g.dim, all, own_);
  Displacements disp;
  PetscCall(solver_.solve(table_, rows, p_.displacement, &disp, 1e-12 * g.dx));
  if (!disp.failure.empty()) {  // LSQR did not converge: nothing moves, the stepper stops
    rep->failure = disp.failure;
    u->assign(table_.grains.size(), Vec3{0, 0, 0});
    PetscFunctionReturn(0);
  }
  rep->rrmse = disp.rrmse;
  for (int d = 0; d < 3; ++d) {
    rep->lsqr_iterations += disp.lsqr_iterations[d];
    rep->lsqr_seconds += disp.lsqr_seconds[d];
    rep->linear_seconds += disp.linear_seconds[d];
  }
  *u = disp.used();
  PetscFunctionReturn(0);
}

PetscErrorCode GrainMotion::measure_responses(const Grid& g, const GbParams& gp,
                                              const std::vector<double>& deficit,
                                              std::vector<Contact>* all, std::vector<double>* R,
                                              ResponseCounts* counts, MotionReport* rep) {
  PetscFunctionBeginUser;
  const double l0 = gb_l0(gp.eps);
  // Trial: a jump of l0 along every boundary's normal, in the direction its deficit asks for
  // (so that the upwind directions are those of the step).
  for (size_t q = 0; q < all->size(); ++q) {
    Contact& c = (*all)[q];
    const Vec3 n = unit_normal(c);
    const double sgn = deficit[q] >= 0 ? 1.0 : -1.0;
    for (int d = 0; d < 3; ++d) c.du[d] = sgn * l0 * n[d];
  }
  std::vector<Vec3> ut;
  MotionReport trial;
  PetscCall(solve_contacts(g, *all, &ut, &trial));
  if (!trial.failure.empty()) {
    rep->failure = trial.failure;
    PetscFunctionReturn(0);
  }
  rep->lsqr_iterations += trial.lsqr_iterations;
  rep->lsqr_seconds += trial.lsqr_seconds;
  rep->linear_seconds += trial.linear_seconds;
  // The advection these displacements cause in unit time, and its effect on each GB's mean
  // χμ: the deficit removed per unit normal jump, R_b.
  field_.velocity = ut;
  std::vector<double> resp;
  PetscCall(gb_response(sums_, field_, &resp));
  std::vector<double> jump(all->size()), asked(all->size());
  for (size_t q = 0; q < all->size(); ++q) {
    jump[q] = normal_jump((*all)[q], ut);
    asked[q] = deficit[q] >= 0 ? 1.0 : -1.0;
  }
  // A fresh contact measured far below the others (32× below the mean on the 500-grain body)
  // would jump 2.7 cells in one step, and the displacement limit would then slow every grain.
  *R = boundary_responses(resp, jump, asked, l0, p_.gb_response_floor, counts);
  PetscFunctionReturn(0);
}

PetscErrorCode GrainMotion::calibrate_jumps(const Grid& g, const GbParams& gp, double a,
                                            const std::vector<double>& deficit,
                                            std::vector<Contact>* all, MotionReport* rep) {
  PetscFunctionBeginUser;
  const double l0 = gb_l0(gp.eps);
  ResponseCounts counts;
  std::vector<double> R;
  const bool measure = !has_responses_ || ++updates_since_response_ >= p_.gb_response_interval;
  if (measure) {
    PetscCall(measure_responses(g, gp, deficit, all, &R, &counts, rep));
    if (!rep->failure.empty()) PetscFunctionReturn(0);
    if (p_.gb_response_interval > 1) {  // kept for the updates until the next measurement
      last_responses_.clear();
      for (size_t q = 0; q < all->size(); ++q) last_responses_[{(*all)[q].a, (*all)[q].b}] = R[q];
      response_mean_ = counts.mean;
      has_responses_ = true;
      updates_since_response_ = 0;
    }
  } else {
    std::vector<BoundaryKey> keys;
    keys.reserve(all->size());
    for (const auto& c : *all) keys.emplace_back(c.a, c.b);
    R = reused_responses(keys, last_responses_, response_mean_, &counts);
  }
  rep->calibrated = true;
  rep->measured = measure;
  rep->unmeasured = counts.unmeasured;
  rep->floored = counts.floored;
  rep->gb_response_min = 1e300;
  rep->gb_response_max = 0;
  for (size_t q = 0; q < all->size(); ++q) {
    rep->gb_response_min = std::min(rep->gb_response_min, R[q] * l0);
    rep->gb_response_max = std::max(rep->gb_response_max, R[q] * l0);
    Contact& c = (*all)[q];
    const Vec3 n = unit_normal(c);
    const double J = a * deficit[q] / R[q];
    for (int d = 0; d < 3; ++d) c.du[d] = J * n[d];
  }
  PetscFunctionReturn(0);
}

PetscErrorCode GrainMotion::mdi_velocities(const Grid& g, const ModelParams& m, double dt, MotionReport* rep) {
  PetscFunctionBeginUser;
  const bool constraint = p_.absorption == AbsorptionForm::Constraint;
  const size_t N = table_.grains.size();
  const double* surf = sums_.surface.data();  // Σ w μ, Σ w per grain; [2N], [2N+1]: all
  const double mu_hat = surf[2 * N + 1] > 0 ? surf[2 * N] / surf[2 * N + 1] : 0.0;
  const double f_omega = vacancy_volume_factor(p_.omega);
  // Relaxation n → n_eq over the step, integrated exactly: the factor 1 − exp(−Δt/t_r).
  const double relax = -std::expm1(-dt / p_.t_r);
  // The sweep's GB sums have μ as the density. Relaxation form: the per-cell part of
  // ΩΔn = f_Ω χ (μ̂ + p_ext − μ) relax is −f_Ω χ μ relax (its jump l0 Σ w s n̂ / V scales with
  // it), the μ̂ part a constant per boundary added through its mean normal below. Constraint
  // form: the GB mean of μ gives the deficit.
  std::vector<Contact> all = sums_.contacts;
  if (!constraint) {
    const double scale = -f_omega * m.chi * relax;
    for (auto& c : all) {
      for (int d = 0; d < 3; ++d) c.du[d] *= scale;
      c.mean *= scale;
    }
  }
  GbParams gp;
  gp.eps = m.eps;
  gp.g_T = p_.g_T;
  gp.vapour_max = p_.gb_vapour_max;
  const double l0 = m.l0();
  std::vector<double> deficit(all.size(), 0.0);  // D_b = χ(μ̂_b + p_ext − μ̄_b)
  for (size_t q = 0; q < all.size(); ++q) {
    Contact& c = all[q];
    const double wsum = surf[2 * c.a + 1] + surf[2 * c.b + 1];
    const double mh = (!p_.mu_hat_global && wsum > 0) ? (surf[2 * c.a] + surf[2 * c.b]) / wsum : mu_hat;
    if (constraint) {
      deficit[q] = m.chi * (mh + p_.p_ext - c.mean);
    } else {
      const double k = f_omega * m.chi * (mh + p_.p_ext) * relax * l0 / c.V;
      for (int d = 0; d < 3; ++d) c.du[d] += k * c.nbar[d];
      deficit[q] = dot3(c.du, c.nbar);
    }
    // Absorb only: a boundary that would emit (push its grains apart) does not move.
    if (p_.absorb_only && deficit[q] < 0) deficit[q] = 0, c.du = {0, 0, 0};
  }
  count_contacts(all);
  rep->contacts = static_cast<PetscInt>(all.size());
  for (auto& v : field_.velocity) v = {0, 0, 0};
  pending_jumps_.clear();
  has_pending_ = true;
  if (all.empty()) PetscFunctionReturn(0);  // nothing touches: nothing moves
  int size;
  PetscCallMPI(MPI_Comm_size(comm_, &size));
  // The contact graph changes rarely: partition and assemble C only when it does.
  std::vector<std::pair<PetscInt, PetscInt>> pairs;
  pairs.reserve(all.size());
  for (const auto& c : all) pairs.emplace_back(c.a, c.b);
  const bool rebuild = pairs != last_pairs_;
  if (rebuild) {
    label_components(all, &table_);
    own_ = ownership_metis(static_cast<PetscInt>(N), all, size);
  } else {
    for (size_t q = 0; q < N; ++q) table_.grains[q].component = components_[q];
  }
  if (rebuild) {
    PetscCall(solver_.build(table_, distribute(comm_, g.dim, all, own_), own_));
    last_pairs_ = pairs;
    components_.resize(N);
    for (size_t q = 0; q < N; ++q) components_[q] = table_.grains[q].component;
  }
  if (constraint)
    PetscCall(calibrate_jumps(g, gp, absorbed_fraction(dt, p_.t_r, f_omega), deficit, &all, rep));
  if (!rep->failure.empty()) PetscFunctionReturn(0);
  std::vector<Vec3> u;
  PetscCall(solve_contacts(g, all, &u, rep));
  if (!rep->failure.empty()) {  // nothing moves; the stepper stops the run
    for (auto& v : field_.velocity) v = {0, 0, 0};
    PetscFunctionReturn(0);
  }
  double umax = 0;
  for (const auto& x : u) umax = std::max(umax, std::sqrt(dot3(x, x)));
  // The displacement per step does not shrink with Δt: limit it, uniformly (keeps momentum).
  if (umax > p_.disp_limit * g.dx) rep->limit_factor = p_.disp_limit * g.dx / umax;
  for (size_t q = 0; q < N; ++q)
    for (int d = 0; d < 3; ++d) field_.velocity[q][d] = u[q][d] * rep->limit_factor / dt;
  // The absorption overshoots when a boundary's jump flips sign against the last update's
  // while the limiter holds the step (the answer is then set by -disp_limit), or flips with a
  // growing size on three updates in a row (it diverges before the limiter is reached). The
  // run stops: a smaller step does not help (the saturated jump does not shrink with it), and
  // retrying let a growing oscillation pass the check on an attempt where it did not grow.
  const double small = 0.01 * p_.disp_limit * g.dx;  // flips of negligible jumps do not count
  for (const auto& c : all) {
    Jump now{normal_jump(c, u) * rep->limit_factor, 0};
    const auto it = last_jumps_.find({c.a, c.b});
    const bool flip = it != last_jumps_.end() && it->second.j * now.j < 0 &&
                      std::fabs(now.j) > small && std::fabs(it->second.j) > small;
    if (flip && std::fabs(now.j) > std::fabs(it->second.j)) now.growing_flips = it->second.growing_flips + 1;
    pending_jumps_[{c.a, c.b}] = now;
    if ((flip && rep->limit_factor < 1) || now.growing_flips >= 3) {
      if (!rep->failure.empty()) continue;
      char buf[320];
      std::snprintf(buf, sizeof buf,
                    "MDi absorption oscillates: the jump across boundary %lld-%lld flipped sign "
                    "(%+.3g -> %+.3g)%s (a smaller step does not help; -absorption constraint "
                    "is well-posed)",
                    static_cast<long long>(c.a), static_cast<long long>(c.b), it->second.j, now.j,
                    rep->limit_factor < 1 ? " while the displacement limit -disp_limit was active"
                                          : ", growing, on three updates in a row");
      rep->failure = buf;
    }
  }
  PetscFunctionReturn(0);
}

}  // namespace pfs
