// The interface cells in vector lanes (interface_lanes.hpp) against the scalar listed functions
// the sweep calls for one cell (model.hpp, advection.hpp), lane by lane.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "pfsinter/advection.hpp"
#include "pfsinter/interface_lanes.hpp"
#include "pfsinter/model.hpp"
#include "pfsinter/projection.hpp"

namespace pfs {
namespace {

struct LaneCase {
  std::vector<int> list;                // ascending phases (vapour 0 first when listed)
  std::vector<std::vector<double>> v, h;  // [row][list position]
  std::vector<double> s1, s2;             // [row]: the row cell's sums, h follows from them
  double mu = 0, dc = 0;
};

// One cell's rates and dc as the scalar sweep computes them (sweep.cpp, the interface branch).
void scalar_rates(const LaneCase& c, int dim, const ModelParams& m, double dx, bool advect,
                  Limiter lim, const std::vector<std::vector<double>>& vel, std::vector<double>* rate,
                  double* dc) {
  const int na = static_cast<int>(c.list.size()), nf = 2 * dim;
  std::vector<double> tv(13 * na), th(13 * na);
  for (int t = 0; t < 13; ++t)
    for (int a = 0; a < na; ++a) tv[t * na + a] = c.v[t][a], th[t * na + a] = c.h[t][a];
  const double* pn[6];
  for (int q = 0; q < nf; ++q) pn[q] = &tv[(1 + 4 * (q / 2) + (q % 2 ? 2 : 0)) * na];
  std::vector<double> grad(na), force(na), chem(na), sup(na), scratch(4 * na), as(na), ar(na);
  std::vector<int> iscratch(2 * na);
  rate->assign(na, 0.0);
  model::listed_forces(tv.data(), pn, nf, c.list.data(), na, c.mu, 1.0 / dx, m, grad.data(),
                       force.data(), chem.data());
  model::listed_support(tv.data(), pn, nf, na, sup.data());
  model::listed_rates_supported(tv.data(), sup.data(), c.list.data(), na, force.data(), chem.data(),
                                m, rate->data(), scratch.data(), iscratch.data());
  const double inv_te = 1.0 / (model::tau_listed(tv.data(), c.list.data(), na, m) * m.eps);
  for (int a = 0; a < na; ++a) (*rate)[a] *= inv_te;
  *dc = c.dc;
  if (!advect) return;
  Grid g;
  g.dim = dim;
  g.dx = dx;
  for (int d = 0; d < 3; ++d) g.N[d] = d < dim ? 64 : 1;
  const PetscInt ijk[3] = {32, 32, dim == 3 ? 32 : 0};
  std::vector<const double*> v(na);
  for (int a = 0; a < na; ++a) v[a] = model::is_vapour(c.list[a]) ? nullptr : vel[c.list[a]].data();
  ListedFaces faces;
  faces.resize(na);
  std::vector<double> sv(na), sh(na);
  listed_advection(g, ijk, tv.data(), th.data(), na, na, v.data(), lim, &faces, sv.data(), sh.data());
  for (int a = 0; a < na; ++a) {
    if (!v[a]) continue;
    as[a] = sv[a] / dx;
    *dc -= sh[a] / dx;
  }
  model::advective_rates_supported(sup.data(), c.list.data(), na, as.data(), m, ar.data(), iscratch.data());
  for (int a = 0; a < na; ++a)
    if (!model::is_vapour(c.list[a])) (*rate)[a] += ar[a];
}

// Random interface cells: 1-4 of 9 grains, the vapour in half of them; per row a value for each
// listed phase, a fifth of them 0, and one grain in four a trace below -ghost_support in all
// rows (the support rule holds it).
LaneCase random_cell(std::mt19937& rng, std::mt19937& rng_sums) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  LaneCase c;
  if (u(rng) < 0.5) c.list.push_back(0);
  std::vector<int> grains = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  std::shuffle(grains.begin(), grains.end(), rng);
  const int ng = 1 + static_cast<int>(u(rng) * 4) + (c.list.empty() ? 1 : 0);
  for (int x = 0; x < std::min(ng, 4); ++x) c.list.push_back(grains[x]);
  std::sort(c.list.begin(), c.list.end());
  const int na = static_cast<int>(c.list.size());
  std::vector<bool> trace(na);
  for (int a = 0; a < na; ++a) trace[a] = c.list[a] != 0 && u(rng) < 0.25;
  c.v.assign(13, std::vector<double>(na));
  c.h.assign(13, std::vector<double>(na));
  c.s1.assign(13, 0.0);
  c.s2.assign(13, 0.0);
  for (int t = 0; t < 13; ++t) {
    for (int a = 0; a < na; ++a) {
      double x = u(rng) < 0.2 ? 0.0 : u(rng);
      if (trace[a]) x *= 1e-4;
      if (t == 0 && x == 0) x = trace[a] ? 3e-5 : 0.3;  // listed: positive at the cell
      c.v[t][a] = x;
    }
    // The row cell's sums over its listed values and one phase the cell does not list; h as
    // derive_cell takes it (0 where φ is not positive).
    const double extra = 0.3 * u(rng_sums);
    double sq = extra * extra;
    model::Sums s;
    s.s1 = extra;
    for (int a = 0; a < na; ++a) s.s1 += c.v[t][a], sq += c.v[t][a] * c.v[t][a];
    s.s2 = 0.5 * (s.s1 * s.s1 - sq);
    c.s1[t] = s.s1, c.s2[t] = s.s2;
    for (int a = 0; a < na; ++a) c.h[t][a] = c.v[t][a] > 0 ? model::h_from_sums(s, c.v[t][a]) : 0.0;
  }
  c.mu = 0.5 * (u(rng) - 0.5);
  c.dc = u(rng) - 0.5;
  return c;
}

void check_batches(int dim, bool advect, Limiter lim, unsigned seed) {
  std::mt19937 rng(seed), rng_sums(seed + 1000);  // the sums' own stream: the cells as before
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ModelParams m;
  m.eps = 4 * m.dx;
  std::vector<std::vector<double>> vel(10, std::vector<double>(3));
  for (auto& v : vel)
    for (int d = 0; d < 3; ++d) v[d] = u(rng) < -0.6 ? 0.0 : u(rng);  // some components 0
  int held = 0, compared = 0;
  for (int batch = 0; batch < 1600 / kLanes; ++batch) {
    LaneBatch b;
    b.dim = dim;
    b.ns = 0;
    int slot_of[10];
    std::fill(slot_of, slot_of + 10, -1);
    const int lanes = 1 + batch % kLanes;
    std::vector<LaneCase> cells;
    for (int l = 0; l < lanes; ++l) cells.push_back(random_cell(rng, rng_sums));
    // Slots in the order the cells name them (not ascending: lane_sort_slots orders them).
    for (int l = lanes - 1; l >= 0; --l)
      for (int p : cells[l].list)
        if (slot_of[p] < 0) slot_of[p] = b.ns, b.phase[b.ns++] = p;
    b.lanes = lanes;
    // Garbage everywhere a lane does not list a slot: the kernel must zero it.
    for (int s = 0; s < b.ns; ++s) {
      b.listed[s] = LaneV{};
      for (int t = 0; t < 13; ++t)
        for (int x = 0; x < kLanes; ++x) b.v[t][s][x] = 0.7 + 0.1 * x;
    }
    for (int l = 0; l < lanes; ++l) {
      const LaneCase& c = cells[l];
      for (size_t a = 0; a < c.list.size(); ++a) {
        const int s = slot_of[c.list[a]];
        b.listed[s][l] = 1.0;
        for (int t = 0; t < 13; ++t) b.v[t][s][l] = c.v[t][a];
      }
      for (int t = 0; t < 13; ++t) b.s1[t][l] = c.s1[t], b.s2[t][l] = c.s2[t];
      b.mu[l] = c.mu;
      b.dc[l] = c.dc;
    }
    lane_sort_slots(&b);
    for (int s = 0; s < b.ns; ++s) b.vel[s] = b.phase[s] == 0 ? nullptr : vel[b.phase[s]].data();
    lane_interface_rates(&b, m, m.dx, advect, lim);
    for (int l = 0; l < lanes; ++l) {
      std::vector<double> ref;
      double dc_ref;
      scalar_rates(cells[l], dim, m, m.dx, advect, lim, vel, &ref, &dc_ref);
      double scale = std::fabs(dc_ref);
      for (double r : ref) scale = std::max(scale, std::fabs(r));
      for (size_t a = 0; a < ref.size(); ++a) {
        if (cells[l].list[a] == 0) continue;  // the vapour's rate is not used
        const double got = b.rate[slot_of[cells[l].list[a]]][l];
        EXPECT_NEAR(got, ref[a], 1e-13 * scale) << "batch " << batch << " lane " << l << " phase "
                                               << cells[l].list[a];
        held += ref[a] == 0.0 && got == 0.0;
        ++compared;
      }
      EXPECT_NEAR(b.dc[l], dc_ref, 1e-13 * scale) << "batch " << batch << " lane " << l;
    }
  }
  EXPECT_GT(compared, 1000);
  EXPECT_GT(held, 20);  // the support rule was exercised (a trace held at 0)
}

TEST(InterfaceLanes, EqualTheScalarRates3D) {
  check_batches(3, false, Limiter::VanLeer, 1);
}
TEST(InterfaceLanes, EqualTheScalarRates2D) {
  check_batches(2, false, Limiter::VanLeer, 2);
}
TEST(InterfaceLanes, EqualTheScalarRatesAdvectedEveryLimiter) {
  const Limiter all[] = {Limiter::Upwind, Limiter::Minmod, Limiter::VanLeer, Limiter::MC};
  for (int k = 0; k < 4; ++k) {
    check_batches(3, true, all[k], 10 + k);
    check_batches(2, true, all[k], 20 + k);
  }
}

// The fused step's update of one cell as sweep.cpp writes it (φ + Δt rate, the departure from
// the simplex, project_cell, the new state's M and τ/γ_max), against lane_euler_update.
TEST(InterfaceLanes, EulerUpdateEqualsTheCellByCellUpdate) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ModelParams m;
  const int nmax = 3;
  int projected = 0, overflowed = 0, lanes_seen = 0;
  for (int batch = 0; batch < 2000 / kLanes; ++batch) {
    LaneBatch b;
    b.ns = 0;
    int slot_of[10];
    std::fill(slot_of, slot_of + 10, -1);
    std::vector<std::vector<int>> lists(kLanes);
    for (int l = 0; l < kLanes; ++l) {
      if (u(rng) < 0.5) lists[l].push_back(0);
      std::vector<int> grains = {1, 2, 3, 4, 5, 6, 7, 8, 9};
      std::shuffle(grains.begin(), grains.end(), rng);
      const int ng = 1 + static_cast<int>(u(rng) * 4);
      lists[l].insert(lists[l].end(), grains.begin(), grains.begin() + ng);
      std::sort(lists[l].begin(), lists[l].end());
      for (int p : lists[l])
        if (slot_of[p] < 0) slot_of[p] = b.ns, b.phase[b.ns++] = p;
    }
    for (int s = 0; s < b.ns; ++s) b.listed[s] = LaneV{}, b.v[0][s] = LaneV{} + 0.3, b.rate[s] = LaneV{} + 1.0;
    b.lanes = kLanes;
    const double dt = 0.01;
    std::vector<std::vector<double>> vals(kLanes), rates(kLanes);
    for (int l = 0; l < kLanes; ++l) {
      // Values near the simplex, rates that may push them off it (negative, or Σ > 1).
      double left = 1.0;
      for (int p : lists[l]) {
        const double v = p == 0 ? 0.2 : left * u(rng);
        if (p != 0) left -= v;
        vals[l].push_back(v);
        rates[l].push_back(40.0 * (u(rng) - 0.5));
        const int s = slot_of[p];
        b.listed[s][l] = 1.0, b.v[0][s][l] = v, b.rate[s][l] = rates[l].back();
      }
    }
    lane_sort_slots(&b);
    LaneUpdate up;
    lane_euler_update(b, m, dt, nmax, &up);
    for (int l = 0; l < kLanes; ++l) {
      std::vector<double> nv;
      std::vector<int> ids;
      double sum = 0, viol = 0;
      for (size_t a = 0; a < lists[l].size(); ++a) {
        if (lists[l][a] == 0) continue;
        const double v = vals[l][a] + dt * rates[l][a];
        viol = std::max(viol, std::max(-v, v - 1.0));
        sum += v;
        nv.push_back(v);
        ids.push_back(lists[l][a]);
      }
      viol = std::max(viol, sum - 1.0);
      projected += project_cell(nv.data(), static_cast<int>(nv.size())) > 0;
      EXPECT_EQ(up.viol[l], viol);
      EXPECT_EQ(up.nonfinite[l], 0);
      for (size_t a = 0; a < nv.size(); ++a)
        EXPECT_NEAR(up.nv[slot_of[ids[a]]][l], nv[a], 1e-15) << "batch " << batch << " lane " << l;
      std::vector<double> vv;
      std::vector<int> ll;
      double vs = 0;
      for (double v : nv)
        if (v > 0) vs += v;
      double pv = 1.0 - vs;
      if (pv < 1e-14 && pv > -1e-14) pv = 0.0;
      if (pv > 0) vv.push_back(pv), ll.push_back(0);
      for (size_t a = 0; a < nv.size(); ++a)
        if (nv[a] > 0) vv.push_back(nv[a]), ll.push_back(ids[a]);
      const int ngrains = static_cast<int>(vv.size()) - (pv > 0 ? 1 : 0);
      EXPECT_EQ(up.overflow[l] != 0, ngrains > nmax);
      ++lanes_seen;
      if (ngrains > nmax) {
        ++overflowed;
        continue;
      }
      // sweep.cpp's cell_state, from model.hpp's terms.
      double ss = 0, sq = 0;
      for (int a = pv > 0 ? 1 : 0; a < static_cast<int>(vv.size()); ++a) ss += vv[a], sq += vv[a] * vv[a];
      model::Sums sm;
      sm.s1 = (pv > 0 ? pv : 0.0) + ss;
      sm.s2 = 0.5 * (sm.s1 * sm.s1 - (sq + pv * pv));
      double hs = 0;
      for (int a = pv > 0 ? 1 : 0; a < static_cast<int>(vv.size()); ++a) hs += model::h_from_sums(sm, vv[a]);
      const double mob = model::mobility_from_sums(m, pv > 0 ? pv : 0.0, ss, sq, hs);
      EXPECT_NEAR(up.mob[l], mob, 1e-14 * std::fabs(mob) + 1e-300);
      const int n = static_cast<int>(vv.size());
      const double tg = n >= 2 ? model::tau_listed(vv.data(), ll.data(), n, m) / model::gamma_max_listed(ll.data(), n, m)
                               : 1e300;
      EXPECT_NEAR(up.tau_gamma[l], tg, 1e-14 * tg);
    }
  }
  EXPECT_GT(projected, 100);   // the projection was exercised
  EXPECT_GT(overflowed, 20);   // and the overflow flag
  EXPECT_GT(lanes_seen - overflowed, 500);
}

// A non-finite rate is flagged in its lane only.
TEST(InterfaceLanes, EulerUpdateFlagsANonFiniteLane) {
  LaneBatch b;
  b.ns = 2, b.lanes = kLanes;
  b.phase[0] = 1, b.phase[1] = 2;
  for (int s = 0; s < 2; ++s) b.listed[s] = LaneV{} + 1.0, b.v[0][s] = LaneV{} + 0.5, b.rate[s] = LaneV{};
  b.rate[1][kLanes - 1] = NAN;
  lane_sort_slots(&b);
  LaneUpdate up;
  lane_euler_update(b, ModelParams{}, 0.01, 6, &up);
  for (int l = 0; l < kLanes; ++l) EXPECT_EQ(up.nonfinite[l] != 0, l == kLanes - 1) << "lane " << l;
}

}  // namespace
}  // namespace pfs
