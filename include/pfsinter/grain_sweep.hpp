// What the velocity models need from the fields per grain and per grain boundary, in one pass
// over the owned cells with the sweep's ring (sweep.hpp): the grains' moments, surface sums
// for μ̂, the GB integrals, ADV-μ's force sums; and, for MDi's constraint form, the GB
// response per unit velocity of every grain near each boundary, so that the response to any
// trial velocities is a sum over a few terms per boundary (no second pass over the cells).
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
  bool response = false; // with gb: the GB response terms (gb_response), limiter `limiter`
  Limiter limiter = Limiter::VanLeer;
  GbParams gbp;          // g_T, ε, the vapour bound of a GB cell
};

// One grain's share of a boundary's response: Σ_GB cells w dV K with K the cell's χ ∂μ/∂t
// from the advection per unit velocity of the grain along axis d, k[2d] where v_d > 0 and
// k[2d + 1] where v_d < 0 (the upwind side follows the sign).
struct ResponseTerm {
  PetscInt grain = 0;
  double k[6] = {0, 0, 0, 0, 0, 0};
};

struct GrainSweepSums {
  std::vector<double> surface;   // [2 g]: Σ w μ, [2 g + 1]: Σ w; [2N], [2N + 1]: all grains
  std::vector<double> advmu;     // [6 g + d]: Σ μ Δ∇_d dV, [6 g + 3 + d]: Σ Δ∇_d dV
  std::vector<double> moments;   // [4 g]: Σ φ_g dV, [4 g + 1 + d]: Σ φ_g x_d dV
  std::vector<Contact> contacts; // sorted by (a, b): V, A, area, nbar; du = l0 Σ w μ n̂ / V and
                                 // mean = Σ w μ / V (μ as the density: scale for another)
  // With response: contact q's terms response_terms[response_first[q] .. response_first[q + 1]),
  // ascending grain ids.
  std::vector<size_t> response_first;
  std::vector<ResponseTerm> response_terms;
};

// One pass over the ghosted state Uloc; per-grain sums for the grid's g.n_grains grains. All
// sums are global (reduced over ranks; the same on every rank). Collective.
PetscErrorCode grain_sweep(const Grid& g, const ModelParams& m, Vec Uloc, SweepWork* w,
                           const GrainSweepSpec& spec, GrainSweepSums* out);

// For each of grain_sweep's contacts (spec.response): the GB-weighted mean of χ ∂μ/∂t from
// the advection alone with the velocities of `adv` at the GB cells (the unit tests' reference:
// advection_mu_rate, tests/unit/reference_mu_rate.hpp), Σ_terms Σ_d v_d k[2d + σ(v_d)] / V:
// the rate is linear in the velocities for fixed upwind sides. The same on every rank.
PetscErrorCode gb_response(const GrainSweepSums& sums, const AdvectionField& adv, std::vector<double>* mean);

}  // namespace pfs
