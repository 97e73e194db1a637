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

namespace pfs {
namespace {

struct LaneCase {
  std::vector<int> list;                // ascending phases (vapour 0 first when listed)
  std::vector<std::vector<double>> v, h;  // [row][list position]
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
LaneCase random_cell(std::mt19937& rng) {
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
  for (int t = 0; t < 13; ++t)
    for (int a = 0; a < na; ++a) {
      double x = u(rng) < 0.2 ? 0.0 : u(rng);
      if (trace[a]) x *= 1e-4;
      if (t == 0 && x == 0) x = trace[a] ? 3e-5 : 0.3;  // listed: positive at the cell
      c.v[t][a] = x;
      c.h[t][a] = x * x * (3 - 2 * x);
    }
  c.mu = 0.5 * (u(rng) - 0.5);
  c.dc = u(rng) - 0.5;
  return c;
}

void check_batches(int dim, bool advect, Limiter lim, unsigned seed) {
  std::mt19937 rng(seed);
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
    for (int l = 0; l < lanes; ++l) cells.push_back(random_cell(rng));
    // Slots in the order the cells name them (not ascending: lane_sort_slots orders them).
    for (int l = lanes - 1; l >= 0; --l)
      for (int p : cells[l].list)
        if (slot_of[p] < 0) slot_of[p] = b.ns, b.phase[b.ns++] = p;
    b.lanes = lanes;
    // Garbage everywhere a lane does not list a slot: the kernel must zero it.
    for (int s = 0; s < b.ns; ++s) {
      b.listed[s] = LaneV{};
      for (int t = 0; t < 13; ++t)
        for (int x = 0; x < kLanes; ++x) b.v[t][s][x] = 0.7 + 0.1 * x, b.h[t][s][x] = 0.4;
    }
    for (int l = 0; l < lanes; ++l) {
      const LaneCase& c = cells[l];
      for (size_t a = 0; a < c.list.size(); ++a) {
        const int s = slot_of[c.list[a]];
        b.listed[s][l] = 1.0;
        for (int t = 0; t < 13; ++t) b.v[t][s][l] = c.v[t][a], b.h[t][s][l] = c.h[t][a];
      }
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

}  // namespace
}  // namespace pfs
