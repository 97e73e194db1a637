#include "pfsinter/sweep.hpp"

#include <petsclog.h>

#include <algorithm>
#include <climits>
#include <cmath>

#include "pfsinter/diffusion_substeps.hpp"
#include "pfsinter/interface_lanes.hpp"
#include "pfsinter/model.hpp"
#include "pfsinter/phases.hpp"
#include "pfsinter/projection.hpp"
#include "pfsinter/stencil.hpp"

namespace pfs {

void SweepWork::resize(const Grid& g, const Box& b, PetscInt rows) {
  outer = g.dim - 1;
  planes = 2 * g.stencil_width + 1;
  plane_stride = g.dim == 2 ? b.gm[0] : b.gm[0] * b.gm[1];
  plane_size = g.dim == 2 ? b.gm[0] : std::min(rows, b.gm[1]) * b.gm[0];
  tile_first = 0;
  const size_t n = static_cast<size_t>(planes) * static_cast<size_t>(plane_size);
  if (ring.size() < n) ring.assign(n, Derived{});
  if (cls.size() < n) cls.assign(n, Derived::kMixed);
  nmax = g.nmax;
  if (ids.size() < n * nmax) ids.assign(n * nmax, 0);
  plane_base.resize(b.gm[outer]);
  for (PetscInt p = 0; p < b.gm[outer]; ++p) plane_base[p] = (p % planes) * plane_size;
}

PetscInt sweep_tile_rows(const Grid& g, const Box& b) {
  const double budget = 4.0 * 1024 * 1024;
  const double row = static_cast<double>(b.gm[0]) * (2 * g.stencil_width + 1) *
                     (8.0 * g.dof() + sizeof(SweepWork::Derived) + 8.0);
  const PetscInt sw = g.stencil_width;
  PetscInt rows = static_cast<PetscInt>(budget / row);
  return std::max<PetscInt>(rows, 8 + 2 * sw);
}

namespace {
// derive_cell over the first `count` entries: the entries beyond the ones in use are 0 (write_cell)
// and add exactly nothing to any sum, so a fill that has read the cell's ids passes their
// count (a vapour cell then costs no loop at all).
inline void derive_entries(const Grid& g, const ModelParams& m, const PetscScalar* uc, int count,
                           SweepWork::Derived* d, double* h) {
  // The stored values in entry order: their sum (the vapour) and Σφ², then h_S, M from the sums.
  double ss = 0, sq = 0;
  for (int k = 0; k < count; ++k) {
    const double q = uc[k];
    ss += q;
    sq += q * q;
  }
  double pv = 1.0 - ss;
  if (pv < 1e-14 && pv > -1e-14) pv = 0.0;  // vapour_fraction's snap
  const double s1 = pv + ss;
  model::Sums sm;
  sm.s1 = s1;
  sm.s2 = 0.5 * (s1 * s1 - (sq + pv * pv));
  double hs = 0, sg = 0, sgq = 0;
  for (int k = 0; k < count; ++k) {
    const double v = uc[k];
    if (!(v > 0)) {  // a zero phase adds exactly nothing
      if (h) h[k] = 0.0;
      continue;
    }
    const double hk = model::h_from_sums(sm, v);
    if (h) h[k] = hk;
    hs += hk;
    sg += v;
    sgq += v * v;
  }
  d->phi_v = pv;
  d->s1 = sm.s1;
  d->s2 = sm.s2;
  d->hs = hs;
  d->mu = model::mu_from_c(m, uc[g.conc()], hs);
  d->mob = model::mobility_from_sums(m, pv, sg, sgq, hs);
}
}  // namespace

void derive_cell(const Grid& g, const ModelParams& m, const PetscScalar* uc, SweepWork::Derived* d,
                 double* h) {
  derive_entries(g, m, uc, g.nmax, d, h);
}

void derive_stored(const Grid& g, const ModelParams& m, const PetscScalar* uc, SweepWork::Derived* d) {
  int ids[kMaxPhases];
  d->n = read_ids(g, uc, ids);
  derive_entries(g, m, uc, d->n, d, nullptr);
}

namespace {
inline void fill_one(const Grid& g, const ModelParams& m, const PetscScalar* uc, SweepWork::Derived* d, int* id,
                     int* cls) {
  d->n = read_ids(g, uc, id);
  derive_entries(g, m, uc, d->n, d, nullptr);
  *cls = d->n == 0 ? SweepWork::Derived::kVapourOnly
                   : (d->n == 1 && d->phi_v == 0 ? id[0] : SweepWork::Derived::kMixed);
}
}  // namespace

void sweep_fill_plane(const Grid& g, const Box& b, const ModelParams& m, const PetscScalar* u,
                      SweepWork* w, PetscInt p) {
  const int dof = g.dof();
  const PetscInt ps = w->plane_size, first = (p - b.gs[w->outer]) * w->plane_stride + w->tile_first;
  const PetscInt base = w->plane_base[p - b.gs[w->outer]];
  for (PetscInt off = 0; off < ps; ++off)
    fill_one(g, m, u + (first + off) * dof, &w->ring[base + off], &w->ids[static_cast<size_t>(base + off) * w->nmax],
             &w->cls[base + off]);
}

namespace {

// What the sweep hands its consumer for one owned cell.
enum class CellKind { Vapour, Bulk, Interface };
struct CellRates {
  CellKind kind = CellKind::Vapour;
  int na = 0;
  const int* list = nullptr;    // active phases, ascending (vapour first when present)
  const double* vals = nullptr; // their values at the cell
  const double* rate = nullptr; // dφ/dt of each listed phase (the vapour's entry unused)
  double dc = 0;                // dc/dt
  double flops = 0;
};

// The sweep: planes of derived values filled ahead, every owned cell's rates handed to emit.
// Every owned cell's rates go to emit(o, c, CellRates); a full batch of interface cells in lanes
// goes to emit_batch(batch, o[], c[], emit_lane), which may hand lane l to emit by emit_lane(l).
// Without `emit_vapour` the consumer leaves a vapour cell as it is, and the row's vapour
// shortcut cells are not handed over (the others still are).
template <class Emit, class EmitBatch>
PetscErrorCode sweep(const Grid& g, const ModelParams& m, const PetscScalar* u, SweepWork* w,
                     const AdvectionField* adv, bool diffusion, const SweepExtras& x, bool emit_vapour,
                     Emit&& emit, EmitBatch&& emit_batch) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const Stencil st(g, b);
  const int dof = g.dof(), od = g.dim - 1;
  const bool advect = adv && adv->active;
  const double inv_dx = 1.0 / g.dx, inv_dx2 = inv_dx * inv_dx;
  // The active list holds at most the vapour and the grains stored in 7 cells.
  const int n = 1 + 7 * g.nmax;
  std::vector<int> list(n);
  // The forces and rates of the listed phases.
  std::vector<double> grad(n), force(n), chem(n), rate(n), a_s(n),
      scratch(4 * static_cast<size_t>(n)), sup(n), adv_rate(n);
  std::vector<int> iscratch(2 * static_cast<size_t>(n));
  // The listed phases' φ (and, advecting, h) at 13 cells (the cell, ±1, ±2 along each axis);
  // each listed grain's place in the list (−1: not listed, set per cell and reset after it) and
  // the cell's grains.
  std::vector<double> tab_v(13 * static_cast<size_t>(n)), tab_h(advect ? tab_v.size() : 0);
  // The advection of one cell: the listed phases' velocities, face reconstructions and sums.
  ListedFaces adv_faces;
  if (advect) adv_faces.resize(n);
  std::vector<const double*> adv_vel(n);
  std::vector<double> adv_sv(n), adv_sh(n);
  std::vector<int> pos_of(static_cast<size_t>(g.n_grains), -1), grains_of(7 * static_cast<size_t>(g.nmax));
  double flops = 0;
  // Interface cells in batches of kLanes (interface_lanes.hpp): each cell's rows are gathered
  // into its lane at its visit, the batch's rates computed and handed over when it is full.
  const bool lanes_on = m.sweep_lanes && !m.solid_surface && !m.chem_by_presence;
  LaneBatch lb;
  lb.dim = g.dim;
  PetscInt lane_o[kLanes], lane_c[kLanes];  // each lane's owned and ghosted index
  // phase → batch slot; kLaneSlots (the discard slot) for the phases not in the batch
  std::vector<int> slot_of(static_cast<size_t>(g.n_grains) + 1, kLaneSlots);
  int lane_list[kLaneSlots];
  double lane_vals[kLaneSlots], lane_rate[kLaneSlots];
  auto flush = [&]() {
    if (lb.lanes == 0) return;
    lane_sort_slots(&lb);
    for (int s = 0; s < lb.ns; ++s)
      lb.vel[s] = advect && lb.phase[s] != model::kVapour ? adv->v(lb.phase[s] - 1) : nullptr;
    lane_interface_rates(&lb, m, g.dx, advect, advect ? adv->limiter : Limiter::Upwind);
    // Lane l as one cell's CellRates: its listed phases in order.
    auto emit_lane = [&](int l) {
      CellRates cr;
      cr.kind = CellKind::Interface;
      int na = 0;
      for (int si = 0; si < lb.ns; ++si) {
        const int s = lb.order[si];
        if (!(lb.listed[s][l] > 0)) continue;
        lane_list[na] = lb.phase[s], lane_vals[na] = lb.v[0][s][l], lane_rate[na++] = lb.rate[s][l];
      }
      cr.na = na;
      cr.list = lane_list;
      cr.vals = lane_vals;
      cr.rate = lane_rate;
      cr.dc = lb.dc[l];
      emit(lane_o[l], lane_c[l], cr);
    };
    emit_batch(static_cast<const LaneBatch&>(lb), lane_o, lane_c, emit_lane);
    for (int s = 0; s < lb.ns; ++s) slot_of[lb.phase[s]] = kLaneSlots;
    lb.ns = 0;
    lb.lanes = 0;
  };
  // A cell whose 13 rows all lie in the domain, not the one -test_nan_step poisons.
  auto batchable = [&](PetscInt i, PetscInt j, PetscInt k) {
    const PetscInt ijk[3] = {i, j, k};
    for (int d = 0; d < g.dim; ++d)
      if (ijk[d] < 2 || ijk[d] > g.N[d] - 3) return false;
    return !(x.nan_cell && i == x.nan_ijk[0] && j == x.nan_ijk[1] && k == x.nan_ijk[2]);
  };
  // The solid's μ diffusion Σ_faces M_f (μ_n − μ_c)/Δx² of the cell d0 from its face
  // neighbours' ring slots rn.
  auto diffusion_rate = [&](const SweepWork::Derived& d0, const PetscInt* rn, int count) {
    double dc = 0;
    for (int q = 0; q < count; ++q) {
      const SweepWork::Derived& dn = w->ring[rn[q]];
      dc += diffusion_face_flux(d0.mob, d0.mu, dn.mob, dn.mu);
    }
    flops += 4.0 * count + 1;
    return dc * inv_dx2;
  };
  // Marks cell c's phases in lane l (creating the slots the batch lacks) and gathers the 7 rows
  // of the cell and its face neighbours in the same walk; false where the slots overflow (the
  // lane's marks, its gathered values and the new slots are then undone). *na: phases marked.
  // Row t of face q: 0 for the cell, then −1 and +1 along each axis (t = 1 + 4d, 3 + 4d).
  // A phase stored at a row before the row that creates its slot is not positive there: its
  // value is the new slot's 0, as the lanes take a zero entry (they compute only the listed).
  double pv_rows[7];
  static constexpr int row_of[7] = {0, 1, 3, 5, 7, 9, 11};
  // Zeroes lane l at the gathered rows of the first `ncells` cells (a cell that did not enter
  // the batch), so that the lane's next cell finds 0 where it stores nothing.
  auto unwrite = [&](int l, const PetscInt* ring_of, int ncells) {
    for (int q = 0; q < ncells; ++q) {
      const SweepWork::Derived& d = w->ring[ring_of[q]];
      const int* id = w->ids_at(ring_of[q]);
      const int t = row_of[q];
      for (int e = 0; e < d.n; ++e) {
        const int s = slot_of[1 + id[e]];
        lb.v[t][s][l] = 0.0;
      }
    }
  };
  // The batch's slot of a phase, made (0 at every row, listed nowhere) where it has none;
  // kLaneSlots where the slots are full.
  auto slot = [&](int phase) {
    int s = slot_of[phase];
    if (s == kLaneSlots && lb.ns < kLaneSlots) {
      s = slot_of[phase] = lb.ns++;
      lb.phase[s] = phase;
      lb.listed[s] = LaneV{};
      for (int t = 0; t < 13; ++t) lb.v[t][s] = LaneV{};
    }
    return s;
  };
  auto mark_gather = [&](int l, const PetscInt* ring_of, const PetscInt* cell_of, int ncells, int* na) {
    const int ns0 = lb.ns;
    // The slots the cell lists, as bits (in a register: no store-to-load chain through
    // lb.listed per entry); written to lb.listed once the walk succeeds.
    unsigned listed = 0;
    int q = 0;
    bool ok = true;
    for (; q < ncells && ok; ++q) {
      const SweepWork::Derived& d = w->ring[ring_of[q]];
      const int* id = w->ids_at(ring_of[q]);
      const PetscScalar* uq = u + cell_of[q] * dof;
      const int t = row_of[q];
      pv_rows[q] = d.phi_v;
      lb.s1[t][l] = d.s1, lb.s2[t][l] = d.s2;
      if (d.phi_v > 0) {
        const int s = slot(model::kVapour);
        ok = s < kLaneSlots;
        if (ok) listed |= 1u << s;
      }
      for (int e = 0; e < d.n && ok; ++e) {
        const double val = uq[e];
        int s = slot_of[1 + id[e]];
        if (val > 0) {
          s = slot(1 + id[e]);
          ok = s < kLaneSlots;
          if (!ok) break;
          listed |= 1u << s;
        }
        lb.v[t][s][l] = val;
      }
    }
    if (!ok) {
      for (int s = ns0; s < lb.ns; ++s) slot_of[lb.phase[s]] = kLaneSlots;
      lb.ns = ns0;
      unwrite(l, ring_of, q);
      *na = 0;
      return false;
    }
    for (unsigned bits = listed; bits; bits &= bits - 1) lb.listed[__builtin_ctz(bits)][l] = 1.0;
    *na = __builtin_popcount(listed);
    return true;
  };
  // Cell c into the batch: its phases marked, its rows gathered; false (nothing changed) where
  // it lists fewer than 2 phases or the slots overflow an empty batch.
  auto batch_cell = [&](PetscInt i, PetscInt j, PetscInt k, PetscInt c, PetscInt r0, const PetscInt* rn,
                        const FaceNeighbours& f, PetscInt in_plane) {
    const PetscInt cell_of[7] = {c, f.idx[0], f.idx[1], f.idx[2], f.idx[3], f.idx[4], f.idx[5]};
    const PetscInt ring_of[7] = {r0, rn[0], rn[1], rn[2], rn[3], rn[4], rn[5]};
    int l = lb.lanes, na = 0;
    if (!mark_gather(l, ring_of, cell_of, f.count + 1, &na)) {
      if (lb.lanes == 0) return false;
      flush();
      l = 0;
      if (!mark_gather(l, ring_of, cell_of, f.count + 1, &na)) return false;
    }
    if (na < 2) {  // not an interface cell: unmark and unwrite (its new slots stay, empty)
      for (int s = 0; s < lb.ns; ++s) lb.listed[s][l] = 0.0;
      unwrite(l, ring_of, f.count + 1);
      return false;
    }
    ++w->interface_cells, ++w->lane_cells;
    lb.lanes = l + 1;
    lane_o[l] = b.oindex(i, j, k), lane_c[l] = c;
    const SweepWork::Derived& d0 = w->ring[r0];
    lb.mu[l] = d0.mu;
    lb.dc[l] = diffusion ? diffusion_rate(d0, rn, f.count) : 0.0;
    // The vapour's 7 rows, now that its slot is known, then (advecting) the rows ±2 along each
    // axis: t = 2 + 4d, 4 + 4d. Every stored grain of the batch goes to its slot (the others to
    // the discard slot); lane_interface_rates zeroes the slots this cell does not list.
    const int svs = slot_of[model::kVapour];
    const int sv = svs < kLaneSlots && lb.listed[svs][l] > 0 ? svs : kLaneSlots;
    for (int q = 0; q <= f.count; ++q) lb.v[row_of[q]][sv][l] = pv_rows[q];
    auto gather = [&](int t, PetscInt r, PetscInt cc) {
      const SweepWork::Derived& dd = w->ring[r];
      lb.v[t][sv][l] = dd.phi_v;
      lb.s1[t][l] = dd.s1, lb.s2[t][l] = dd.s2;
      const int* id = w->ids_at(r);
      const PetscScalar* uq = u + cc * dof;
      for (int e = 0; e < dd.n; ++e) lb.v[t][slot_of[1 + id[e]]][l] = uq[e];
    };
    if (advect)
      for (int d = 0; d < g.dim; ++d) {
        const PetscInt e = st.stride(d);
        const bool plane = d == od;
        auto ring = [&](int off) { return plane ? w->plane_base[w->cur_plane + off] + in_plane : r0 + off * e; };
        gather(2 + 4 * d, ring(-2), c - 2 * e), gather(4 + 4 * d, ring(2), c + 2 * e);
      }
    const int grains = na - (sv < kLaneSlots ? 1 : 0);
    flops += na * (18.0 * f.count + 45.0) + 10.0 + (advect ? 60.0 * grains : 0.0);
    if (lb.lanes == kLanes) flush();
    return true;
  };
  // The shortcut kind of every inner cell of the row being visited (visit_row, below): 0 visit,
  // 1 vapour, 2 bulk.
  std::vector<signed char> row_kind(static_cast<size_t>(b.xm[0]));
  // kLanes consecutive cells along x as one batch (a strip): the x rows of all lanes are one
  // gather of the kLanes + 4 cells c − 2 … c + kLanes + 1 into per-slot strips, read back as
  // shifted vectors, and every lane's list follows from the gathered values (a phase is listed
  // where it is positive at one of the 7 cells, the vapour where φ_V is), with no per-entry
  // marking. The lanes then hold what batch_cell gathers for the same cells (the kernel zeroes
  // the slots a lane does not list). Cell c is inner, its own shortcuts failed; false (nothing
  // changed but a flush) where the strip leaves the owned row or the domain's inner cells,
  // holds the poisoned cell, has a shortcut cell, overflows the slots or a lane lists fewer
  // than 2 phases. The caller skips the strip's next kLanes − 1 cells.
  constexpr int kStrip = kLanes + 4;
  double xs_v[kLaneSlots + 1][kStrip], xs_s1[kStrip], xs_s2[kStrip];
  auto strip_batch = [&](PetscInt i, PetscInt j, PetscInt k, PetscInt c, PetscInt r0, const PetscInt* rn, PetscInt in_plane) {
    if (i + kLanes - 1 > g.N[0] - 3 || i + kLanes > b.xs[0] + b.xm[0]) return false;
    if (x.nan_cell && x.nan_ijk[1] == j && x.nan_ijk[2] == k && x.nan_ijk[0] >= i && x.nan_ijk[0] < i + kLanes)
      return false;
    const int nf = 2 * g.dim;
    for (int l = 1; l < kLanes; ++l)  // no shortcut cell (the row's test: the strip is inner)
      if (row_kind[i - b.xs[0] + l] != 0) return false;
    flush();
    // flush leaves the empty slots a cell that listed fewer than 2 phases made (no lane uses
    // them); the strip starts from none, so that every slot is zeroed where it is made.
    for (int sl = 0; sl < lb.ns; ++sl) slot_of[lb.phase[sl]] = kLaneSlots;
    lb.ns = 0;
    // The ring slot of row t's cell for lane 0 (row 0 and the x rows: see the strips), the y
    // and z rows as the visit's rn: the same plane's ±stride or the next planes' same spot.
    auto ring_row = [&](int d, int off) {
      return d == od ? w->plane_base[w->cur_plane + off] + in_plane : r0 + off * st.stride(d);
    };
    // Every slot is 0 at every strip position until written: a phase met at a cell before the
    // one that makes its slot is not positive there (batch_cell's rule).
    __builtin_memset(xs_v, 0, sizeof xs_v);
    auto undo = [&]() {
      for (int sl = 0; sl < lb.ns; ++sl) slot_of[lb.phase[sl]] = kLaneSlots;
      lb.ns = 0;
      return false;
    };
    // One walk over each cell: the phases positive at some lane's 7 cells get slots (`make`:
    // the x strip's c − 1 … c + kLanes, the other axes' ±1 rows), then the ±2 cells (advecting)
    // put their entries in the slots there are. φ_V goes to xs_pv / pv_yz until the vapour's
    // slot is known. mark_gather's loop is the same walk with the listed bits: one shared walk
    // made the fields 2–4 % slower in each form tried (docs/performance.md), so both stay.
    bool ok = true;
    auto walk = [&](PetscInt r, PetscInt cc, bool make, double* to, int stride_to) {
      const SweepWork::Derived& d = w->ring[r];
      if (make && d.phi_v > 0) ok = ok && slot(model::kVapour) < kLaneSlots;
      const int* id = w->ids_at(r);
      const PetscScalar* uq = u + cc * dof;
      for (int e = 0; e < d.n && ok; ++e) {
        const double val = uq[e];
        int sl = slot_of[1 + id[e]];
        if (make && val > 0) {
          sl = slot(1 + id[e]);
          ok = sl < kLaneSlots;
          if (!ok) break;
        }
        to[sl * stride_to] = val;
      }
    };
    double xs_pv[kStrip];
    LaneV pv_yz[13];
    auto x_cell = [&](int p, bool make) {
      const SweepWork::Derived& d = w->ring[r0 + p];
      xs_pv[p + 2] = d.phi_v, xs_s1[p + 2] = d.s1, xs_s2[p + 2] = d.s2;
      walk(r0 + p, c + p, make, &xs_v[0][p + 2], kStrip);
    };
    // The other axes' row t (offset off along d), lane by lane.
    auto yz_row = [&](int d, int o, bool make) {
      const int off = o == 0 ? -1 : o == 1 ? -2 : o == 2 ? 1 : 2;
      const int t = 1 + 4 * d + o;
      const PetscInt rr = ring_row(d, off), cc = c + off * st.stride(d);
      for (int l = 0; l < kLanes && ok; ++l) {
        const SweepWork::Derived& dd = w->ring[rr + l];
        pv_yz[t][l] = dd.phi_v;
        lb.s1[t][l] = dd.s1, lb.s2[t][l] = dd.s2;
        walk(rr + l, cc + l, make, reinterpret_cast<double*>(&lb.v[t][0]) + l, kLanes);
      }
    };
    static_assert(sizeof(LaneV) == kLanes * sizeof(double), "lanes of doubles");
    for (int p = -1; p <= kLanes && ok; ++p) x_cell(p, true);
    for (int d = 1; d < g.dim && ok; ++d)
      for (const int o : {0, 2}) yz_row(d, o, true);
    if (!ok) return undo();
    if (advect) {
      x_cell(-2, false), x_cell(kLanes + 1, false);
      for (int d = 1; d < g.dim; ++d)
        for (const int o : {1, 3}) yz_row(d, o, false);
    }
    const int svs = slot_of[model::kVapour];
    const int sv = svs < kLaneSlots ? svs : kLaneSlots;
    auto load = [](const double* a) {
      LaneV v;
      __builtin_memcpy(&v, a, sizeof v);
      return v;
    };
    // Rows 0, x − 1, x + 1 (and x − 2, x + 2 advecting: rows 2, 4) from the strips.
    const int xr[5] = {0, 1, 3, 2, 4}, xo[5] = {0, -1, 1, -2, 2};
    for (int q = 0; q < (advect ? 5 : 3); ++q) {
      const int t = xr[q], o = xo[q] + 2;
      for (int sl = 0; sl < lb.ns; ++sl) lb.v[t][sl] = load(&xs_v[sl][o]);
      if (sv < kLaneSlots) lb.v[t][sv] = load(&xs_pv[o]);
      lb.s1[t] = load(&xs_s1[o]), lb.s2[t] = load(&xs_s2[o]);
    }
    if (sv < kLaneSlots)
      for (int d = 1; d < g.dim; ++d)
        for (int o = 0; o < 4; ++o)
          if (advect || o == 0 || o == 2) lb.v[1 + 4 * d + o][sv] = pv_yz[1 + 4 * d + o];
    // Each lane's list: positive at one of its 7 cells.
    const int rows7[7] = {0, 1, 3, 5, 7, 9, 11};
    LaneV na = LaneV{};
    for (int sl = 0; sl < lb.ns; ++sl) {
      LaneMask pos = lb.v[0][sl] > 0;
      for (int q = 1; q <= nf; ++q) pos |= lb.v[rows7[q]][sl] > 0;
      lb.listed[sl] = pos ? LaneV{} + 1.0 : LaneV{};
      na += lb.listed[sl];
    }
    for (int l = 0; l < kLanes; ++l)
      if (na[l] < 2) {
        for (int sl = 0; sl < lb.ns; ++sl) lb.listed[sl] = LaneV{};
        return undo();
      }
    const bool vap_slot = sv < kLaneSlots;
    for (int l = 0; l < kLanes; ++l) {
      lane_o[l] = b.oindex(i + l, j, k), lane_c[l] = c + l;
      const SweepWork::Derived& d0 = w->ring[r0 + l];
      lb.mu[l] = d0.mu;
      if (diffusion) {
        PetscInt rl[6];
        for (int q = 0; q < nf; ++q) rl[q] = rn[q] + l;
        lb.dc[l] = diffusion_rate(d0, rl, nf);
      } else {
        lb.dc[l] = 0.0;
      }
      const int nl = static_cast<int>(na[l]);
      const int grains = nl - (vap_slot && lb.listed[sv][l] > 0 ? 1 : 0);
      flops += nl * (18.0 * nf + 45.0) + 10.0 + (advect ? 60.0 * grains : 0.0);
    }
    w->interface_cells += kLanes, w->lane_cells += kLanes, w->strip_cells += kLanes;
    lb.lanes = kLanes;
    flush();
    return true;
  };
  int strip_skip = 0;  // cells of the last strip still to be visited (done)
  // The cell's work as a named lambda outside PetscCall: profiles then resolve its lines.
  auto visit = [&](PetscInt i, PetscInt j, PetscInt k, PetscInt c) {
        if (strip_skip > 0) {  // emitted with the strip that began before it
          --strip_skip;
          return;
        }
        const PetscInt r0 = w->ring_index(c);
        // Face neighbours' ring slots: the same plane's ±stride, or the next plane's same spot.
        // A cell off the domain's faces has all 2·dim at fixed offsets, in faces()' order.
        FaceNeighbours f;
        PetscInt rn[6] = {0, 0, 0, 0, 0, 0};
        const PetscInt in_plane = r0 - w->plane_base[w->cur_plane];
        const bool inner = i > 0 && i < g.N[0] - 1 && j > 0 && j < g.N[1] - 1 &&
                           (g.dim == 2 || (k > 0 && k < g.N[2] - 1));
        if (inner) {
          f.count = 2 * g.dim;
          for (int d = 0; d < g.dim; ++d) {
            const PetscInt e = st.stride(d);
            f.idx[2 * d] = c - e, f.idx[2 * d + 1] = c + e, f.dir[2 * d] = f.dir[2 * d + 1] = d;
            rn[2 * d] = d == od ? w->plane_base[w->cur_plane - 1] + in_plane : r0 - e;
            rn[2 * d + 1] = d == od ? w->plane_base[w->cur_plane + 1] + in_plane : r0 + e;
          }
        } else {
          f = st.faces(i, j, k);
          for (int q = 0; q < f.count; ++q) {
            const PetscInt delta = f.idx[q] - c;
            if (f.dir[q] == od)
              rn[q] = w->plane_base[w->cur_plane + (delta > 0 ? 1 : -1)] + in_plane;
            else
              rn[q] = r0 + delta;
          }
        }
        // The hand-over of a cell's rates (with -test_nan_step's NaN).
        auto hand_over = [&](CellRates& cr) {
          if (x.nan_cell && i == x.nan_ijk[0] && j == x.nan_ijk[1] && k == x.nan_ijk[2]) {
            cr.dc = NAN;
            if (cr.kind == CellKind::Vapour) cr.kind = CellKind::Bulk;
          }
          emit(b.oindex(i, j, k), c, cr);
        };
        // visit_row hands the shortcut cells (vapour only, one grain alone) over itself.
        // An interior cell goes to the batch (interface_lanes.hpp) with no list of its own: its
        // phases (the vapour where any of the 7 cells holds it, the grains with a positive value
        // there) are marked in its lane of the batch's slots. Back to the list below where it
        // lists fewer than 2 (the scalar path's vapour and bulk kinds), or where the batch's
        // slots overflow even when empty.
        if (lanes_on && batchable(i, j, k)) {
          if (m.sweep_strips && inner && strip_batch(i, j, k, c, r0, rn, in_plane)) {
            strip_skip = kLanes - 1;
            return;
          }
          if (batch_cell(i, j, k, c, r0, rn, f, in_plane)) return;
        }
        // The active list: the vapour where any of the 7 cells holds it, then the union of the
        // grains with a positive value there (ascending phase index 1 + id); pos_of[id] is a
        // listed grain's place in the list until the cell is done.
        int na = 0;
        const PetscInt cell_of[7] = {c, f.idx[0], f.idx[1], f.idx[2], f.idx[3], f.idx[4], f.idx[5]};
        const PetscInt ring_of[7] = {r0, rn[0], rn[1], rn[2], rn[3], rn[4], rn[5]};
        bool vapour = false;
        const int ng = positive_grains_of(*w, u, dof, cell_of, ring_of, f.count + 1, pos_of.data(), grains_of.data(), &vapour);
        if (vapour) list[na++] = model::kVapour;
        for (int x = 0; x < ng; ++x) pos_of[grains_of[x]] = na, list[na++] = 1 + grains_of[x];
        // Unlists the grains when the cell is done (every return path below passes here).
        struct Unlist {
          std::vector<int>& pos;
          const int* grains;
          const int& n;
          ~Unlist() {
            for (int x = 0; x < n; ++x) pos[grains[x]] = -1;
          }
        } unlist{pos_of, grains_of.data(), ng};
        CellRates cr;
        cr.na = na;
        cr.list = list.data();
        cr.vals = tab_v.data();
        cr.rate = rate.data();
        const SweepWork::Derived& d0 = w->ring[r0];
        if (na == 0 || (na == 1 && model::is_vapour(list[0]))) {
          // Vapour only: M = 0 and h = 0 throughout the stencil, every rate is exactly zero.
          cr.kind = CellKind::Vapour;
        } else {
          double dc = diffusion ? diffusion_rate(d0, rn, f.count) : 0.0;
          if (na == 1) {
            // One grain, no vapour: its φ is 1 throughout, no φ rate and no net advection
            // (the same velocity on both faces of a constant field); only μ diffuses.
            cr.kind = CellKind::Bulk;
          } else {
            cr.kind = CellKind::Interface;
            ++w->interface_cells;
            // Row t of the table: the listed phases at the cell (t = 0) and at the cells ±1, ±2
            // along each axis (t = 1 + 4d + {0, 1, 2, 3} for −1, −2, +1, +2), each gathered
            // once: φ in tab_v (the vapour's too), h in tab_h for the advection. The cell and
            // its face neighbours feed the forces, all 13 the upwind reconstructions. Ring
            // slots: along the plane direction the same spot of the planes ±1, ±2 (filled for
            // the stencil width), else offsets within the plane.
            const PetscInt ijk[3] = {i, j, k};
            PetscInt ring_at[13], cell_at[13];
            ring_at[0] = r0, cell_at[0] = c;
            for (int d = 0; d < g.dim; ++d) {
              const int offs[4] = {-1, -2, 1, 2};
              for (int o = 0; o < 4; ++o) {
                const PetscInt at = ijk[d] + offs[o];
                if (at < 0 || at >= g.N[d]) continue;
                ring_at[1 + 4 * d + o] = d == od ? w->plane_base[w->cur_plane + offs[o]] + in_plane
                                                 : r0 + offs[o] * st.stride(d);
                cell_at[1 + 4 * d + o] = c + offs[o] * st.stride(d);
              }
            }
            auto row = [&](int t) {
              double* qv = &tab_v[static_cast<size_t>(t) * n];
              const PetscInt r = ring_at[t];
              const SweepWork::Derived& dd = w->ring[r];
              for (int a = 0; a < na; ++a) qv[a] = 0.0;
              if (vapour) qv[0] = dd.phi_v;
              const int* id = w->ids_at(r);
              const PetscScalar* uq = u + cell_at[t] * dof;
              if (!advect) {
                for (int e = 0; e < dd.n; ++e) {
                  const int a = pos_of[id[e]];
                  if (a >= 0) qv[a] = uq[e];
                }
                return;
              }
              double* qh = &tab_h[static_cast<size_t>(t) * n];
              for (int a = 0; a < na; ++a) qh[a] = 0.0;
              // h from the row cell's sums, 0 where φ is not positive (derive_cell's rule).
              model::Sums sm;
              sm.s1 = dd.s1, sm.s2 = dd.s2;
              for (int e = 0; e < dd.n; ++e) {
                const int a = pos_of[id[e]];
                if (a < 0) continue;
                qv[a] = uq[e];
                qh[a] = uq[e] > 0 ? model::h_from_sums(sm, uq[e]) : 0.0;
              }
            };
            row(0);
            const double* pn[6];
            for (int q = 0; q < f.count; ++q) {
              const int t = 1 + 4 * f.dir[q] + (f.idx[q] > c ? 2 : 0);
              row(t);
              pn[q] = &tab_v[static_cast<size_t>(t) * n];
            }
            model::listed_forces(tab_v.data(), pn, f.count, list.data(), na, d0.mu, inv_dx, m,
                                 grad.data(), force.data(), chem.data());
            model::listed_support(tab_v.data(), pn, f.count, na, sup.data());
            model::listed_rates_supported(tab_v.data(), sup.data(), list.data(), na, force.data(),
                                          chem.data(), m, rate.data(), scratch.data(),
                                          iscratch.data());
            const double inv_te = 1.0 / (model::tau_listed(tab_v.data(), list.data(), na, m) * m.eps);
            for (int a = 0; a < na; ++a) rate[a] *= inv_te;
            flops += na * (18.0 * f.count + 45.0) + 10.0;
            if (advect) {
              // Grains' advection outside λ (model::advective_rates_supported): the rows ±2.
              for (int d = 0; d < g.dim; ++d)
                for (int o = 1; o < 4; o += 2) {
                  const PetscInt at = ijk[d] + (o == 1 ? -2 : 2);
                  if (at >= 0 && at < g.N[d]) row(1 + 4 * d + o);
                }
              // Every face reconstruction of every listed grain (its φ and its h at 2·dim
              // faces) in one branch-free pass, summed per grain.
              int grains = 0;
              for (int a = 0; a < na; ++a) {
                adv_vel[a] = model::is_vapour(list[a]) ? nullptr : adv->v(list[a] - 1);
                grains += adv_vel[a] != nullptr;
              }
              listed_advection(g, ijk, tab_v.data(), tab_h.data(), n, na, adv_vel.data(), adv->limiter,
                               &adv_faces, adv_sv.data(), adv_sh.data());
              for (int a = 0; a < na; ++a) {
                if (!adv_vel[a]) continue;
                a_s[a] = adv_sv[a] / g.dx;
                dc -= adv_sh[a] / g.dx;
              }
              model::advective_rates_supported(sup.data(), list.data(), na, a_s.data(), m,
                                               adv_rate.data(), iscratch.data());
              for (int a = 0; a < na; ++a)
                if (!model::is_vapour(list[a])) rate[a] += adv_rate[a];
              flops += 60.0 * grains;
            }
          }
          cr.dc = dc;
        }
        hand_over(cr);
  };
  // A row at once: the shortcut test of its cells on the ring's classes (contiguous ints, one
  // branch-free loop): no cell of the stencil stores a grain (vapour only), or all store the
  // same one grain alone (bulk: φ = 1 throughout, only μ diffuses). Its vapour and bulk cells
  // are handed over without a visit, the other cells visited. Most cells of a packing's box
  // are shortcut cells (the fresh 212's: 60 % vapour, 1 % bulk). A face off the domain is
  // the cell itself: it compares equal and its diffusion flux is exactly 0, so the sum is the
  // one over the faces there are, to the bit.
  auto visit_row = [&](PetscInt j, PetscInt k, PetscInt c_first) {
    const PetscInt i0 = b.xs[0], n0 = b.xm[0];
    if (!x.shortcuts) {
      std::fill(row_kind.begin(), row_kind.end(), 0);  // the strips' test reads it
      for (PetscInt a = 0; a < n0; ++a) visit(i0 + a, j, k, c_first + a);
      return;
    }
    // The ring slots of the row's first cell and of its face neighbours along y and z (the
    // visit's rn); along x the next slots, but the cell itself at the domain's first and last.
    const PetscInt r0 = w->ring_index(c_first), in_plane = r0 - w->plane_base[w->cur_plane];
    const PetscInt jk[3] = {0, j, k};
    PetscInt rn[6] = {r0 - 1, r0 + 1, r0, r0, r0, r0};
    for (int d = 1; d < g.dim; ++d) {
      const PetscInt e = st.stride(d);
      if (jk[d] > 0) rn[2 * d] = d == od ? w->plane_base[w->cur_plane - 1] + in_plane : r0 - e;
      if (jk[d] < g.N[d] - 1) rn[2 * d + 1] = d == od ? w->plane_base[w->cur_plane + 1] + in_plane : r0 + e;
    }
    const PetscInt ia = std::max<PetscInt>(i0, 1) - i0, ib = std::min<PetscInt>(i0 + n0, g.N[0] - 1) - i0;
    auto slots_of = [&](PetscInt a, PetscInt* rl) {  // cell a's 6 face slots
      for (int q = 0; q < 6; ++q) rl[q] = rn[q] + a;
      if (a < ia) rl[0] = r0 + a;
      if (a >= ib) rl[1] = r0 + a;
    };
    const int* cl = w->cls.data();
    auto kind = [&](int c0, bool same) {
      return static_cast<signed char>(same ? (c0 == SweepWork::Derived::kVapourOnly ? 1 : 2) : 0);
    };
    for (PetscInt a = ia; a < ib; ++a) {
      const int c0 = cl[r0 + a];
      const bool same = (c0 != SweepWork::Derived::kMixed) & (cl[rn[0] + a] == c0) & (cl[rn[1] + a] == c0) &
                        (cl[rn[2] + a] == c0) & (cl[rn[3] + a] == c0) & (cl[rn[4] + a] == c0) &
                        (cl[rn[5] + a] == c0);
      row_kind[a] = kind(c0, same);
    }
    auto end_cell = [&](PetscInt a) {  // the domain's first or last cell along x
      PetscInt rl[6];
      slots_of(a, rl);
      const int c0 = cl[r0 + a];
      bool same = c0 != SweepWork::Derived::kMixed;
      for (int q = 0; q < 6; ++q) same = same && cl[rl[q]] == c0;
      row_kind[a] = kind(c0, same);
    };
    for (PetscInt a = 0; a < std::min(ia, n0); ++a) end_cell(a);
    for (PetscInt a = std::max(ia, ib); a < n0; ++a) end_cell(a);
    const int nf = 2 * g.dim;
    const bool nan_row = x.nan_cell && x.nan_ijk[1] == j && x.nan_ijk[2] == k;
    for (PetscInt a = 0; a < n0; ++a) {
      const PetscInt i = i0 + a, c = c_first + a;
      if (row_kind[a] == 0 || strip_skip > 0 || (nan_row && x.nan_ijk[0] == i)) {
        visit(i, j, k, c);
        continue;
      }
      if (row_kind[a] == 1 && !emit_vapour) continue;
      CellRates cr;
      cr.kind = row_kind[a] == 1 ? CellKind::Vapour : CellKind::Bulk;
      if (cr.kind == CellKind::Bulk && diffusion) {
        PetscInt rl[6];
        slots_of(a, rl);
        cr.dc = diffusion_rate(w->ring[r0 + a], rl, nf);
      }
      emit(b.oindex(i, j, k), c, cr);
    }
  };
  PetscCall(for_each_owned_row(g, m, u, b, w, visit_row));
  flush();
  PetscCall(PetscLogFlops(flops));
  PetscFunctionReturn(0);
}

// The reductions of one cell's state, from its non-zero phases (list, vals; vapour first).
struct CellState {
  double mob = 0, tau_gamma = 1e300;  // τ/γ_max only where ≥ 2 phases
};
CellState cell_state(const double* vals, const int* list, int n, double c, const ModelParams& m) {
  CellState st;
  // h_S and M exactly as fill_plane derives them from the stored values.
  const bool v = n > 0 && model::is_vapour(list[0]);
  double ss = 0, sq = 0;  // the grains' Σφ and Σφ², then the vapour: sweep_fill_plane's order
  for (int a = v ? 1 : 0; a < n; ++a) ss += vals[a], sq += vals[a] * vals[a];
  const double pv = v ? vals[0] : 0.0, s1 = pv + ss;
  sq += pv * pv;
  model::Sums sm;
  sm.s1 = s1;
  sm.s2 = 0.5 * (s1 * s1 - sq);
  double hs = 0, sg = 0, sgq = 0;
  for (int a = v ? 1 : 0; a < n; ++a) {
    hs += model::h_from_sums(sm, vals[a]);
    sg += vals[a];
    sgq += vals[a] * vals[a];
  }
  (void)c;
  st.mob = model::mobility_from_sums(m, v ? vals[0] : 0.0, sg, sgq, hs);
  if (n >= 2)
    st.tau_gamma = model::tau_listed(vals, list, n, m) / model::gamma_max_listed(list, n, m);
  return st;
}

PetscErrorCode reduce(const Grid& g, const ModelParams& m, StepReductions* r) {
  PetscFunctionBeginUser;
  double loc[6] = {r->max_mob_over_chi, -r->min_tau_over_gamma, r->max_violation, r->nonfinite,
                   r->dropped, r->overflow_cells},
         glob[6];
  PetscCallMPI(MPI_Allreduce(loc, glob, 3, MPI_DOUBLE, MPI_MAX, PetscObjectComm((PetscObject)g.da)));
  PetscCallMPI(MPI_Allreduce(&loc[3], &glob[3], 3, MPI_DOUBLE, MPI_SUM, PetscObjectComm((PetscObject)g.da)));
  r->max_mob_over_chi = glob[0] / m.chi;
  r->min_tau_over_gamma = -glob[1];
  r->max_violation = glob[2];
  r->nonfinite = glob[3];
  r->dropped = glob[4];
  r->overflow_cells = glob[5];
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode rhs_sweep(const Grid& g, const ModelParams& m, Vec Uloc, Vec F, SweepWork* w,
                         const AdvectionField* adv, bool diffusion, const SweepExtras& x) {
  PetscFunctionBeginUser;
  const PetscScalar* u;
  PetscScalar* fa;
  PetscCall(VecGetArrayRead(Uloc, &u));
  PetscCall(VecGetArray(F, &fa));
  const int dof = g.dof(), nmax = g.nmax;
  auto each_lane = [](const LaneBatch& lb, const PetscInt*, const PetscInt*, auto& emit_lane) {
    for (int l = 0; l < lb.lanes; ++l) emit_lane(l);
  };
  PetscCall(sweep(g, m, u, w, adv, diffusion, x, true, [&](PetscInt o, PetscInt c, const CellRates& cr) {
    PetscScalar* out = fa + o * dof;
    for (int e = 0; e < dof; ++e) out[e] = 0.0;  // the id words' rate is 0
    out[g.conc()] = cr.dc;
    if (cr.kind != CellKind::Interface) return;
    // The rate of each stored grain; a listed grain the cell does not store gets none (the
    // pre-step of the general path stores the neighbours' grains, stepper.cpp).
    int ids[kMaxPhases];
    const int ns = read_ids(g, u + c * dof, ids);
    int a = 0;
    for (int e = 0; e < ns && e < nmax; ++e) {
      while (a < cr.na && cr.list[a] < 1 + ids[e]) ++a;
      if (a < cr.na && cr.list[a] == 1 + ids[e]) out[g.value(e)] = cr.rate[a];
    }
  }, each_lane));
  PetscCall(VecRestoreArrayRead(Uloc, &u));
  PetscCall(VecRestoreArray(F, &fa));
  PetscFunctionReturn(0);
}

PetscErrorCode fused_euler_step(const Grid& g, const ModelParams& m, Vec Uloc, Vec U, double dt,
                                SweepWork* w, const AdvectionField* adv, const SweepExtras& x,
                                StepReductions* out, bool diffusion, const NewStateFields& fields) {
  PetscFunctionBeginUser;
  const PetscScalar* u;
  PetscScalar* un;
  PetscCall(VecGetArrayRead(Uloc, &u));
  PetscCall(VecGetArray(U, &un));
  const int dof = g.dof(), nmax = g.nmax;
  const double dv = g.cell_volume();
  StepReductions r;
  double max_mob = 0;
  std::vector<double> nv(1 + 7 * static_cast<size_t>(nmax));
  std::vector<int> nl(1 + 7 * static_cast<size_t>(nmax));
  const bool keep = fields.mob != nullptr;
  // M and μ of the new state of owned cell o, just written with nz entries (NewStateFields):
  // derive_stored without decoding the ids it needs not.
  auto keep_cell = [&](PetscInt o, const PetscScalar* cell, int nz) {
    SweepWork::Derived d;
    derive_entries(g, m, cell, nz, &d, nullptr);
    fields.mob[o] = d.mob, fields.mu[o] = d.mu;
  };
  // A vapour cell keeps its state: it is handed over only where its M and μ are written.
  PetscCall(sweep(g, m, u, w, adv, diffusion, x, keep, [&](PetscInt o, PetscInt c, const CellRates& cr) {
    PetscScalar* cell = un + o * dof;
    const double* old = u + c * dof;
    if (cr.kind == CellKind::Vapour) {  // nothing changes, M = 0: the ring's values are the new state's
      if (keep) fields.mob[o] = w->at(c).mob, fields.mu[o] = w->at(c).mu;
      return;
    }
    const double cnew = old[g.conc()] + dt * cr.dc;
    if (!std::isfinite(cnew)) r.nonfinite += 1;
    cell[g.conc()] = cnew;
    if (cr.kind == CellKind::Bulk) {
      // φ unchanged: M and h_S are the ones of the start of the step; one phase: no phase limit.
      const SweepWork::Derived& d0 = w->at(c);
      max_mob = std::max(max_mob, d0.mob);
      if (keep) fields.mob[o] = d0.mob, fields.mu[o] = model::mu_from_c(m, cnew, d0.hs);
      return;
    }
    // New values of the listed grains (cr.vals holds each at the cell, 0 where not stored).
    int ng = 0;
    double sum = 0, viol = 0;
    bool finite = true;
    for (int a = 0; a < cr.na; ++a) {
      if (model::is_vapour(cr.list[a])) continue;
      const double v = cr.vals[a] + dt * cr.rate[a];
      finite = finite && std::isfinite(v);
      viol = std::max(viol, std::max(-v, v - 1.0));
      sum += v;
      nl[ng] = cr.list[a] - 1;
      nv[ng++] = v;
    }
    viol = std::max(viol, sum - 1.0);
    if (!finite) r.nonfinite += 1;
    r.max_violation = std::max(r.max_violation, viol);
    // The simplex projection on the listed grains: the others are zero, add nothing to its
    // sums and stay zero (θ ≥ 0), so this is project_cell of the whole cell to the bit.
    project_cell(nv.data(), ng);
    // The new list: the grains with a positive value, ids ascending.
    int nz = 0;
    for (int a = 0; a < ng; ++a)
      if (nv[a] > 0) nv[nz] = nv[a], nl[nz++] = nl[a];
    if (nz > nmax) {
      // More grains than N_max: the smallest go, the kept ones share their amount in proportion
      // (Σφ and so the vapour unchanged; c is untouched, μ absorbs the change of h_S).
      r.overflow_cells += 1;
      double total = 0, kept = 0;
      for (int a = 0; a < nz; ++a) total += nv[a];
      while (nz > nmax) {
        int small = 0;
        for (int a = 1; a < nz; ++a)
          if (nv[a] < nv[small]) small = a;
        r.dropped += nv[small] * dv;
        for (int a = small; a + 1 < nz; ++a) nv[a] = nv[a + 1], nl[a] = nl[a + 1];
        --nz;
      }
      for (int a = 0; a < nz; ++a) kept += nv[a];
      for (int a = 0; a < nz; ++a) nv[a] *= total / kept;
    }
    write_cell(g, cell, nl.data(), nv.data(), nz);
    if (keep) keep_cell(o, cell, nz);
    // The new state's reductions, from its non-zero phases exactly as the next fill sees them.
    double vs = 0;
    for (int e = 0; e < nz; ++e) vs += nv[e];
    double pv = 1.0 - vs;
    if (pv < 1e-14 && pv > -1e-14) pv = 0.0;
    double vv[kMaxPhases + 1];
    int ll[kMaxPhases + 1];
    int nc = 0;
    if (pv > 0) vv[nc] = pv, ll[nc++] = model::kVapour;
    for (int a = 0; a < nz; ++a) vv[nc] = nv[a], ll[nc++] = 1 + nl[a];
    const CellState st = cell_state(vv, ll, nc, cnew, m);
    max_mob = std::max(max_mob, st.mob);
    r.min_tau_over_gamma = std::min(r.min_tau_over_gamma, st.tau_gamma);
  }, [&](const LaneBatch& lb, const PetscInt* o, const PetscInt* c, auto& emit_lane) {
    // The same update of a batch in lanes (lane_euler_update); a lane that keeps more than
    // N_max grains goes through the cell's path above (its overflow rule).
    LaneUpdate up;
    lane_euler_update(lb, m, dt, nmax, &up);
    for (int l = 0; l < lb.lanes; ++l) {
      if (up.overflow[l]) {
        emit_lane(l);
        continue;
      }
      PetscScalar* cell = un + o[l] * dof;
      const double cnew = u[c[l] * dof + g.conc()] + dt * lb.dc[l];
      if (!std::isfinite(cnew)) r.nonfinite += 1;
      cell[g.conc()] = cnew;
      if (up.nonfinite[l]) r.nonfinite += 1;
      r.max_violation = std::max(r.max_violation, up.viol[l]);
      int nz = 0;
      for (int si = 0; si < lb.ns; ++si) {
        const int s = lb.order[si];
        if (lb.phase[s] == model::kVapour || !(up.nv[s][l] > 0)) continue;
        nl[nz] = lb.phase[s] - 1, nv[nz++] = up.nv[s][l];
      }
      write_cell(g, cell, nl.data(), nv.data(), nz);
      if (keep) keep_cell(o[l], cell, nz);
      max_mob = std::max(max_mob, up.mob[l]);
      r.min_tau_over_gamma = std::min(r.min_tau_over_gamma, up.tau_gamma[l]);
    }
  }));
  PetscCall(VecRestoreArrayRead(Uloc, &u));
  PetscCall(VecRestoreArray(U, &un));
  r.max_mob_over_chi = max_mob;
  PetscCall(reduce(g, m, &r));
  *out = r;
  PetscFunctionReturn(0);
}

PetscErrorCode fused_restore(const Grid& g, Vec Uloc, Vec U) {
  PetscFunctionBeginUser;
  PetscCall(DMLocalToGlobal(g.da, Uloc, INSERT_VALUES, U));
  PetscFunctionReturn(0);
}

PetscErrorCode state_reductions(const Grid& g, const ModelParams& m, Vec Uloc, StepReductions* out) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const PetscScalar* u;
  PetscCall(VecGetArrayRead(Uloc, &u));
  const int dof = g.dof();
  double vals[kMaxPhases + 1];
  int list[kMaxPhases + 1];
  CellPhases p;
  StepReductions r;
  double max_mob = 0;
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const PetscScalar* uc = u + b.gindex(i, j, k) * dof;
        read_cell(g, uc, &p);
        int nz = 0;
        const double pv = vapour_fraction(uc, g.nmax);
        if (pv > 0) vals[nz] = pv, list[nz++] = model::kVapour;
        for (int e = 0; e < p.n; ++e)
          if (p.v[e] > 0) vals[nz] = p.v[e], list[nz++] = 1 + p.id[e];
        const CellState st = cell_state(vals, list, nz, uc[g.conc()], m);
        max_mob = std::max(max_mob, st.mob);
        r.min_tau_over_gamma = std::min(r.min_tau_over_gamma, st.tau_gamma);
      }
  PetscCall(VecRestoreArrayRead(Uloc, &u));
  r.max_mob_over_chi = max_mob;
  PetscCall(reduce(g, m, &r));
  *out = r;
  PetscFunctionReturn(0);
}

}  // namespace pfs
