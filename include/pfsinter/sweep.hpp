// One pass over the owned cells of a ghosted state, the engine of the right-hand side and of
// the fused explicit step (docs/performance.md).
//
// Per cell the work follows the phases present: the active list (phases non-zero at the cell
// or a face neighbour), the forces in O(na) per face (model.hpp, listed_forces), λ, τ, the
// solid flux and the advection. A cell whose stencil holds the vapour only does nothing (all
// its rates are exactly zero); one grain without vapour only diffuses μ. What neighbours need
// of each other (mask of the non-zero phases, φ_V, μ, M, the sums of h) lives in a ring of
// 2w + 1 planes of derived values (w = the stencil width), filled once per plane, instead of a
// field-sized cache.
//
// Two consumers of the same rates: rhs_sweep writes dU/dt into a vector (every TS type), and
// fused_euler_step writes the explicit Euler update U ← P(U + Δt F) in place, with the validity
// checks and the reductions of the next stable step, in the same pass: the state at the start of
// the step stays in the ghosted vector, so a rejected step is undone from there.
#pragma once
#include <petscvec.h>

#include <cstdint>
#include <vector>

#include "pfsinter/advection.hpp"
#include "pfsinter/grid.hpp"
#include "pfsinter/params.hpp"

namespace pfs {

// What the fused step found in the new state (global after fused_euler_step).
struct StepReductions {
  double max_mob_over_chi = 0;     // max M/χ: the diffusion limit of the next step
  double min_tau_over_gamma = 1e300;  // min τ/γ_max over cells holding ≥ 2 phases: the phase limit
  double max_violation = 0;        // largest departure from the simplex before the projection
  double nonfinite = 0;            // cells with a non-finite new value
};

// The ring of derived per-cell values, sized once per grid and reused (no allocation per step).
class SweepWork {
 public:
  struct Derived {
    double phi_v = 0, mu = 0, mob = 0, hs = 0;
    double s1 = 0, s2 = 0;  // Σφ and Σ_{a<b} φ_aφ_b over all phases: h of any phase from them
  };
  void resize(const Grid& g, const Box& b);
  int words = 1;  // 64-bit mask words per cell
  int planes = 3;
  PetscInt plane_size = 1;
  int outer = 1;  // the plane direction: y in 2D, z in 3D
  std::vector<Derived> ring;
  std::vector<std::uint64_t> mask;
  PetscInt ring_index(PetscInt c) const {
    const PetscInt p = c / plane_size;
    return (p % planes) * plane_size + (c - p * plane_size);
  }
  const Derived& at(PetscInt c) const { return ring[ring_index(c)]; }
  const std::uint64_t* bits(PetscInt c) const { return &mask[static_cast<size_t>(ring_index(c)) * words]; }
};

// A cell's phase values, mask and μ from the ring and the ghosted state (what the passes
// that need them read instead of a cache).
struct RingView {
  const SweepWork& w;
  const PetscScalar* u;
  int dof;
  double value(PetscInt c, int a) const { return a == 0 ? w.at(c).phi_v : u[c * dof + (a - 1)]; }
  const std::uint64_t* bits(PetscInt c) const { return w.bits(c); }
  int words() const { return w.words; }
  double mu(PetscInt c) const { return w.at(c).mu; }
};

// Derived values of every ghosted cell of plane p of the ghosted state u into the ring.
void sweep_fill_plane(const Grid& g, const Box& b, const ModelParams& m, const PetscScalar* u,
                      SweepWork* w, PetscInt p);

// Visits every owned cell (i, j, k, ghosted index c) plane by plane with the ring filled for
// the planes within the stencil width: what every pass that needs neighbours' derived values
// uses instead of a field-sized cache.
template <class Fn>
PetscErrorCode for_each_owned_cell(const Grid& g, const ModelParams& m, const PetscScalar* u,
                                   const Box& b, SweepWork* w, Fn&& fn) {
  PetscFunctionBeginUser;
  w->resize(g, b);
  const int od = w->outer, d1 = g.dim == 3 ? 1 : 2, sw = g.stencil_width;
  const PetscInt gfirst = b.gs[od], glast = b.gs[od] + b.gm[od] - 1;
  PetscInt filled = gfirst - 1, ijk[3];
  for (ijk[od] = b.xs[od]; ijk[od] < b.xs[od] + b.xm[od]; ++ijk[od]) {
    const PetscInt need = ijk[od] + sw < glast ? ijk[od] + sw : glast;
    PetscInt p = ijk[od] - sw > gfirst ? ijk[od] - sw : gfirst;
    if (p <= filled) p = filled + 1;
    for (; p <= need; ++p) sweep_fill_plane(g, b, m, u, w, p);
    filled = need;
    for (ijk[d1] = b.xs[d1]; ijk[d1] < b.xs[d1] + b.xm[d1]; ++ijk[d1])
      for (ijk[0] = b.xs[0]; ijk[0] < b.xs[0] + b.xm[0]; ++ijk[0])
        fn(ijk[0], ijk[1], ijk[2], b.gindex(ijk[0], ijk[1], ijk[2]));
  }
  PetscFunctionReturn(0);
}

// Extra terms of a sweep: the NaN of -test_nan_step at one global cell (i, j, k) of c's rate.
struct SweepExtras {
  bool nan_cell = false;
  PetscInt nan_ijk[3] = {0, 0, 0};
};

// dU/dt of the ghosted state Uloc into the global vector F (all slots and c of every owned
// cell); `adv` the grains' velocities (nullptr or inactive: none); without `diffusion` the μ
// diffusion of c is left out (the implicit part of IMEX).
PetscErrorCode rhs_sweep(const Grid& g, const ModelParams& m, Vec Uloc, Vec F, SweepWork* w,
                         const AdvectionField* adv, bool diffusion, const SweepExtras& x = {});

// One explicit Euler step: U ← P(Uloc + Δt F(Uloc)) on the owned cells, P the simplex
// projection; only the phases of a cell's active list and c are written (the others are zero
// and stay so). Uloc must hold U with its ghosts and is not changed, so U can be restored
// from it (fused_restore). The reductions are global. Collective.
PetscErrorCode fused_euler_step(const Grid& g, const ModelParams& m, Vec Uloc, Vec U, double dt,
                                SweepWork* w, const AdvectionField* adv, const SweepExtras& x,
                                StepReductions* out);

// U ← the owned part of Uloc: undoes a fused step.
PetscErrorCode fused_restore(const Grid& g, Vec Uloc, Vec U);

// The reductions of a state (as fused_euler_step computes them for its result): the stable
// step of the first step and of the general path. Collective.
PetscErrorCode state_reductions(const Grid& g, const ModelParams& m, Vec Uloc, StepReductions* out);

}  // namespace pfs
