// The μ diffusion of c sub-cycled within one explicit step (-diffusion_substeps N).
//
// The explicit step is limited by the diffusion, Δt ≤ Δx²/(2d max M/χ), at about a quarter of
// the phase-field limit for the paper's parameters (docs/tradeoff.md). With N > 1 the fused
// sweep advances φ and the advective part of c over a step up to N× that limit (Lie
// splitting), and this module then advances c by ∇·(M∇μ) over the same step in as many
// explicit substeps as the new state's diffusion limit needs, with φ, so h_S and M, held at
// the new state: per substep only μ (exchanged) and M (ghosted once) are read, not the
// cell's phases.
// First order in Δt like the step itself; ∫c is kept to round-off (every face flux is added
// to one side and taken from the other).
#pragma once
#include <petscdm.h>
#include <petscvec.h>

#include <vector>

#include "pfsinter/grid.hpp"
#include "pfsinter/params.hpp"

namespace pfs {

// The flux of c into cell c from its face neighbour n per unit Δx⁻²: the face mobility (the
// mean of the two cells' M) times the difference of μ; what the fused sweep's diffusion sums.
inline double diffusion_face_flux(double mob_c, double mu_c, double mob_n, double mu_n) {
  return 0.5 * (mob_c + mob_n) * (mu_n - mu_c);
}

// Substeps for a step dt at the explicit diffusion limit `limit` (> 0) times dt_factor: the
// least n with dt/n within it (at least 1).
int diffusion_substep_count(double dt, double limit, double dt_factor);

class DiffusionSubsteps {
 public:
  // A 1-dof DMDA of g's layout: μ global and ghosted, M ghosted.
  PetscErrorCode setup(const Grid& g);
  PetscErrorCode destroy();
  // The start of the substeps: M and μ of every owned cell of U (owned order). The fused step
  // writes them as it writes each cell of the new state (open_start: M into the global μ
  // vector's array until close_start, μ into mu0), so apply() reads no phase of U;
  // fill_start derives them from U itself (a pass over the state: tests, references).
  PetscErrorCode open_start(const Grid& g, double** mob, double** mu);
  PetscErrorCode close_start();
  PetscErrorCode fill_start(const Grid& g, const ModelParams& m, Vec U);
  // c of U advanced by ∇·(M∇μ) over dt in n substeps from the start filled for U, φ fixed;
  // `nonfinite` gets the cells whose new c is not finite (global). Collective.
  PetscErrorCode apply(const Grid& g, const ModelParams& m, Vec U, double dt, int n,
                       double* nonfinite);
  bool active() const { return da_ != nullptr; }

 private:
  DM da_ = nullptr;
  Vec mu_ = nullptr, muloc_ = nullptr, mobloc_ = nullptr;
  std::vector<double> mu0_;  // μ of the owned cells before the substeps (c moves by χ Δμ)
  PetscScalar* open_ = nullptr;  // mu_'s array between open_start and close_start
};

}  // namespace pfs
