// Advection operator and the sign conventions of the velocity models.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <vector>

#include "pfsinter/advection.hpp"
#include "pfsinter/model.hpp"
#include "pfsinter/scene.hpp"
#include "pfsinter/gb_integrals.hpp"
#include "pfsinter/grain_sweep.hpp"
#include "pfsinter/mdi_absorption.hpp"
#include "pfsinter/phases.hpp"
#include "pfsinter/relist.hpp"
#include "reference_mu_rate.hpp"
#include "pfsinter/rhs.hpp"
#include "pfsinter/velocity.hpp"

using namespace pfs;

TEST(Advection, LimitedSlopes) {
  EXPECT_EQ(limited_slope(1.0, -1.0, Limiter::VanLeer), 0.0);  // extremum: first order
  EXPECT_NEAR(limited_slope(1.0, 3.0, Limiter::VanLeer), 1.5, 1e-15);
  EXPECT_NEAR(limited_slope(1.0, 3.0, Limiter::Minmod), 1.0, 1e-15);
  EXPECT_NEAR(limited_slope(1.0, 3.0, Limiter::MC), 2.0, 1e-15);
  EXPECT_NEAR(limited_slope(-2.0, -1.0, Limiter::Minmod), -1.0, 1e-15);
  EXPECT_EQ(limited_slope(1.0, 3.0, Limiter::Upwind), 0.0);
  // A linear profile is reconstructed exactly by every limiter but upwind.
  for (Limiter l : {Limiter::Minmod, Limiter::VanLeer, Limiter::MC})
    EXPECT_NEAR(face_value(1.0, 2.0, 3.0, true, l), 2.5, 1e-15);
  EXPECT_EQ(face_value(0.0, 2.0, 3.0, false, Limiter::VanLeer), 2.0);
}

// The sweep's batched reconstruction equals face_value element by element, to round-off (the
// compiler may contract differently in the vectorised loop), extrema, plateaus, zero and
// negative differences included; a missing upstream cell passed as uu = u gives first order.
TEST(Advection, BatchedFaceValuesEqualFaceValue) {
  const int n = 400;
  std::vector<double> uu(n), u(n), d(n), f(n);
  unsigned s = 7;
  auto rnd = [&] { s = s * 1103515245u + 12345u; return ((s >> 8) % 1000) / 1000.0; };
  for (int i = 0; i < n; ++i) {
    uu[i] = rnd(), u[i] = rnd(), d[i] = rnd();
    if (i % 7 == 0) d[i] = u[i];                    // a plateau downwind
    if (i % 13 == 0) d[i] = 2 * u[i] - uu[i];       // a linear profile: a = b
    if (i % 17 == 0) uu[i] = u[i] + (u[i] - d[i]);  // a = −b: van Leer's a + b = 0
    if (i % 11 == 0) uu[i] = u[i];                  // a missing upstream cell (first order)
  }
  for (Limiter l : {Limiter::Upwind, Limiter::Minmod, Limiter::VanLeer, Limiter::MC}) {
    face_values(uu.data(), u.data(), d.data(), n, l, f.data());
    for (int i = 0; i < n; ++i) {
      const double want = face_value(uu[i], u[i], d[i], true, l);
      ASSERT_TRUE(std::isfinite(f[i])) << i;
      EXPECT_NEAR(f[i], want, 1e-15) << i;
      if (i % 11 == 0) EXPECT_EQ(f[i], face_value(0.0, u[i], d[i], false, l));
    }
  }
  // The slopes alone (listed_advection_unit's), and the limiters' oddness it relies on:
  // slope(−b, −a) = −slope(a, b) to the bit.
  std::vector<double> a(n), b(n), sl(n), neg(n), ma(n), mb(n);
  for (int i = 0; i < n; ++i) {
    a[i] = u[i] - uu[i], b[i] = d[i] - u[i];
    ma[i] = -b[i], mb[i] = -a[i];
  }
  for (Limiter l : {Limiter::Upwind, Limiter::Minmod, Limiter::VanLeer, Limiter::MC}) {
    limited_slopes(a.data(), b.data(), n, l, sl.data());
    limited_slopes(ma.data(), mb.data(), n, l, neg.data());
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(sl[i], limited_slope(a[i], b[i], l)) << i;
      EXPECT_EQ(neg[i], -sl[i]) << i;
    }
  }
}

// The sweep's and the response pass's advection (listed_advection, the faces of all listed
// phases from 13-row tables) equals the scalar reference advective_divergence at every cell of
// a small 3D grid, the domain's faces and corners included: velocities of both signs, a
// component at rest, every limiter, φ and h with plateaus and extrema. Rows outside the domain
// hold NaN (never read), and a phase without a velocity (the vapour) is left untouched.
TEST(Advection, ListedAdvectionEqualsTheScalarReference) {
  Grid g;
  const PetscInt N[3] = {6, 5, 7};
  ASSERT_EQ(grid_create(PETSC_COMM_WORLD, 3, N, 4, 4, 1.0, 2, &g), 0);
  Box b;
  ASSERT_EQ(grid_box(g, &b), 0);
  const Stencil st(g, b);
  const int n = 4;  // the vapour (no velocity) and grains 0, 1, 2
  AdvectionField adv;
  adv.active = true;
  adv.velocity = {{0.7, -0.3, 0.0}, {-1.1, 0.4, 0.25}, {0.0, 0.0, -0.6}};
  // q(phase, cell): plateaus (rounded to 0.25 on some cells) and extrema from a hash.
  auto q = [](int which, int a, PetscInt i, PetscInt j, PetscInt k) {
    const unsigned h = static_cast<unsigned>((i * 73856093) ^ (j * 19349663) ^ (k * 83492791) ^ (a * 2654435761u) ^ which);
    const double v = (h % 1000) / 1000.0;
    return (h >> 12) % 3 == 0 ? std::round(4 * v) / 4 : v;
  };
  std::vector<std::vector<double>> field(2 * n, std::vector<double>(static_cast<size_t>(b.ghosted_cells()), 0.0));
  for (PetscInt k = b.gs[2]; k < b.gs[2] + b.gm[2]; ++k)
    for (PetscInt j = b.gs[1]; j < b.gs[1] + b.gm[1]; ++j)
      for (PetscInt i = b.gs[0]; i < b.gs[0] + b.gm[0]; ++i)
        for (int a = 0; a < n; ++a)
          for (int which = 0; which < 2; ++which)
            field[2 * a + which][static_cast<size_t>(b.gindex(i, j, k))] = q(which, a, i, j, k);
  std::vector<double> tv(13 * n), th(13 * n), sv(n), sh(n);
  std::vector<const double*> vel = {nullptr, adv.v(0), adv.v(1), adv.v(2)};
  ListedFaces faces, unit_faces;
  faces.resize(n);
  unit_faces.resize(2 * n);
  std::vector<double> Fv(6 * n), Fh(6 * n);
  int cells = 0;
  for (Limiter l : {Limiter::Upwind, Limiter::Minmod, Limiter::VanLeer, Limiter::MC}) {
    adv.limiter = l;
    for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
      for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
        for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
          const PetscInt ijk[3] = {i, j, k};
          std::fill(tv.begin(), tv.end(), NAN);
          std::fill(th.begin(), th.end(), NAN);
          auto row = [&](int t, PetscInt c) {
            for (int a = 0; a < n; ++a) tv[t * n + a] = field[2 * a][c], th[t * n + a] = field[2 * a + 1][c];
          };
          const PetscInt c = b.gindex(i, j, k);
          row(0, c);
          const int offs[4] = {-1, -2, 1, 2};
          for (int d = 0; d < 3; ++d)
            for (int o = 0; o < 4; ++o)
              if (ijk[d] + offs[o] >= 0 && ijk[d] + offs[o] < N[d]) row(1 + 4 * d + o, c + offs[o] * st.stride(d));
          sv[0] = sh[0] = -7.0;  // the vapour's: not written
          listed_advection(g, ijk, tv.data(), th.data(), n, n, vel.data(), l, &faces, sv.data(), sh.data());
          EXPECT_EQ(sv[0], -7.0);
          EXPECT_EQ(sh[0], -7.0);
          for (int a = 1; a < n; ++a) {
            const double rv = advective_divergence(g, b, st, adv, a - 1, field[2 * a].data(), 1, i, j, k);
            const double rh = advective_divergence(g, b, st, adv, a - 1, field[2 * a + 1].data(), 1, i, j, k);
            ASSERT_TRUE(std::isfinite(sv[a]) && std::isfinite(sh[a])) << i << " " << j << " " << k;
            EXPECT_NEAR(sv[a] / g.dx, rv, 1e-14) << "phase " << a << " cell " << i << " " << j << " " << k;
            EXPECT_NEAR(sh[a] / g.dx, rh, 1e-14) << "phase " << a << " cell " << i << " " << j << " " << k;
          }
          // Per unit velocity, both upwind sides (MDi's response terms): Σ_d v_d F[σ(v_d)].
          listed_advection_unit(g, ijk, tv.data(), th.data(), n, n, l, &unit_faces, Fv.data(), Fh.data());
          for (int a = 1; a < n; ++a) {
            double uv = 0, uh = 0;
            for (int d = 0; d < 3; ++d) {
              const double v = vel[a][d];
              if (v == 0) continue;
              uv += v * Fv[6 * a + 2 * d + (v > 0 ? 0 : 1)];
              uh += v * Fh[6 * a + 2 * d + (v > 0 ? 0 : 1)];
            }
            EXPECT_NEAR(uv, sv[a], 1e-14) << "phase " << a << " cell " << i << " " << j << " " << k;
            EXPECT_NEAR(uh, sh[a], 1e-14) << "phase " << a << " cell " << i << " " << j << " " << k;
          }
          ++cells;
        }
  }
  EXPECT_EQ(cells, 4 * b.owned_cells());
  grid_destroy(&g);
}

namespace {

// Two particles (R = 10 voxels) with μ lowered (or raised) by `dmu` in a band around the GB.
struct PairState {
  Grid g;
  Scene scene;
  ModelParams m;
  Vec U = nullptr, Ul = nullptr;
  explicit PairState(double dmu) {
    Params p;
    p.run.scene = "two_particle";
    p.run.radius = 10;
    scene = build_scene(p);
    const int nmax = scene_phases_max(PETSC_COMM_WORLD, scene, p).nmax;
    grid_create(PETSC_COMM_WORLD, 2, scene.n, nmax, static_cast<PetscInt>(scene.grains.size()), m.dx, 2,
                &g);
    DMCreateGlobalVector(g.da, &U);
    DMCreateLocalVector(g.da, &Ul);
    scene_initialise(scene, g, m, U);
    const double xmid = 0.5 * (scene.grains[0].centre[0] + scene.grains[1].centre[0]);
    PetscScalar*** u;
    DMDAVecGetArrayDOF(g.da, U, &u);
    PetscInt xs, ys, xm, ym;
    DMDAGetCorners(g.da, &xs, &ys, nullptr, &xm, &ym, nullptr);
    for (PetscInt j = ys; j < ys + ym; ++j)
      for (PetscInt i = xs; i < xs + xm; ++i) {
        const double x = g.x(0, i), band = std::exp(-std::pow((x - xmid) / 0.3, 2));
        u[j][i][g.conc()] += m.chi * dmu * band;  // c = h_S + χμ: shifts μ by dmu·band
      }
    DMDAVecRestoreArrayDOF(g.da, U, &u);
  }
  // The reference passes' cache of the ghosted state (with the grains' h).
  void fill_cache(CellCache* cc) {
    DMGlobalToLocal(g.da, U, INSERT_VALUES, Ul);
    Box b;
    grid_box(g, &b);
    cc->want_h = true;
    const PetscScalar* u;
    VecGetArrayRead(Ul, &u);
    fill_cell_cache(g, b, m, u, cc);
    VecRestoreArrayRead(Ul, &u);
  }
  // Every cell also stores, at 0, its neighbours' grains (the general path's pre-step), so that
  // the right-hand side gives a rate to a grain the advection brings in.
  void relist() {
    double short_cells = 0;
    relist_state(g, U, Ul, &short_cells);
    EXPECT_EQ(short_cells, 0.0);
  }
  ~PairState() {
    VecDestroy(&U);
    VecDestroy(&Ul);
    grid_destroy(&g);
  }
  Vec3 velocity_difference(const MotionParams& mp, MotionReport* rep) {
    GrainMotion motion(PETSC_COMM_WORLD, mp);
    motion.init(g, scene, U);
    motion.update(g, m, U, Ul, 1e-5, rep);
    const auto& t = motion.table().grains;
    return {t[0].v[0] - t[1].v[0], t[0].v[1] - t[1].v[1], t[0].v[2] - t[1].v[2]};
  }
};

}  // namespace

TEST(VelocitySign, DepletedBoundaryPullsGrainsTogether) {
  PairState depleted(-0.5);  // μ_GB < μ̂
  for (MotionModel model : {MotionModel::MDi, MotionModel::AdvMu}) {
    MotionParams mp;
    mp.model = model;
    MotionReport rep;
    const Vec3 dv = depleted.velocity_difference(mp, &rep);
    // Grain 0 sits left of grain 1; n̂ points from 0 into 1 (+x): approach ⇔ v0 − v1 > 0.
    EXPECT_GT(dv[0], 0.0) << (model == MotionModel::MDi ? "MDi" : "ADV-mu");
    EXPECT_LT(std::fabs(dv[1]), 1e-6 * std::fabs(dv[0]));
  }
}

TEST(VelocitySign, EnrichedBoundaryPushesApartUnlessAbsorbOnly) {
  PairState enriched(+2.0);  // μ_GB well above μ̂
  MotionParams mp;
  mp.model = MotionModel::MDi;
  MotionReport rep;
  EXPECT_EQ(enriched.velocity_difference(mp, &rep)[0], 0.0);  // the default: absorb only
  mp.absorb_only = false;
  EXPECT_LT(enriched.velocity_difference(mp, &rep)[0], 0.0);  // emission allowed
}

TEST(VelocitySign, MomentumIsConserved) {
  PairState depleted(-0.5);
  for (MotionModel model : {MotionModel::MDi, MotionModel::AdvMu}) {
    MotionParams mp;
    mp.model = model;
    GrainMotion motion(PETSC_COMM_WORLD, mp);
    motion.init(depleted.g, depleted.scene, depleted.U);
    MotionReport rep;
    motion.update(depleted.g, depleted.m, depleted.U, depleted.Ul, 1e-5, &rep);
    double p = 0, scale = 0;
    for (const auto& gr : motion.table().grains) {
      p += gr.mass * gr.v[0];
      scale += gr.mass * std::fabs(gr.v[0]);
    }
    EXPECT_LT(std::fabs(p), 1e-10 * scale);
  }
}

TEST(Vacancies, VolumeFactorIsOmegaAvogadroOverMolarVolume) {
  EXPECT_NEAR(vacancy_volume_factor(1.22e-5), 1.22e-29 * 6.02214076e23 / 7.1e-6, 1e-12);
}

namespace {

// The GB's deficit χ(μ̂ − μ̄) of a two-grain state, μ̂ the surface mean (weights 4φ_Vφ_g), μ̄
// the GB mean of gb_contacts (weights 4φ_0φ_1 over φ_0φ_1 ≥ g_T).
double pair_deficit(PairState& st, Vec U) {
  const Grid& g = st.g;
  DMGlobalToLocal(g.da, U, INSERT_VALUES, st.Ul);
  Box b;
  grid_box(g, &b);
  CellCache cc;
  const PetscScalar* u;
  VecGetArrayRead(st.Ul, &u);
  fill_cell_cache(g, b, st.m, u, &cc);
  VecRestoreArrayRead(st.Ul, &u);
  DM dm1;
  Vec mu;
  gb_jump_dm(g, &dm1);
  DMCreateGlobalVector(dm1, &mu);
  PetscScalar* s;
  VecGetArray(mu, &s);
  double sw[2] = {0, 0};
  for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
    for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
      const PetscInt c = b.gindex(i, j, 0);
      const double* p = cc.phases(c);
      s[b.oindex(i, j, 0)] = cc.mu[c];
      const double w = 4 * p[0] * (p[1] + p[2]);
      sw[0] += w * cc.mu[c];
      sw[1] += w;
    }
  VecRestoreArray(mu, &s);
  MPI_Allreduce(MPI_IN_PLACE, sw, 2, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  std::vector<Contact> all;
  gb_contacts(g, U, mu, GbParams{st.m.eps, 0.14}, &all);
  VecDestroy(&mu);
  DMDestroy(&dm1);
  EXPECT_EQ(all.size(), 1u);
  return st.m.chi * (sw[0] / sw[1] - all.at(0).mean);
}

}  // namespace

// Constraint form with t_r ≪ Δt: the step's jump, advected, removes the whole deficit (to the
// linearisation of h_S); the relaxation form leaves (1 − f_Ω G′) of it, G′ < 1 the measured
// response.
TEST(Absorption, ConstraintStepRemovesTheDeficit) {
  PairState st(-0.05);  // a jump of 0.03 cells: the advection is close to linear in it
  const double dt = 1e-5;
  double g_prime = 0;
  for (AbsorptionForm form : {AbsorptionForm::Constraint, AbsorptionForm::Relaxation}) {
    MotionParams mp;
    mp.model = MotionModel::MDi;
    mp.absorption = form;
    mp.disp_limit = 1;
    GrainMotion motion(PETSC_COMM_WORLD, mp);
    motion.init(st.g, st.scene, st.U);
    MotionReport rep;
    motion.update(st.g, st.m, st.U, st.Ul, dt, &rep);
    ASSERT_EQ(rep.limit_factor, 1.0);
    const double before = pair_deficit(st, st.U);
    // One Euler step of the advection alone: the RHS with the velocities minus without.
    st.relist();
    Vec F0, F1, U1;
    VecDuplicate(st.U, &F0);
    VecDuplicate(st.U, &F1);
    VecDuplicate(st.U, &U1);
    RhsWork w;
    DMGlobalToLocal(st.g.da, st.U, INSERT_VALUES, st.Ul);
    rhs_evaluate(st.g, st.m, st.Ul, F1, &w, &motion.field());
    rhs_evaluate(st.g, st.m, st.Ul, F0, &w, nullptr);
    VecAXPY(F1, -1.0, F0);
    VecWAXPY(U1, dt, F1, st.U);
    const double after = pair_deficit(st, U1);
    VecDestroy(&F0);
    VecDestroy(&F1);
    VecDestroy(&U1);
    EXPECT_GT(before, 0.0);
    if (form == AbsorptionForm::Constraint) {
      // Measured: 0.0041 -> -7e-5 (μ̂ and the weights move a little with the surfaces).
      EXPECT_LT(std::fabs(after), 0.05 * before) << "deficit " << before << " -> " << after;
      g_prime = rep.gb_response_min;
      EXPECT_EQ(rep.gb_response_min, rep.gb_response_max);  // one boundary
      EXPECT_GT(g_prime, 0.1);
      EXPECT_LT(g_prime, 1.0);
      EXPECT_EQ(rep.unmeasured, 0);
    } else {
      // The paper's jump l0 f_Ω D is filled to G′ (measured 0.30 here): 72 % of D is left.
      const double left = 1 - vacancy_volume_factor(mp.omega) * g_prime;
      EXPECT_NEAR(after / before, left, 0.05) << "deficit " << before << " -> " << after;
    }
  }
}

TEST(Absorption, FractionSaturatesAtOneWhateverOmega) {
  EXPECT_EQ(absorbed_fraction(1e-5, 1e-8, 1.035), 1.0);
  EXPECT_EQ(absorbed_fraction(1e-5, 1e-8, 5.17), 1.0);
  EXPECT_NEAR(absorbed_fraction(1e-5, 1e-2, 1.035), 1.035 * 1e-3, 1e-6);  // rate regime
  EXPECT_NEAR(absorbed_fraction(1e-5, 1e-5, 0.5), 0.5 * (1 - std::exp(-1.0)), 1e-15);
}

// R_b from the trial: four boundaries measured (R = 2, 2, 2 and a fresh contact's 0.05), one
// whose jump stayed below 0.1 l0 and one with a response against its jump: those two take the
// mean of the measured (1.5125), and the fresh one the floor, 0.25 × that mean.
TEST(Absorption, ResponsesTakeTheMeanWhereUnmeasuredAndTheFloorWhereTiny) {
  const double l0 = 0.5;
  const std::vector<double> resp = {1.0, 1.5, -1.0, 0.025, 1.0, -0.5};
  const std::vector<double> jump = {0.5, 0.75, -0.5, 0.5, 0.01, 0.5};
  const std::vector<double> asked = {1, 1, -1, 1, 1, 1};
  ResponseCounts n;
  std::vector<double> R = boundary_responses(resp, jump, asked, l0, 0.25, &n);
  const double mean = (2.0 + 2.0 + 2.0 + 0.05) / 4;
  ASSERT_EQ(R.size(), 6u);
  EXPECT_EQ(R[0], 2.0);
  EXPECT_EQ(R[1], 2.0);
  EXPECT_EQ(R[2], 2.0);                 // closing: resp and jump both negative, measured
  EXPECT_DOUBLE_EQ(R[3], 0.25 * mean);  // the fresh contact: floored
  EXPECT_DOUBLE_EQ(R[4], mean);         // jump below 0.1 l0: unmeasured
  EXPECT_DOUBLE_EQ(R[5], mean);         // negative response: unmeasured
  EXPECT_EQ(n.unmeasured, 2);
  EXPECT_EQ(n.floored, 1);
  // Floor 0: as measured; nothing measured: the sharp GB's 1/l0 for all.
  R = boundary_responses(resp, jump, asked, l0, 0.0, &n);
  EXPECT_EQ(R[3], 0.05);
  EXPECT_EQ(n.floored, 0);
  R = boundary_responses({-1.0}, {0.5}, {1}, l0, 0.25, &n);
  EXPECT_EQ(R[0], 1 / l0);
  EXPECT_EQ(n.unmeasured, 1);
  EXPECT_EQ(n.mean, 1 / l0);
}

// -gb_response_interval: between measurements a boundary keeps its R (floored or not), one the
// last measurement did not see takes that measurement's mean and is counted.
TEST(MdiAbsorption, ReusedResponsesKeepEachBoundarysAndGiveNewOnesTheMean) {
  const std::map<BoundaryKey, double> last = {{{0, 1}, 2.0}, {{1, 2}, 0.5}, {{2, 5}, 3.0}};
  ResponseCounts n;
  const std::vector<double> R = reused_responses({{1, 2}, {0, 1}, {3, 4}, {2, 5}}, last, 1.75, &n);
  ASSERT_EQ(R.size(), 4u);
  EXPECT_EQ(R[0], 0.5);
  EXPECT_EQ(R[1], 2.0);
  EXPECT_EQ(R[2], 1.75);  // a fresh contact
  EXPECT_EQ(R[3], 3.0);
  EXPECT_EQ(n.unmeasured, 1);
  EXPECT_EQ(n.floored, 0);
  EXPECT_EQ(n.mean, 1.75);
}

TEST(SurfaceMean, WeightsOverAllCellsOrTheSurfaceRegion) {
  EXPECT_EQ(surface_weight(0.5, 0.5, false, 0.14), 1.0);
  EXPECT_NEAR(surface_weight(0.95, 0.05, false, 0.14), 0.19, 1e-15);  // a foot cell counts
  EXPECT_EQ(surface_weight(0.95, 0.05, true, 0.14), 0.0);             // ... unless truncated
  EXPECT_EQ(surface_weight(0.5, 0.5, true, 0.14), 1.0);
}

// -gb_vapour_max: the GB cells counted shrink to those with little or no vapour. Two particles
// at R = 10 voxels, t = 0: every GB cell touches the neck's vapour (the diffuse junction is as
// wide as the neck), so the core measure finds no boundary at all.
TEST(GbMeasure, VapourMaxKeepsTheCellsInsideTheSolid) {
  PairState st(0.0);
  GrainMotion motion(PETSC_COMM_WORLD, MotionParams{});
  motion.init(st.g, st.scene, st.U);
  std::vector<double> V;
  for (double vmax : {1.0, 0.05, 0.0}) {
    GbParams gp{st.m.eps, 0.14, vmax};
    std::vector<Contact> all;
    gb_contacts(st.g, st.U, nullptr, gp, &all);
    V.push_back(all.empty() ? 0.0 : all[0].V);
  }
  EXPECT_GT(V[0], 0.0);
  EXPECT_GT(V[1], 0.0);
  EXPECT_LT(V[1], 0.5 * V[0]);  // most of the paper's GB weight sits in cells with vapour
  EXPECT_EQ(V[2], 0.0);
}

// The response's advection (mdi_absorption.cpp) is the right-hand side's: χ dμ/dt from
// advection_mu_rate equals ċ − Σ ∂h_S/∂φ_a φ̇_a of rhs(with velocities) − rhs(without).
// With the support rule (-ghost_support, on by default) the RHS holds the inflow of a grain
// into cells where it is a trace below Θ, which the linear response does not: equal to 1e-10
// with the rule off, and within Θ of the largest rate with it on (the held inflow is a trace's).
namespace {
void response_against_rhs(double ghost_support, double tol);
}
TEST(Absorption, ResponseAdvectionIsTheRhsAdvection) { response_against_rhs(0.0, 1e-10); }
TEST(Absorption, TheSupportRuleMovesTheRhsAdvectionByATrace) { response_against_rhs(1e-3, 1e-3); }
namespace {
void response_against_rhs(double ghost_support, double tol) {
  PairState st(-0.05);
  st.m.ghost_support = ghost_support;
  MotionParams mp;
  mp.model = MotionModel::Imposed;
  GrainMotion motion(PETSC_COMM_WORLD, mp);
  motion.init(st.g, st.scene, st.U);
  MotionReport rep;
  motion.update(st.g, st.m, st.U, st.Ul, 1e-5, &rep);
  AdvectionField adv = motion.field();
  adv.velocity = {{3.0, 0.5, 0}, {-2.0, 0.25, 0}};  // approach, and some shear
  st.relist();
  const Grid& g = st.g;
  Box b;
  grid_box(g, &b);
  CellCache cc;
  st.fill_cache(&cc);
  DM dm1;
  Vec r;
  gb_jump_dm(g, &dm1);
  DMCreateGlobalVector(dm1, &r);
  advection_mu_rate(g, cc, adv, r);
  Vec F0, F1;
  VecDuplicate(st.U, &F0);
  VecDuplicate(st.U, &F1);
  RhsWork w;
  rhs_evaluate(g, st.m, st.Ul, F1, &w, &adv);
  rhs_evaluate(g, st.m, st.Ul, F0, &w, nullptr);
  VecAXPY(F1, -1.0, F0);
  const PetscScalar *f, *rr, *u;
  VecGetArrayRead(F1, &f);
  VecGetArrayRead(r, &rr);
  VecGetArrayRead(st.U, &u);
  double worst = 0, scale = 0;
  const int n = static_cast<int>(g.n_grains) + 1;
  for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
    for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
      const PetscInt o = b.oindex(i, j, 0);
      const double* p = cc.phases(b.gindex(i, j, 0));
      std::vector<double> dphi(n, 0.0);
      // The rates of the cell's stored grains (entry e holds grain ids[e]).
      int ids[kMaxPhases];
      const int ns = read_ids(g, u + o * g.dof(), ids);
      for (int e = 0; e < ns; ++e) dphi[1 + ids[e]] = f[o * g.dof() + g.value(e)], dphi[0] -= dphi[1 + ids[e]];
      double want = f[o * g.dof() + g.conc()];
      for (int a = 0; a < n; ++a) want -= model::dh_solid(p, n, a) * dphi[a];
      worst = std::max(worst, std::fabs(rr[o] - want));
      scale = std::max(scale, std::fabs(want));
    }
  VecRestoreArrayRead(F1, &f);
  VecRestoreArrayRead(r, &rr);
  VecRestoreArrayRead(st.U, &u);
  EXPECT_GT(scale, 1.0);
  EXPECT_LT(worst, tol * scale);
  VecDestroy(&F0);
  VecDestroy(&F1);
  VecDestroy(&r);
  DMDestroy(&dm1);
}
}  // namespace

// The one-pass grain sweep gives the integrals of gb_contacts (the reference, cell by cell):
// V, the GB mean of μ, the jump l0 Σ w μ n̂ / V and the mean normal; and gb_response the GB
// mean of advection_mu_rate's rate.
TEST(GrainSweep, EqualsTheReferenceGbIntegralsAndResponse) {
  PairState st(-0.05);
  MotionParams mp;
  mp.model = MotionModel::MDi;
  GrainMotion motion(PETSC_COMM_WORLD, mp);
  motion.init(st.g, st.scene, st.U);
  MotionReport rep;
  motion.update(st.g, st.m, st.U, st.Ul, 1e-5, &rep);
  const Grid& g = st.g;
  Box b;
  grid_box(g, &b);
  CellCache cc;
  st.fill_cache(&cc);
  DM dm1;
  Vec mu, r;
  gb_jump_dm(g, &dm1);
  DMCreateGlobalVector(dm1, &mu);
  DMCreateGlobalVector(dm1, &r);
  PetscScalar* s;
  VecGetArray(mu, &s);
  for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
    for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) s[b.oindex(i, j, 0)] = cc.mu[b.gindex(i, j, 0)];
  VecRestoreArray(mu, &s);
  const GbParams gp{st.m.eps, 0.14};
  std::vector<Contact> ref;
  gb_contacts(g, st.U, mu, gp, &ref);
  GrainSweepSpec spec;
  spec.gb = true;
  spec.moments = true;
  spec.gbp = gp;
  spec.response = true;
  spec.limiter = motion.field().limiter;
  SweepWork w;
  GrainSweepSums sums;
  ASSERT_EQ(grain_sweep(g, st.m, st.Ul, &w, spec, &sums), 0);
  // The moments are grain_table_update's (its own pass over the global state), the one-grain
  // cells included.
  GrainTable want = motion.table(), got = want;
  ASSERT_EQ(grain_table_update(g, st.U, &want), 0);
  grain_table_set_moments(&got, sums.moments);
  for (size_t q = 0; q < want.grains.size(); ++q) {
    EXPECT_GT(want.grains[q].mass, 0.0);
    EXPECT_NEAR(got.grains[q].mass, want.grains[q].mass, 1e-12 * want.grains[q].mass);
    for (int d = 0; d < 2; ++d) EXPECT_NEAR(got.grains[q].x[d], want.grains[q].x[d], 1e-12 * g.dx * g.N[0]);
  }
  ASSERT_EQ(sums.response_first.size(), 2u);
  EXPECT_GE(sums.response_first[1], 2u);  // at least the boundary's two grains
  ASSERT_EQ(ref.size(), 1u);
  ASSERT_EQ(sums.contacts.size(), 1u);
  const Contact &a = ref[0], &c = sums.contacts[0];
  EXPECT_EQ(a.a, c.a);
  EXPECT_EQ(a.b, c.b);
  EXPECT_NEAR(c.V, a.V, 1e-12 * a.V);
  EXPECT_NEAR(c.mean, a.mean, 1e-12 * std::fabs(a.mean));
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(c.du[d], a.du[d], 1e-12 * (std::fabs(a.du[0]) + std::fabs(a.du[1])));
    EXPECT_NEAR(c.nbar[d], a.nbar[d], 1e-12 * (std::fabs(a.nbar[0]) + std::fabs(a.nbar[1])));
  }
  // The response to trial velocities (approach and shear, then every sign reversed, and one
  // grain at rest): the terms of both upwind sides of every axis.
  AdvectionField adv = motion.field();
  for (const std::vector<Vec3>& vel : {std::vector<Vec3>{{3.0, 0.5, 0}, {-2.0, 0.25, 0}},
                                       std::vector<Vec3>{{-1.5, -0.75, 0}, {2.5, -0.5, 0}},
                                       std::vector<Vec3>{{0, 0, 0}, {1.0, -2.0, 0}}}) {
    adv.velocity = vel;
    advection_mu_rate(g, cc, adv, r);
    std::vector<Contact> rref;
    gb_contacts(g, st.U, r, gp, &rref);
    std::vector<double> resp;
    ASSERT_EQ(gb_response(sums, adv, &resp), 0);
    ASSERT_EQ(resp.size(), 1u);
    EXPECT_GT(std::fabs(rref[0].mean), 1e-3);
    EXPECT_NEAR(resp[0], rref[0].mean, 1e-10 * std::fabs(rref[0].mean)) << vel[0][0];
  }
  VecDestroy(&mu);
  VecDestroy(&r);
  DMDestroy(&dm1);
}
