// The explicit stable step (MODEL.md §4), recomputed every step; the minimum wins.
#pragma once
#include <string>

#include "pfsinter/rhs.hpp"
#include "pfsinter/sweep.hpp"

namespace pfs {

struct StableStep {
  double diffusion = 0;  // Δx² / (2d · max M/χ)
  double phase = 0;      // Δx² / (4d) · min over cells holding ≥ 2 phases of τ(φ)/γ_max(pairs)
  double dt = 0;         // min of the above and the user cap, times -dt_factor
  double explicit_dt = 0;  // min(diffusion, phase): the explicit limit, whatever the scheme
  std::string limit;     // which one limits: "diffusion", "phase", "max_dt", "advection",
                         // "end" or "rejected" (a step cut after a rejection)
};

// The explicit diffusion limit Δx²/(2d · max M/χ) (1e300 where no cell has a mobility).
double diffusion_limit(const Grid& g, double max_mob_over_chi);

// The step from the reductions of a state (sweep.hpp: computed by the fused step for its
// result, or by state_reductions).
// With `substeps` > 1 (explicit, -diffusion_substeps) the diffusion limit counts that many times.
StableStep stable_step_from(const Grid& g, const StepReductions& r, double dt_factor, double max_dt,
                            bool implicit_diffusion = false, double diffusion_multiple = 0,
                            int substeps = 1);

// With `implicit_diffusion` (IMEX: the μ diffusion is in the implicit part) the diffusion limit
// is reported but does not cap the step, unless `diffusion_multiple` > 0: then the step is at
// most that multiple of it (how the trade-off study sets "k × the explicit limit").
PetscErrorCode stable_step(const Grid& g, const ModelParams& m, Vec Uloc, double dt_factor,
                           double max_dt, RhsWork* w, StableStep* out,
                           bool implicit_diffusion = false, double diffusion_multiple = 0,
                           int substeps = 1);

}  // namespace pfs
