// The contact system C u = Δu: matrix structure, LSQR against a dense SVD solve, the linear
// fit's closed forms, momentum per component, rank and ordering independence.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

#include "helpers.hpp"
#include "pfsinter/packing.hpp"

using namespace pfs;
using namespace pfs::test;

namespace {

// The paper's 2×2 example (ids 0..3 = its 1..4): 0 1 along x, 2 3 above them.
std::vector<Vec3> square_2x2() { return {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}; }

std::vector<double> matrix_rows(Mat C, PetscInt nrows, PetscInt ncols) {
  std::vector<double> A(static_cast<size_t>(nrows * ncols), 0.0);
  std::vector<PetscInt> r(nrows), c(ncols);
  std::iota(r.begin(), r.end(), PetscInt(0));
  std::iota(c.begin(), c.end(), PetscInt(0));
  MatGetValues(C, nrows, r.data(), ncols, c.data(), A.data());
  return A;
}

}  // namespace

TEST(ContactSolver, Paper2x2MatrixAndDisplacements) {
  // Given jumps: grains of each boundary approach by δ along its normal.
  const double delta = 0.3;
  std::vector<Contact> c = {pair(0, 1, {delta, 0, 0}), pair(0, 2, {0, delta, 0}),
                            pair(1, 3, {0, delta, 0}), pair(2, 3, {delta, 0, 0})};
  sort_contacts(&c);
  GrainTable t = table_at(2, square_2x2(), c);
  ContactSolver s(PETSC_COMM_SELF);
  const Ownership own = ownership_natural(4, 1);
  const ContactSet cs = distribute(PETSC_COMM_SELF, 2, c, own);
  ASSERT_EQ(s.build(t, cs, own), 0);
  // The paper's printed x-matrix; its rows C13 and C24 carry the opposite sign, which the
  // paper notes is irrelevant when the normal has no x-component (zero right-hand side).
  const double paper[16] = {1, -1, 0, 0, -1, 0, 1, 0, 0, -1, 0, 1, 0, 0, 1, -1};
  const double flip[4] = {1, -1, -1, 1};
  const std::vector<double> A = matrix_rows(s.matrix(), 4, 4);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(A[i], flip[i / 4] * paper[i]) << "entry " << i;
  Displacements r;
  ASSERT_EQ(s.solve(t, cs, DisplacementMethod::Both, &r), 0);
  const double ux[4] = {delta / 2, -delta / 2, delta / 2, -delta / 2};
  const double uy[4] = {delta / 2, delta / 2, -delta / 2, -delta / 2};
  for (int g = 0; g < 4; ++g) {
    EXPECT_NEAR(r.lsqr[g][0], ux[g], 1e-12);
    EXPECT_NEAR(r.lsqr[g][1], uy[g], 1e-12);
    EXPECT_NEAR(r.linear[g][0], ux[g], 1e-12);
    EXPECT_NEAR(r.linear[g][1], uy[g], 1e-12);
  }
}

TEST(ContactSolver, Paper2x2InconsistentMatchesPaperMatrixDense) {
  // Inconsistent x-jumps: the least-squares answer of the paper's own matrix (dense SVD)
  // must equal ours although two row signs differ (their right-hand sides are zero).
  std::vector<Contact> c = {pair(0, 1, {1.0, 0, 0}), pair(0, 2, {0, 0, 0}), pair(1, 3, {0, 0, 0}),
                            pair(2, 3, {0.4, 0, 0})};
  GrainTable t = table_at(2, square_2x2(), c);
  Displacements r;
  ASSERT_EQ(solve_on(PETSC_COMM_SELF, t, c, ownership_natural(4, 1), DisplacementMethod::Lsqr, &r), 0);
  const std::vector<double> paper = {1, -1, 0, 0, -1, 0, 1, 0, 0, -1, 0, 1, 0, 0, 1, -1};
  const std::vector<double> u = dense_lsq(t, paper, 4, {1.0, 0, 0, 0.4});
  for (int g = 0; g < 4; ++g) EXPECT_NEAR(r.lsqr[g][0], u[g], 1e-12);
  EXPECT_GT(std::fabs(u[0] - u[1] - 1.0), 1e-3);  // really inconsistent: not solved exactly
}

TEST(ContactSolver, LinearChainUnequalSpacings) {
  // Chain 0-1-2-3-4 along x with unequal gaps; y has a 1e-9 wobble that must not create a
  // slope (guard DᵀD ≤ 1e-12 Σ DᵀD).
  const std::vector<Vec3> x = {{0, 0, 0}, {1, 1e-9, 0}, {3, 0, 0}, {3.5, -1e-9, 0}, {6, 0, 0}};
  const double du[4] = {0.1, 0.3, -0.2, 0.4};
  std::vector<Contact> c;
  for (int b = 0; b < 4; ++b) c.push_back(pair(b, b + 1, {du[b], 1e-3 * (b + 1), 0}));
  GrainTable t = table_at(2, x, c);
  Displacements r;
  ASSERT_EQ(solve_on(PETSC_COMM_WORLD, t, c, ownership_natural(5, world_size()), DisplacementMethod::Both, &r), 0);
  double sDdu = 0, sD = 0, sD2 = 0, sdu = 0;
  for (int b = 0; b < 4; ++b) {
    const double D = x[b][0] - x[b + 1][0];
    sDdu += D * du[b], sD += D, sD2 += D * D, sdu += du[b];
  }
  EXPECT_NEAR(r.lsqr[0][0] - r.lsqr[4][0], sdu, 1e-10);
  EXPECT_NEAR(r.linear[0][0] - r.linear[4][0], sDdu * sD / sD2, 1e-12);
  EXPECT_GT(std::fabs(sdu - sDdu * sD / sD2), 1e-2);  // the two really differ here
  for (int g = 0; g < 5; ++g) EXPECT_EQ(r.linear[g][1], 0.0);
  EXPECT_EQ(r.slope[1], 0.0);
}

namespace {
struct PackingCase {
  Packing p;
  GrainTable t;
  std::vector<Contact> c;
};
PackingCase packing_case(const std::string& name, double sigma, unsigned long long seed) {
  PackingCase k;
  k.p = read_cloud(std::string(PFS_PACKINGS_DIR) + "/" + name);
  k.c = geometric_contacts(k.p);
  study_rhs(k.p, 1.0, sigma, seed, 0.0, &k.c);
  k.t = packing_grains(k.p);
  label_components(k.c, &k.t);
  return k;
}
}  // namespace

TEST(ContactSolver, LsqrMatchesDenseSvdOn212) {
  PetscOptionsSetValue(nullptr, "-contact_ksp_rtol", "1e-14");
  const PackingCase k = packing_case("212particles.cloud", 1.0, 7);
  Displacements r;
  ASSERT_EQ(solve_on(PETSC_COMM_WORLD, k.t, k.c, ownership_metis(k.t.size(), k.c, world_size()), DisplacementMethod::Lsqr, &r), 0);
  PetscOptionsClearValue(nullptr, "-contact_ksp_rtol");
  const std::vector<double> A = dense_c(k.t.size(), k.c);
  for (int d = 0; d < 3; ++d) {
    std::vector<double> rhs;
    for (const auto& x : k.c) rhs.push_back(x.du[d]);
    const std::vector<double> u = dense_lsq(k.t, A, static_cast<PetscBLASInt>(k.c.size()), rhs);
    double diff = 0;
    for (size_t g = 0; g < u.size(); ++g) diff = std::max(diff, std::fabs(u[g] - r.lsqr[g][d]));
    EXPECT_LE(diff, 1e-8 * max_abs(r.lsqr, d)) << "dimension " << d;
    EXPECT_GT(max_abs(r.lsqr, d), 0.1);
  }
}

TEST(ContactSolver, SameOnAllRanksAndOrderings) {
  // WORLD (1 or 2 ranks, METIS) against SELF with a random column order: same result.
  PetscOptionsSetValue(nullptr, "-contact_ksp_rtol", "1e-14");
  const PackingCase k = packing_case("603particles.cloud", 0.5, 11);
  int size = 1;
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  Displacements rw, rs;
  ASSERT_EQ(solve_on(PETSC_COMM_WORLD, k.t, k.c, ownership_metis(k.t.size(), k.c, size), DisplacementMethod::Both, &rw), 0);
  Ownership shuffled = ownership_natural(k.t.size(), 1);
  std::shuffle(shuffled.position.begin(), shuffled.position.end(), std::mt19937_64(5));
  ASSERT_EQ(solve_on(PETSC_COMM_SELF, k.t, k.c, shuffled, DisplacementMethod::Both, &rs), 0);
  PetscOptionsClearValue(nullptr, "-contact_ksp_rtol");
  for (int d = 0; d < 3; ++d) {
    for (size_t g = 0; g < rw.lsqr.size(); ++g) {
      EXPECT_NEAR(rw.lsqr[g][d], rs.lsqr[g][d], 1e-10 * max_abs(rs.lsqr, d));
      EXPECT_NEAR(rw.linear[g][d], rs.linear[g][d], 1e-10 * max_abs(rs.linear, d));
    }
    EXPECT_NEAR(rw.rrmse[d], rs.rrmse[d], 1e-10 * rs.rrmse[d]);
  }
}

TEST(ContactSolver, IsolatedGrainsStayAndMomentumPerComponent) {
  const PackingCase k = packing_case("51particles.cloud", 1.0, 3);
  Displacements r;
  ASSERT_EQ(solve_on(PETSC_COMM_WORLD, k.t, k.c, ownership_metis(k.t.size(), k.c, world_size()), DisplacementMethod::Both, &r), 0);
  std::vector<PetscInt> count(k.t.grains.size(), 0);
  for (const auto& g : k.t.grains) count[g.component]++;
  PetscInt isolated = 0;
  for (const auto& g : k.t.grains)
    if (count[g.component] == 1) {
      isolated++;
      for (int d = 0; d < 3; ++d) {
        EXPECT_EQ(r.lsqr[g.id][d], 0.0);
        EXPECT_EQ(r.linear[g.id][d], 0.0);
      }
    }
  EXPECT_EQ(isolated, 1);  // the packing's README: one grain of 51 touches nobody
  for (const auto* u : {&r.lsqr, &r.linear})
    for (int d = 0; d < 3; ++d) {
      double mom = 0, mass = 0;
      for (const auto& g : k.t.grains) mom += g.mass * (*u)[g.id][d], mass += g.mass;
      EXPECT_NEAR(mom / mass, 0.0, 1e-12 * max_abs(*u, d));
    }
}

TEST(ContactSolver, RrmseUndefinedWhereTheRangeIsRoundOff) {
  // A chain along x: LSQR's y displacements are round-off (1e-14 of x's), z exactly zero.
  const std::vector<Vec3> lsqr = {{1.0, 1e-14, 0}, {-1.0, -2e-14, 0}, {0.5, 0, 0}};
  const std::vector<Vec3> lin = {{1.1, 1e-13, 0}, {-0.9, 0, 0}, {0.4, 3e-14, 0}};
  double rmse, rrmse;
  rmse_rrmse(lsqr, lin, 0, &rmse, &rrmse);
  EXPECT_NEAR(rmse, 0.1, 1e-12);
  EXPECT_NEAR(rrmse, 0.05, 1e-12);  // RMSE over the range 2
  for (int d : {1, 2}) {
    rmse_rrmse(lsqr, lin, d, &rmse, &rrmse);
    EXPECT_TRUE(std::isnan(rrmse)) << "dim " << d << ": rrmse " << rrmse;
  }
}

TEST(ContactSolver, RegularLatticesExactAtSigmaZero) {
  for (const char* kind : {"square", "hex", "cubic"}) {
    const Packing p = make_lattice(kind, 6);
    std::vector<Contact> c = geometric_contacts(p);
    study_rhs(p, 0.7, 0.0, 1, 0.0, &c);
    GrainTable t = packing_grains(p);
    label_components(c, &t);
    Displacements r;
    ASSERT_EQ(solve_on(PETSC_COMM_WORLD, t, c, ownership_metis(t.size(), c, world_size()), DisplacementMethod::Both, &r), 0);
    for (int d = 0; d < p.dim; ++d) {
      EXPECT_LE(r.rrmse[d], 1e-10) << kind << " dim " << d;
      // Exact answer: u = −ξ (x − x_m) / spacing (spacing 1): the lattice shrinks uniformly.
      const std::vector<double> xm = component_centres(t, d);
      for (const auto& g : t.grains) EXPECT_NEAR(r.lsqr[g.id][d], -0.7 * (g.x[d] - xm[g.id]), 1e-9) << kind;
    }
  }
}

TEST(ContactSolver, NonConvergenceIsAnError) {
  PetscOptionsSetValue(nullptr, "-contact_ksp_max_it", "2");
  const PackingCase k = packing_case("212particles.cloud", 1.0, 7);
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  Displacements r;
  PetscErrorCode ierr = solve_on(PETSC_COMM_WORLD, k.t, k.c, ownership_natural(k.t.size(), world_size()), DisplacementMethod::Lsqr, &r);
  PetscPopErrorHandler();
  PetscOptionsClearValue(nullptr, "-contact_ksp_max_it");
  EXPECT_EQ(ierr, PETSC_ERR_NOT_CONVERGED);
}
