// One pass over the owned cells of a ghosted state, the engine of the right-hand side and of
// the fused explicit step (docs/performance.md).
//
// Per cell the work follows the phases present: the active list (the grains with a positive
// value at the cell or a face neighbour, phases.hpp, and the vapour where any holds it), the forces in O(na) per face (model.hpp, listed_forces), λ, τ, the
// solid flux and the advection; interior interface cells go 8 at a time through the vector lanes
// of interface_lanes.hpp (-sweep_lanes), a run of 8 along x as one strip (-sweep_strips). A
// cell whose stencil holds the vapour only does nothing (all its rates are exactly zero); one
// grain without vapour only diffuses μ. What neighbours need
// of each other (φ_V, μ, M, the sums of h) lives in a ring of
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
  double dropped = 0;              // Σ φ dV dropped from cells listing more than N_max grains
  double overflow_cells = 0;       // cells that dropped a grain
};

// The ring of derived per-cell values, sized once per grid and reused (no allocation per step).
class SweepWork {
 public:
  struct Derived {
    double phi_v = 0, mu = 0, mob = 0, hs = 0;
    double s1 = 0, s2 = 0;  // Σφ and Σ_{a<b} φ_aφ_b over the cell's phases (model::Sums)
    int n = 0;              // entries in use (their ids: ids[ring slot * nmax + k])
    // What the sweep's shortcuts compare (cls, below): kVapourOnly (no entry), the id of the
    // one grain a cell stores alone without vapour, or kMixed.
    static constexpr int kVapourOnly = -1, kMixed = -2;
  };
  // Sizes the ring for tiles of `rows` ghosted rows (3D: rows of y; 2D: the whole plane).
  void resize(const Grid& g, const Box& b, PetscInt rows);
  int planes = 3;
  PetscInt plane_stride = 1;  // cells of one ghosted plane of the state (ghosted index step)
  PetscInt plane_size = 1;    // cells of one ring plane: the tile's rows of a plane
  int outer = 1;  // the plane direction: y in 2D, z in 3D
  std::vector<Derived> ring;
  std::vector<int> ids;  // the decoded ids of every ring cell: decoded once per fill, not per read
  // Every ring cell's class (Derived::kVapourOnly, the grain, kMixed; sweep_fill_plane sets
  // it) in an array of its own, so that a row's shortcut test reads contiguous ints.
  std::vector<int> cls;
  int nmax = 1;
  const int* ids_at(PetscInt r) const { return &ids[static_cast<size_t>(r) * nmax]; }
  // Grain `grain`'s value at ghosted cell c (its state uc), 0 where not stored.
  double value(PetscInt c, const PetscScalar* uc, int grain) const {
    const PetscInt r = ring_index(c);
    const int* id = ids_at(r);
    for (int k = 0, n = ring[r].n; k < n; ++k)
      if (id[k] == grain) return uc[k];
    return 0.0;
  }
  // The ring slot of ghosted cell c within the stencil width of the plane being visited and of
  // the tile's rows (for_each_owned_cell sets them): a step or two of planes, no division.
  PetscInt ring_index(PetscInt c) const {
    PetscInt off = c - cur_first;
    int pl = cur_plane;
    while (off < 0) off += plane_stride, --pl;
    while (off >= plane_stride) off -= plane_stride, ++pl;
    return plane_base[pl] + off;
  }
  std::vector<PetscInt> plane_base;  // ring offset of every ghosted plane ((p − gs) mod planes)
  int cur_plane = 0;                  // the plane being visited (from the first ghosted one)
  PetscInt cur_first = 0;             // ghosted index of its first cell in the tile
  PetscInt tile_first = 0;            // offset in a plane of the tile's first ghosted row
  const Derived& at(PetscInt c) const { return ring[ring_index(c)]; }
  // Interface cells the sweeps visited on this rank, those of them computed in vector lanes,
  // and those of the lanes batched as strips along x (-sweep_strips).
  double interface_cells = 0, lane_cells = 0, strip_cells = 0;
};

// A cell's stored phases (phases.hpp), φ_V and μ from the ring and the ghosted state (what the
// passes that need them read instead of a cache).
struct RingView {
  const SweepWork& w;
  const Grid& g;
  const PetscScalar* u;
  const PetscScalar* cell(PetscInt c) const { return u + c * g.dof(); }
  double phi_v(PetscInt c) const { return w.at(c).phi_v; }
  double mu(PetscInt c) const { return w.at(c).mu; }
};

// The grains with a positive value at n ghosted cells (states at cells[q], ring slots rings[q]),
// each once and in ascending id, into grains; returns their number. pos[id] < 0 marks a grain not
// yet listed and is set to 0 for each listed one (the caller sets its place and resets it to −1
// when the cell is done). *vapour becomes true where any of the cells holds vapour. The active
// set of the sweep's scalar list and of MDi's per-cell response (a handful of grains).
inline int positive_grains_of(const SweepWork& w, const PetscScalar* u, int dof, const PetscInt* cells,
                              const PetscInt* rings, int n, int* pos, int* grains, bool* vapour) {
  int ng = 0;
  for (int q = 0; q < n; ++q) {
    const SweepWork::Derived& d = w.ring[rings[q]];
    *vapour = *vapour || d.phi_v > 0;
    const int* id = w.ids_at(rings[q]);
    const PetscScalar* uq = u + cells[q] * dof;
    for (int e = 0; e < d.n; ++e)
      if (uq[e] > 0 && pos[id[e]] < 0) pos[id[e]] = 0, grains[ng++] = id[e];
  }
  for (int x = 1; x < ng; ++x)  // insertion sort
    for (int y = x; y > 0 && grains[y - 1] > grains[y]; --y) {
      const int t = grains[y - 1];
      grains[y - 1] = grains[y], grains[y] = t;
    }
  return ng;
}

// Derived values of one cell from its stored values and c (what the ring holds per cell).
// With `h`, the h of each stored entry as well (nmax values; 0 where the value is not positive).
void derive_cell(const Grid& g, const ModelParams& m, const PetscScalar* uc, SweepWork::Derived* d,
                 double* h = nullptr);

// The same over the entries in use only (their ids read first, as the fill does): derive_cell
// to round-off (the compiler contracts the two loops into FMAs differently), without the loop
// over empty entries.
void derive_stored(const Grid& g, const ModelParams& m, const PetscScalar* uc, SweepWork::Derived* d);

// Derived values of every ghosted cell of plane p of the ghosted state u into the ring.
void sweep_fill_plane(const Grid& g, const Box& b, const ModelParams& m, const PetscScalar* u,
                      SweepWork* w, PetscInt p);

// Ghosted rows per tile: the ring's planes of one tile and the state rows they read stay within
// about 4 MiB of cache (a whole 3D plane of a 144² packing is 3.6 MB of state alone).
PetscInt sweep_tile_rows(const Grid& g, const Box& b);

// Visits every owned row along x, row(j, k, ghosted index of its cell i = b.xs[0]), plane by
// plane with the ring filled for the planes within the stencil width: what every pass that
// needs neighbours' derived values uses instead of a field-sized cache.
template <class RowFn>
PetscErrorCode for_each_owned_row(const Grid& g, const ModelParams& m, const PetscScalar* u,
                                   const Box& b, SweepWork* w, RowFn&& row) {
  PetscFunctionBeginUser;
  const int od = g.dim - 1, d1 = g.dim == 3 ? 1 : 2, sw = g.stencil_width;
  // 3D: tiles of rows along y (each with sw ghost rows either side) swept through all planes.
  const PetscInt rows = g.dim == 3 ? sweep_tile_rows(g, b) : 1;
  w->resize(g, b, rows);
  const PetscInt gfirst = b.gs[od], glast = b.gs[od] + b.gm[od] - 1;
  const PetscInt tile = g.dim == 3 ? rows - 2 * sw : b.xm[d1];
  for (PetscInt j0 = b.xs[d1]; j0 < b.xs[d1] + b.xm[d1]; j0 += tile) {
    const PetscInt j1 = j0 + tile < b.xs[d1] + b.xm[d1] ? j0 + tile : b.xs[d1] + b.xm[d1];
    if (g.dim == 3) {
      const PetscInt r0 = j0 - sw > b.gs[1] ? j0 - sw : b.gs[1];
      const PetscInt r1 = j1 + sw < b.gs[1] + b.gm[1] ? j1 + sw : b.gs[1] + b.gm[1];
      w->tile_first = (r0 - b.gs[1]) * b.gm[0];
      w->plane_size = (r1 - r0) * b.gm[0];
    }
    PetscInt filled = gfirst - 1, ijk[3];
    for (ijk[od] = b.xs[od]; ijk[od] < b.xs[od] + b.xm[od]; ++ijk[od]) {
      const PetscInt need = ijk[od] + sw < glast ? ijk[od] + sw : glast;
      PetscInt p = ijk[od] - sw > gfirst ? ijk[od] - sw : gfirst;
      if (p <= filled) p = filled + 1;
      for (; p <= need; ++p) sweep_fill_plane(g, b, m, u, w, p);
      filled = need;
      w->cur_plane = static_cast<int>(ijk[od] - gfirst);
      w->cur_first = (ijk[od] - gfirst) * w->plane_stride + w->tile_first;
      for (ijk[d1] = j0; ijk[d1] < j1; ++ijk[d1]) row(ijk[1], ijk[2], b.gindex(b.xs[0], ijk[1], ijk[2]));
    }
  }
  PetscFunctionReturn(0);
}

// The same cell by cell: fn(i, j, k, ghosted index c).
template <class Fn>
PetscErrorCode for_each_owned_cell(const Grid& g, const ModelParams& m, const PetscScalar* u,
                                   const Box& b, SweepWork* w, Fn&& fn) {
  return for_each_owned_row(g, m, u, b, w, [&](PetscInt j, PetscInt k, PetscInt c0) {
    for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) fn(i, j, k, c0 + (i - b.xs[0]));
  });
}

// Extra terms of a sweep: the NaN of -test_nan_step at one global cell (i, j, k) of c's rate.
// Without `shortcuts` every vapour and bulk cell takes the general path: the reference the
// unit tests compare the shortcuts with (the same rates, to the bit).
struct SweepExtras {
  bool nan_cell = false;
  PetscInt nan_ijk[3] = {0, 0, 0};
  bool shortcuts = true;
};

// dU/dt of the ghosted state Uloc into the global vector F (every stored value and c of every
// owned cell; the id words' rate is 0; a listed phase the cell does not store gets no rate:
// stepper's pre-step stores the neighbours' grains first); `adv` the grains' velocities (nullptr or inactive: none); without `diffusion` the μ
// diffusion of c is left out (the implicit part of IMEX).
PetscErrorCode rhs_sweep(const Grid& g, const ModelParams& m, Vec Uloc, Vec F, SweepWork* w,
                         const AdvectionField* adv, bool diffusion, const SweepExtras& x = {});

// Where fused_euler_step writes M and μ of every owned cell of the new state (owned order;
// nullptr: nowhere), as derive_stored finds them: the start of the diffusion substeps
// (diffusion_substeps.hpp), from the cells while they are in cache instead of a pass over U.
struct NewStateFields {
  double* mob = nullptr;
  double* mu = nullptr;
};

// One explicit Euler step: U ← P(Uloc + Δt F(Uloc)) on the owned cells, P the simplex
// projection; the cell's new list is its active list's grains with a positive value (at most
// N_max: the smallest beyond are dropped, their amount counted in StepReductions). Uloc must hold U with its ghosts and is not changed, so U can be restored
// from it (fused_restore). The reductions are global. Collective. Without `diffusion` c gets
// only its advective part (-diffusion_substeps: diffusion_substeps.hpp adds the rest).
PetscErrorCode fused_euler_step(const Grid& g, const ModelParams& m, Vec Uloc, Vec U, double dt,
                                SweepWork* w, const AdvectionField* adv, const SweepExtras& x,
                                StepReductions* out, bool diffusion = true,
                                const NewStateFields& fields = {});

// U ← the owned part of Uloc: undoes a fused step.
PetscErrorCode fused_restore(const Grid& g, Vec Uloc, Vec U);

// The reductions of a state (as fused_euler_step computes them for its result): the stable
// step of the first step and of the general path. Collective.
PetscErrorCode state_reductions(const Grid& g, const ModelParams& m, Vec Uloc, StepReductions* out);

}  // namespace pfs
