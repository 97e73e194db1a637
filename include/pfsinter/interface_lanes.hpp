// The rates of up to kLanes interface cells at once: SIMD across cells (docs/performance.md).
//
// A batch holds the union of its cells' active lists as slots (the phase of each, ascending, so
// the vapour comes first where any cell lists it) and, per slot and lane (cell), the 13-row
// table of φ and h the scalar sweep gathers (sweep.cpp): row 0 the cell, 1 + 4d + {0, 1, 2, 3}
// the cells −1, −2, +1, +2 along d. A slot a cell does not list is zeroed in its lane and
// masked out of its λ and means, so every lane gets the rates of the scalar listed functions
// (model.hpp: listed_forces, listed_support, listed_rates_supported, tau_listed; advection.hpp:
// listed_advection; advective_rates_supported), to round-off (the compiler contracts into FMAs
// differently), because a phase that is zero in the 7 cells adds exactly nothing to any of their
// sums. Each operation acts on all lanes at once (GCC vector types, the branches as selects).
//
// Scope: cells whose 13 rows lie in the domain (no missing face), the pairwise surface gradient
// and the equal chemical share (the defaults); the sweep computes other cells one by one.
#pragma once
#include "pfsinter/params.hpp"
#include "pfsinter/velocity_params.hpp"

namespace pfs {

// Cells per batch: one vector register of doubles of the build's target. A GCC vector wider
// than the target's registers is lowered piece by piece, its selects element by element (8
// lanes on an AVX2 build made the fields 1.4× slower than one by one).
#if defined(__AVX512F__)
constexpr int kLanes = 8;
#elif defined(__AVX2__)
constexpr int kLanes = 4;
#else
constexpr int kLanes = 2;
#endif
constexpr int kLaneSlots = 16;  // phases in the union of a batch's lists
// kLanes doubles as one GCC vector (v[l] reads and writes lane l).
typedef double LaneV __attribute__((vector_size(8 * kLanes)));
typedef long long LaneMask __attribute__((vector_size(8 * kLanes)));

struct LaneBatch {
  int dim = 3;
  int lanes = 0;                 // cells in the batch
  int ns = 0;                    // slots in use
  int phase[kLaneSlots];         // phase index of each slot (0 the vapour, 1 + grain id)
  int order[kLaneSlots];         // the slots in ascending phase order (filled by lane_sort_slots)
  const double* vel[kLaneSlots]; // each slot's grain velocity (nullptr: the vapour, or no advection)
  LaneV listed[kLaneSlots];  // 1 where the lane's cell lists the slot, else 0
  LaneV mu;                  // the cells' μ
  LaneV v[13][kLaneSlots + 1];  // φ (the vapour's φ_V) at the 13 rows; the last slot discards
  // Each row's cell sums s1 = Σφ and s2 = Σ_{a<b} φ_aφ_b over all its phases (advecting only):
  // the advection's h (model::h_from_sums) of a slot at a row follows from them and its φ.
  LaneV s1[13], s2[13];
  // In: each cell's μ diffusion rate of c; out: dc/dt, its advective part −Σ_grains (h flux)/Δx
  // subtracted grain by grain as the scalar sweep does. And each listed slot's dφ/dt.
  LaneV dc;
  LaneV rate[kLaneSlots];
};

// Fills b->order from b->phase (insertion sort: a handful).
void lane_sort_slots(LaneBatch* b);

// The explicit Euler update of a batch's grains (the fused step, sweep.cpp, lane by lane): the
// new values φ + Δt rate of the listed grains (0 in the other slots), their departure from the
// simplex before the projection, the simplex projection (projection.cpp's Michelot iteration),
// and, in a lane whose new state keeps at most nmax grains, the reductions of the new state
// (the sweep's cell_state: M, and τ/γ_max where it holds ≥ 2 phases).
struct LaneUpdate {
  LaneV nv[kLaneSlots];  // the grains' new values, projected (slots in b->order)
  LaneV viol;            // largest departure from the simplex before the projection
  LaneMask nonfinite;    // a new grain value is not finite
  LaneMask overflow;     // more than nmax positive grains: the caller drops the smallest
  LaneV mob, tau_gamma;  // the new state's M and τ/γ_max (1e300 below 2 phases); not overflow
};
void lane_euler_update(const LaneBatch& b, const ModelParams& m, double dt, int nmax, LaneUpdate* out);

// The rates of every lane (b->order must be set). `advect`: with the advection of the grains
// (b->vel, limiter l); dx the cell size (the advection divides by it, as the scalar sweep).
void lane_interface_rates(LaneBatch* b, const ModelParams& m, double dx, bool advect, Limiter l);

}  // namespace pfs
