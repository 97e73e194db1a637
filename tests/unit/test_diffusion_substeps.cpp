// The sub-cycled μ diffusion of -diffusion_substeps (diffusion_substeps.hpp): its substep
// count, one substep against the fused sweep's diffusion, the discrete heat equation in a bulk
// grain (exact), and ∫c with φ untouched.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "pfsinter/diffusion_substeps.hpp"
#include "pfsinter/model.hpp"
#include "pfsinter/phases.hpp"
#include "pfsinter/stable_step.hpp"
#include "pfsinter/sweep.hpp"
#include "row_grid.hpp"
#include "sphere_box.hpp"

using namespace pfs;

TEST(DiffusionSubsteps, CountIsTheLeastWithinTheLimit) {
  EXPECT_EQ(diffusion_substep_count(4.0, 1.0, 1.0), 4);      // exactly four limits: four
  EXPECT_EQ(diffusion_substep_count(4.0 * (1 + 1e-9), 1.0, 1.0), 5);
  EXPECT_EQ(diffusion_substep_count(0.3, 1.0, 1.0), 1);
  EXPECT_EQ(diffusion_substep_count(2.0, 1.0, 0.5), 4);      // -dt_factor shortens the substeps
  EXPECT_EQ(diffusion_substep_count(1.0, 1e300, 1.0), 1);    // no mobility anywhere
  EXPECT_EQ(diffusion_substep_count(1.0, 0.0, 1.0), 1);      // no limit known: one
}

namespace {

// A row of nx cells (2D grid, ny = 1), one ghost layer.
struct Row : RowGrid {
  Row(int nx, int nmax, PetscInt grains, double dx) { make(nx, nmax, grains, dx, 1); }
  ~Row() { destroy(); }
};

}  // namespace

// One substep over dt is the explicit Euler update of c by the sweep's own diffusion rate (the
// same face flux, the same derived μ and M), and φ and the ids stay as they were, bit for bit.
TEST(DiffusionSubsteps, OneSubstepIsTheSweepsDiffusion) {
  Row r(8, 2, 4, 0.25);
  r.set(0, {0}, {1.0}, 1.02);
  r.set(1, {0}, {0.95}, 0.97);
  r.set(2, {0, 1}, {0.6, 0.35}, 0.96);
  r.set(3, {1}, {0.9}, 0.93);
  r.set(4, {1}, {0.5}, 0.52);
  r.set(5, {1}, {0.1}, 0.11);
  r.set(6, {}, {}, 0.004);
  r.set(7, {}, {}, 0.0);
  const std::vector<double> before = r.values();
  Vec F;
  VecDuplicate(r.U, &F);
  DMGlobalToLocal(r.g.da, r.U, INSERT_VALUES, r.Ul);
  SweepWork w;
  ASSERT_EQ(rhs_sweep(r.g, r.m, r.Ul, F, &w, nullptr, true), 0);
  const PetscScalar* f;
  VecGetArrayRead(F, &f);
  const std::vector<double> rate(f, f + before.size());
  VecRestoreArrayRead(F, &f);
  VecDestroy(&F);
  DiffusionSubsteps sub;
  ASSERT_EQ(sub.setup(r.g), 0);
  const double dt = 2e-4;
  double bad = -1;
  ASSERT_EQ(sub.fill_start(r.g, r.m, r.U), 0);
  ASSERT_EQ(sub.apply(r.g, r.m, r.U, dt, 1, &bad), 0);
  EXPECT_EQ(bad, 0.0);
  const std::vector<double> after = r.values();
  const int dof = r.g.dof();
  double moved = 0;
  for (int i = 0; i < 8; ++i) {
    const int c = i * dof + r.g.conc();
    EXPECT_NEAR(after[c], before[c] + dt * rate[c], 1e-15) << "cell " << i;
    moved = std::max(moved, std::fabs(after[c] - before[c]));
    for (int e = 0; e < dof; ++e)
      if (e != r.g.conc()) EXPECT_EQ(after[i * dof + e], before[i * dof + e]) << "cell " << i;
  }
  EXPECT_GT(moved, 1e-6) << "the test state must diffuse";
  sub.destroy();
}

// Inside one grain (φ = 1, so h_S = 1 and M = χ D_vol) μ = (c − c_eq)/χ obeys the discrete heat
// equation: a cosine mode k of the zero-flux row is an eigenvector of the face stencil, so n
// substeps of τ multiply it by (1 − τ D_vol λ)^n, λ = (2 − 2 cos(πk/N))/Δx² (k = N/2: τ within
// the stable Δx²/(4 D_vol), where round-off in the other modes is not amplified).
TEST(DiffusionSubsteps, BulkGrainFollowsTheDiscreteHeatEquation) {
  const int N = 16, n = 3, k = N / 2;
  const double dx = 0.25;
  Row r(N, 1, 1, dx);
  const double chi = r.m.chi, ceq = r.m.c_solid_eq, D = r.m.D_vol;
  const double lambda = (2.0 - 2.0 * std::cos(M_PI * k / N)) / (dx * dx);
  const double tau = 0.3 / (D * lambda), amp = 0.05;
  ASSERT_LT(tau, dx * dx / (4 * D));
  auto mode = [&](int i) { return std::cos(M_PI * k * (i + 0.5) / N); };
  for (int i = 0; i < N; ++i) r.set(i, {0}, {1.0}, ceq + chi * amp * mode(i));
  DiffusionSubsteps sub;
  ASSERT_EQ(sub.setup(r.g), 0);
  double bad = -1;
  ASSERT_EQ(sub.fill_start(r.g, r.m, r.U), 0);
  ASSERT_EQ(sub.apply(r.g, r.m, r.U, n * tau, n, &bad), 0);
  const std::vector<double> after = r.values();
  const double factor = std::pow(1.0 - tau * D * lambda, n);
  for (int i = 0; i < N; ++i) {
    const double mu = (after[i * r.g.dof() + r.g.conc()] - ceq) / chi;
    EXPECT_NEAR(mu, amp * factor * mode(i), 1e-14) << "cell " << i;
  }
  sub.destroy();
}

// Many substeps across surfaces and a boundary keep Σc to round-off and flatten μ (no new
// extremum: each substep is within its stability limit).
TEST(DiffusionSubsteps, KeepsTheAmountAndFlattensMu) {
  Row r(10, 2, 3, 0.25);
  for (int i = 0; i < 10; ++i) {
    const double p = 0.5 + 0.5 * std::cos(0.7 * i);
    if (p > 1e-3) r.set(i, {i < 5 ? 0 : 2}, {p}, p * (1.0 + 0.02 * (i % 3)));
    else r.set(i, {}, {}, 0.001);
  }
  // Σc, the range of μ and the largest M/χ of a state.
  struct Stats {
    double sum = 0, lo = 1e300, hi = -1e300, max_mob = 0;
  };
  auto stats = [&](const std::vector<double>& u) {
    Stats st;
    for (int i = 0; i < 10; ++i) {
      SweepWork::Derived d;
      derive_cell(r.g, r.m, u.data() + i * r.g.dof(), &d);
      st.sum += u[i * r.g.dof() + r.g.conc()];
      st.lo = std::min(st.lo, d.mu);
      st.hi = std::max(st.hi, d.mu);
      st.max_mob = std::max(st.max_mob, d.mob / r.m.chi);
    }
    return st;
  };
  const Stats s0 = stats(r.values());
  const double limit = diffusion_limit(r.g, s0.max_mob);  // the stable substep of this state
  DiffusionSubsteps sub;
  ASSERT_EQ(sub.setup(r.g), 0);
  double bad = -1;
  ASSERT_EQ(sub.fill_start(r.g, r.m, r.U), 0);
  ASSERT_EQ(sub.apply(r.g, r.m, r.U, 40 * limit, 40, &bad), 0);
  const Stats s1 = stats(r.values());
  const double sum0 = s0.sum, sum1 = s1.sum, lo0 = s0.lo, lo1 = s1.lo, hi0 = s0.hi, hi1 = s1.hi;
  EXPECT_NEAR(sum1, sum0, 1e-15 * std::fabs(sum0));
  EXPECT_GE(lo1, lo0 - 1e-14);
  EXPECT_LE(hi1, hi0 + 1e-14);
  EXPECT_LT(hi1 - lo1, 0.9 * (hi0 - lo0)) << "40 substeps at the limit must flatten mu";
  sub.destroy();
}

// The start the fused step writes as it writes each cell (NewStateFields) is the one a pass over
// its new state derives, bit for bit, at vapour, bulk and interface cells, in lanes and strips
// and cell by cell, with c's diffusion in the step or not: a 3D box with two touching spheres and a third grain at their neck.
TEST(DiffusionSubsteps, TheFusedStepsStartIsItsNewStatesOwn) {
  Grid g;
  const PetscInt n[3] = {24, 16, 16};
  ASSERT_EQ(grid_create(PETSC_COMM_SELF, 3, n, 3, 3, 0.25, 2, &g), 0);
  Vec U, Ul;
  DMCreateGlobalVector(g.da, &U);
  DMCreateLocalVector(g.da, &Ul);
  ModelParams m;
  fill_sphere_box(g, U);
  const int dof = g.dof();
  for (const int config : {0, 1, 2, 3}) {  // strips on / off, with the diffusion of c or without
    const bool strips = config < 2, diffusion = config % 2 == 0;
    m.sweep_strips = strips;
    Vec V;
    VecDuplicate(U, &V);
    VecCopy(U, V);
    DMGlobalToLocal(g.da, V, INSERT_VALUES, Ul);
    const size_t cells = static_cast<size_t>(n[0] * n[1] * n[2]);
    std::vector<double> mob(cells, -1.0), mu(cells, -1.0);
    NewStateFields fields;
    fields.mob = mob.data(), fields.mu = mu.data();
    SweepWork w;
    StepReductions r;
    ASSERT_EQ(fused_euler_step(g, m, Ul, V, 1e-4, &w, nullptr, SweepExtras{}, &r, diffusion, fields), 0);
    EXPECT_EQ(r.nonfinite, 0.0);
    EXPECT_GT(w.lane_cells, 8.0) << "the box must fill lane batches";
    if (strips) EXPECT_GT(w.strip_cells, 8.0) << "and strips";
    const PetscScalar* v;
    VecGetArrayRead(V, &v);
    int vapour = 0, bulk = 0;
    for (size_t o = 0; o < cells; ++o) {
      SweepWork::Derived d;
      derive_stored(g, m, v + o * dof, &d);
      EXPECT_EQ(mob[o], d.mob) << "cell " << o;
      EXPECT_EQ(mu[o], d.mu) << "cell " << o;
      vapour += d.n == 0, bulk += d.n == 1 && d.phi_v == 0;
    }
    VecRestoreArrayRead(V, &v);
    EXPECT_GT(vapour, 100);
    EXPECT_GT(bulk, 100);
    VecDestroy(&V);
  }
  VecDestroy(&Ul);
  VecDestroy(&U);
  grid_destroy(&g);
}
