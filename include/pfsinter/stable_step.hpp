// The explicit stable step (MODEL.md §4), recomputed every step; the minimum wins.
#pragma once
#include <string>

#include "pfsinter/rhs.hpp"

namespace pfs {

struct StableStep {
  double diffusion = 0;  // Δx² / (2d · max M/χ)
  double phase = 0;      // Δx² / (4d) · min over interface cells of τ(φ)/γ_max(active pairs)
  double dt = 0;         // min of the above and the user cap, times -dt_factor
  std::string limit;     // which one limits: "diffusion", "phase", "max_dt" or "end"
};

PetscErrorCode stable_step(const Grid& g, const ModelParams& m, Vec Uloc, double dt_factor,
                           double max_dt, RhsWork* w, StableStep* out);

}  // namespace pfs
