// The IMEX split (issue 5): the stiff μ diffusion of the solid goes into the implicit part.
//
// In the stored c, ∂c/∂t ⊃ ∇·(M∇μ) with μ = (c − h_S(φ))/χ. For the φ of a stage this is
// linear in c: ∇·((M/χ)∇c) − ∇·((M/χ)∇h_S). The IFunction is
//     F_φ = U̇_φ (and the ids'), F_c = U̇_c − Σ_faces M_f (μ_n − μ_c)/Δx²
// and the RHSFunction everything else (phase fields, advection; rhs_evaluate without the
// diffusion). Both parts are sums of face fluxes in c, so ∫c stays a linear invariant of the
// ARK scheme; the Newton/Krylov solve keeps it to the solver tolerance (docs/stability.md).
//
// Jacobian: shift·I − ∂(diffusion)/∂c on the c rows (a 5/7-point symmetric M-matrix), shift·I
// on the φ and id rows; the c–φ coupling is left out of the pattern (DMDASetBlockFills), so Newton
// needs one more iteration after the phases of the stage are settled. -snes_fd_color colours the
// same pattern and must give the same result.
#pragma once
#include <petscmat.h>

#include "pfsinter/rhs.hpp"

namespace pfs {

// Sets the DMDA's block fills to the pattern above (before DMCreateMatrix).
PetscErrorCode imex_block_fills(const Grid& g);

// F = U̇ − I(U) from the ghosted local state Uloc and the global U̇.
PetscErrorCode imex_ifunction(const Grid& g, const ModelParams& m, Vec Uloc, Vec Udot, Vec F,
                              RhsWork* w);

// J = shift·∂F/∂U̇ + ∂F/∂U (c–c and the other rows' diagonal) into the assembled J.
PetscErrorCode imex_ijacobian(const Grid& g, const ModelParams& m, Vec Uloc, double shift, Mat J,
                              RhsWork* w);

}  // namespace pfs
