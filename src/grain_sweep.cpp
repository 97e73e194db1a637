#include "pfsinter/grain_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>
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
  size_t index_of(PetscInt a, PetscInt b) {
    const unsigned long long k = (static_cast<unsigned long long>(a) << 32) | static_cast<unsigned>(b);
    if (k == last_key) return last;  // the GB cell before was mostly on the same boundary
    auto it = index.find(k);
    last_key = k;
    if (it != index.end()) return last = it->second;
    index.emplace(k, sums.size());
    keys.emplace_back(a, b);
    sums.emplace_back();
    return last = sums.size() - 1;
  }
  unsigned long long last_key = ~0ull;
  size_t last = 0;
  PairSum& at(PetscInt a, PetscInt b) { return sums[index_of(a, b)]; }
};

// Each boundary's response terms (PairTable index), its grains in order of first appearance:
// a handful per boundary, so a linear search.
struct TermTable {
  std::vector<std::vector<ResponseTerm>> of;
  ResponseTerm& at(size_t pair, PetscInt grain) {
    if (pair >= of.size()) of.resize(pair + 1);
    std::vector<ResponseTerm>& v = of[pair];
    for (ResponseTerm& t : v)
      if (t.grain == grain) return t;
    v.emplace_back();
    v.back().grain = grain;
    return v.back();
  }
};
constexpr int kTermPacked = 9;  // a, b, grain, k[6]

// All ranks' response terms summed in rank order, per contact of `contacts` (sorted by (a, b))
// in ascending grain order.
PetscErrorCode reduce_terms(MPI_Comm comm, const PairTable& pairs, const TermTable& terms,
                            const std::vector<Contact>& contacts, GrainSweepSums* out) {
  PetscFunctionBeginUser;
  std::vector<double> mine;
  for (size_t q = 0; q < pairs.keys.size() && q < terms.of.size(); ++q)
    for (const ResponseTerm& t : terms.of[q]) {
      const double rec[kTermPacked] = {double(pairs.keys[q].first), double(pairs.keys[q].second), double(t.grain),
                                       t.k[0], t.k[1], t.k[2], t.k[3], t.k[4], t.k[5]};
      mine.insert(mine.end(), rec, rec + kTermPacked);
    }
  std::vector<double> all;
  PetscCall(allgather_concat(comm, mine, MPI_DOUBLE, &all));
  // Sorted by (a, b, grain), stably: equal keys stay in rank order, so the sums are the same on
  // every rank.
  const size_t nrec = all.size() / kTermPacked;
  std::vector<size_t> order(nrec);
  for (size_t r = 0; r < nrec; ++r) order[r] = r;
  auto key = [&](size_t r) {
    const double* x = &all[r * kTermPacked];
    return std::make_tuple(static_cast<PetscInt>(x[0]), static_cast<PetscInt>(x[1]), static_cast<PetscInt>(x[2]));
  };
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return key(x) < key(y); });
  out->response_first.assign(1, 0);
  out->response_terms.clear();
  size_t r = 0;
  for (const Contact& c : contacts) {
    for (; r < nrec && std::make_pair(std::get<0>(key(order[r])), std::get<1>(key(order[r]))) ==
                           std::make_pair(c.a, c.b);
         ++r) {
      const double* x = &all[order[r] * kTermPacked];
      const PetscInt grain = static_cast<PetscInt>(x[2]);
      if (out->response_terms.size() == out->response_first.back() || out->response_terms.back().grain != grain) {
        out->response_terms.emplace_back();
        out->response_terms.back().grain = grain;
      }
      for (int j = 0; j < 6; ++j) out->response_terms.back().k[j] += x[3 + j];
    }
    out->response_first.push_back(out->response_terms.size());
  }
  PetscCheck(r == nrec, comm, PETSC_ERR_PLIB, "GB response: terms of a boundary without a contact");
  PetscFunctionReturn(0);
}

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

// ∇(φ_a − φ_b) by central differences from diff(d, side), φ_a − φ_b at the face neighbour
// along d on `side` (±1); a neighbour outside the domain is the mirror image of the cell itself
// (zero-flux boundary), so the one-sided difference is halved there (gb_integrals' rule).
template <class Diff>
Vec3 central_gradient(const Grid& g, Diff&& diff) {
  Vec3 gr = {0, 0, 0};
  for (int d = 0; d < g.dim; ++d) gr[d] = (diff(d, 1) - diff(d, -1)) / (2.0 * g.dx);
  return gr;
}

// The same from the ring: the values read with its decoded ids (SweepWork::value), not by
// decoding the cell's id words once per value.
Vec3 grad_difference(const Grid& g, const Box& b, const SweepWork& w, const PetscScalar* u,
                     const PetscInt ijk[3], int ga, int gb) {
  const int dof = g.dof();
  return central_gradient(g, [&](int d, int side) {
    PetscInt n[3] = {ijk[0], ijk[1], ijk[2]};
    n[d] = side < 0 ? std::max<PetscInt>(ijk[d] - 1, 0) : std::min<PetscInt>(ijk[d] + 1, g.N[d] - 1);
    const PetscInt cn = b.gindex(n[0], n[1], n[2]);
    const PetscScalar* p = u + cn * dof;
    return w.value(cn, p, ga) - w.value(cn, p, gb);
  });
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

// The response per unit velocity of one GB cell: χ ∂μ/∂t from the advection alone is
// (1/Δx) Σ_q (−H_q + G_q F_q) over the active grains q (a positive value at the cell or a face
// neighbour), F_q and H_q the advective sums of φ_q and h_q (listed_advection), with
// G_q = ∂h_S/∂φ_q − ∂h_S/∂φ_V less, where none of the 7 cells holds vapour, its mean over the
// active grains: ∂φ_q/∂t = −F_q/Δx, with that mean removed where there is no vapour, and the
// derived vapour takes −Σ of them. Each F_q = Σ_d v_d Fv[6q + 2d + σ(v_d)] (and H_q alike), so
// K[6q + 2d + σ] = (−Fh + G_q Fv)/Δx is the cell's rate per unit velocity of grain q along d.
class CellResponse {
 public:
  static constexpr int kActive = 7 * kMaxPhases;
  int na = 0;
  int active[kActive];
  double K[6 * kActive];

  explicit CellResponse(size_t n_grains) : pos_(n_grains, -1), tab_v_(13 * kActive), tab_h_(13 * kActive) {
    faces_.resize(2 * kActive);
  }
  // Cell c (ijk) of the sweep's visit: its ring and the ghosted state u; phi_v its vapour.
  void compute(const Grid& g, const Stencil& st, const SweepWork& w, const PetscScalar* u, const PetscInt ijk[3],
               PetscInt c, double phi_v, Limiter lim) {
    const int dof = g.dof();
    for (int q = 0; q < na; ++q) pos_[static_cast<size_t>(active[q])] = -1;  // the last cell's marks
    // Row t's ghosted cell (the sweep's layout: the cell, then 1 + 4d + {0, 1, 2, 3} for −1, −2,
    // +1, +2 along d), −1 outside the domain.
    PetscInt* row = row_;
    row[0] = c;
    for (int t = 1; t < 13; ++t) row[t] = -1;
    const int off[4] = {-1, -2, 1, 2};
    for (int d = 0; d < g.dim; ++d)
      for (int o = 0; o < 4; ++o)
        if (ijk[d] + off[o] >= 0 && ijk[d] + off[o] < g.N[d]) row[1 + 4 * d + o] = c + off[o] * st.stride(d);
    // The active grains: positive at the cell or a face neighbour (the sweep's list).
    PetscInt cells[7] = {c}, rings[7] = {w.ring_index(c)};
    int nc = 1;
    for (int d = 0; d < g.dim; ++d)
      for (const int t : {1 + 4 * d, 3 + 4 * d})
        if (row[t] >= 0) cells[nc] = row[t], rings[nc] = w.ring_index(row[t]), ++nc;
    bool vapour = false;
    const int na_last = na;
    int last[kActive];
    std::copy_n(active, na, last);
    na = positive_grains_of(w, u, dof, cells, rings, nc, pos_.data(), active, &vapour);
    for (int q = 0; q < na; ++q) pos_[static_cast<size_t>(active[q])] = q;
    // The cell after the last one along x with the same active grains: its x rows −2, −1, 0, +1
    // are the last cell's −1, 0, +1, +2 (all in the domain), only +2 is new.
    const bool next_x = ijk[0] >= 2 && ijk[0] + 2 < g.N[0] && ijk[0] == last_ijk_[0] + 1 &&
                        ijk[1] == last_ijk_[1] && ijk[2] == last_ijk_[2] && na == na_last &&
                        std::equal(active, active + na, last);
    for (int d = 0; d < 3; ++d) last_ijk_[d] = ijk[d];
    int t0 = 0;
    if (next_x) {
      for (const int* mv : {kShift[0], kShift[1], kShift[2], kShift[3]}) {
        std::copy_n(&tab_v_[static_cast<size_t>(mv[1]) * na], na, &tab_v_[static_cast<size_t>(mv[0]) * na]);
        std::copy_n(&tab_h_[static_cast<size_t>(mv[1]) * na], na, &tab_h_[static_cast<size_t>(mv[0]) * na]);
      }
      t0 = 4;
    }
    // Their φ and h at the 13 rows (h from the row's sums, as the ring's fill derives it).
    for (int t = t0; t < 13; ++t) {
      if (row[t] < 0) continue;
      double* qv = &tab_v_[static_cast<size_t>(t) * na];
      double* qh = &tab_h_[static_cast<size_t>(t) * na];
      for (int a = 0; a < na; ++a) qv[a] = 0.0, qh[a] = 0.0;
      const PetscInt r = w.ring_index(row[t]);
      const SweepWork::Derived& dr = w.ring[r];
      const int* id = w.ids_at(r);
      const PetscScalar* uc = u + row[t] * dof;
      for (int e = 0; e < dr.n; ++e) {
        const int a = pos_[static_cast<size_t>(id[e])];
        if (a < 0) continue;
        qv[a] = uc[e];
        qh[a] = uc[e] > 0 ? model::h_of_sums(dr.s1, dr.s2, uc[e]) : 0.0;
      }
    }
    listed_advection_unit(g, ijk, tab_v_.data(), tab_h_.data(), na, na, lim, &faces_, Fv_, Fh_);
    // ∂h_S/∂φ at the cell over the vapour and the active grains (row 0).
    double pc[1 + kActive], D[1 + kActive];
    pc[0] = phi_v;
    for (int q = 0; q < na; ++q) pc[1 + q] = tab_v_[static_cast<size_t>(q)];
    model::dh_solid_all(pc, na + 1, D);
    double mean = 0;
    for (int q = 0; q < na; ++q) mean += D[1 + q] - D[0];
    mean = vapour ? 0.0 : mean / na;
    const double inv_dx = 1.0 / g.dx;
    for (int q = 0; q < na; ++q) {
      const double G = D[1 + q] - D[0] - mean;
      for (int j = 0; j < 6; ++j) K[6 * q + j] = (G * Fv_[6 * q + j] - Fh_[6 * q + j]) * inv_dx;
    }
  }

  // φ_a − φ_b of two active grains at the face neighbour along d on `side` (the cell itself
  // outside the domain), from the table: SweepWork::value's values to the bit.
  double diff(int d, int side, int ga, int gb) const {
    int t = side < 0 ? 1 + 4 * d : 3 + 4 * d;
    if (row_[t] < 0) t = 0;
    const double* qv = &tab_v_[static_cast<size_t>(t) * na];
    return qv[pos_[static_cast<size_t>(ga)]] - qv[pos_[static_cast<size_t>(gb)]];
  }

 private:
  PetscInt row_[13];
  PetscInt last_ijk_[3] = {-10, -10, -10};  // the last computed cell
  // The x rows' shift to the next cell along x, in an order that reads each row before it is
  // overwritten: {to, from} = x−2 ← x−1, x−1 ← 0, 0 ← x+1, x+1 ← x+2.
  static constexpr int kShift[4][2] = {{2, 1}, {1, 0}, {0, 3}, {3, 4}};
  std::vector<int> pos_;  // grain id → active index of the last computed cell, −1 elsewhere
  std::vector<double> tab_v_, tab_h_;
  ListedFaces faces_;
  double Fv_[6 * kActive], Fh_[6 * kActive];
};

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
  PairTable pairs;
  TermTable terms;
  const bool response = spec.gb && spec.response;
  CellResponse cr(response ? N : 0);
  const Stencil st(g, b);
  CellPhases ph;
  // A cell that stores more than one phase, or one with vapour.
  auto mixed_cell = [&](PetscInt i, PetscInt j, PetscInt k, PetscInt c, const SweepWork::Derived& dc) {
    const Vec3 x = {g.x(0, i), g.x(1, j), g.dim == 3 ? g.x(2, k) : 0.0};
    auto moment = [&](int grain, double v) {
      add_moment(out->moments.data() + 4 * static_cast<size_t>(grain), v, dv, x);
    };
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
    if (spec.gb) {
      bool response_known = false;
      gb_pairs(ph, dc.phi_v, spec.gbp, [&](int ga, int gb, double wgt) {
        const size_t pi = pairs.index_of(ga, gb);
        if (response) {
          if (!response_known) cr.compute(g, st, *w, u, ijk, c, dc.phi_v, spec.limiter), response_known = true;
          for (int q = 0; q < cr.na; ++q) {
            ResponseTerm& t = terms.at(pi, cr.active[q]);
            for (int j = 0; j < 6; ++j) t.k[j] += wgt * dv * cr.K[6 * q + j];
          }
        }
        // The table's rows where the response has gathered them, else the ring's.
        const Vec3 gr = response ? central_gradient(g, [&](int d, int side) { return cr.diff(d, side, ga, gb); })
                                 : grad_difference(g, b, *w, u, ijk, ga, gb);
        const double len = std::sqrt(gr[0] * gr[0] + gr[1] * gr[1] + gr[2] * gr[2]);
        PairSum& ps = pairs.sums[pi];
        ps.V += wgt * dv;
        ps.S += wgt * dc.mu * dv;
        if (len == 0.0) return;  // no direction here: counts in V only
        for (int d = 0; d < 3; ++d) {
          const double n = -gr[d] / len;
          ps.J[d] += wgt * dc.mu * n * dv;
          ps.nb[d] += wgt * n * dv;
        }
      });
    }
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
  };
  // Row by row on the ring's classes: a vapour cell adds nothing, a cell that stores one grain
  // alone without vapour its moment only (no surface weight, no pair).
  PetscCall(for_each_owned_row(g, m, u, b, w, [&](PetscInt j, PetscInt k, PetscInt c_first) {
    const PetscInt r0 = w->ring_index(c_first);
    const int* cls = w->cls.data() + r0;
    for (PetscInt a = 0; a < b.xm[0]; ++a) {
      if (cls[a] == SweepWork::Derived::kVapourOnly) continue;
      const PetscInt i = b.xs[0] + a, c = c_first + a;
      if (cls[a] != SweepWork::Derived::kMixed) {
        if (spec.moments) {
          const Vec3 x = {g.x(0, i), g.x(1, j), g.dim == 3 ? g.x(2, k) : 0.0};
          add_moment(out->moments.data() + 4 * static_cast<size_t>(cls[a]), u[c * dof + g.value(0)], dv, x);
        }
        continue;
      }
      mixed_cell(i, j, k, c, w->ring[r0 + a]);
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
  out->response_first.clear();
  out->response_terms.clear();
  if (response) PetscCall(reduce_terms(comm, pairs, terms, out->contacts, out));
  PetscFunctionReturn(0);
}

PetscErrorCode gb_response(const GrainSweepSums& sums, const AdvectionField& adv, std::vector<double>* mean) {
  PetscFunctionBeginUser;
  const size_t n = sums.contacts.size();
  PetscCheck(sums.response_first.size() == n + 1, PETSC_COMM_SELF, PETSC_ERR_PLIB,
             "GB response: the grain sweep did not collect the response terms");
  mean->assign(n, 0.0);
  for (size_t q = 0; q < n; ++q) {
    double S = 0;
    for (size_t r = sums.response_first[q]; r < sums.response_first[q + 1]; ++r) {
      const ResponseTerm& t = sums.response_terms[r];
      const double* v = adv.v(static_cast<int>(t.grain));
      for (int d = 0; d < 3; ++d)
        if (v[d] != 0.0) S += v[d] * t.k[2 * d + (v[d] > 0 ? 0 : 1)];
    }
    (*mean)[q] = S / sums.contacts[q].V;
  }
  PetscFunctionReturn(0);
}

}  // namespace pfs
