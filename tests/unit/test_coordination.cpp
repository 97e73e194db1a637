// Density box and coordination number (MODEL.md §7) against hand-counted cases.
#include <gtest/gtest.h>

#include <cmath>

#include "pfsinter/coordination.hpp"
#include "pfsinter/diagnostics.hpp"
#include "pfsinter/phases.hpp"
#include "pfsinter/scene.hpp"

using namespace pfs;

namespace {

// A 2D test scene of n × n cells (the test adds grains where it needs them).
Scene square_scene(PetscInt n) {
  Scene s;
  s.kind = "test";
  s.dim = 2;
  s.n[0] = s.n[1] = n;
  return s;
}

}  // namespace

TEST(SolidBox, InterpolatesTheOutermostHalfCrossings) {
  // Cell centres at 0.5, 1.5, ...: the ½ crossing between 0.25 (x = 1.5) and 0.75 (x = 2.5)
  // is at 2.0; the last cell at ½ exactly (x = 5.5) is the upper edge.
  const std::vector<std::vector<double>> prof = {{0, 0.25, 0.75, 1, 1, 0.5, 0}, {1, 1, 1}};
  Vec3 lo, hi;
  ASSERT_TRUE(solid_box_from_profiles(prof, 1.0, 0.5, &lo, &hi));
  EXPECT_NEAR(lo[0], 2.0, 1e-14);
  EXPECT_NEAR(hi[0], 5.5, 1e-14);
  EXPECT_EQ(lo[1], 0.0);  // solid up to the domain's faces
  EXPECT_EQ(hi[1], 3.0);
  EXPECT_FALSE(solid_box_from_profiles({{0, 0.4, 0.2}}, 1.0, 0.5, &lo, &hi));
}

namespace {

// n × n grains at unit spacing, touching their 4 lattice neighbours.
GrainTable lattice(int n, std::vector<std::pair<PetscInt, PetscInt>>* pairs) {
  GrainTable t;
  t.dim = 2;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      Grain g;
      g.id = j * n + i;
      g.x = {static_cast<double>(i), static_cast<double>(j), 0};
      t.grains.push_back(g);
      if (i > 0) pairs->emplace_back(g.id - 1, g.id);
      if (j > 0) pairs->emplace_back(g.id - n, g.id);
    }
  return t;
}

}  // namespace

TEST(Coordination, AveragesTheGrainsInsideTheShrunkBox) {
  std::vector<std::pair<PetscInt, PetscInt>> pairs;
  const GrainTable t = lattice(3, &pairs);
  const std::vector<char> present(9, 1);
  const Vec3 lo = {-0.5, -0.5, 0}, hi = {2.5, 2.5, 0};
  const Coordination all = coordination_from_pairs(pairs, present, t, lo, hi, 0.0);
  EXPECT_EQ(all.grains, 9);
  EXPECT_EQ(all.contacts, 12);
  EXPECT_EQ(all.inner, 9);
  EXPECT_NEAR(all.mean, 24.0 / 9.0, 1e-14);  // corners 2, edges 3, centre 4
  const Coordination inner = coordination_from_pairs(pairs, present, t, lo, hi, 1.0);
  EXPECT_EQ(inner.inner, 1);
  EXPECT_EQ(inner.mean, 4.0);
  const Coordination none = coordination_from_pairs(pairs, present, t, lo, hi, 2.0);
  EXPECT_EQ(none.inner, 0);
  EXPECT_TRUE(std::isnan(none.mean));
}

TEST(Coordination, LabelFieldOfAGridOfTouchingDiscs) {
  // 3 × 3 discs R = 1 at the two-particle distance 2R − π²ε/12 (a GB from t = 0); diagonal
  // pairs meet only across a pore.
  ModelParams m;
  Scene s = square_scene(72);
  const double R = 1.0, d = 2 * R - M_PI * M_PI * m.eps / 12, x0 = 3.6 - d;
  GrainTable t;
  t.dim = 2;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      GrainSpec gs;
      gs.centre[0] = x0 + i * d, gs.centre[1] = x0 + j * d, gs.radius = R;
      s.grains.push_back(gs);
      Grain gr;
      gr.id = j * 3 + i;
      gr.x = {gs.centre[0], gs.centre[1], 0};
      t.grains.push_back(gr);
    }
  Grid g;  // N_max 4: at most two grains share a point of the initial state
  ASSERT_EQ(grid_create(PETSC_COMM_WORLD, 2, s.n, 4, 9, m.dx, 1, &g), 0);
  Vec U, Ul;
  DMCreateGlobalVector(g.da, &U);
  DMCreateLocalVector(g.da, &Ul);
  ASSERT_EQ(scene_initialise(s, g, m, U), 0);
  DMGlobalToLocal(g.da, U, INSERT_VALUES, Ul);
  const double half = R;  // the box: x0 − R … x0 + 2d + R (the profile's ½ level is the surface)
  const Vec3 lo = {x0 - half, x0 - half, 0}, hi = {x0 + 2 * d + half, x0 + 2 * d + half, 0};
  Coordination all, centre;
  ASSERT_EQ(coordination_number(g, Ul, t, lo, hi, 0.0, &all), 0);
  EXPECT_EQ(all.grains, 9);
  EXPECT_EQ(all.contacts, 12);
  EXPECT_NEAR(all.mean, 24.0 / 9.0, 1e-14);
  ASSERT_EQ(coordination_number(g, Ul, t, lo, hi, 1.5 * R, &centre), 0);
  EXPECT_EQ(centre.inner, 1);
  EXPECT_EQ(centre.mean, 4.0);
  // The density's box from the same fields: the disc surfaces, within a cell.
  RhsWork w;
  Diagnostics diag;
  ASSERT_EQ(compute_diagnostics(g, s, m, Ul, &w, &diag), 0);
  ASSERT_TRUE(diag.box_found);
  for (int q = 0; q < 2; ++q) {
    EXPECT_NEAR(diag.box_lo[q], lo[q], 0.5 * g.dx) << "axis " << q;
    EXPECT_NEAR(diag.box_hi[q], hi[q], 0.5 * g.dx) << "axis " << q;
  }
  VecDestroy(&Ul);
  VecDestroy(&U);
  grid_destroy(&g);
}

TEST(Diagnostics, CountTheGrainsThatShareACell) {
  // 8 × 8 cells of one grain, except a cell with three grains (0.5, 0.3, 0.2: 0.2 beyond the two
  // largest) and one with four (0.25 each: 0.5 beyond them). Every cell's grains sum to 1.
  ModelParams m;
  const Scene s = square_scene(8);
  Grid g;
  ASSERT_EQ(grid_create(PETSC_COMM_WORLD, 2, s.n, 4, 4, m.dx, 1, &g), 0);
  Vec U, Ul;
  DMCreateGlobalVector(g.da, &U);
  DMCreateLocalVector(g.da, &Ul);
  PetscScalar*** u;
  DMDAVecGetArrayDOF(g.da, U, &u);
  PetscInt xs, ys, xm, ym;
  DMDAGetCorners(g.da, &xs, &ys, nullptr, &xm, &ym, nullptr);
  for (PetscInt j = ys; j < ys + ym; ++j)
    for (PetscInt i = xs; i < xs + xm; ++i) {
      const int ids[4] = {0, 1, 2, 3};
      double phi[4] = {1, 0, 0, 0};
      int n = 1;
      if (i == 2 && j == 3) phi[0] = 0.5, phi[1] = 0.3, phi[2] = 0.2, n = 3;
      if (i == 6 && j == 6) phi[0] = phi[1] = phi[2] = phi[3] = 0.25, n = 4;
      write_cell(g, u[j][i], ids, phi, n);
      u[j][i][g.conc()] = 1.0;
    }
  DMDAVecRestoreArrayDOF(g.da, U, &u);
  DMGlobalToLocal(g.da, U, INSERT_VALUES, Ul);
  RhsWork w;
  Diagnostics d;
  ASSERT_EQ(compute_diagnostics(g, s, m, Ul, &w, &d), 0);
  EXPECT_EQ(d.phases_max, 4);
  EXPECT_NEAR(d.minor_fraction, (0.2 + 0.5) / 64.0, 1e-14);
  VecDestroy(&U);
  VecDestroy(&Ul);
  grid_destroy(&g);
}
