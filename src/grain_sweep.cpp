#include "pfsinter/grain_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "pfsinter/allgather.hpp"
#include "pfsinter/grain_table.hpp"
#include "pfsinter/model.hpp"
#include "pfsinter/phases.hpp"
#include "pfsinter/stencil.hpp"
#include "pfsinter/velocity.hpp"

namespace pfs {

namespace {

// Partial sums of one grain boundary on one rank.
struct PairSum {
  double V = 0, S = 0;        // Σ w dV, Σ w s dV
  double J[3] = {0, 0, 0};    // Σ w s n̂ dV
  double nb[3] = {0, 0, 0};   // Σ w n̂ dV
};
constexpr int kPacked = 10;

// Boundaries in order of first appearance, found by key (a, b): O(1) per GB cell.
struct PairTable {
  std::unordered_map<unsigned long long, size_t> index;
  std::vector<std::pair<PetscInt, PetscInt>> keys;
  std::vector<PairSum> sums;
  PairSum& at(PetscInt a, PetscInt b) {
    const unsigned long long k = (static_cast<unsigned long long>(a) << 32) | static_cast<unsigned>(b);
    auto it = index.find(k);
    if (it != index.end()) return sums[it->second];
    index.emplace(k, sums.size());
    keys.emplace_back(a, b);
    sums.emplace_back();
    return sums.back();
  }
};

// All ranks' partial sums, summed in rank order, sorted by (a, b).
PetscErrorCode reduce(MPI_Comm comm, const PairTable& local,
                      std::vector<std::pair<std::pair<PetscInt, PetscInt>, PairSum>>* total) {
  PetscFunctionBeginUser;
  std::vector<size_t> order(local.keys.size());
  for (size_t q = 0; q < order.size(); ++q) order[q] = q;
  std::sort(order.begin(), order.end(), [&](size_t x, size_t y) { return local.keys[x] < local.keys[y]; });
  std::vector<double> mine;
  mine.reserve(order.size() * kPacked);
  for (const size_t q : order) {
    const PairSum& p = local.sums[q];
    const double rec[kPacked] = {double(local.keys[q].first), double(local.keys[q].second), p.V, p.S,
                                 p.J[0], p.J[1], p.J[2], p.nb[0], p.nb[1], p.nb[2]};
    mine.insert(mine.end(), rec, rec + kPacked);
  }
  std::vector<double> all;
  PetscCall(allgather_concat(comm, mine, MPI_DOUBLE, &all));
  PairTable t;
  for (size_t r = 0; r < all.size(); r += kPacked) {
    PairSum& p = t.at(static_cast<PetscInt>(all[r]), static_cast<PetscInt>(all[r + 1]));
    p.V += all[r + 2];
    p.S += all[r + 3];
    for (int d = 0; d < 3; ++d) p.J[d] += all[r + 4 + d], p.nb[d] += all[r + 7 + d];
  }
  total->clear();
  for (size_t q = 0; q < t.keys.size(); ++q) total->push_back({t.keys[q], t.sums[q]});
  std::sort(total->begin(), total->end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  PetscFunctionReturn(0);
}

// Ghosted cell c's entries with a positive value (ascending ids): the ids as the ring decoded
// them (c within the stencil of the cell being visited), the values from the state u.
void positive_phases(const SweepWork& w, PetscInt c, const PetscScalar* u, int dof, CellPhases* ph) {
  const PetscInt r = w.ring_index(c);
  const int* id = w.ids_at(r);
  const PetscScalar* uc = u + c * dof;
  int n = 0;
  for (int e = 0; e < w.ring[r].n; ++e)
    if (uc[e] > 0) ph->id[n] = id[e], ph->v[n++] = uc[e];
  ph->n = n;
}

// ∇(φ_a − φ_b) by central differences; a neighbour outside the domain is the mirror image of
// the cell itself (zero-flux boundary), so the one-sided difference is halved there
// (gb_integrals' rule).
// The values are read with the ring's decoded ids (SweepWork::value), not by decoding the
// cell's id words once per value.
Vec3 grad_difference(const Grid& g, const Box& b, const SweepWork& w, const PetscScalar* u,
                     const PetscInt ijk[3], int ga, int gb) {
  Vec3 gr = {0, 0, 0};
  const int dof = g.dof();
  for (int d = 0; d < g.dim; ++d) {
    PetscInt lo[3] = {ijk[0], ijk[1], ijk[2]}, hi[3] = {ijk[0], ijk[1], ijk[2]};
    lo[d] = std::max<PetscInt>(ijk[d] - 1, 0);
    hi[d] = std::min<PetscInt>(ijk[d] + 1, g.N[d] - 1);
    const PetscInt ch = b.gindex(hi[0], hi[1], hi[2]), cl = b.gindex(lo[0], lo[1], lo[2]);
    const PetscScalar *ph = u + ch * dof, *pl = u + cl * dof;
    gr[d] = ((w.value(ch, ph, ga) - w.value(ch, ph, gb)) - (w.value(cl, pl, ga) - w.value(cl, pl, gb))) /
            (2.0 * g.dx);
  }
  return gr;
}

// ADV-μ's difference of one grain's φ (advmu_velocities' rule): central, one-sided at the
// boundary.
double grain_gradient(const Grid& g, const Box& b, const SweepWork& w, const PetscScalar* u,
                      const PetscInt ijk[3], int grain, int d) {
  const int dof = g.dof();
  const bool lo = ijk[d] > 0, hi = ijk[d] < g.N[d] - 1;
  PetscInt l[3] = {ijk[0], ijk[1], ijk[2]}, h[3] = {ijk[0], ijk[1], ijk[2]};
  if (lo) --l[d];
  if (hi) ++h[d];
  const PetscInt cl = b.gindex(l[0], l[1], l[2]), ch = b.gindex(h[0], h[1], h[2]);
  const double pl = w.value(cl, u + cl * dof, grain), ph = w.value(ch, u + ch * dof, grain);
  const double span = (lo && hi) ? 2.0 : ((lo || hi) ? 1.0 : 0.0);
  return span > 0 ? (ph - pl) / (span * g.dx) : 0.0;
}

// The GB cells of one cell: the pairs of its phases `ph` (positive, ascending ids) with
// φ_a ≥ g_T, φ_aφ_b ≥ g_T (and the vapour at most gbp.vapour_max); visit(ga, gb, w) per pair,
// ga < gb, in the order of gb_integrals.
template <class Visit>
void gb_pairs(const CellPhases& ph, double phi_v, const GbParams& gbp, Visit&& visit) {
  int act[kMaxPhases];
  int na = 0;
  for (int e = 0; e < ph.n; ++e)
    if (ph.v[e] >= gbp.g_T) act[na++] = e;  // φ_aφ_b ≥ g_T needs φ_a ≥ g_T
  if (na < 2 || phi_v > gbp.vapour_max) return;
  for (int p = 0; p < na; ++p)
    for (int q = p + 1; q < na; ++q) {
      const double gg = ph.v[act[p]] * ph.v[act[q]];
      if (gg < gbp.g_T) continue;
      visit(ph.id[act[p]], ph.id[act[q]], 4.0 * gg);
    }
}

}  // namespace

PetscErrorCode grain_sweep(const Grid& g, const ModelParams& m, Vec Uloc, SweepWork* w,
                           const GrainSweepSpec& spec, GrainSweepSums* out) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const PetscScalar* u;
  PetscCall(VecGetArrayRead(Uloc, &u));
  const size_t N = static_cast<size_t>(g.n_grains);
  const int dof = g.dof();
  const double dv = g.cell_volume();
  out->surface.assign(spec.surface ? 2 * N + 2 : 0, 0.0);
  out->advmu.assign(spec.advmu ? 6 * N : 0, 0.0);
  out->moments.assign(spec.moments ? 4 * N : 0, 0.0);
  out->gb_cells.clear();
  PairTable pairs;
  CellPhases ph;
  PetscCall(for_each_owned_cell(g, m, u, b, w, [&](PetscInt i, PetscInt j, PetscInt k, PetscInt c) {
    const SweepWork::Derived& dc = w->at(c);
    if (dc.cls == SweepWork::Derived::kVapourOnly) return;
    const Vec3 x = {g.x(0, i), g.x(1, j), g.dim == 3 ? g.x(2, k) : 0.0};
    auto moment = [&](int grain, double v) {
      add_moment(out->moments.data() + 4 * static_cast<size_t>(grain), v, dv, x);
    };
    // One grain without vapour: its moment only (no surface weight, no pair).
    if (dc.cls != SweepWork::Derived::kMixed) {
      if (spec.moments) moment(dc.cls, u[c * dof + g.value(0)]);
      return;
    }
    positive_phases(*w, c, u, dof, &ph);
    if (ph.n == 0) return;  // vapour only
    if (spec.moments)
      for (int e = 0; e < ph.n; ++e) moment(ph.id[e], ph.v[e]);
    const PetscInt ijk[3] = {i, j, k};
    if (spec.surface && dc.phi_v > 0)
      for (int e = 0; e < ph.n; ++e) {
        const double sw = surface_weight(dc.phi_v, ph.v[e], spec.surface_truncated, spec.gbp.g_T);
        if (sw == 0) continue;
        const size_t gr = static_cast<size_t>(ph.id[e]);
        out->surface[2 * gr] += sw * dc.mu;
        out->surface[2 * gr + 1] += sw;
        out->surface[2 * N] += sw * dc.mu;
        out->surface[2 * N + 1] += sw;
      }
    if (spec.gb)
      gb_pairs(ph, dc.phi_v, spec.gbp, [&](int ga, int gb, double wgt) {
        if (out->gb_cells.empty() || out->gb_cells.back() != c) out->gb_cells.push_back(c);
        const Vec3 gr = grad_difference(g, b, *w, u, ijk, ga, gb);
        const double len = std::sqrt(gr[0] * gr[0] + gr[1] * gr[1] + gr[2] * gr[2]);
        PairSum& ps = pairs.at(ga, gb);
        ps.V += wgt * dv;
        ps.S += wgt * dc.mu * dv;
        if (len == 0.0) return;  // no direction here: counts in V only
        for (int d = 0; d < 3; ++d) {
          const double n = -gr[d] / len;
          ps.J[d] += wgt * dc.mu * n * dv;
          ps.nb[d] += wgt * n * dv;
        }
      });
    if (spec.advmu && dc.phi_v <= spec.gbp.vapour_max)
      // Pairs of the grains present at the cell with φ_1φ_2 ≥ g_T (advmu_velocities).
      for (int p = 0; p < ph.n; ++p)
        for (int q = p + 1; q < ph.n; ++q) {
          if (ph.v[p] * ph.v[q] < spec.gbp.g_T) continue;
          const int g1 = ph.id[p], g2 = ph.id[q];
          for (int d = 0; d < g.dim; ++d) {
            const double diff = grain_gradient(g, b, *w, u, ijk, g1, d) - grain_gradient(g, b, *w, u, ijk, g2, d);
            out->advmu[6 * g1 + d] += dc.mu * diff * dv;
            out->advmu[6 * g1 + 3 + d] += diff * dv;
            out->advmu[6 * g2 + d] -= dc.mu * diff * dv;
            out->advmu[6 * g2 + 3 + d] -= diff * dv;
          }
        }
  }));
  PetscCall(VecRestoreArrayRead(Uloc, &u));
  MPI_Comm comm = PetscObjectComm((PetscObject)g.da);
  for (std::vector<double>* v : {&out->surface, &out->advmu, &out->moments})
    if (!v->empty())
      PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, v->data(), static_cast<int>(v->size()), MPI_DOUBLE, MPI_SUM, comm));
  out->contacts.clear();
  if (spec.gb) {
    std::vector<std::pair<std::pair<PetscInt, PetscInt>, PairSum>> total;
    PetscCall(reduce(comm, pairs, &total));
    const double l0 = gb_l0(spec.gbp.eps), l0T = gb_l0_truncated(spec.gbp.eps, spec.gbp.g_T);
    for (const auto& [key, p] : total) {
      Contact c{key.first, key.second, p.V, p.V / l0, p.V / l0T};
      for (int d = 0; d < 3; ++d) c.du[d] = l0 * p.J[d] / p.V, c.nbar[d] = p.nb[d];
      c.mean = p.S / p.V;
      out->contacts.push_back(c);
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode gb_response(const Grid& g, const ModelParams& m, Vec Uloc, const AdvectionField& adv,
                           const GbParams& gbp, const std::vector<Contact>& contacts,
                           const std::vector<PetscInt>& gb_cells, std::vector<double>* mean) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const Stencil st(g, b);
  const PetscScalar* u;
  PetscCall(VecGetArrayRead(Uloc, &u));
  const int dof = g.dof();
  const double dv = g.cell_volume();
  // The 13 cells of the upwind stencil (row t: the cell, then 1 + 4d + {0, 1, 2, 3} for −1,
  // −2, +1, +2 along d, the sweep's layout), each decoded as the ring's fill does.
  struct Decoded {
    SweepWork::Derived d;
    int id[kMaxPhases];
    double h[kMaxPhases];
    const PetscScalar* u = nullptr;  // nullptr: outside the domain
  };
  // row[t] points into pool; the x rows of a GB cell right after the one before (along x) are
  // that cell's rows shifted by one, so only its +2 cell is decoded anew.
  Decoded pool[13];
  Decoded* row[13];
  for (int t = 0; t < 13; ++t) row[t] = &pool[t];
  PetscInt prev_c = -1;
  const int row_of[5] = {1, 0, 0, 2, 3};  // offset −2, −1, (0), +1, +2 along d → t − 1 − 4d
  // The active grains: those of the cell and its (up to 6) face neighbours.
  constexpr int kActive = 7 * kMaxPhases;
  int active[kActive];
  double pc[1 + kActive], dphi[1 + kActive], sum_v[kActive], sum_h[kActive];
  const double* vel[kActive];
  ListedFaces faces;
  faces.resize(kActive);
  // Their φ and h at the 13 rows, gathered once per cell: the face reconstructions
  // (listed_advection, the sweep's) then read rows, not each cell's ids.
  std::vector<double> tab_v(13 * static_cast<size_t>(kActive)), tab_h(tab_v.size());
  std::vector<int> pos(adv.velocity.size(), -1);  // grain id → active index, −1 elsewhere
  PairTable pairs;
  CellPhases ph;
  for (const PetscInt c : gb_cells) {
    const PetscInt ijk[3] = {b.gs[0] + c % b.gm[0], b.gs[1] + (c / b.gm[0]) % b.gm[1],
                             g.dim == 3 ? b.gs[2] + c / (b.gm[0] * b.gm[1]) : 0};
    auto decode = [&](int t, PetscInt cc) {
      row[t]->u = u + cc * dof;
      fill_cell(g, m, row[t]->u, &row[t]->d, row[t]->id, row[t]->h);
    };
    // The same ghosted row, one cell on (c − 1 owned, so not the wrap to the next row).
    const bool next_along_x = c == prev_c + 1 && ijk[0] > b.xs[0];
    prev_c = c;
    if (next_along_x) {  // −2 ← −1 ← 0 ← +1 ← +2 (rows 2, 1, 0, 3, 4); the old −2 takes the new +2
      Decoded* freed = row[2];
      row[2] = row[1], row[1] = row[0], row[0] = row[3], row[3] = row[4], row[4] = freed;
      row[4]->u = nullptr;
      if (ijk[0] + 2 < g.N[0]) decode(4, c + 2);
    } else {
      for (int t = 0; t < 5; ++t) row[t]->u = nullptr;
      decode(0, c);
      for (int o = -2; o <= 2; ++o)
        if (o != 0 && ijk[0] + o >= 0 && ijk[0] + o < g.N[0]) decode(1 + row_of[o + 2], c + o);
    }
    for (int t = 5; t < 13; ++t) row[t]->u = nullptr;
    for (int d = 1; d < g.dim; ++d)
      for (int o = -2; o <= 2; ++o)
        if (o != 0 && ijk[d] + o >= 0 && ijk[d] + o < g.N[d]) decode(1 + 4 * d + row_of[o + 2], c + o * st.stride(d));
    const Decoded& r0 = *row[0];
    ph.n = 0;
    for (int e = 0; e < r0.d.n; ++e)
      if (r0.u[e] > 0) ph.id[ph.n] = r0.id[e], ph.v[ph.n++] = r0.u[e];
    bool rate_known = false;
    double rate = 0;
    gb_pairs(ph, r0.d.phi_v, gbp, [&](int ga, int gb, double wgt) {
      if (!rate_known) {
        // χ ∂μ/∂t of the advection alone: each active grain's −A_g outside λ, the derived
        // vapour −ΣA_g where active, else the grains' mean removed; the solid with
        // J = Σ h_g v_g (tests/unit/reference_mu_rate.hpp writes the same cell by cell).
        // Active: the phases with a positive value at the cell or a face neighbour (rows
        // 1 + 4d and 3 + 4d).
        bool vapour = r0.d.phi_v > 0;
        // Each grain once (pos marks it, as the sweep's list does), then ascending ids: a
        // handful, so an insertion sort.
        int na = 0;
        auto add_positive = [&](const Decoded& q) {
          for (int e = 0; e < q.d.n; ++e)
            if (q.u[e] > 0 && pos[static_cast<size_t>(q.id[e])] < 0)
              pos[static_cast<size_t>(q.id[e])] = 0, active[na++] = q.id[e];
        };
        add_positive(r0);
        for (int d = 0; d < g.dim; ++d)
          for (const int t : {1 + 4 * d, 3 + 4 * d})
            if (row[t]->u) {
              vapour = vapour || row[t]->d.phi_v > 0;
              add_positive(*row[t]);
            }
        for (int x = 1; x < na; ++x)
          for (int y = x; y > 0 && active[y - 1] > active[y]; --y) std::swap(active[y - 1], active[y]);
        for (int q = 0; q < na; ++q) pos[static_cast<size_t>(active[q])] = q;
        for (int t = 0; t < 13; ++t) {
          if (!row[t]->u) continue;
          double* qv = &tab_v[static_cast<size_t>(t) * na];
          double* qh = &tab_h[static_cast<size_t>(t) * na];
          for (int a = 0; a < na; ++a) qv[a] = 0.0, qh[a] = 0.0;
          for (int e = 0; e < row[t]->d.n; ++e) {
            const int a = pos[static_cast<size_t>(row[t]->id[e])];
            if (a >= 0) qv[a] = row[t]->u[e], qh[a] = row[t]->h[e];
          }
        }
        for (int q = 0; q < na; ++q) vel[q] = adv.v(active[q]);
        listed_advection(g, ijk, tab_v.data(), tab_h.data(), na, na, vel, adv.limiter, &faces, sum_v, sum_h);
        int nc = 1;
        double dcs = 0, mn = 0;
        pc[0] = r0.d.phi_v;
        dphi[0] = 0;
        for (int q = 0; q < na; ++q) {
          pc[nc] = tab_v[static_cast<size_t>(q)];  // row 0: the cell
          dphi[nc] = -(sum_v[q] / g.dx);
          mn += dphi[nc];
          dcs -= sum_h[q] / g.dx;
          ++nc;
        }
        for (int q = 0; q < na; ++q) pos[static_cast<size_t>(active[q])] = -1;
        if (na + (vapour ? 1 : 0) >= 2) {
          mn = (!vapour && nc > 1) ? mn / (nc - 1) : 0.0;
          for (int a = 1; a < nc; ++a) {
            dphi[a] -= mn;
            dphi[0] -= dphi[a];  // the vapour, derived
          }
          double dhs = 0;
          for (int a = 0; a < nc; ++a) dhs += model::dh_solid(pc, nc, a) * dphi[a];
          rate = dcs - dhs;
        }
        rate_known = true;
      }
      PairSum& ps = pairs.at(ga, gb);
      ps.V += wgt * dv;
      ps.S += wgt * rate * dv;
    });
  }
  PetscCall(VecRestoreArrayRead(Uloc, &u));
  std::vector<std::pair<std::pair<PetscInt, PetscInt>, PairSum>> total;
  PetscCall(reduce(PetscObjectComm((PetscObject)g.da), pairs, &total));
  PetscCheck(total.size() == contacts.size(), PetscObjectComm((PetscObject)g.da), PETSC_ERR_PLIB,
             "GB response: contact sets differ");
  mean->assign(contacts.size(), 0.0);
  for (size_t q = 0; q < total.size(); ++q) {
    PetscCheck(total[q].first.first == contacts[q].a && total[q].first.second == contacts[q].b,
               PetscObjectComm((PetscObject)g.da), PETSC_ERR_PLIB, "GB response: contact sets differ");
    (*mean)[q] = total[q].second.S / total[q].second.V;
  }
  PetscFunctionReturn(0);
}

}  // namespace pfs
