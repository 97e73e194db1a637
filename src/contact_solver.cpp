#include "pfsinter/contact_solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "pfsinter/options.hpp"

namespace pfs {

DisplacementMethod parse_displacement_method(const std::string& s) {
  if (s == "lsqr") return DisplacementMethod::Lsqr;
  if (s == "linear") return DisplacementMethod::Linear;
  if (s == "both") return DisplacementMethod::Both;
  throw InputError("displacement method '" + s + "' is not lsqr, linear or both");
}

ContactSolver::~ContactSolver() { destroy(); }

PetscErrorCode ContactSolver::destroy() {
  PetscFunctionBeginUser;
  PetscCall(VecScatterDestroy(&toall_));
  PetscCall(VecDestroy(&xall_));
  PetscCall(VecDestroy(&x_));
  PetscCall(VecDestroy(&b_));
  PetscCall(KSPDestroy(&ksp_));
  PetscCall(MatDestroy(&C_));
  PetscFunctionReturn(0);
}

namespace {

// C: one row per contact (+1 at a, −1 at b); rows of this rank, columns by ownership.
PetscErrorCode assemble_contact_matrix(MPI_Comm comm, PetscInt ncols_local, PetscInt n_grains,
                                       const ContactSet& c, const Ownership& own, Mat* C) {
  PetscFunctionBeginUser;
  const PetscInt nrows = static_cast<PetscInt>(c.local.size());
  PetscCall(MatCreate(comm, C));
  PetscCall(MatSetSizes(*C, nrows, ncols_local, c.n_global, n_grains));
  PetscCall(MatSetType(*C, MATAIJ));
  PetscCall(MatSeqAIJSetPreallocation(*C, 2, nullptr));
  PetscCall(MatMPIAIJSetPreallocation(*C, 2, nullptr, 1, nullptr));
  for (PetscInt i = 0; i < nrows; ++i) {
    const PetscInt row = c.first_row + i;
    const PetscInt cols[2] = {own.position[c.local[i].a], own.position[c.local[i].b]};
    const PetscScalar vals[2] = {1.0, -1.0};
    PetscCall(MatSetValues(*C, 1, &row, 2, cols, vals, INSERT_VALUES));
  }
  PetscCall(MatAssemblyBegin(*C, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(*C, MAT_FINAL_ASSEMBLY));
  PetscFunctionReturn(0);
}

// The contact KSP's type, preconditioner and defaults, then the -contact_* options.
PetscErrorCode configure_contact_ksp(KSP ksp, PetscInt n_grains) {
  PetscFunctionBeginUser;
  PetscCall(KSPSetOptionsPrefix(ksp, "contact_"));
  PetscCall(KSPSetType(ksp, KSPLSQR));
  PC pc;
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PCSetType(pc, PCNONE));
  PetscCall(KSPSetTolerances(ksp, 1e-12, PETSC_DEFAULT, PETSC_DEFAULT, std::max<PetscInt>(10000, 10 * n_grains)));
  PetscCall(KSPSetFromOptions(ksp));
  PetscFunctionReturn(0);
}

// LSQR without preconditioner; tight defaults because the linear fit is judged against it.
PetscErrorCode create_lsqr(MPI_Comm comm, Mat C, PetscInt n_grains, KSP* ksp) {
  PetscFunctionBeginUser;
  PetscCall(KSPCreate(comm, ksp));
  PetscCall(KSPSetOperators(*ksp, C, C));
  PetscCall(configure_contact_ksp(*ksp, n_grains));
  // Zero initial guess is what makes LSQR return the minimum-norm solution: not optional.
  PetscCall(KSPSetInitialGuessNonzero(*ksp, PETSC_FALSE));
  PetscFunctionReturn(0);
}

}  // namespace

void check_contact_ksp_options(MPI_Comm comm) {
  KSP probe = nullptr;
  std::string ksp_type, pc_type;
  // A bad option value throws out of the callback: the probe is destroyed on both paths.
  struct Destroy {
    KSP* k;
    ~Destroy() {
      if (*k) KSPDestroy(k);
    }
  } destroy{&probe};
  parse_petsc_options([&]() -> PetscErrorCode {
    PetscFunctionBeginUser;
    PetscCall(KSPCreate(comm, &probe));
    PetscCall(configure_contact_ksp(probe, 1));
    KSPType kt;
    PC pc;
    PCType pt;
    PetscCall(KSPGetType(probe, &kt));
    PetscCall(KSPGetPC(probe, &pc));
    PetscCall(PCGetType(pc, &pt));
    ksp_type = kt ? kt : "";
    pc_type = pt ? pt : PCNONE;
    PetscCall(KSPDestroy(&probe));
    PetscFunctionReturn(0);
  });
  // C is rectangular (boundaries × grains): a square-system Krylov method or preconditioner
  // stops PETSc with a size mismatch. LSQR from a zero guess gives the minimum-norm solution.
  if (ksp_type != KSPLSQR)
    throw InputError("option -contact_ksp_type: '" + ksp_type +
                     "' cannot solve the rectangular contact system C u = Δu (only lsqr)");
  if (pc_type != PCNONE)
    throw InputError("option -contact_pc_type: '" + pc_type +
                     "' needs a square matrix; the contact system's C is rectangular (none)");
}

PetscErrorCode ContactSolver::build(const GrainTable& t, const ContactSet& c, const Ownership& own) {
  PetscFunctionBeginUser;
  PetscCall(destroy());
  int rank = 0, size = 1;
  PetscCallMPI(MPI_Comm_rank(comm_, &rank));
  PetscCallMPI(MPI_Comm_size(comm_, &size));
  PetscCheck(static_cast<int>(own.first.size()) == size + 1, comm_, PETSC_ERR_ARG_SIZ,
             "ownership is for %d parts, the communicator has %d ranks",
             static_cast<int>(own.first.size()) - 1, size);
  own_ = own;
  const PetscInt ncols = own.first[rank + 1] - own.first[rank];
  PetscCall(assemble_contact_matrix(comm_, ncols, t.size(), c, own, &C_));
  PetscCall(MatCreateVecs(C_, &x_, &b_));
  PetscCall(VecScatterCreateToAll(x_, &toall_, &xall_));
  PetscCall(create_lsqr(comm_, C_, t.size(), &ksp_));
  PetscFunctionReturn(0);
}

PetscErrorCode ContactSolver::solve_lsqr_dim(const ContactSet& c, int d, std::vector<double>* u,
                                             PetscInt* its, std::string* failure) {
  PetscFunctionBeginUser;
  PetscScalar* b = nullptr;
  PetscCall(VecGetArray(b_, &b));
  for (size_t i = 0; i < c.local.size(); ++i) b[i] = c.local[i].du[d];
  PetscCall(VecRestoreArray(b_, &b));
  PetscCall(VecSet(x_, 0.0));
  PetscCall(KSPSolve(ksp_, b_, x_));
  KSPConvergedReason reason;
  PetscCall(KSPGetConvergedReason(ksp_, &reason));
  PetscCall(KSPGetIterationNumber(ksp_, its));
  if (reason <= 0) {  // a result for the caller to act on, not a PETSc error (TS callbacks)
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "the contact LSQR did not converge (%s after %lld iterations in %c): raise "
                  "-contact_ksp_max_it or -contact_ksp_rtol",
                  KSPConvergedReasons[reason], static_cast<long long>(*its), "xyz"[d]);
    *failure = buf;
    PetscFunctionReturn(0);
  }
  // Every rank needs every grain's displacement (the advection reads any grain's velocity).
  PetscCall(VecScatterBegin(toall_, x_, xall_, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterEnd(toall_, x_, xall_, INSERT_VALUES, SCATTER_FORWARD));
  const PetscScalar* xa = nullptr;
  PetscCall(VecGetArrayRead(xall_, &xa));
  for (size_t g = 0; g < u->size(); ++g) (*u)[g] = xa[own_.position[g]];
  PetscCall(VecRestoreArrayRead(xall_, &xa));
  PetscFunctionReturn(0);
}

PetscErrorCode ContactSolver::solve_lsqr(const GrainTable& t, const ContactSet& c,
                                         Displacements* out) {
  PetscFunctionBeginUser;
  out->lsqr.assign(t.grains.size(), Vec3{0, 0, 0});
  std::vector<double> u(t.grains.size(), 0.0);
  for (int d = 0; d < t.dim; ++d) {
    const double t0 = MPI_Wtime();
    std::fill(u.begin(), u.end(), 0.0);
    if (c.n_global > 0) PetscCall(solve_lsqr_dim(c, d, &u, &out->lsqr_iterations[d], &out->failure));
    if (!out->failure.empty()) PetscFunctionReturn(0);
    remove_component_mean(t, &u);
    out->lsqr_seconds[d] = MPI_Wtime() - t0;
    for (size_t g = 0; g < u.size(); ++g) out->lsqr[g][d] = u[g];
  }
  PetscFunctionReturn(0);
}

PetscErrorCode ContactSolver::solve_linear(const GrainTable& t, const ContactSet& c,
                                           Displacements* out) {
  PetscFunctionBeginUser;
  // D_b = C(x − x_m) = x_a − x_b: x_m cancels in D, it only enters u = m (x − x_m).
  std::array<double, 3> p = {0, 0, 0}, q = {0, 0, 0};
  for (int d = 0; d < t.dim; ++d) {
    const double t0 = MPI_Wtime();
    double pq[2] = {0.0, 0.0};
    for (const auto& k : c.local) {
      const double D = t.grains[k.a].x[d] - t.grains[k.b].x[d];
      pq[0] += D * k.du[d];
      pq[1] += D * D;
    }
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, pq, 2, MPI_DOUBLE, MPI_SUM, comm_));
    p[d] = pq[0], q[d] = pq[1];
    out->linear_seconds[d] = MPI_Wtime() - t0;
  }
  const double qsum = q[0] + q[1] + q[2];
  out->linear.assign(t.grains.size(), Vec3{0, 0, 0});
  for (int d = 0; d < t.dim; ++d) {
    const double t0 = MPI_Wtime();
    // A direction without extent (a chain along x has D_y = 0) gets no slope.
    out->slope[d] = (q[d] <= 1e-12 * qsum || q[d] == 0.0) ? 0.0 : p[d] / q[d];
    const std::vector<double> xm = component_centres(t, d);
    for (const auto& g : t.grains)
      out->linear[g.id][d] = out->slope[d] * (g.x[d] - xm[g.id]);
    std::vector<double> u(t.grains.size());
    for (size_t g = 0; g < u.size(); ++g) u[g] = out->linear[g][d];
    remove_component_mean(t, &u);  // zeroes one-grain components; the rest is ~0 already
    for (size_t g = 0; g < u.size(); ++g) out->linear[g][d] = u[g];
    out->linear_seconds[d] += MPI_Wtime() - t0;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode ContactSolver::solve(const GrainTable& t, const ContactSet& c, DisplacementMethod m,
                                    Displacements* out, double floor) {
  PetscFunctionBeginUser;
  out->dim = t.dim;
  out->method = m;
  out->lsqr.clear();
  out->linear.clear();
  out->failure.clear();
  if (m != DisplacementMethod::Linear) PetscCall(solve_lsqr(t, c, out));
  if (!out->failure.empty()) PetscFunctionReturn(0);
  if (m != DisplacementMethod::Lsqr) PetscCall(solve_linear(t, c, out));
  if (m == DisplacementMethod::Both)
    for (int d = 0; d < t.dim; ++d) rmse_rrmse(out->lsqr, out->linear, d, &out->rmse[d], &out->rrmse[d], floor);
  PetscFunctionReturn(0);
}

namespace {
// Per component label: Σ m, Σ m·v, and the grain count (labels are grain ids, so arrays of N).
struct ComponentSums {
  std::vector<double> mass, moment;
  std::vector<PetscInt> count;
};
ComponentSums component_sums(const GrainTable& t, const std::vector<double>& v) {
  ComponentSums s{std::vector<double>(t.grains.size(), 0.0), std::vector<double>(t.grains.size(), 0.0),
                  std::vector<PetscInt>(t.grains.size(), 0)};
  for (const auto& g : t.grains) {  // id order: the same sums on every rank
    s.mass[g.component] += g.mass;
    s.moment[g.component] += g.mass * v[g.id];
    s.count[g.component] += 1;
  }
  return s;
}
}  // namespace

void remove_component_mean(const GrainTable& t, std::vector<double>* u) {
  const ComponentSums s = component_sums(t, *u);
  for (const auto& g : t.grains) {
    const PetscInt c = g.component;
    if (s.count[c] < 2 || s.mass[c] <= 0.0) (*u)[g.id] = 0.0;
    else (*u)[g.id] -= s.moment[c] / s.mass[c];
  }
}

std::vector<double> component_centres(const GrainTable& t, int d) {
  std::vector<double> x(t.grains.size());
  for (const auto& g : t.grains) x[g.id] = g.x[d];
  const ComponentSums s = component_sums(t, x);
  std::vector<double> xm(t.grains.size(), 0.0);
  for (const auto& g : t.grains)
    xm[g.id] = s.mass[g.component] > 0.0 ? s.moment[g.component] / s.mass[g.component] : g.x[d];
  return xm;
}

void rmse_rrmse(const std::vector<Vec3>& a, const std::vector<Vec3>& b, int d, double* rmse,
                double* rrmse, double floor) {
  double s = 0.0, lo = 0.0, hi = 0.0, scale = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    s += (a[i][d] - b[i][d]) * (a[i][d] - b[i][d]);
    lo = i ? std::min(lo, a[i][d]) : a[i][d];
    hi = i ? std::max(hi, a[i][d]) : a[i][d];
    for (int e = 0; e < 3; ++e) scale = std::max(scale, std::fabs(a[i][e]));
  }
  *rmse = a.empty() ? 0.0 : std::sqrt(s / static_cast<double>(a.size()));
  // A range at round-off level of the largest displacement (a chain's y) has no meaning as a
  // denominator: the ratio would be noise over noise.
  *rrmse = (hi - lo) > std::max(kRrmseRangeFloor * scale, floor) ? *rmse / (hi - lo) : NAN;
}

}  // namespace pfs
