#include "pfsinter/stable_step.hpp"

#include <algorithm>
#include <vector>

namespace pfs {

PetscErrorCode stable_step(const Grid& g, const ModelParams& m, Vec Uloc, double dt_factor,
                           double max_dt, RhsWork* w, StableStep* out, bool implicit_diffusion,
                           double diffusion_multiple) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const PetscScalar* u;
  PetscCall(VecGetArrayRead(Uloc, &u));
  fill_cell_cache(g, b, m, u, &w->cache);
  PetscCall(VecRestoreArrayRead(Uloc, &u));
  const CellCache& cc = w->cache;
  const Stencil st(g, b);
  std::vector<int> active(cc.n);
  double max_diff = 0, min_tau_gamma = 1e300;
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const PetscInt c = b.gindex(i, j, k);
        max_diff = std::max(max_diff, cc.mob[c] / m.chi);
        const FaceNeighbours f = st.faces(i, j, k);
        const int na = active_phases(cc, c, f, active.data());
        if (na < 2) continue;
        double gmax = 0;
        for (int p = 0; p < na; ++p)
          for (int q = p + 1; q < na; ++q)
            gmax = std::max(gmax, model::pair_gamma(m, active[p], active[q]));
        if (gmax > 0)
          min_tau_gamma = std::min(min_tau_gamma, model::tau(cc.phases(c), active.data(), na, m) / gmax);
      }
  double loc[2] = {max_diff, -min_tau_gamma}, glob[2];
  PetscCallMPI(MPI_Allreduce(loc, glob, 2, MPI_DOUBLE, MPI_MAX, PetscObjectComm((PetscObject)g.da)));
  const double dx2 = g.dx * g.dx;
  out->diffusion = glob[0] > 0 ? dx2 / (2.0 * g.dim * glob[0]) : 1e300;
  out->phase = -glob[1] < 1e299 ? dx2 / (4.0 * g.dim) * (-glob[1]) : 1e300;
  out->explicit_dt = std::min(out->diffusion, out->phase);
  double dt = out->diffusion;
  out->limit = "diffusion";
  if (implicit_diffusion) {
    // The remaining explicit criterion, times -dt_factor; the diffusion only if asked for.
    dt = out->phase * dt_factor;
    out->limit = "phase";
    if (diffusion_multiple > 0 && diffusion_multiple * out->diffusion < dt) {
      dt = diffusion_multiple * out->diffusion;
      out->limit = "diffusion";
    }
  } else {
    if (out->phase < dt) {
      dt = out->phase;
      out->limit = "phase";
    }
    dt *= dt_factor;
  }
  if (max_dt < dt) {
    dt = max_dt;
    out->limit = "max_dt";
  }
  out->dt = dt;
  PetscFunctionReturn(0);
}

}  // namespace pfs
