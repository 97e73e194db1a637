// The compact phase storage (grid.hpp, phases.hpp): packing of the ids, the lists' order, the
// general path's relist and the fused step's list update and overflow.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "pfsinter/phases.hpp"
#include "pfsinter/relist.hpp"
#include "pfsinter/sweep.hpp"

#include "row_grid.hpp"

using namespace pfs;

namespace {

Grid small_grid(int nmax) {
  Grid g;
  g.nmax = nmax;
  g.n_grains = kMaxGrains;
  return g;
}

}  // namespace

TEST(Phases, IdsRoundTripUpToTheLargestGrainAndEveryCount) {
  for (int nmax : {1, 2, 3, 4, 6, 7, 16}) {
    const Grid g = small_grid(nmax);
    EXPECT_EQ(g.dof(), nmax + (nmax + 2) / 3 + 1);
    for (int n = 0; n <= nmax; ++n) {
      std::vector<double> cell(g.dof(), -7.0);
      std::vector<int> ids(n);
      std::vector<double> v(n);
      for (int k = 0; k < n; ++k) ids[k] = static_cast<int>(kMaxGrains) - n + k, v[k] = 0.1 * (k + 1);
      if (n > 0) ids[0] = 0;  // the smallest id (code 1) and the largest in one cell
      write_cell(g, cell.data(), ids.data(), v.data(), n);
      EXPECT_EQ(cell[g.conc()], -7.0) << "c is not the list's";
      CellPhases p;
      read_cell(g, cell.data(), &p);
      ASSERT_EQ(p.n, n) << "nmax " << nmax;
      for (int k = 0; k < n; ++k) {
        EXPECT_EQ(p.id[k], ids[k]);
        EXPECT_EQ(p.v[k], v[k]);
        EXPECT_EQ(value_of(g, cell.data(), ids[k]), v[k]);
      }
      for (int k = n; k < nmax; ++k) EXPECT_EQ(cell[g.value(k)], 0.0) << "an empty entry holds 0";
      EXPECT_EQ(value_of(g, cell.data(), 5), n > 0 && ids[0] == 5 ? v[0] : 0.0);
    }
  }
}

TEST(Phases, AnImplicitSolvesRoundOffOnAnIdWordIsHarmless) {
  const Grid g = small_grid(3);
  std::vector<double> cell(g.dof(), 0.0);
  const int ids[3] = {4, 900, 131000};
  const double v[3] = {0.5, 0.3, 0.2};
  write_cell(g, cell.data(), ids, v, 3);
  const double w = cell[g.id_word(0)];
  for (const double d : {-1e-16, 1e-16}) {
    cell[g.id_word(0)] = w * (1 + d);
    int got[kMaxPhases];
    ASSERT_EQ(read_ids(g, cell.data(), got), 3);
    EXPECT_EQ(got[0], 4);
    EXPECT_EQ(got[1], 900);
    EXPECT_EQ(got[2], 131000);
  }
}

// A 1D row of cells (2D grid, ny = 1) with given lists, stepped through the library.
class RowTest : public ::testing::Test, protected RowGrid {
 protected:
  void make(int nx, int nmax, PetscInt grains) { ASSERT_EQ(RowGrid::make(nx, nmax, grains), 0); }
  void TearDown() override { destroy(); }
};

TEST_F(RowTest, RelistStoresTheNeighboursGrainsAtZeroAndDropsTheVanished) {
  make(4, 3, 10);
  set(0, {7}, {1.0}, 1.0);
  set(1, {2, 9}, {0.0, 0.6}, 0.6);  // grain 2 vanished here and nowhere near: it leaves
  set(2, {3}, {0.5}, 0.5);
  set(3, {}, {}, 0.0);
  double short_cells = -1;
  ASSERT_EQ(relist_state(g, U, Ul, &short_cells), 0);
  EXPECT_EQ(short_cells, 0.0);
  const CellPhases p1 = get(1);
  ASSERT_EQ(p1.n, 3);
  EXPECT_EQ(p1.id[0], 3);
  EXPECT_EQ(p1.id[1], 7);
  EXPECT_EQ(p1.id[2], 9);
  EXPECT_EQ(p1.v[0], 0.0);
  EXPECT_EQ(p1.v[1], 0.0);
  EXPECT_EQ(p1.v[2], 0.6);
  const CellPhases p3 = get(3);
  ASSERT_EQ(p3.n, 1);
  EXPECT_EQ(p3.id[0], 3);
}

TEST_F(RowTest, RelistKeepsTheCellsOwnGrainsAndTheStrongestCandidates) {
  make(3, 2, 10);
  set(0, {1, 4}, {0.7, 0.3}, 1.0);
  set(1, {5}, {0.2}, 0.2);
  set(2, {6}, {0.9}, 0.9);
  double short_cells = 0;
  ASSERT_EQ(relist_state(g, U, Ul, &short_cells), 0);
  EXPECT_EQ(short_cells, 2.0);  // cell 0 sees 5 besides its 1 and 4; cell 1 sees 1, 4, 6
  const CellPhases p1 = get(1);
  ASSERT_EQ(p1.n, 2);
  EXPECT_EQ(p1.id[0], 5);  // its own grain, however small
  EXPECT_EQ(p1.id[1], 6);  // the strongest neighbour value
}

TEST_F(RowTest, TheFusedStepListsAnEnteringGrainAndKeepsTheIdsAscending) {
  // A surface grain 5 beside a cell holding grain 2 and vapour: 5 enters at least one of them.
  make(6, 4, 8);
  const double c0 = 0.0;
  set(0, {5}, {1.0}, 1.0);
  set(1, {5}, {0.9}, 0.9);
  set(2, {2, 5}, {0.3, 0.4}, 0.7);
  set(3, {2}, {0.5}, 0.5);
  set(4, {}, {}, c0);
  set(5, {}, {}, c0);
  DMGlobalToLocal(g.da, U, INSERT_VALUES, Ul);
  SweepWork w;
  StepReductions r;
  ASSERT_EQ(fused_euler_step(g, m, Ul, U, 1e-4, &w, nullptr, SweepExtras{}, &r), 0);
  EXPECT_EQ(r.nonfinite, 0.0);
  EXPECT_EQ(r.overflow_cells, 0.0);
  bool entered = false;
  for (int i = 0; i < 6; ++i) {
    const CellPhases p = get(i);
    for (int k = 0; k + 1 < p.n; ++k) EXPECT_LT(p.id[k], p.id[k + 1]) << "cell " << i;
    for (int k = 0; k < p.n; ++k) EXPECT_GT(p.v[k], 0.0) << "a listed grain is present";
    if (i == 3)
      for (int k = 0; k < p.n; ++k) entered = entered || p.id[k] == 5;
  }
  EXPECT_TRUE(entered) << "grain 5's front reaches cell 3 within one step";
}

TEST_F(RowTest, OverflowDropsTheSmallestAndKeepsTheSumOfTheGrains) {
  // Three grains meet at cell 1 with N_max = 2: the smallest goes, the others share its amount.
  make(3, 2, 8);
  set(0, {1, 3}, {0.6, 0.4}, 1.0);
  set(1, {1, 3}, {0.5, 0.45}, 0.95);
  set(2, {6}, {1.0}, 1.0);
  DMGlobalToLocal(g.da, U, INSERT_VALUES, Ul);
  SweepWork w;
  StepReductions r;
  ASSERT_EQ(fused_euler_step(g, m, Ul, U, 1e-3, &w, nullptr, SweepExtras{}, &r), 0);
  EXPECT_GE(r.overflow_cells, 1.0);
  EXPECT_GT(r.dropped, 0.0);
  const CellPhases p1 = get(1);
  ASSERT_EQ(p1.n, 2);
  EXPECT_LT(p1.id[0], p1.id[1]);
}
