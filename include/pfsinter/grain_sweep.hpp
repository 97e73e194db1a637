// What the velocity models need from the fields per grain and per grain boundary, in one pass
// over the owned cells with the sweep's ring (sweep.hpp): the grains' moments, surface sums
// for μ̂, the GB integrals, ADV-μ's force sums; and, for MDi's constraint form, the GB
// response to trial velocities in a second pass over the GB cells only (no ring).
//
// A phase belongs to the grain its stored id names; a cell's phases are its entries with a
// positive value. The GB sums are those of gb_contacts, cell for cell.
#pragma once
#include <vector>

#include "pfsinter/advection.hpp"
#include "pfsinter/contacts.hpp"
#include "pfsinter/gb_integrals.hpp"
#include "pfsinter/sweep.hpp"

namespace pfs {

struct GrainSweepSpec {
  bool surface = false;  // Σ w μ and Σ w per grain and globally, w = 4φ_Vφ_g (surface_weight)
  bool surface_truncated = false;  // w = 0 where φ_Vφ_g < g_T (-mu_hat_region gT)
  bool gb = false;       // GB pairs: V, Σ w μ, Σ w μ n̂, Σ w n̂ (w = 4φ_aφ_b ≥ 4 g_T)
  bool advmu = false;    // ADV-μ: Σ μ (∇φ_g − ∇φ_β) dV and Σ (∇φ_g − ∇φ_β) dV per grain
  bool moments = false;  // Σ φ_g dV and Σ φ_g x dV per grain (grain_table_set_moments)
  GbParams gbp;          // g_T, ε, the vapour bound of a GB cell
};

struct GrainSweepSums {
  std::vector<double> surface;   // [2 g]: Σ w μ, [2 g + 1]: Σ w; [2N], [2N + 1]: all grains
  std::vector<double> advmu;     // [6 g + d]: Σ μ Δ∇_d dV, [6 g + 3 + d]: Σ Δ∇_d dV
  std::vector<double> moments;   // [4 g]: Σ φ_g dV, [4 g + 1 + d]: Σ φ_g x_d dV
  std::vector<Contact> contacts; // sorted by (a, b): V, A, area, nbar; du = l0 Σ w μ n̂ / V and
                                 // mean = Σ w μ / V (μ as the density: scale for another)
  std::vector<PetscInt> gb_cells; // with gb: the ghosted indices of this rank's GB cells, in
                                 // visiting order (what gb_response visits)
};

// One pass over the ghosted state Uloc; per-grain sums for the grid's g.n_grains grains. All
// sums are global (reduced over ranks; the same on every rank). Collective.
PetscErrorCode grain_sweep(const Grid& g, const ModelParams& m, Vec Uloc, SweepWork* w,
                           const GrainSweepSpec& spec, GrainSweepSums* out);

// For each contact of `contacts` (sorted, as grain_sweep made them): the GB-weighted mean of
// χ ∂μ/∂t from the advection alone with the velocities of `adv` at the GB cells (the unit
// tests' reference: advection_mu_rate, tests/unit/reference_mu_rate.hpp). It visits only
// `gb_cells` (grain_sweep's, of the same Uloc) and decodes their 13-cell stencils itself:
// a few per cent of the cells, so no ring of whole planes. Collective.
PetscErrorCode gb_response(const Grid& g, const ModelParams& m, Vec Uloc, const AdvectionField& adv,
                           const GbParams& gbp, const std::vector<Contact>& contacts,
                           const std::vector<PetscInt>& gb_cells, std::vector<double>* mean);

}  // namespace pfs
