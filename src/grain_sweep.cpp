#include "pfsinter/grain_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "pfsinter/allgather.hpp"
#include "pfsinter/model.hpp"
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

// ∇(φ_s − φ_t) by central differences; a neighbour outside the domain is the mirror image of
// the cell itself (zero-flux boundary), so the one-sided difference is halved there
// (gb_integrals' rule).
Vec3 grad_difference(const Grid& g, const Box& b, const PetscScalar* u, const PetscInt ijk[3], int s,
                     int t) {
  Vec3 gr = {0, 0, 0};
  const int dof = g.dof();
  for (int d = 0; d < g.dim; ++d) {
    PetscInt lo[3] = {ijk[0], ijk[1], ijk[2]}, hi[3] = {ijk[0], ijk[1], ijk[2]};
    lo[d] = std::max<PetscInt>(ijk[d] - 1, 0);
    hi[d] = std::min<PetscInt>(ijk[d] + 1, g.N[d] - 1);
    const PetscScalar* ph = u + b.gindex(hi[0], hi[1], hi[2]) * dof;
    const PetscScalar* pl = u + b.gindex(lo[0], lo[1], lo[2]) * dof;
    gr[d] = ((ph[s] - ph[t]) - (pl[s] - pl[t])) / (2.0 * g.dx);
  }
  return gr;
}

// ADV-μ's difference of one slot (advmu_velocities' rule): central, one-sided at the boundary.
double slot_gradient(const Grid& g, const Box& b, const PetscScalar* u, const PetscInt ijk[3], int s,
                     int d) {
  const int dof = g.dof();
  const bool lo = ijk[d] > 0, hi = ijk[d] < g.N[d] - 1;
  PetscInt l[3] = {ijk[0], ijk[1], ijk[2]}, h[3] = {ijk[0], ijk[1], ijk[2]};
  if (lo) --l[d];
  if (hi) ++h[d];
  const double pl = u[b.gindex(l[0], l[1], l[2]) * dof + s], ph = u[b.gindex(h[0], h[1], h[2]) * dof + s];
  const double span = (lo && hi) ? 2.0 : ((lo || hi) ? 1.0 : 0.0);
  return span > 0 ? (ph - pl) / (span * g.dx) : 0.0;
}

// The GB cells of one cell: the pairs of slots with φ_s ≥ g_T, φ_sφ_t ≥ g_T (and the vapour
// at most gbp.vapour_max), with their grains; visit(s, t, ga, gb, w) per pair, in the order of
// gb_integrals (ascending slots).
template <class Visit>
void gb_pairs(const SweepWork& w, const PetscScalar* uc, PetscInt c, double phi_v,
              const GbParams& gbp, const OwnerFn& owner, const Vec3& x, Visit&& visit) {
  int act[64];
  int na = 0;
  const std::uint64_t* mk = w.bits(c);
  for (int q = 0; q < w.words && na < 64; ++q)
    for (std::uint64_t bits = mk[q] & (q == 0 ? ~std::uint64_t(1) : ~std::uint64_t(0)); bits && na < 64;
         bits &= bits - 1) {
      const int s = 64 * q + __builtin_ctzll(bits) - 1;
      if (uc[s] >= gbp.g_T) act[na++] = s;  // φ_sφ_t ≥ g_T needs φ_s ≥ g_T
    }
  if (na < 2 || phi_v > gbp.vapour_max) return;
  PetscInt grain[64];
  for (int a = 0; a < na; ++a) grain[a] = owner(c, act[a], x);
  for (int p = 0; p < na; ++p)
    for (int q = p + 1; q < na; ++q) {
      const double gg = uc[act[p]] * uc[act[q]];
      if (gg < gbp.g_T || grain[p] < 0 || grain[q] < 0) continue;
      visit(act[p], act[q], grain[p], grain[q], 4.0 * gg);
    }
}

}  // namespace

PetscErrorCode grain_sweep(const Grid& g, const ModelParams& m, Vec Uloc, SweepWork* w,
                           const OwnerFn& owner, size_t n_grains, const GrainSweepSpec& spec,
                           GrainSweepSums* out) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const PetscScalar* u;
  PetscCall(VecGetArrayRead(Uloc, &u));
  const size_t N = n_grains;
  const int dof = g.dof();
  const double dv = g.cell_volume();
  out->surface.assign(spec.surface ? 2 * N + 2 : 0, 0.0);
  out->advmu.assign(spec.advmu ? 6 * N : 0, 0.0);
  PairTable pairs;
  PetscCall(for_each_owned_cell(g, m, u, b, w, [&](PetscInt i, PetscInt j, PetscInt k, PetscInt c) {
    const SweepWork::Derived& dc = w->at(c);
    const std::uint64_t* mk = w->bits(c);
    if ((mk[0] >> 1) == 0 && w->words == 1) return;  // vapour only
    const PetscScalar* uc = u + c * dof;
    const Vec3 x = {g.x(0, i), g.x(1, j), g.dim == 3 ? g.x(2, k) : 0.0};
    const PetscInt ijk[3] = {i, j, k};
    if (spec.surface && dc.phi_v > 0)
      for (int q = 0; q < w->words; ++q)
        for (std::uint64_t bits = mk[q] & (q == 0 ? ~std::uint64_t(1) : ~std::uint64_t(0)); bits;
             bits &= bits - 1) {
          const int s = 64 * q + __builtin_ctzll(bits) - 1;
          const PetscInt gr = owner(c, s, x);
          if (gr < 0) continue;
          const double sw = surface_weight(dc.phi_v, uc[s], spec.surface_truncated, spec.gbp.g_T);
          if (sw == 0) continue;
          out->surface[2 * gr] += sw * dc.mu;
          out->surface[2 * gr + 1] += sw;
          out->surface[2 * N] += sw * dc.mu;
          out->surface[2 * N + 1] += sw;
        }
    if (spec.gb)
      gb_pairs(*w, uc, c, dc.phi_v, spec.gbp, owner, x,
               [&](int s, int t, PetscInt ga, PetscInt gb, double wgt) {
                 if (ga > gb) std::swap(ga, gb), std::swap(s, t);  // oriented from the lower id
                 const Vec3 gr = grad_difference(g, b, u, ijk, s, t);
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
    if (spec.advmu && dc.phi_v <= spec.gbp.vapour_max) {
      // Pairs of the grains present at the cell with φ_sφ_t ≥ g_T (advmu_velocities).
      int pres[64];
      int np = 0;
      for (int q = 0; q < w->words; ++q)
        for (std::uint64_t bits = mk[q] & (q == 0 ? ~std::uint64_t(1) : ~std::uint64_t(0)); bits && np < 64;
             bits &= bits - 1)
          pres[np++] = 64 * q + __builtin_ctzll(bits) - 1;
      for (int p = 0; p < np; ++p)
        for (int q = p + 1; q < np; ++q) {
          const int s1 = pres[p], s2 = pres[q];
          if (uc[s1] * uc[s2] < spec.gbp.g_T) continue;
          const PetscInt g1 = owner(c, s1, x), g2 = owner(c, s2, x);
          if (g1 < 0 || g2 < 0) continue;
          for (int d = 0; d < g.dim; ++d) {
            const double diff = slot_gradient(g, b, u, ijk, s1, d) - slot_gradient(g, b, u, ijk, s2, d);
            out->advmu[6 * g1 + d] += dc.mu * diff * dv;
            out->advmu[6 * g1 + 3 + d] += diff * dv;
            out->advmu[6 * g2 + d] -= dc.mu * diff * dv;
            out->advmu[6 * g2 + 3 + d] -= diff * dv;
          }
        }
    }
  }));
  PetscCall(VecRestoreArrayRead(Uloc, &u));
  MPI_Comm comm = PetscObjectComm((PetscObject)g.da);
  for (std::vector<double>* v : {&out->surface, &out->advmu})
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

PetscErrorCode gb_response(const Grid& g, const ModelParams& m, Vec Uloc, SweepWork* w,
                           const AdvectionField& adv, const GbParams& gbp,
                           const std::vector<Contact>& contacts, std::vector<double>* mean) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const Stencil st(g, b);
  const PetscScalar* u;
  PetscCall(VecGetArrayRead(Uloc, &u));
  const int K = g.K, n = K + 1, dof = g.dof(), words = (K + 1 + 63) / 64;
  const double dv = g.cell_volume();
  std::vector<int> active(n);
  std::vector<double> pc(n), dphi(n);
  PairTable pairs;
  const OwnerFn owner = [&](PetscInt c, int s, const Vec3&) { return adv.owner_of(c, s); };
  PetscCall(for_each_owned_cell(g, m, u, b, w, [&](PetscInt i, PetscInt j, PetscInt k, PetscInt c) {
    const SweepWork::Derived& dc = w->at(c);
    if ((w->bits(c)[0] >> 1) == 0 && words == 1) return;
    const PetscScalar* uc = u + c * dof;
    const Vec3 x = {g.x(0, i), g.x(1, j), g.dim == 3 ? g.x(2, k) : 0.0};
    bool rate_known = false;
    double rate = 0;
    gb_pairs(*w, uc, c, dc.phi_v, gbp, owner, x, [&](int, int, PetscInt ga, PetscInt gb, double wgt) {
      if (!rate_known) {
        // χ ∂μ/∂t of the advection alone: each active grain's −A_s outside λ, the derived
        // vapour −ΣA_s where active, else the grains' mean removed; the solid with
        // J = Σ h_s v_s (tests/unit/reference_mu_rate.hpp writes the same cell by cell).
        const FaceNeighbours f = st.faces(i, j, k);
        int na = 0;
        for (int q = 0; q < words; ++q) {
          std::uint64_t bits = w->bits(c)[q];
          for (int e = 0; e < f.count; ++e) bits |= w->bits(f.idx[e])[q];
          for (; bits; bits &= bits - 1) active[na++] = 64 * q + __builtin_ctzll(bits);
        }
        int nc = 1;
        bool vapour = false;
        double dcs = 0, mn = 0;
        pc[0] = dc.phi_v;
        dphi[0] = 0;
        for (int q = 0; q < na; ++q) {
          if (model::is_vapour(active[q])) {
            vapour = true;
            continue;
          }
          const int s = active[q] - 1;
          pc[nc] = uc[s];
          double div_phi, div_h;
          advective_divergence_pair(
              g, b, st, adv, s, [&](PetscInt cc) { return u[cc * dof + s]; },
              [&](PetscInt cc) {
                const SweepWork::Derived& dd = w->at(cc);
                model::Sums sm;
                sm.s1 = dd.s1;
                sm.s2 = dd.s2;
                return model::h_from_sums(sm, u[cc * dof + s]);
              },
              i, j, k, &div_phi, &div_h);
          dphi[nc] = -div_phi;
          mn += dphi[nc];
          dcs -= div_h;
          ++nc;
        }
        if (na >= 2) {
          mn = (!vapour && nc > 1) ? mn / (nc - 1) : 0.0;
          for (int a = 1; a < nc; ++a) {
            dphi[a] -= mn;
            dphi[0] -= dphi[a];  // the vapour, derived
          }
          double dhs = 0;
          for (int a = 0; a < nc; ++a) dhs += model::dh_solid(pc.data(), nc, a) * dphi[a];
          rate = dcs - dhs;
        }
        rate_known = true;
      }
      if (ga > gb) std::swap(ga, gb);
      PairSum& ps = pairs.at(ga, gb);
      ps.V += wgt * dv;
      ps.S += wgt * rate * dv;
    });
  }));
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
