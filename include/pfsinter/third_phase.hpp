// Whether a grain absent from a free surface stays absent (docs/model.md, third-phase
// stability). On a grain–vapour interface a third grain at φ = 0 is in the active list of every
// cell next to one that holds it; λ then shares the interface's driving force with it, and the
// obstacle's triple term γ_t φ_aφ_bφ_c is what holds it at 0. Below a bound that grows with μ
// (a supersaturated surface drives solid of any grain) the third grain grows: at R ≤ 8 voxels
// "ghosts" of every grain spread over every free surface of a packing within tens of steps
// unless the support rule (-ghost_support, default on; model.hpp listed_rates_supported)
// keeps a grain from starting where it is absent. The drive here is the rule-free one.
#pragma once
#include "pfsinter/params.hpp"

namespace pfs::model {

// Largest rate (F_c − λ)·τε of a third grain c at φ_c = 0 over the cells of a flat grain–vapour
// interface (the obstacle profile, its centre `offset` cells from a cell centre) at chemical
// potential mu, with λ over the three phases: > 0 where the grain would enter.
double third_phase_drive(const ModelParams& m, double mu, double offset);

// The smallest γ_t at which a third grain enters no cell of a flat interface at any offset and
// any chemical potential in [−mu_max, mu_max] (to 1e-6 relative).
double third_phase_gamma_min(const ModelParams& m, double mu_max);

}  // namespace pfs::model
