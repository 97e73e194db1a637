#include "pfsinter/sweep.hpp"

#include <petsclog.h>

#include <algorithm>
#include <cmath>

#include "pfsinter/model.hpp"
#include "pfsinter/projection.hpp"
#include "pfsinter/stencil.hpp"

namespace pfs {

void SweepWork::resize(const Grid& g, const Box& b, PetscInt rows) {
  outer = g.dim - 1;
  planes = 2 * g.stencil_width + 1;
  plane_stride = g.dim == 2 ? b.gm[0] : b.gm[0] * b.gm[1];
  plane_size = g.dim == 2 ? b.gm[0] : std::min(rows, b.gm[1]) * b.gm[0];
  tile_first = 0;
  words = (g.K + 1 + 63) / 64;
  const size_t n = static_cast<size_t>(planes) * static_cast<size_t>(plane_size);
  if (ring.size() < n) ring.assign(n, Derived{});
  if (mask.size() < n * words) mask.assign(n * words, 0);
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

inline void set_bit(std::uint64_t* mask, int a) { mask[a >> 6] |= std::uint64_t(1) << (a & 63); }

}  // namespace

void sweep_fill_plane(const Grid& g, const Box& b, const ModelParams& m, const PetscScalar* u,
                      SweepWork* w, PetscInt p) {
  const int K = g.K, dof = g.dof(), words = w->words;
  const PetscInt ps = w->plane_size, first = (p - b.gs[w->outer]) * w->plane_stride + w->tile_first;
  const PetscInt base = w->plane_base[p - b.gs[w->outer]];
  for (PetscInt off = 0; off < ps; ++off) {
    const PetscScalar* uc = u + (first + off) * dof;
    SweepWork::Derived& d = w->ring[base + off];
    std::uint64_t* mk = &w->mask[static_cast<size_t>(base + off) * words];
    // One pass over the slots: their sum (the vapour), Σφ² and the mask, without branches
    // (an interface cell's slots are positive or not unpredictably).
    double ss = 0, sq = 0;
    if (words == 1) {
      std::uint64_t bits = 0;
      for (int s = 0; s < K; ++s) {
        const double q = uc[s];
        ss += q;
        sq += q * q;
        bits |= static_cast<std::uint64_t>(q > 0) << (1 + s);
      }
      mk[0] = bits;
    } else {
      for (int q = 0; q < words; ++q) mk[q] = 0;
      for (int s = 0; s < K; ++s) {
        const double q = uc[s];
        ss += q;
        sq += q * q;
        if (q > 0) set_bit(mk, 1 + s);
      }
    }
    double pv = 1.0 - ss;
    if (pv < 1e-14 && pv > -1e-14) pv = 0.0;  // vapour_fraction's snap
    if (pv > 0) mk[0] |= 1;
    const double s1 = pv + ss;
    sq += pv * pv;
    model::Sums sm;
    sm.s1 = s1;
    sm.s2 = 0.5 * (s1 * s1 - sq);
    double hs = 0, sg = 0, sgq = 0;
    for (int q = 0; q < words; ++q)
      for (std::uint64_t bits = mk[q] & (q == 0 ? ~std::uint64_t(1) : ~std::uint64_t(0)); bits;
           bits &= bits - 1) {
        const int a = 64 * q + __builtin_ctzll(bits);
        const double v = uc[a - 1];
        hs += model::h_from_sums(sm, v);
        sg += v;
        sgq += v * v;
      }
    d.phi_v = pv;
    d.hs = hs;
    d.s1 = sm.s1;
    d.s2 = sm.s2;
    d.mu = model::mu_from_c(m, uc[K], hs);
    d.mob = model::mobility_from_sums(m, pv, sg, sgq, hs);
  }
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
template <class Emit>
PetscErrorCode sweep(const Grid& g, const ModelParams& m, const PetscScalar* u, SweepWork* w,
                     const AdvectionField* adv, bool diffusion, const SweepExtras& x, Emit&& emit) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const Stencil st(g, b);
  const int n = g.K + 1, dof = g.dof(), words = (g.K + 1 + 63) / 64, od = g.dim - 1;
  const bool advect = adv && adv->active;
  const double inv_dx = 1.0 / g.dx, inv_dx2 = inv_dx * inv_dx;
  std::vector<int> list(n);
  // Values of the listed phases at the cell and its (up to 6) face neighbours, the forces.
  std::vector<double> vals(7 * static_cast<size_t>(n)), grad(n), force(n), chem(n), rate(n), a_s(n),
      scratch(4 * static_cast<size_t>(n)), sup(n), adv_rate(n);
  std::vector<int> iscratch(2 * static_cast<size_t>(n));
  auto value = [&](PetscInt c, int a) {
    return a == model::kVapour ? w->ring[w->ring_index(c)].phi_v : u[c * dof + (a - 1)];
  };
  double flops = 0;
  PetscCall(for_each_owned_cell(g, m, u, b, w, [&](PetscInt i, PetscInt j, PetscInt k, PetscInt c) {
        const PetscInt r0 = w->ring_index(c);
        const FaceNeighbours f = st.faces(i, j, k);
        // Face neighbours' ring slots: the same plane's ±stride, or the next plane's same spot.
        PetscInt rn[6];
        const PetscInt in_plane = r0 - w->plane_base[w->cur_plane];
        for (int q = 0; q < f.count; ++q) {
          const PetscInt delta = f.idx[q] - c;
          if (f.dir[q] == od)
            rn[q] = w->plane_base[w->cur_plane + (delta > 0 ? 1 : -1)] + in_plane;
          else
            rn[q] = r0 + delta;
        }
        int na = 0;
        for (int q = 0; q < words; ++q) {
          std::uint64_t bits = w->mask[static_cast<size_t>(r0) * words + q];
          for (int e = 0; e < f.count; ++e) bits |= w->mask[static_cast<size_t>(rn[e]) * words + q];
          for (; bits; bits &= bits - 1) list[na++] = 64 * q + __builtin_ctzll(bits);
        }
        CellRates cr;
        cr.na = na;
        cr.list = list.data();
        cr.vals = vals.data();
        cr.rate = rate.data();
        for (int a = 0; a < na; ++a) vals[a] = value(c, list[a]);
        const SweepWork::Derived& d0 = w->ring[r0];
        if (na == 0 || (na == 1 && model::is_vapour(list[0]))) {
          // Vapour only: M = 0 and h = 0 throughout the stencil, every rate is exactly zero.
          cr.kind = CellKind::Vapour;
        } else {
          double dc = 0;
          if (diffusion) {
            for (int q = 0; q < f.count; ++q) {
              const SweepWork::Derived& dn = w->ring[rn[q]];
              dc += 0.5 * (d0.mob + dn.mob) * (dn.mu - d0.mu);
            }
            dc *= inv_dx2;
            flops += 4.0 * f.count + 1;
          }
          if (na == 1) {
            // One grain, no vapour: its φ is 1 throughout, no φ rate and no net advection
            // (the same velocity on both faces of a constant field); only μ diffuses.
            cr.kind = CellKind::Bulk;
          } else {
            cr.kind = CellKind::Interface;
            const double* pn[6];
            for (int q = 0; q < f.count; ++q) {
              double* v = &vals[static_cast<size_t>(q + 1) * n];
              for (int a = 0; a < na; ++a) v[a] = value(f.idx[q], list[a]);
              pn[q] = v;
            }
            model::listed_forces(vals.data(), pn, f.count, list.data(), na, d0.mu, inv_dx, m,
                                 grad.data(), force.data(), chem.data());
            model::listed_support(vals.data(), pn, f.count, na, sup.data());
            model::listed_rates_supported(vals.data(), sup.data(), list.data(), na, force.data(),
                                          chem.data(), m, rate.data(), scratch.data(),
                                          iscratch.data());
            const double inv_te = 1.0 / (model::tau_listed(vals.data(), list.data(), na, m) * m.eps);
            for (int a = 0; a < na; ++a) rate[a] *= inv_te;
            flops += na * (18.0 * f.count + 45.0) + 10.0;
            if (advect) {
              // Grains' advection outside λ (model::advective_rates_supported).
              int grains = 0;
              for (int a = 0; a < na; ++a) {
                if (model::is_vapour(list[a])) continue;
                const int s = list[a] - 1;
                // The slot's φ, and the solid moving with its grains: J = Σ h_s v_s (the
                // excess form).
                double div_h;
                advective_divergence_pair(
                    g, b, st, *adv, s, [&](PetscInt cc) { return u[cc * dof + s]; },
                    [&](PetscInt cc) {
                      const SweepWork::Derived& dd = w->ring[w->ring_index(cc)];
                      model::Sums sm;
                      sm.s1 = dd.s1;
                      sm.s2 = dd.s2;
                      return model::h_from_sums(sm, u[cc * dof + s]);
                    },
                    i, j, k, &a_s[a], &div_h);
                ++grains;
                dc -= div_h;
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
        if (x.nan_cell && i == x.nan_ijk[0] && j == x.nan_ijk[1] && k == x.nan_ijk[2]) {
          cr.dc = NAN;
          if (cr.kind == CellKind::Vapour) cr.kind = CellKind::Bulk;
        }
        emit(b.oindex(i, j, k), c, cr);
  }));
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
  double loc[4] = {r->max_mob_over_chi, -r->min_tau_over_gamma, r->max_violation, r->nonfinite},
         glob[4];
  PetscCallMPI(MPI_Allreduce(loc, glob, 3, MPI_DOUBLE, MPI_MAX, PetscObjectComm((PetscObject)g.da)));
  PetscCallMPI(MPI_Allreduce(&loc[3], &glob[3], 1, MPI_DOUBLE, MPI_SUM, PetscObjectComm((PetscObject)g.da)));
  r->max_mob_over_chi = glob[0] / m.chi;
  r->min_tau_over_gamma = -glob[1];
  r->max_violation = glob[2];
  r->nonfinite = glob[3];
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
  const int K = g.K, dof = g.dof();
  PetscCall(sweep(g, m, u, w, adv, diffusion, x, [&](PetscInt o, PetscInt, const CellRates& cr) {
    PetscScalar* out = fa + o * dof;
    for (int s = 0; s < K; ++s) out[s] = 0.0;
    out[K] = cr.dc;
    if (cr.kind != CellKind::Interface) return;
    for (int a = 0; a < cr.na; ++a)
      if (!model::is_vapour(cr.list[a])) out[cr.list[a] - 1] = cr.rate[a];
  }));
  PetscCall(VecRestoreArrayRead(Uloc, &u));
  PetscCall(VecRestoreArray(F, &fa));
  PetscFunctionReturn(0);
}

PetscErrorCode fused_euler_step(const Grid& g, const ModelParams& m, Vec Uloc, Vec U, double dt,
                                SweepWork* w, const AdvectionField* adv, const SweepExtras& x,
                                StepReductions* out) {
  PetscFunctionBeginUser;
  const PetscScalar* u;
  PetscScalar* un;
  PetscCall(VecGetArrayRead(Uloc, &u));
  PetscCall(VecGetArray(U, &un));
  const int K = g.K, dof = g.dof();
  StepReductions r;
  double max_mob = 0;
  std::vector<double> nv(K + 1);
  std::vector<int> nl(K + 1);
  PetscCall(sweep(g, m, u, w, adv, true, x, [&](PetscInt o, PetscInt c, const CellRates& cr) {
    PetscScalar* cell = un + o * dof;
    const double* old = u + c * dof;
    if (cr.kind == CellKind::Vapour) return;  // nothing changes, M = 0
    const double cnew = old[K] + dt * cr.dc;
    if (!std::isfinite(cnew)) r.nonfinite += 1;
    cell[K] = cnew;
    if (cr.kind == CellKind::Bulk) {
      // φ unchanged: M is the one of the start of the step; one phase: no phase limit.
      max_mob = std::max(max_mob, w->ring[w->ring_index(c)].mob);
      return;
    }
    // New grain values of the listed slots (the others are zero and stay so).
    int ng = 0;
    double sum = 0, viol = 0;
    bool finite = true;
    for (int a = 0; a < cr.na; ++a) {
      if (model::is_vapour(cr.list[a])) continue;
      const double v = old[cr.list[a] - 1] + dt * cr.rate[a];
      finite = finite && std::isfinite(v);
      viol = std::max(viol, std::max(-v, v - 1.0));
      sum += v;
      nl[ng] = cr.list[a];
      nv[ng++] = v;
    }
    viol = std::max(viol, sum - 1.0);
    if (!finite) r.nonfinite += 1;
    r.max_violation = std::max(r.max_violation, viol);
    // The simplex projection on the listed slots: the others are zero, add nothing to its
    // sums and stay zero (θ ≥ 0), so this is project_cell of the whole cell to the bit.
    project_cell(nv.data(), ng);
    for (int a = 0; a < ng; ++a) cell[nl[a] - 1] = nv[a];
    // The new state's reductions, from its non-zero phases exactly as the next fill sees them.
    double vs = 0;
    for (int s = 0; s < ng; ++s) vs += nv[s];
    double pv = 1.0 - vs;
    if (pv < 1e-14 && pv > -1e-14) pv = 0.0;
    double sv[64];
    int sl[64];
    std::vector<double> big_v;
    std::vector<int> big_l;
    double* vv = sv;
    int* ll = sl;
    if (ng + 1 > 64) {
      big_v.resize(ng + 1);
      big_l.resize(ng + 1);
      vv = big_v.data();
      ll = big_l.data();
    }
    int nz = 0;
    if (pv > 0) vv[nz] = pv, ll[nz++] = model::kVapour;
    for (int a = 0; a < ng; ++a)
      if (nv[a] > 0) vv[nz] = nv[a], ll[nz++] = nl[a];
    const CellState st = cell_state(vv, ll, nz, cnew, m);
    max_mob = std::max(max_mob, st.mob);
    r.min_tau_over_gamma = std::min(r.min_tau_over_gamma, st.tau_gamma);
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
  const int K = g.K, dof = g.dof();
  std::vector<double> vals(K + 1);
  std::vector<int> list(K + 1);
  StepReductions r;
  double max_mob = 0;
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const PetscScalar* uc = u + b.gindex(i, j, k) * dof;
        int nz = 0;
        const double pv = vapour_fraction(uc, K);
        if (pv > 0) vals[nz] = pv, list[nz++] = model::kVapour;
        for (int s = 0; s < K; ++s)
          if (uc[s] > 0) vals[nz] = uc[s], list[nz++] = 1 + s;
        const CellState st = cell_state(vals.data(), list.data(), nz, uc[K], m);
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
