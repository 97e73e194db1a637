// The sweep's shortcuts (sweep.cpp: a row's vapour and bulk cells classified at once on the
// ring's classes) give every cell the rates the general path gives it, to the bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "pfsinter/advection.hpp"
#include "pfsinter/phases.hpp"
#include "pfsinter/sweep.hpp"
#include "sphere_box.hpp"

using namespace pfs;

namespace {

// The fused step from the box's state, with the shortcuts or without: the new state, the new
// M and μ (NewStateFields, where `start`: the vapour cells are then handed over) and the
// reductions.
struct Result {
  std::vector<double> state, mob, mu;
  StepReductions red;
  double lanes = 0;
};
Result step(const Grid& g, Vec U0, const ModelParams& m, const AdvectionField* adv, bool shortcuts,
            bool start) {
  Result res;
  Vec U, Ul;
  VecDuplicate(U0, &U);
  VecCopy(U0, U);
  DMCreateLocalVector(g.da, &Ul);
  DMGlobalToLocal(g.da, U, INSERT_VALUES, Ul);
  PetscInt n;
  VecGetLocalSize(U, &n);
  const size_t cells = static_cast<size_t>(n / g.dof());
  res.mob.assign(cells, -1.0), res.mu.assign(cells, -1.0);
  NewStateFields fields;
  if (start) fields.mob = res.mob.data(), fields.mu = res.mu.data();
  SweepExtras x;
  x.shortcuts = shortcuts;
  SweepWork w;
  EXPECT_EQ(fused_euler_step(g, m, Ul, U, 1e-4, &w, adv, x, &res.red, true, fields), 0);
  res.lanes = w.lane_cells;
  const PetscScalar* u;
  VecGetArrayRead(U, &u);
  res.state.assign(u, u + n);
  VecRestoreArrayRead(U, &u);
  VecDestroy(&Ul);
  VecDestroy(&U);
  return res;
}

}  // namespace

// 2D and 3D boxes of touching spheres (vapour, bulk and interface cells next to each other
// along every axis), centred or moved so that bulk cells lie on the domain's faces (the first
// and the last, along every axis), without and with advection (the rows ±2), in strips and
// cell by cell, with the substeps' start written or not.
TEST(SweepShortcuts, EveryCellGetsTheGeneralPathsRates) {
  const double shifts[3][3] = {{0, 0, 0}, {-4, -5, -5}, {4, 5, 5}};
  for (const int dim : {2, 3})
    for (const auto& shift : shifts) {
      Grid g;
      const PetscInt n[3] = {24, 16, dim == 3 ? 16 : 1};
      ASSERT_EQ(grid_create(PETSC_COMM_SELF, dim, n, 3, 3, 0.25, 2, &g), 0);
      Vec U;
      DMCreateGlobalVector(g.da, &U);
      fill_sphere_box(g, U, shift);
      AdvectionField adv;
      adv.active = true;
      adv.velocity = {{0.3, -0.2, 0.1}, {-0.3, 0.1, 0.2}, {0.05, 0.2, -0.4}};
      std::vector<double> u0;  // the state before the step
      {
        const PetscScalar* u;
        PetscInt nu;
        VecGetLocalSize(U, &nu);
        VecGetArrayRead(U, &u);
        u0.assign(u, u + nu);
        VecRestoreArrayRead(U, &u);
      }
      for (const int config : {0, 1, 2, 3, 4}) {
        const bool advect = config % 2 == 1, strips = config < 2 || config == 4, start = config < 4;
        ModelParams m;
        m.sweep_strips = strips;
        const Result a = step(g, U, m, advect ? &adv : nullptr, true, start);
        const Result b = step(g, U, m, advect ? &adv : nullptr, false, start);
        SCOPED_TRACE(testing::Message() << dim << "D, shift " << shift[0] << ", advect " << advect
                                        << ", strips " << strips << ", start " << start);
        EXPECT_GT(a.lanes, 8.0) << "the box must fill lane batches";
        ASSERT_EQ(a.state.size(), b.state.size());
        const int dof = g.dof();
        int vapour = 0, bulk = 0, changed = 0, face_bulk = 0;
        for (size_t q = 0; q < a.state.size(); ++q) {
          EXPECT_EQ(a.state[q], b.state[q]) << "cell " << q / dof << " dof " << q % dof;
          changed += a.state[q] != u0[q];
        }
        for (size_t o = 0; o < a.mob.size(); ++o) {
          EXPECT_EQ(a.mob[o], b.mob[o]) << "cell " << o;
          EXPECT_EQ(a.mu[o], b.mu[o]) << "cell " << o;
          vapour += a.state[o * dof] == 0;  // no entry stored
          const bool is_bulk = a.state[o * dof + 1] == 0 && a.state[o * dof] == 1.0;
          bulk += is_bulk;
          const PetscInt i = static_cast<PetscInt>(o) % n[0], j = static_cast<PetscInt>(o) / n[0] % n[1],
                         k = static_cast<PetscInt>(o) / (n[0] * n[1]);
          face_bulk += is_bulk && (i == 0 || i == n[0] - 1 || j == 0 || j == n[1] - 1 ||
                                   (dim == 3 && (k == 0 || k == n[2] - 1)));
        }
        const int least = dim == 3 ? 100 : 20;
        EXPECT_GT(vapour, least) << "vapour cells";
        EXPECT_GT(bulk, least) << "bulk cells";
        EXPECT_GT(changed, least) << "values the step changed";
        if (shift[0] != 0) EXPECT_GT(face_bulk, 4) << "bulk cells on the domain's faces";
        EXPECT_EQ(a.red.max_mob_over_chi, b.red.max_mob_over_chi);
        EXPECT_EQ(a.red.min_tau_over_gamma, b.red.min_tau_over_gamma);
        EXPECT_EQ(a.red.max_violation, b.red.max_violation);
      }
      VecDestroy(&U);
      grid_destroy(&g);
    }
}

// A grain filling the whole box around a second one: bulk cells on every face of the domain,
// whose neighbours past the face (in memory: the next or last row, the next plane) hold the
// same grain. The shortcut's diffusion is the sum over the faces there are, as the general
// path's.
TEST(SweepShortcuts, BulkCellsOnTheDomainsFacesDiffuseOverTheirOwnFaces) {
  for (const int dim : {2, 3}) {
    Grid g;
    const PetscInt n[3] = {20, 12, dim == 3 ? 12 : 1};
    ASSERT_EQ(grid_create(PETSC_COMM_SELF, dim, n, 3, 2, 0.25, 2, &g), 0);
    Vec U;
    DMCreateGlobalVector(g.da, &U);
    PetscScalar* u;
    VecGetArray(U, &u);
    const int dof = g.dof();
    for (PetscInt k = 0; k < n[2]; ++k)
      for (PetscInt j = 0; j < n[1]; ++j)
        for (PetscInt i = 0; i < n[0]; ++i) {
          const double dz = dim == 3 ? k - 6.0 : 0.0;
          const double d = std::sqrt((i - 10.0) * (i - 10.0) + (j - 6.0) * (j - 6.0) + dz * dz);
          const double p = std::min(1.0, std::max(0.0, 0.5 - (d - 3.0) / 3.0));  // grain 1
          int ids[2] = {0, 1}, ns = 2;
          double v[2] = {1.0 - p, p};
          if (p <= 1e-3) ns = 1, v[0] = 1.0;
          if (1.0 - p <= 1e-3) ns = 1, ids[0] = 1, v[0] = 1.0;
          PetscScalar* cell = u + ((k * n[1] + j) * n[0] + i) * dof;
          write_cell(g, cell, ids, v, ns);
          cell[g.conc()] = 1.0 + 0.05 * std::sin(0.9 * i + 0.4 * j + 0.7 * k);  // μ differs everywhere
        }
    VecRestoreArray(U, &u);
    ModelParams m;
    const Result a = step(g, U, m, nullptr, true, false);
    const Result b = step(g, U, m, nullptr, false, false);
    SCOPED_TRACE(testing::Message() << dim << "D");
    ASSERT_EQ(a.state.size(), b.state.size());
    for (size_t q = 0; q < a.state.size(); ++q)
      EXPECT_EQ(a.state[q], b.state[q]) << "cell " << q / dof << " dof " << q % dof;
    VecDestroy(&U);
    grid_destroy(&g);
  }
}
