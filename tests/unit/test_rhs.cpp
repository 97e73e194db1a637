// The discrete right-hand side: forces are the exact gradient of the discrete grand
// potential, λ keeps Σφ fixed, the c flux is conservative, the projection lands on the simplex.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "pfsinter/diagnostics.hpp"
#include "pfsinter/projection.hpp"
#include "pfsinter/rhs.hpp"
#include "pfsinter/scene.hpp"
#include "pfsinter/stable_step.hpp"

using namespace pfs;

namespace {

// A serial 2D box of nx × ny cells with a random multi-phase state (n = 4 phases), some of
// them zero in parts of the box so that the active sets differ from cell to cell.
struct SmallGrid {
  Grid g;
  Box b;
  CellCache cc;
  SmallGrid(int nx, int ny, unsigned seed) {
    g.dim = 2;
    g.nmax = 3;
    g.n_grains = 3;
    g.N[0] = nx;
    g.N[1] = ny;
    g.N[2] = 1;
    g.dx = 0.1;
    for (int d = 0; d < 3; ++d) {
      b.xs[d] = b.gs[d] = 0;
      b.xm[d] = b.gm[d] = g.N[d];
    }
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.05, 1.0);
    cc.n = 4;
    cc.phase.resize(nx * ny * 4);
    cc.mu.resize(nx * ny);
    cc.mob.resize(nx * ny);
    for (int c = 0; c < nx * ny; ++c) {
      double* p = &cc.phase[c * 4];
      double s = 0;
      for (int a = 0; a < 4; ++a) {
        p[a] = u(rng);
        if ((a == 3 && c % nx < nx / 2) || (a == 2 && c / nx == 0)) p[a] = 0;  // absent here
        s += p[a];
      }
      for (int a = 0; a < 4; ++a) p[a] /= s;
      cc.mu[c] = u(rng) - 0.5;
    }
    refresh_masks(&cc);
  }
};

}  // namespace

TEST(Forces, AreTheGradientOfTheDiscreteGrandPotential) {
  SmallGrid sg(6, 5, 11);
  const ModelParams m;
  const Stencil st(sg.g, sg.b);
  const double dv = sg.g.cell_volume();
  int checked = 0;
  for (PetscInt j = 0; j < 5; ++j)
    for (PetscInt i = 0; i < 6; ++i) {
      const PetscInt c = sg.b.gindex(i, j, 0);
      const FaceNeighbours f = st.faces(i, j, 0);
      int active[8];
      const int na = active_phases(sg.cc, c, f, active);
      double force[8];
      cell_forces(sg.cc, c, f, active, na, sg.g.dx, m, force);
      for (int q = 0; q < na; ++q) {
        const int a = active[q];
        double& v = sg.cc.phase[c * 4 + a];
        const double keep = v, h = 1e-6;
        // Ω at φ_a = keep + t h (the masks follow the perturbed values).
        auto omega = [&](double t) {
          double om, fe;
          v = keep + t * h;
          refresh_masks(&sg.cc);
          local_energies(sg.g, sg.b, m, sg.cc, &om, &fe);
          v = keep;
          refresh_masks(&sg.cc);
          return om;
        };
        // A phase absent at the cell (active through a neighbour) sits on the bound φ ≥ 0:
        // one-sided second-order difference there, central elsewhere.
        const double dO = keep > 0 ? (omega(1) - omega(-1)) / (2 * h)
                                   : (-3 * omega(0) + 4 * omega(1) - omega(2)) / (2 * h);
        const double fd = -dO / dv;
        EXPECT_NEAR(force[q], fd, 1e-6 * (1 + std::fabs(fd))) << "cell " << i << "," << j << " phase " << a;
        ++checked;
      }
    }
  EXPECT_GT(checked, 60);
}

TEST(Forces, PlanarProfileIsInEquilibrium) {
  // The continuum profile is an equilibrium of the continuum forces; on the grid the
  // two-phase force difference (what drives φ) is small compared with its parts.
  Grid g;
  g.dim = 2;
  g.nmax = 1;
  g.n_grains = 1;
  g.N[0] = 40;
  g.N[1] = 1;
  g.dx = 0.05;  // ε = 8Δx
  ModelParams m;
  m.eps = 0.4;
  Box b;
  for (int d = 0; d < 3; ++d) {
    b.xs[d] = b.gs[d] = 0;
    b.xm[d] = b.gm[d] = g.N[d];
  }
  CellCache cc;
  cc.n = 2;
  cc.phase.resize(80);
  cc.mu.assign(40, 0.0);
  cc.mob.assign(40, 0.0);
  for (int i = 0; i < 40; ++i) {
    const double p = model::profile((i + 0.5) * g.dx - 1.0, m.eps);
    cc.phase[2 * i] = 1 - p;
    cc.phase[2 * i + 1] = p;
  }
  refresh_masks(&cc);
  const Stencil st(g, b);
  double worst = 0, scale = 0;
  for (int i = 12; i < 28; ++i) {
    const FaceNeighbours f = st.faces(i, 0, 0);
    int active[2];
    const int na = active_phases(cc, i, f, active);
    ASSERT_EQ(na, 2);
    double force[2];
    cell_forces(cc, i, f, active, na, g.dx, m, force);
    worst = std::max(worst, std::fabs(force[1] - force[0]));
    scale = std::max(scale, 16.0 / (M_PI * M_PI) * m.gamma_s / m.eps);
  }
  EXPECT_LT(worst, 0.02 * scale);
}

// The projection treats every phase alike, the derived vapour included: φ' = max(φ − θ, 0),
// Σφ' = 1 (Euclidean projection onto the simplex). Hand cases, vapour = 1 − Σ slots.
static double vapour_of(const double* s, int K) {
  double sum = 0;
  for (int a = 0; a < K; ++a) sum += s[a];
  return 1.0 - sum;
}

TEST(Projection, OneNegativeValueShiftsAllOthersEqually) {
  double a[3] = {-0.01, 0.6, 0.3};  // vapour 0.11
  EXPECT_NEAR(project_cell(a, 3), 0.01, 1e-16);
  const double th = 0.01 / 3;  // (0.6 + 0.3 + 0.11 − 1)/3
  EXPECT_EQ(a[0], 0.0);
  EXPECT_NEAR(a[1], 0.6 - th, 1e-15);
  EXPECT_NEAR(a[2], 0.3 - th, 1e-15);
  EXPECT_NEAR(vapour_of(a, 3), 0.11 - th, 1e-15);  // the vapour pays its share, no more
}

TEST(Projection, TwoNegativeValues) {
  double a[4] = {-0.02, -0.01, 0.7, 0.2};  // vapour 0.13
  EXPECT_NEAR(project_cell(a, 4), 0.02, 1e-16);
  EXPECT_EQ(a[0], 0.0);
  EXPECT_EQ(a[1], 0.0);
  EXPECT_NEAR(a[2], 0.69, 1e-15);
  EXPECT_NEAR(a[3], 0.19, 1e-15);
  EXPECT_NEAR(vapour_of(a, 4), 0.12, 1e-15);
}

TEST(Projection, NegativeVapour) {
  double a[2] = {0.7, 0.35};  // vapour −0.05: the grains give up 0.025 each
  EXPECT_NEAR(project_cell(a, 2), 0.05, 1e-15);
  EXPECT_NEAR(a[0], 0.675, 1e-15);
  EXPECT_NEAR(a[1], 0.325, 1e-15);
  EXPECT_NEAR(vapour_of(a, 2), 0.0, 1e-15);
}

TEST(Projection, SmallPhaseLeavesTheActiveSet) {
  // θ = 0.1 from the three positive phases would make 0.05 negative: it drops to 0 and
  // θ = (0.9 + 0.35 − 1)/2 = 0.125 (the KKT point; clip-and-renormalise would give another).
  double a[3] = {-0.3, 0.05, 0.9};  // vapour 0.35
  project_cell(a, 3);
  EXPECT_EQ(a[0], 0.0);
  EXPECT_EQ(a[1], 0.0);
  EXPECT_NEAR(a[2], 0.775, 1e-15);
  EXPECT_NEAR(vapour_of(a, 3), 0.225, 1e-15);
}

TEST(Projection, FeasibleCellUntouchedBitForBit) {
  double ok[2] = {0.3, 0.2};  // vapour 0.5
  EXPECT_EQ(project_cell(ok, 2), 0.0);
  EXPECT_EQ(ok[0], 0.3);
  EXPECT_EQ(ok[1], 0.2);
  double gb[3] = {0.75, 0.25, 0.0};  // no vapour, an absent slot
  EXPECT_EQ(project_cell(gb, 3), 0.0);
  EXPECT_EQ(gb[0], 0.75);
  EXPECT_EQ(gb[1], 0.25);
  EXPECT_EQ(gb[2], 0.0);
}

TEST(Projection, RoundOffNegativesChangeNothingButThemselves) {
  double a[3] = {0.75, 0.25, -1e-17};  // a round-off negative slot, vapour 0 after rounding
  project_cell(a, 3);
  EXPECT_EQ(a[0], 0.75);
  EXPECT_EQ(a[1], 0.25);
  EXPECT_EQ(a[2], 0.0);
  // Two grains summing to 1 + 2.2e-16: the vapour is a round-off negative.
  double b[3] = {0.25, std::nextafter(std::nextafter(0.75, 1.0), 1.0), 0.0};
  const double b0[3] = {b[0], b[1], b[2]};
  EXPECT_LT(vapour_of(b, 3), 0.0);
  EXPECT_LT(project_cell(b, 3), 1e-15);
  for (int s = 0; s < 3; ++s) {
    EXPECT_GE(b[s], 0.0);
    EXPECT_NEAR(b[s], b0[s], 2e-16);
  }
  EXPECT_EQ(b[2], 0.0);  // an absent phase stays absent
  EXPECT_NEAR(vapour_of(b, 3), 0.0, 2e-16);
}

TEST(Scenes, GrainsOutsideTheDomainAreRejected) {
  Params p;
  p.run.scene = "two_particle";
  p.run.radius = 10;
  p.run.nx = 20;
  EXPECT_THROW(build_scene(p), InputError);
}

// A DMDA state for the parallel-safe pieces (rhs_evaluate, stable_step).
class DmdaTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const PetscInt n[3] = {70, 64, 1};
    ASSERT_EQ(grid_create(PETSC_COMM_WORLD, 2, n, 2, 2, 0.1, 1, &g), 0);
    ASSERT_EQ(DMCreateGlobalVector(g.da, &U), 0);
    ASSERT_EQ(DMCreateGlobalVector(g.da, &F), 0);
    ASSERT_EQ(DMCreateLocalVector(g.da, &Ul), 0);
    Params p;
    p.run.scene = "two_particle";
    p.run.radius = 14;
    p.run.distance = 11;  // a wide neck: GB cells without vapour in their stencil
    p.run.nx = 70;
    p.run.ny = 64;
    scene = build_scene(p);
    ASSERT_EQ(scene_initialise(scene, g, m, U), 0);
    // A non-uniform μ so that the solid flux is not zero.
    PetscScalar*** u;
    DMDAVecGetArrayDOF(g.da, U, &u);
    PetscInt xs, ys, xm, ym;
    DMDAGetCorners(g.da, &xs, &ys, nullptr, &xm, &ym, nullptr);
    for (PetscInt j = ys; j < ys + ym; ++j)
      for (PetscInt i = xs; i < xs + xm; ++i) u[j][i][g.conc()] += 0.05 * std::sin(0.3 * i + 0.2 * j);
    DMDAVecRestoreArrayDOF(g.da, U, &u);
    DMGlobalToLocal(g.da, U, INSERT_VALUES, Ul);
  }
  void TearDown() override {
    VecDestroy(&U);
    VecDestroy(&F);
    VecDestroy(&Ul);
    grid_destroy(&g);
  }
  Grid g;
  ModelParams m;
  Scene scene;
  Vec U = nullptr, F = nullptr, Ul = nullptr;
  RhsWork w;
};

TEST_F(DmdaTest, SolidFluxSumsToZeroAndPhaseRatesKeepTheSimplex) {
  ASSERT_EQ(rhs_evaluate(g, m, Ul, F, &w), 0);
  PetscScalar ***f, ***u;
  DMDAVecGetArrayDOF(g.da, F, &f);
  DMDAVecGetArrayDOF(g.da, Ul, &u);
  PetscInt xs, ys, xm, ym;
  DMDAGetCorners(g.da, &xs, &ys, nullptr, &xm, &ym, nullptr);
  auto vapour = [&](PetscInt j, PetscInt i) { return 1.0 - u[j][i][0] - u[j][i][1]; };
  double dc = 0, dcabs = 0;
  int gb_cells = 0;
  for (PetscInt j = std::max<PetscInt>(ys, 1); j < std::min<PetscInt>(ys + ym, g.N[1] - 1); ++j)
    for (PetscInt i = std::max<PetscInt>(xs, 1); i < std::min<PetscInt>(xs + xm, g.N[0] - 1); ++i) {
      // Where no vapour is in the stencil, λ over the two grains makes their rates cancel (both
      // stored: entries 0 and 1 are grains 0 and 1).
      const bool no_vapour = vapour(j, i) <= 1e-14 && vapour(j, i - 1) <= 1e-14 &&
                             vapour(j, i + 1) <= 1e-14 && vapour(j - 1, i) <= 1e-14 &&
                             vapour(j + 1, i) <= 1e-14;
      if (no_vapour && u[j][i][0] > 0.1 && u[j][i][1] > 0.1) {
        EXPECT_NEAR(f[j][i][0] + f[j][i][1], 0.0, 1e-9 * (std::fabs(f[j][i][0]) + 1));
        ++gb_cells;
      }
    }
  for (PetscInt j = ys; j < ys + ym; ++j)
    for (PetscInt i = xs; i < xs + xm; ++i) {
      dc += f[j][i][g.conc()];
      dcabs += std::fabs(f[j][i][g.conc()]);
    }
  DMDAVecRestoreArrayDOF(g.da, F, &f);
  DMDAVecRestoreArrayDOF(g.da, Ul, &u);
  double sum[3] = {dc, dcabs, static_cast<double>(gb_cells)}, gsum[3];
  MPI_Allreduce(sum, gsum, 3, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  EXPECT_GT(gsum[1], 1e-3);
  EXPECT_NEAR(gsum[0], 0.0, 1e-12 * gsum[1]);
  EXPECT_GT(gsum[2], 2.0);  // the scene does have GB cells away from the surface
}

TEST_F(DmdaTest, StableStepIsLimitedByTripleJunctionDiffusion) {
  StableStep s;
  ASSERT_EQ(stable_step(g, m, Ul, 1.0, 1e300, &w, &s), 0);
  // max M/χ lies between D_s (surface) and D_s + D_gb (triple junction).
  const double lo = 0.01 / (4 * (m.D_s + m.D_gb + m.D_vol)), hi = 0.01 / (4 * m.D_s);
  EXPECT_EQ(s.limit, "diffusion");
  EXPECT_GT(s.dt, lo);
  EXPECT_LT(s.dt, hi);
  EXPECT_NEAR(s.phase, 0.01 / 8 * m.tau_s / m.gamma_s, 1e-12);
  StableStep capped;
  ASSERT_EQ(stable_step(g, m, Ul, 1.0, 1e-6, &w, &capped), 0);
  EXPECT_EQ(capped.limit, "max_dt");
  EXPECT_EQ(capped.dt, 1e-6);
}

TEST_F(DmdaTest, DiagnosticsSumTheStoredSolidAmountAndFindTheBoundingBox) {
  Diagnostics d;
  ASSERT_EQ(compute_diagnostics(g, scene, m, Ul, &w, &d), 0);
  PetscScalar csum;
  VecStrideSum(U, g.conc(), &csum);
  EXPECT_GT(d.solid_amount, 0.0);
  EXPECT_NEAR(d.solid_amount, csum * g.cell_volume(), 1e-12 * d.solid_amount);
  EXPECT_GT(d.solid_volume, 0.0);
  EXPECT_GT(d.density, 0.3);
  EXPECT_LT(d.density, 1.0);
}
