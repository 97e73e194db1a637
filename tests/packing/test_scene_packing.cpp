// -scene packing: N_max from the initial state, domain margin, voxelisation against the
// analytic volumes of the diffuse spheres, the all-grains construction, and rank independence;
// N_max of the other scenes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "pfsinter/grain_table.hpp"
#include "pfsinter/model.hpp"
#include "pfsinter/phases.hpp"
#include "pfsinter/scene_packing.hpp"

namespace pfs {
namespace {

std::string packing_file(int n) { return std::string(PFS_PACKINGS_DIR) + "/" + std::to_string(n) + "particles.cloud"; }

Params packing_params(int n, double radius) {
  Params p;
  p.run.scene = "packing";
  p.run.packing = packing_file(n);
  p.run.dim = 3;
  p.run.radius = radius;
  p.run.packing_neck = 0;  // these tests compare the construction with the file's spheres
  return p;
}

double dist(const GrainSpec& a, const GrainSpec& b) {
  double d2 = 0;
  for (int d = 0; d < 3; ++d) d2 += (a.centre[d] - b.centre[d]) * (a.centre[d] - b.centre[d]);
  return std::sqrt(d2);
}

// Cap of sphere (radius r) beyond the plane at distance a from its centre.
double cap_volume(double r, double a) {
  if (a >= r) return 0.0;
  const double h = r - a;
  return M_PI * h * h * (3 * r - h) / 3.0;
}
// Distance from a's centre to the power plane of a and b.
double power_plane(const GrainSpec& a, const GrainSpec& b) {
  const double D = dist(a, b);
  return (D * D + a.radius * a.radius - b.radius * b.radius) / (2 * D);
}

struct Built {
  Scene s;
  PhasesMax pm;
  Grid g;
  Vec U = nullptr;
  ~Built() {
    VecDestroy(&U);
    grid_destroy(&g);
  }
};

PetscErrorCode build(MPI_Comm comm, const Params& p, Built* b, bool bruteforce = false) {
  PetscFunctionBeginUser;
  build_packing_scene(p, &b->s);
  b->pm = scene_phases_max(comm, b->s, p);
  PetscCall(grid_create(comm, 3, b->s.n, b->pm.nmax, static_cast<PetscInt>(b->s.grains.size()),
                        p.model.dx, 1, &b->g));
  PetscCall(DMCreateGlobalVector(b->g.da, &b->U));
  if (bruteforce) {
    Scene copy = b->s;
    copy.kind = "grid";  // scene_initialise's all-grains loop
    PetscCall(scene_initialise(copy, b->g, p.model, b->U));
  } else {
    PetscCall(packing_initialise(b->s, b->g, p.model, b->U));
  }
  PetscFunctionReturn(0);
}

class PackingScene : public ::testing::TestWithParam<int> {};

// The most grains at a cell of the state U and at a cell and its 3^dim box neighbours, from
// the stored ids (a ghosted copy). Collective.
void stored_phases_max(const Grid& g, Vec U, int* cell_max, int* near_max) {
  Box b;
  grid_box(g, &b);
  Vec L;
  DMGetLocalVector(g.da, &L);
  DMGlobalToLocal(g.da, U, INSERT_VALUES, L);
  const PetscScalar* u;
  VecGetArrayRead(L, &u);
  int loc[2] = {0, 0};
  const PetscInt hi[3] = {g.N[0] - 1, g.N[1] - 1, g.dim == 3 ? g.N[2] - 1 : 0};
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        std::vector<int> seen;
        int ids[kMaxPhases];
        loc[0] = std::max(loc[0], read_ids(g, u + b.gindex(i, j, k) * g.dof(), ids));
        // The cell and its face neighbours (the sweep's stencil).
        const PetscInt ijk[3] = {i, j, k};
        auto add = [&](PetscInt ii, PetscInt jj, PetscInt kk) {
          const int n = read_ids(g, u + b.gindex(ii, jj, kk) * g.dof(), ids);
          seen.insert(seen.end(), ids, ids + n);
        };
        add(i, j, k);
        for (int d = 0; d < g.dim; ++d)
          for (int side = -1; side <= 1; side += 2) {
            PetscInt q[3] = {ijk[0], ijk[1], ijk[2]};
            q[d] += side;
            if (q[d] >= 0 && q[d] <= hi[d]) add(q[0], q[1], q[2]);
          }
        std::sort(seen.begin(), seen.end());
        const int distinct = static_cast<int>(std::unique(seen.begin(), seen.end()) - seen.begin());
        loc[1] = std::max(loc[1], distinct);
      }
  VecRestoreArrayRead(L, &u);
  DMRestoreLocalVector(g.da, &L);
  int glob[2];
  MPI_Allreduce(loc, glob, 2, MPI_INT, MPI_MAX, PetscObjectComm((PetscObject)g.da));
  *cell_max = glob[0];
  *near_max = glob[1];
}

// N_max from the scene equals what the voxelised state stores (ids at a cell and its face
// neighbours); the cell lists are the construction's (at most two grains, ids ascending).
TEST_P(PackingScene, PhasesMaxFollowsTheStoredState) {
  const Params p = packing_params(GetParam(), 8);
  Built b;
  ASSERT_EQ(build(PETSC_COMM_WORLD, p, &b), 0);
  int cell_max = 0, near_max = 0;
  stored_phases_max(b.g, b.U, &cell_max, &near_max);
  EXPECT_EQ(b.pm.cell_max, cell_max);
  EXPECT_EQ(b.pm.near_max, near_max);
  EXPECT_EQ(b.pm.cell_max, 2);
  EXPECT_GE(b.pm.near_max, 2);
  EXPECT_EQ(b.pm.nmax, b.pm.near_max);
  EXPECT_FALSE(b.pm.from_option);
  // Rank independence: the whole domain on each rank gives the same.
  const PhasesMax self = scene_phases_max(PETSC_COMM_SELF, b.s, p);
  EXPECT_EQ(self.nmax, b.pm.nmax);
  EXPECT_EQ(self.near_max, b.pm.near_max);
  PetscPrintf(PETSC_COMM_WORLD, "packing %d: %s, dof %d\n", GetParam(),
              describe_phases_max(b.pm).c_str(), b.g.dof());
  // -phases_max overrides; below what a cell holds it is refused, naming the option.
  Params q = p;
  q.run.phases_max = 7;
  const PhasesMax set = scene_phases_max(PETSC_COMM_WORLD, b.s, q);
  EXPECT_EQ(set.nmax, 7);
  EXPECT_TRUE(set.from_option);
  q.run.phases_max = 1;
  try {
    scene_phases_max(PETSC_COMM_WORLD, b.s, q);
    ADD_FAILURE() << "-phases_max 1 accepted with two grains at a cell";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("option -phases_max = 1"), std::string::npos) << e.what();
  }
}

// The cell-list proximity graph equals the brute-force one.
TEST_P(PackingScene, ProximityGraphEqualsBruteForce) {
  const Params p = packing_params(GetParam(), 8);
  Scene s;
  build_packing_scene(p, &s);
  const double gap = 2 * M_PI * M_PI * p.model.eps / 4;  // two interface widths
  const auto adj = proximity_graph(s.grains, gap);
  size_t edges = 0, brute = 0;
  for (size_t a = 0; a < s.grains.size(); ++a) {
    edges += adj[a].size();
    for (size_t b = 0; b < s.grains.size(); ++b)
      if (a != b && dist(s.grains[a], s.grains[b]) - s.grains[a].radius - s.grains[b].radius < gap) ++brute;
  }
  EXPECT_EQ(edges, brute);
}

TEST_P(PackingScene, DomainKeepsTheMarginAndMeanRadius) {
  const Params p = packing_params(GetParam(), 8);
  Scene s;
  build_packing_scene(p, &s);
  const double dx = p.model.dx, half = M_PI * M_PI * p.model.eps / 8;
  double mean = 0, inv_r = 0;
  for (const auto& g : s.grains) {
    mean += g.radius;
    inv_r += 1.0 / g.radius;
    for (int d = 0; d < 3; ++d) {
      EXPECT_GE(g.centre[d] - g.radius - half, kPackingMarginVoxels * dx - 1e-9);
      EXPECT_LE(g.centre[d] + g.radius + half, s.n[d] * dx - kPackingMarginVoxels * dx + 1e-9);
    }
  }
  EXPECT_NEAR(mean / s.grains.size(), 8 * dx, 1e-12);
  EXPECT_EQ(s.dim, 3);
  // Gibbs–Thomson over the grains as built: 2γ_s⟨1/r⟩ (above 2γ_s/⟨r⟩ for polydisperse radii).
  EXPECT_NEAR(s.mu0, 2 * p.model.gamma_s * inv_r / s.grains.size(), 1e-12);
  EXPECT_GT(s.mu0, 2 * p.model.gamma_s / (8 * dx));
}

// Quadrature of grain a's share ∫φ_a dV of the continuous construction (obstacle profile of
// the distance into the union, split by the two nearest grains by power distance with the GB
// profile across their bisector), on a lattice of spacing 0.9 Δx offset from the cell centres,
// from the grains near a. Independent of the voxelisation: other points, no buckets.
double quadrature_grain_volume(const std::vector<GrainSpec>& gr, const std::vector<int>& near, int a,
                               double eps, double dx) {
  // A grain's share reaches past its own diffuse shell where it is the second-nearest grain
  // inside a neighbour (the GB profile across the power plane): integrate over r_a + W.
  const double rb = gr[a].radius + M_PI * M_PI * eps / 4, h = 0.9 * dx;
  const int m = static_cast<int>(std::ceil(rb / h));
  double sum = 0;
  std::vector<int> cand(near);
  cand.push_back(a);
  std::sort(cand.begin(), cand.end());
  for (int iz = -m; iz <= m; ++iz)
  for (int iy = -m; iy <= m; ++iy)
  for (int ix = -m; ix <= m; ++ix) {
    const double e[3] = {(ix + 0.31) * h, (iy + 0.17) * h, (iz + 0.43) * h};
    if (e[0] * e[0] + e[1] * e[1] + e[2] * e[2] > rb * rb) continue;
    double x[3];
    for (int d = 0; d < 3; ++d) x[d] = gr[a].centre[d] + e[d];
    double solid = -1e300, p1 = 1e300, p2 = 1e300;
    int g1 = -1, g2 = -1;
    for (const int q : cand) {
      double d2 = 0;
      for (int d = 0; d < 3; ++d) d2 += (x[d] - gr[q].centre[d]) * (x[d] - gr[q].centre[d]);
      solid = std::max(solid, gr[q].radius - std::sqrt(d2));
      const double pw = d2 - gr[q].radius * gr[q].radius;
      if (pw < p1) {
        p2 = p1, g2 = g1, p1 = pw, g1 = q;
      } else if (pw < p2) {
        p2 = pw, g2 = q;
      }
    }
    const double phi = model::profile(solid, eps);
    if (g1 != a && g2 != a) continue;
    if (g2 < 0) {
      sum += phi;
      continue;
    }
    const double bis = (p2 - p1) / (2 * dist(gr[g1], gr[g2]));
    const double w1 = model::profile(bis, eps);
    sum += g1 == a ? phi * w1 : phi * (1 - w1);
  }
  return sum * h * h * h;
}

// (c) the solid volume against the sharp spheres minus their lenses, (d) every grain's
// mass against a quadrature of its share of the continuous construction and its sharp volume.
TEST_P(PackingScene, VoxelisedVolumesMatchTheSpheres) {
  const Params p = packing_params(GetParam(), 8);
  Built b;
  ASSERT_EQ(build(PETSC_COMM_WORLD, p, &b), 0);
  const Scene& s = b.s;
  const double W = M_PI * M_PI * p.model.eps / 4, dv = b.g.cell_volume();
  Box box;
  ASSERT_EQ(grid_box(b.g, &box), 0);
  const PetscScalar* u;
  VecGetArrayRead(b.U, &u);
  double loc = 0, solid = 0;
  for (PetscInt c = 0; c < box.owned_cells(); ++c)
    loc += grains_sum(b.g, u + c * b.g.dof());
  VecRestoreArrayRead(b.U, &u);
  MPI_Allreduce(&loc, &solid, 1, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  solid *= dv;
  double sharp = 0, lens = 0;
  std::vector<double> sharp_share(s.grains.size());
  for (size_t a = 0; a < s.grains.size(); ++a) {
    const double r = s.grains[a].radius;
    sharp += 4.0 / 3.0 * M_PI * r * r * r;
    sharp_share[a] = 4.0 / 3.0 * M_PI * r * r * r;
    for (size_t c = 0; c < s.grains.size(); ++c) {
      if (c == a || dist(s.grains[a], s.grains[c]) >= r + s.grains[c].radius) continue;
      const double cap = cap_volume(r, power_plane(s.grains[a], s.grains[c]));
      sharp_share[a] -= cap;
      lens += cap;  // the two caps of a pair make its lens
    }
  }
  const double ratio = solid / (sharp - lens);
  PetscPrintf(PETSC_COMM_WORLD,
              "packing %d: solid %.6g against sharp spheres - lenses %.6g: ratio %.4f (lenses %.3g %% "
              "of the spheres)\n", GetParam(), solid, sharp - lens, ratio, 100 * lens / sharp);
  EXPECT_NEAR(ratio, 1.0, 0.06);

  GrainTable t;
  t.dim = 3;
  for (size_t a = 0; a < s.grains.size(); ++a) {
    Grain gr;
    gr.id = static_cast<PetscInt>(a);
    gr.x = {s.grains[a].centre[0], s.grains[a].centre[1], s.grains[a].centre[2]};
    t.grains.push_back(gr);
  }
  ASSERT_EQ(grain_table_update(b.g, b.U, &t), 0);
  const auto near = proximity_graph(s.grains, 1.5 * W);
  // The quadrature is the slow part: each rank takes every size-th grain.
  int rank = 0, size = 1;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  double worst_mc = 0, lo = 1e300, hi = 0, sum = 0;
  for (size_t a = 0; a < s.grains.size(); ++a) {
    lo = std::min(lo, t.grains[a].mass / sharp_share[a]);
    hi = std::max(hi, t.grains[a].mass / sharp_share[a]);
    sum += t.grains[a].mass;
    if (static_cast<int>(a % size) != rank) continue;
    const double q = quadrature_grain_volume(s.grains, near[a], static_cast<int>(a), p.model.eps, p.model.dx);
    worst_mc = std::max(worst_mc, std::abs(t.grains[a].mass / q - 1));
  }
  MPI_Allreduce(MPI_IN_PLACE, &worst_mc, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  PetscPrintf(PETSC_COMM_WORLD,
              "packing %d: grain masses within %.3f %% of a quadrature of the construction; "
              "mass / (sharp sphere - caps) in %.3f..%.3f\n", GetParam(), 100 * worst_mc, lo, hi);
  EXPECT_LT(worst_mc, 0.01);
  EXPECT_GT(lo, 0.9);
  EXPECT_LT(hi, 1.0 + 0.142 * std::pow(W / (5.9 * p.model.dx), 2));  // an isolated smallest grain
  EXPECT_NEAR(sum, solid, 1e-9 * solid);  // every solid cell belongs to a grain
}

// One isolated sphere: ∫φ dV = (4/3)πr³ + 8πr W²(1/8 − 1/π²) (the diffuse profile's
// curvature term, +21.6 % at r = 8 voxels, W = π²ε/4 = 9.87 voxels).
TEST(PackingSceneInit, IsolatedSphereHasTheDiffuseVolume) {
  // A file per rank and rank count: the ranks, and the 1- and 2-rank tests that ctest runs
  // side by side, would otherwise truncate the file while another one reads it.
  int rank = 0, size = 1;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  const std::string path = std::string(PFS_TEST_TMP) + "/one_sphere_n" + std::to_string(size) +
                           "r" + std::to_string(rank) + ".cloud";
  {
    std::ofstream f(path);
    f << "# x,y,z,r\n1.5,2.5,-3,2\n";
  }
  Params p = packing_params(51, 8);
  p.run.packing = path;
  Built b;
  ASSERT_EQ(build(PETSC_COMM_WORLD, p, &b), 0);
  ASSERT_EQ(b.g.nmax, 1);  // one grain: N_max is capped at the number of grains
  PetscReal s0;
  VecStrideNorm(b.U, 0, NORM_1, &s0);
  const double sum = s0 * b.g.cell_volume();
  const double r = 0.8, W = M_PI * M_PI * p.model.eps / 4;
  const double expect = 4.0 / 3.0 * M_PI * r * r * r + 8 * M_PI * r * W * W * (0.125 - 1 / (M_PI * M_PI));
  PetscPrintf(PETSC_COMM_WORLD, "one sphere: %.6f, analytic %.6f (sharp %.6f)\n", sum, expect,
              4.0 / 3.0 * M_PI * r * r * r);
  EXPECT_NEAR(sum / expect, 1.0, 2e-3);
}

INSTANTIATE_TEST_SUITE_P(SharedPackings, PackingScene, ::testing::Values(51, 212));

// The bucket grid changes only which grains a cell looks at, not the result.
TEST(PackingSceneInit, EqualsTheAllGrainsConstruction) {
  const Params p = packing_params(51, 8);
  Built fast, brute;
  ASSERT_EQ(build(PETSC_COMM_WORLD, p, &fast), 0);
  ASSERT_EQ(build(PETSC_COMM_WORLD, p, &brute, true), 0);
  PetscReal diff;
  VecAXPY(brute.U, -1.0, fast.U);
  VecNorm(brute.U, NORM_INFINITY, &diff);
  EXPECT_LE(diff, 1e-14);
}

// WORLD (any number of ranks) against SELF (the whole domain on each rank): identical.
TEST(PackingSceneInit, SameFieldsOnAnyRankCount) {
  const Params p = packing_params(51, 8);
  Built world, self;
  ASSERT_EQ(build(PETSC_COMM_WORLD, p, &world), 0);
  ASSERT_EQ(build(PETSC_COMM_SELF, p, &self), 0);
  Box bw, bs;
  ASSERT_EQ(grid_box(world.g, &bw), 0);
  ASSERT_EQ(grid_box(self.g, &bs), 0);
  const PetscScalar *uw, *us;
  VecGetArrayRead(world.U, &uw);
  VecGetArrayRead(self.U, &us);
  const int dof = world.g.dof();
  double diff = 0;
  for (PetscInt k = bw.xs[2]; k < bw.xs[2] + bw.xm[2]; ++k)
    for (PetscInt j = bw.xs[1]; j < bw.xs[1] + bw.xm[1]; ++j)
      for (PetscInt i = bw.xs[0]; i < bw.xs[0] + bw.xm[0]; ++i)
        for (int q = 0; q < dof; ++q)
          diff = std::max(diff, std::abs(uw[bw.oindex(i, j, k) * dof + q] - us[bs.oindex(i, j, k) * dof + q]));
  VecRestoreArrayRead(world.U, &uw);
  VecRestoreArrayRead(self.U, &us);
  double gd;
  MPI_Allreduce(&diff, &gd, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  EXPECT_EQ(gd, 0.0);
}

TEST(PackingSceneInput, ErrorsNameTheOptionOrFile) {
  Params p = packing_params(51, 8);
  Scene s;
  auto message = [&](const Params& q) {
    try {
      Scene t;
      build_packing_scene(q, &t);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  Params q = p;
  q.run.nx = 40;
  EXPECT_NE(message(q).find("option -nx = 40"), std::string::npos) << message(q);
  q = p;
  q.run.packing = "/nonexistent.cloud";
  EXPECT_NE(message(q).find("/nonexistent.cloud"), std::string::npos) << message(q);
  q = p;
  q.run.packing = "";
  EXPECT_NE(message(q).find("-packing"), std::string::npos) << message(q);
  q = p;
  q.run.padding = 5;
  EXPECT_NE(message(q).find("-padding"), std::string::npos) << message(q);
}

// N_max of the other scenes: the grains near a cell (at it or a face neighbour), capped at the
// number of grains; the same as the stored initial state says.
TEST(ScenePhasesMax, FollowsTheSceneAndItsStoredState) {
  struct Case {
    const char* scene;
    int count;  // -n_particles
    int nmax, near;
  };
  const Case cases[] = {{"two_particle", 0, 2, 2}, {"chain", 8, 2, 2}, {"single", 0, 1, 1},
                        {"embedded", 0, 2, 2},     {"planar", 0, 1, 1}, {"block_chain", 3, 2, 2}};
  for (const Case& c : cases) {
    Params p;
    p.run.scene = c.scene;
    if (c.count) p.run.n_particles = c.count;
    const Scene s = build_scene(p);
    const PhasesMax pm = scene_phases_max(PETSC_COMM_WORLD, s, p);
    EXPECT_EQ(pm.nmax, c.nmax) << c.scene << ": " << describe_phases_max(pm);
    EXPECT_EQ(pm.near_max, c.near) << c.scene;
    Grid g;
    ASSERT_EQ(grid_create(PETSC_COMM_WORLD, s.dim, s.n, pm.nmax, static_cast<PetscInt>(s.grains.size()),
                          p.model.dx, 1, &g), 0);
    Vec U;
    ASSERT_EQ(DMCreateGlobalVector(g.da, &U), 0);
    ASSERT_EQ(scene_initialise(s, g, p.model, U), 0);
    int cell_max = 0, near_max = 0;
    stored_phases_max(g, U, &cell_max, &near_max);
    EXPECT_EQ(pm.cell_max, cell_max) << c.scene;
    EXPECT_EQ(pm.near_max, near_max) << c.scene;
    VecDestroy(&U);
    grid_destroy(&g);
  }
  Params p;
  p.run.phases_max = 1;
  try {
    scene_phases_max(PETSC_COMM_WORLD, build_scene(p), p);
    ADD_FAILURE() << "-phases_max 1 accepted for two particles";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("-phases_max"), std::string::npos) << e.what();
  }
}

TEST(PackingNeck, DefaultGrowsEverySphereByTheTwoParticleOverlap) {
  Params p = packing_params(51, 8);
  const Scene bare = build_scene(p);
  p.run.packing_neck = -1;  // the default
  const Scene necked = build_scene(p);
  ASSERT_EQ(bare.grains.size(), necked.grains.size());
  const double neck = M_PI * M_PI * p.model.eps / 24.0;
  for (size_t i = 0; i < bare.grains.size(); ++i)
    EXPECT_NEAR(necked.grains[i].radius - bare.grains[i].radius, neck, 1e-12);
}

}  // namespace
}  // namespace pfs
