// Advection operator and the sign conventions of the velocity models.
#include <gtest/gtest.h>

#include <cmath>

#include "pfsinter/advection.hpp"
#include "pfsinter/model.hpp"
#include "pfsinter/scene.hpp"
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
    grid_create(PETSC_COMM_WORLD, 2, scene.n, scene.K, m.dx, 2, &g);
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
        u[j][i][2] += m.chi * dmu * band;  // c = h_S + χμ: shifts μ by dmu·band
      }
    DMDAVecRestoreArrayDOF(g.da, U, &u);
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
  EXPECT_LT(enriched.velocity_difference(mp, &rep)[0], 0.0);
  mp.absorb_only = true;
  EXPECT_EQ(enriched.velocity_difference(mp, &rep)[0], 0.0);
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
