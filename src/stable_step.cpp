#include "pfsinter/stable_step.hpp"

#include <algorithm>

namespace pfs {

double diffusion_limit(const Grid& g, double max_mob_over_chi) {
  return max_mob_over_chi > 0 ? g.dx * g.dx / (2.0 * g.dim * max_mob_over_chi) : 1e300;
}

StableStep stable_step_from(const Grid& g, const StepReductions& r, double dt_factor, double max_dt,
                            bool implicit_diffusion, double diffusion_multiple, int substeps) {
  StableStep out;
  const double dx2 = g.dx * g.dx;
  out.diffusion = diffusion_limit(g, r.max_mob_over_chi);
  out.phase = r.min_tau_over_gamma < 1e299 ? dx2 / (4.0 * g.dim) * r.min_tau_over_gamma : 1e300;
  out.explicit_dt = std::min(out.diffusion, out.phase);
  // Sub-cycled diffusion (-diffusion_substeps): the phase step may span that many limits.
  double dt = out.diffusion * (substeps > 1 ? substeps : 1);
  out.limit = "diffusion";
  if (implicit_diffusion) {
    // The remaining explicit criterion, times -dt_factor; the diffusion only if asked for.
    dt = out.phase * dt_factor;
    out.limit = "phase";
    if (diffusion_multiple > 0 && diffusion_multiple * out.diffusion < dt) {
      dt = diffusion_multiple * out.diffusion;
      out.limit = "diffusion";
    }
  } else {
    if (out.phase < dt) {
      dt = out.phase;
      out.limit = "phase";
    }
    dt *= dt_factor;
  }
  if (max_dt < dt) {
    dt = max_dt;
    out.limit = "max_dt";
  }
  out.dt = dt;
  return out;
}

PetscErrorCode stable_step(const Grid& g, const ModelParams& m, Vec Uloc, double dt_factor,
                           double max_dt, RhsWork*, StableStep* out, bool implicit_diffusion,
                           double diffusion_multiple, int substeps) {
  PetscFunctionBeginUser;
  StepReductions r;
  PetscCall(state_reductions(g, m, Uloc, &r));
  *out = stable_step_from(g, r, dt_factor, max_dt, implicit_diffusion, diffusion_multiple, substeps);
  PetscFunctionReturn(0);
}

}  // namespace pfs
