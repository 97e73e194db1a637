#include "pfsinter/diagnostics.hpp"

#include <algorithm>
#include <cmath>

#include "pfsinter/compensated_sum.hpp"
#include "pfsinter/model.hpp"
#include "pfsinter/phases.hpp"

namespace pfs {

PetscErrorCode solid_cross_section(const Grid& g, Vec U, double X, double* area) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const PetscScalar* u;
  PetscCall(VecGetArrayRead(U, &u));
  // Columns i0 and i0+1 bracket X (cell centres at (i + ½)Δx).
  const double xi = X / g.dx - 0.5;
  const PetscInt i0 = static_cast<PetscInt>(std::floor(xi));
  const double f = xi - static_cast<double>(i0);
  const double dA = g.dim == 2 ? g.dx : g.dx * g.dx;
  double loc = 0;
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        double wgt = 0;
        if (i == i0) wgt = 1.0 - f;
        else if (i == i0 + 1) wgt = f;
        else continue;
        const PetscScalar* uc = u + b.oindex(i, j, k) * g.dof();
        loc += wgt * (1.0 - vapour_fraction(uc, g.nmax)) * dA;
      }
  PetscCall(VecRestoreArrayRead(U, &u));
  PetscCallMPI(MPI_Allreduce(&loc, area, 1, MPI_DOUBLE, MPI_SUM, PetscObjectComm((PetscObject)U)));
  PetscFunctionReturn(0);
}

bool solid_box_from_profiles(const std::vector<std::vector<double>>& prof, double dx, double level,
                             Vec3* lo, Vec3* hi) {
  *lo = {0, 0, 0};
  *hi = {0, 0, 0};
  for (size_t d = 0; d < prof.size(); ++d) {
    const auto& p = prof[d];
    const long n = static_cast<long>(p.size());
    long i = 0, j = n - 1;
    while (i < n && p[i] < level) ++i;
    while (j >= 0 && p[j] < level) --j;
    if (i > j) return false;
    const auto x = [&](long q) { return (static_cast<double>(q) + 0.5) * dx; };
    (*lo)[d] = i > 0 ? x(i - 1) + (level - p[i - 1]) / (p[i] - p[i - 1]) * dx : 0.0;
    (*hi)[d] = j < n - 1 ? x(j) + (p[j] - level) / (p[j] - p[j + 1]) * dx : static_cast<double>(n) * dx;
  }
  return true;
}

PetscErrorCode compute_diagnostics(const Grid& g, const Scene& s, const ModelParams& m, Vec Uloc,
                                   RhsWork* w, Diagnostics* out) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const PetscScalar* u;
  PetscCall(VecGetArrayRead(Uloc, &u));
  const size_t N = static_cast<size_t>(g.n_grains);
  const int dof = g.dof();
  // Local sums: [h_S μ, then per grain mass, mx, my, mz, then Σ minor φ, Σφ_grains] (c and
  // h_S in compensated sums below).
  const size_t kMinor = 1 + 4 * N;
  std::vector<double> loc(kMinor + 2, 0.0), glob(kMinor + 2);
  int phases_max = 0;
  // Per axis, the largest h_S over the other axes (the box of the density).
  std::vector<std::vector<double>> prof(g.dim);
  for (int d = 0; d < g.dim; ++d) prof[d].assign(g.N[d], 0.0);
  const SweepWork& sw = w->sweep;
  // One pass with the energies: the ring's h_S and μ, the grains present from the state.
  double energies[2];
  CellPhases ph;
  // ∫c and ∫h_S compensated (compensated_sum.hpp): the mass drift and the density must not
  // depend on the order of the cells (the number of ranks) beyond an ulp.
  CompensatedSum c_sum, hs_sum;
  PetscCall(ring_energies(g, m, u, b, &w->sweep, &energies[0], &energies[1],
                          [&](PetscInt i, PetscInt j, PetscInt k, PetscInt c) {
    const SweepWork::Derived& dc = sw.at(c);
    const double hs = dc.hs;
    c_sum.add(u[c * dof + g.conc()]);
    const PetscInt ijk[3] = {i, j, k};
    for (int d = 0; d < g.dim; ++d) prof[d][ijk[d]] = std::max(prof[d][ijk[d]], hs);
    hs_sum.add(hs);
    loc[0] += hs * dc.mu;
    const double x[3] = {g.x(0, i), g.x(1, j), g.dim == 3 ? g.x(2, k) : 0.0};
    read_cell(g, u + c * dof, &ph);
    int n = 0;
    double top1 = 0, top2 = 0, sum = 0;
    for (int e = 0; e < ph.n; ++e) {
      const double p = ph.v[e];
      if (!(p > 0)) continue;  // present: φ > 0
      const size_t gr = static_cast<size_t>(ph.id[e]);
      loc[1 + 4 * gr] += p;
      for (int d = 0; d < 3; ++d) loc[2 + 4 * gr + d] += p * x[d];
      ++n;
      sum += p;
      if (p > top1) top2 = top1, top1 = p;
      else if (p > top2) top2 = p;
    }
    phases_max = std::max(phases_max, n);
    loc[kMinor] += n > 2 ? sum - top1 - top2 : 0.0;
    loc[kMinor + 1] += sum;
  }));
  PetscCall(VecRestoreArrayRead(Uloc, &u));
  // The ranks' sums and carries add separately: one rounding of the total each.
  double sc[4] = {c_sum.sum, hs_sum.sum, c_sum.carry, hs_sum.carry}, gsc[4];
  PetscCallMPI(MPI_Allreduce(sc, gsc, 4, MPI_DOUBLE, MPI_SUM, PetscObjectComm((PetscObject)g.da)));
  double eg[2];
  PetscCallMPI(MPI_Allreduce(energies, eg, 2, MPI_DOUBLE, MPI_SUM, PetscObjectComm((PetscObject)g.da)));
  out->free_energy = eg[1];
  PetscCallMPI(MPI_Allreduce(loc.data(), glob.data(), static_cast<int>(loc.size()), MPI_DOUBLE,
                             MPI_SUM, PetscObjectComm((PetscObject)g.da)));
  for (int d = 0; d < g.dim; ++d)
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, prof[d].data(), static_cast<int>(g.N[d]), MPI_DOUBLE,
                               MPI_MAX, PetscObjectComm((PetscObject)g.da)));
  const double dv = g.cell_volume();
  out->box_found = solid_box_from_profiles(prof, g.dx, 0.5, &out->box_lo, &out->box_hi);
  double box = out->box_found ? 1.0 : 0.0;
  for (int d = 0; d < g.dim && box > 0; ++d) box *= out->box_hi[d] - out->box_lo[d];
  PetscCallMPI(MPI_Allreduce(&phases_max, &out->phases_max, 1, MPI_INT, MPI_MAX,
                             PetscObjectComm((PetscObject)g.da)));
  out->minor_fraction = glob[kMinor + 1] > 0 ? glob[kMinor] / glob[kMinor + 1] : 0.0;
  const double c_total = gsc[0] + gsc[2], hs_total = gsc[1] + gsc[3];
  out->solid_amount = c_total * dv;
  out->solid_volume = hs_total * dv;
  out->density = box > 0 ? out->solid_volume / box : 0.0;
  out->mu_solid_mean = hs_total > 0 ? glob[0] / hs_total : 0.0;
  out->grain_mass.assign(N, 0.0);
  out->grain_bary.assign(N, {0, 0, 0});
  for (size_t q = 0; q < N; ++q) {
    const double mass = glob[1 + 4 * q];
    out->grain_mass[q] = mass * dv;
    for (int d = 0; d < 3; ++d) out->grain_bary[q][d] = mass > 0 ? glob[2 + 4 * q + d] / mass : 0.0;
  }
  out->neck = NAN;
  out->centre_distance = NAN;
  if (s.kind == "two_particle" && N == 2) {
    double d2 = 0;
    for (int d = 0; d < 3; ++d) {
      const double e = out->grain_bary[1][d] - out->grain_bary[0][d];
      d2 += e * e;
    }
    out->centre_distance = std::sqrt(d2);
    const double X = 0.5 * (out->grain_bary[0][0] + out->grain_bary[1][0]);
    Vec U;
    PetscCall(DMGetGlobalVector(g.da, &U));
    PetscCall(DMLocalToGlobal(g.da, Uloc, INSERT_VALUES, U));
    double area;
    PetscCall(solid_cross_section(g, U, X, &area));
    PetscCall(DMRestoreGlobalVector(g.da, &U));
    out->neck = g.dim == 2 ? 0.5 * area : std::sqrt(area / M_PI);
  }
  PetscFunctionReturn(0);
}

}  // namespace pfs
