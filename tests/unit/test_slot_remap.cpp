// Slot-mates that come too close are separated: one moves to a free slot, no mass is lost.
#include <gtest/gtest.h>

#include "pfsinter/grain_table.hpp"
#include "pfsinter/scene.hpp"
#include "pfsinter/slot_remap.hpp"

using namespace pfs;

namespace {

// ∫φ per grain, with each grain read from its own (current) slot.
std::vector<double> grain_masses(const Grid& g, Vec U, GrainTable* t) {
  grain_table_update(g, U, t);
  std::vector<double> m;
  for (const auto& gr : t->grains) m.push_back(gr.mass);
  return m;
}

}  // namespace

TEST(SlotRemap, CloseSlotMatesGetSeparatedSlotsWithoutLosingMass) {
  // Three discs R = 1.0 in a row: grains 0 and 2 share slot 0 but are pushed together to a
  // surface gap of 0.6 (< 2 interface widths ≈ 1.97); grain 1 (slot 1) sits far above them.
  ModelParams m;
  Scene s;
  s.kind = "test";
  s.dim = 2;
  s.n[0] = 80;
  s.n[1] = 70;
  s.K = 3;
  const double R = 1.0;
  GrainSpec a, b, c;
  a.centre[0] = 2.5, a.centre[1] = 2.0, a.radius = R, a.slot = 0;
  b.centre[0] = 5.1, b.centre[1] = 2.0, b.radius = R, b.slot = 0;
  c.centre[0] = 3.8, c.centre[1] = 5.8, c.radius = R, c.slot = 1;
  s.grains = {a, b, c};
  Grid g;
  ASSERT_EQ(grid_create(PETSC_COMM_WORLD, 2, s.n, s.K, m.dx, 1, &g), 0);
  Vec U;
  DMCreateGlobalVector(g.da, &U);
  ASSERT_EQ(scene_initialise(s, g, m, U), 0);
  GrainTable t;
  t.dim = 2;
  for (int i = 0; i < 3; ++i) {
    Grain gr;
    gr.id = i;
    gr.slot = s.grains[i].slot;
    for (int d = 0; d < 3; ++d) gr.x[d] = s.grains[i].centre[d];
    t.grains.push_back(gr);
  }
  const auto before = grain_masses(g, U, &t);
  Vec U0;
  VecDuplicate(U, &U0);
  VecCopy(U, U0);
  const double gap = 2 * M_PI * M_PI * m.eps / 4;
  ASSERT_LT(grain_surface_gap(t, 0, 1), gap);
  std::vector<RemapEvent> ev;
  int unresolved = -1;
  ASSERT_EQ(remap_close_slot_mates(g, U, &t, gap, &ev, &unresolved), 0);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].grain, 1);
  EXPECT_EQ(ev[0].from, 0);
  EXPECT_EQ(ev[0].to, 2);  // slot 1 holds grain 2 within the gap of grain 1: not free
  EXPECT_EQ(unresolved, 0);
  EXPECT_EQ(t.grains[1].slot, 2);
  const auto after = grain_masses(g, U, &t);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(after[i], before[i], 1e-12 * before[i]) << "grain " << i;
  // Σφ of every cell is unchanged (the vapour, and so c's meaning, stay as they were).
  PetscInt n;
  VecGetLocalSize(U, &n);
  const PetscScalar *u, *u0;
  VecGetArrayRead(U, &u);
  VecGetArrayRead(U0, &u0);
  double worst = 0;
  for (PetscInt q = 0; q < n / 4; ++q) {
    const double s1 = u[4 * q] + u[4 * q + 1] + u[4 * q + 2], s0 = u0[4 * q] + u0[4 * q + 1] + u0[4 * q + 2];
    worst = std::max(worst, std::fabs(s1 - s0));
    EXPECT_EQ(u[4 * q + 3], u0[4 * q + 3]);
  }
  VecRestoreArrayRead(U, &u);
  VecRestoreArrayRead(U0, &u0);
  EXPECT_LT(worst, 1e-15);
  // Nothing left to do: a second pass moves nobody.
  ASSERT_EQ(remap_close_slot_mates(g, U, &t, gap, &ev, &unresolved), 0);
  EXPECT_TRUE(ev.empty());
  VecDestroy(&U);
  VecDestroy(&U0);
  grid_destroy(&g);
}

TEST(SlotRemap, SlotMatesWithoutAFreeSlotAreListedWithTheirGap) {
  // Two discs in the only slot, 0.3 apart (less than one interface width ≈ 0.99): nowhere to
  // move, so the pair is reported with its gap (the run stops on such a pair, velocity.cpp).
  ModelParams m;
  Scene s;
  s.kind = "test";
  s.dim = 2;
  s.n[0] = 70;
  s.n[1] = 40;
  s.K = 1;
  GrainSpec a, b;
  a.centre[0] = 2.2, a.centre[1] = 2.0, a.radius = 1.0;
  b.centre[0] = 4.5, b.centre[1] = 2.0, b.radius = 1.0;
  s.grains = {a, b};
  Grid g;
  ASSERT_EQ(grid_create(PETSC_COMM_WORLD, 2, s.n, s.K, m.dx, 1, &g), 0);
  Vec U;
  DMCreateGlobalVector(g.da, &U);
  ASSERT_EQ(scene_initialise(s, g, m, U), 0);
  GrainTable t;
  t.dim = 2;
  for (int i = 0; i < 2; ++i) {
    Grain gr;
    gr.id = i;
    for (int d = 0; d < 3; ++d) gr.x[d] = s.grains[i].centre[d];
    t.grains.push_back(gr);
  }
  grain_table_update(g, U, &t);
  const double width = M_PI * M_PI * m.eps / 4;
  std::vector<RemapEvent> ev;
  std::vector<CloseMates> close;
  int unresolved = -1;
  ASSERT_EQ(remap_close_slot_mates(g, U, &t, 2 * width, &ev, &unresolved, &close), 0);
  EXPECT_TRUE(ev.empty());
  EXPECT_EQ(unresolved, 1);
  ASSERT_EQ(close.size(), 1u);
  EXPECT_EQ(close[0].a, 0);
  EXPECT_EQ(close[0].b, 1);
  EXPECT_LT(close[0].gap, width);
  EXPECT_NEAR(close[0].gap, grain_surface_gap(t, 0, 1), 1e-15);
  VecDestroy(&U);
  grid_destroy(&g);
}
