// Per-boundary integrals on synthetic fields: a flat GB (area, normal, jump), the paper's
// 2×2 grains (masses, contacts, matrix, displacements), and the same numbers on any number of
// ranks.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "helpers.hpp"
#include "pfsinter/gb_integrals.hpp"
#include "pfsinter/phases.hpp"

using namespace pfs;
using namespace pfs::test;

namespace {

const double kEps = 0.4, kDx = 0.1;

// MODEL.md §3 planar profile, 0 → 1 across x = 0 over |x| ≤ π²ε/8.
double profile(double x) {
  const double h = M_PI * M_PI * kEps / 8.0;
  if (x <= -h) return 0.0;
  if (x >= h) return 1.0;
  return 0.5 * (1.0 + std::sin(4.0 * x / (M_PI * kEps)));
}

// φ of every grain (ids 0 .. n_grains − 1) at a point.
using PhaseFn = std::function<void(const Vec3&, double* phi)>;

// Grid of n_grains grains, all of which a cell may store, and the default (zero-flux) layout of
// grid.hpp.
Grid make_grid(MPI_Comm comm, int dim, std::array<PetscInt, 3> n, int n_grains) {
  Grid g;
  PetscInt nn[3] = {n[0], n[1], n[2]};
  grid_create(comm, dim, nn, n_grains, n_grains, kDx, 1, &g);
  return g;
}

// State with the grains' φ from f at the cell centres, each grain with φ > 0 stored (c = 0:
// not used here).
Vec fill_state(const Grid& g, const PhaseFn& f) {
  Vec v;
  DMCreateGlobalVector(g.da, &v);
  Box b;
  grid_box(g, &b);
  PetscScalar* a;
  VecGetArray(v, &a);
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        PetscScalar* cell = a + b.oindex(i, j, k) * g.dof();
        double phi[kMaxPhases], v[kMaxPhases];
        int ids[kMaxPhases], n = 0;
        f({g.x(0, i), g.x(1, j), g.dim == 3 ? g.x(2, k) : 0.0}, phi);
        for (int q = 0; q < g.n_grains; ++q)
          if (phi[q] > 0) ids[n] = q, v[n++] = phi[q];
        write_cell(g, cell, ids, v, n);
        cell[g.conc()] = 0.0;
      }
  VecRestoreArray(v, &a);
  return v;
}

Vec constant_jump(const Grid& g, double s, DM* dm1) {
  gb_jump_dm(g, dm1);
  Vec j;
  DMCreateGlobalVector(*dm1, &j);
  VecSet(j, s);
  return j;
}

// Flat GB through (3 + offset, Ly/2) with normal ∝ (1, −tilt) between the left grain (0) and
// the right grain (1), or the other way round (`swapped`); area = the plane's area inside the
// box.
struct FlatGb {
  int dim = 2;
  double offset = 0.0, tilt = 0.0;
  bool swapped = false;
};
void flat_gb_case(MPI_Comm comm, const FlatGb& k, std::vector<Contact>* c, double* area) {
  std::array<PetscInt, 3> n = {60, 40, k.dim == 3 ? 6 : 1};
  const double ly = n[1] * kDx, cosa = 1.0 / std::sqrt(1.0 + k.tilt * k.tilt);
  // swapped: grain 0 is the right one, grain 1 the left one.
  const PhaseFn f = [&](const Vec3& x, double* phi) {
    const double right = profile((x[0] - 3.0 - k.offset - k.tilt * (x[1] - 0.5 * ly)) * cosa);
    phi[k.swapped ? 0 : 1] = right;
    phi[k.swapped ? 1 : 0] = 1.0 - right;
  };
  Grid g = make_grid(comm, k.dim, n, 2);
  Vec st = fill_state(g, f);
  DM dm1;
  Vec jump = constant_jump(g, 0.05, &dm1);
  EXPECT_EQ(gb_contacts(g, st, jump, GbParams{kEps, 0.14}, c), 0);
  *area = ly / cosa * (k.dim == 3 ? n[2] * kDx : 1.0);
  VecDestroy(&jump);
  DMDestroy(&dm1);
  VecDestroy(&st);
  grid_destroy(&g);
}

}  // namespace

TEST(GbIntegrals, TruncatedLengthIsModelValue) {
  EXPECT_NEAR(gb_l0_truncated(0.4, 0.14), 0.384, 5e-4);  // MODEL.md §5.3
  EXPECT_NEAR(gb_l0_truncated(0.4, 0.14) / gb_l0(0.4), 0.778, 5e-4);
}

TEST(GbIntegrals, GridAlignedFlatBoundaryNormalJumpAndMeanArea) {
  // The band φφ ≥ g_T is only ~4.6 cells wide, so a grid-aligned GB's area depends on where
  // it sits inside a cell (docs/contacts.md); over the sub-cell offsets it averages out.
  for (int dim : {2, 3})
    for (bool swapped : {false, true}) {
      double sum = 0.0, area = 0.0;
      const int n_off = 10;  // offsets k/10 of a cell: the mean of a shifted Riemann sum is the integral
      for (int io = 0; io < n_off; ++io) {
        const double off = io / double(n_off);
        std::vector<Contact> c;
        flat_gb_case(PETSC_COMM_WORLD, FlatGb{dim, off * kDx, 0.0, swapped}, &c, &area);
        ASSERT_EQ(c.size(), 1u);
        EXPECT_EQ(c[0].a, 0);
        EXPECT_EQ(c[0].b, 1);
        EXPECT_NEAR(c[0].A, c[0].V / gb_l0(kEps), 1e-14);
        // Normal from grain 0 into grain 1: +x, or −x when grain 0 is the right-hand one.
        const double sign = swapped ? -1.0 : 1.0;
        EXPECT_NEAR(c[0].du[0], sign * gb_l0(kEps) * 0.05, 1e-12);
        EXPECT_NEAR(c[0].du[1], 0.0, 1e-12);
        EXPECT_GT(sign * c[0].nbar[0], 0.0);
        sum += c[0].area;
        if (dim == 2 && !swapped)
          PetscPrintf(PETSC_COMM_WORLD, "  aligned GB offset %.2f dx: area/geometric = %.4f\n", off, c[0].area / area);
      }
      EXPECT_NEAR(sum / n_off, area, 0.02 * area) << "dim " << dim;
    }
}

TEST(GbIntegrals, TiltedFlatBoundaryAreaWithinTwoPercent) {
  // Tilt so the plane crosses 5 cells over the box height: it samples all sub-cell offsets.
  for (int dim : {2, 3}) {
    const double tilt = 0.125;
    std::vector<Contact> c;
    double area = 0.0;
    flat_gb_case(PETSC_COMM_WORLD, FlatGb{dim, 0.0, tilt, false}, &c, &area);
    ASSERT_EQ(c.size(), 1u);
    PetscPrintf(PETSC_COMM_WORLD, "  tilted GB dim %d: area/geometric = %.4f\n", dim, c[0].area / area);
    EXPECT_NEAR(c[0].area, area, 0.02 * area) << "dim " << dim;
    const double cosa = 1.0 / std::sqrt(1.0 + tilt * tilt), l0s = gb_l0(kEps) * 0.05;
    EXPECT_NEAR(c[0].du[0], l0s * cosa, 0.01 * l0s);
    EXPECT_NEAR(c[0].du[1], -l0s * tilt * cosa, 0.01 * l0s);
  }
}

namespace {
// The paper's 2×2 (ids 0..3 = its 1..4; 0 1 along x, 2 3 above) centred at (2, 2); diagonal
// grains share cells around the centre but never reach φφ ≥ g_T (at most 1/16 there).
void square_phases(const Vec3& x, double* phi) {
  const double px = profile(x[0] - 2.0), py = profile(x[1] - 2.0);
  phi[0] = (1 - px) * (1 - py);
  phi[1] = px * (1 - py);
  phi[2] = (1 - px) * py;
  phi[3] = px * py;
}
void square_case(MPI_Comm comm, GrainTable* t, std::vector<Contact>* c) {
  Grid g = make_grid(comm, 2, {40, 40, 1}, 4);
  Vec st = fill_state(g, square_phases);
  DM dm1;
  Vec jump = constant_jump(g, 0.05, &dm1);
  *t = table_at(2, {{1, 1, 0}, {3, 1, 0}, {1, 3, 0}, {3, 3, 0}}, {});
  EXPECT_EQ(grain_table_update(g, st, t), 0);
  EXPECT_EQ(gb_contacts(g, st, jump, GbParams{kEps, 0.14}, c), 0);
  VecDestroy(&jump);
  DMDestroy(&dm1);
  VecDestroy(&st);
  grid_destroy(&g);
}
}  // namespace

TEST(GbIntegrals, Square2x2FromFields) {
  GrainTable t;
  std::vector<Contact> c;
  square_case(PETSC_COMM_WORLD, &t, &c);
  double total = 0;
  for (const auto& g : t.grains) {
    total += g.mass;
    EXPECT_NEAR(g.mass, 4.0, 0.02 * 4.0);
  }
  EXPECT_NEAR(total, 16.0, 1e-10);  // Σφ = 1 everywhere on a 4×4 domain
  EXPECT_LT(t.grains[0].x[0], 2.0);
  EXPECT_GT(t.grains[3].x[1], 2.0);
  ASSERT_EQ(c.size(), 4u);
  const PetscInt want[4][2] = {{0, 1}, {0, 2}, {1, 3}, {2, 3}};  // the paper's {C12, C13, C24, C34}
  const int axis[4] = {0, 1, 1, 0};
  const double l0s = gb_l0(kEps) * 0.05;
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(c[i].a, want[i][0]);
    EXPECT_EQ(c[i].b, want[i][1]);
    // Jump along the boundary's normal from a into b, magnitude close to l0·s.
    EXPECT_NEAR(c[i].du[axis[i]], l0s, 0.1 * l0s) << "pair " << i;
    EXPECT_NEAR(c[i].du[1 - axis[i]], 0.0, 0.1 * l0s) << "pair " << i;
  }
  label_components(c, &t);
  Displacements r;
  ASSERT_EQ(solve_on(PETSC_COMM_WORLD, t, c, ownership_metis(4, c, world_size()), DisplacementMethod::Lsqr, &r), 0);
  const std::vector<double> A = dense_c(4, c);
  for (int d = 0; d < 2; ++d) {
    std::vector<double> rhs;
    for (const auto& k : c) rhs.push_back(k.du[d]);
    const std::vector<double> u = dense_lsq(t, A, 4, rhs);
    for (int g = 0; g < 4; ++g) EXPECT_NEAR(r.lsqr[g][d], u[g], 1e-10);
  }
  // The grains approach: 0 moves right and up, 3 left and down.
  EXPECT_GT(r.lsqr[0][0], 0.4 * l0s);
  EXPECT_GT(r.lsqr[0][1], 0.4 * l0s);
  EXPECT_LT(r.lsqr[3][0], -0.4 * l0s);
  EXPECT_LT(r.lsqr[3][1], -0.4 * l0s);
}

TEST(GbIntegrals, SameOnAllRanks) {
  GrainTable tw, ts;
  std::vector<Contact> cw, cs;
  square_case(PETSC_COMM_WORLD, &tw, &cw);
  square_case(PETSC_COMM_SELF, &ts, &cs);
  ASSERT_EQ(cw.size(), cs.size());
  for (size_t i = 0; i < cw.size(); ++i) {
    EXPECT_EQ(cw[i].a, cs[i].a);
    EXPECT_EQ(cw[i].b, cs[i].b);
    EXPECT_NEAR(cw[i].V, cs[i].V, 1e-10 * cs[i].V);
    for (int d = 0; d < 2; ++d) EXPECT_NEAR(cw[i].du[d], cs[i].du[d], 1e-10 * std::fabs(cs[i].du[0] + cs[i].du[1]));
  }
  for (size_t g = 0; g < tw.grains.size(); ++g) {
    EXPECT_NEAR(tw.grains[g].mass, ts.grains[g].mass, 1e-10 * ts.grains[g].mass);
    EXPECT_NEAR(tw.grains[g].x[0], ts.grains[g].x[0], 1e-10);
  }
}
