// The packing generator's pieces: the lens volume and the measured fraction against closed
// forms, the component join's bound on overlaps, the relaxation and its jam detection, the
// radii, and whole packings (fraction, overlap, one component, bit-for-bit reruns).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <set>

#include "pfsinter/options.hpp"
#include "pfsinter/pack_generator.hpp"

using namespace pfs;

namespace {

double ball(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }

Packing spheres(const std::vector<Vec3>& x, const std::vector<double>& r) {
  Packing p;
  p.x = x;
  p.r = r;
  return p;
}

PetscInt component_count(const Packing& p) {
  const auto label = connected_components(p.size(), geometric_contacts(p));
  return static_cast<PetscInt>(std::set<PetscInt>(label.begin(), label.end()).size());
}

}  // namespace

TEST(PackVolume, LensOfTwoBallsAgainstClosedForms) {
  // Inside, outside, containing.
  EXPECT_DOUBLE_EQ(sphere_in_sphere_volume(1.0, 5.0, 3.0), ball(1.0));
  EXPECT_DOUBLE_EQ(sphere_in_sphere_volume(1.0, 5.0, 6.0), 0.0);
  EXPECT_DOUBLE_EQ(sphere_in_sphere_volume(5.0, 1.0, 2.0), ball(1.0));
  // Equal unit balls one radius apart: the lens is 5π/12.
  EXPECT_NEAR(sphere_in_sphere_volume(1.0, 1.0, 1.0), 5.0 * M_PI / 12.0, 1e-14);
  // A ball centred on the other's surface, r ≪ R: half of it inside (a flat cut).
  EXPECT_NEAR(sphere_in_sphere_volume(1e-3, 1.0, 1.0) / ball(1e-3), 0.5, 1e-3);
  // Continuous where the cases meet.
  EXPECT_NEAR(sphere_in_sphere_volume(1.0, 3.0, 2.0 + 1e-9), ball(1.0), 1e-7);
  EXPECT_NEAR(sphere_in_sphere_volume(1.0, 3.0, 4.0 - 1e-9), 0.0, 1e-7);
}

TEST(PackVolume, LensAgainstASliceIntegral) {
  // Cross-sections along the axis: ∫ π min(ρ_r², ρ_R²) dz over the overlap, midpoint rule.
  const double r = 1.3, R = 2.0, d = 2.1;
  const int n = 200000;
  double v = 0.0;
  const double lo = d - r, hi = R, h = (hi - lo) / n;
  for (int i = 0; i < n; ++i) {
    const double z = lo + (i + 0.5) * h;
    const double a = r * r - (z - d) * (z - d), b = R * R - z * z;
    v += M_PI * std::max(0.0, std::min(a, b)) * h;
  }
  EXPECT_NEAR(sphere_in_sphere_volume(r, R, d), v, 1e-8);
}

TEST(PackVolume, FractionInSphere) {
  // One unit ball at the centre of a ball of radius 2: 1/8; another outside adds nothing.
  const Packing p = spheres({{0, 0, 0}, {5, 0, 0}}, {1.0, 1.0});
  EXPECT_NEAR(fraction_in_sphere(p, {0, 0, 0}, 2.0), 0.125, 1e-15);
}

TEST(PackJoin, MovesTheSmallestComponentIntoContact) {
  // 0–1 touch; 2 sits 0.5 beyond 1 along x. 2 moves (the smaller side) and overlaps 1 by δ.
  Packing p = spheres({{0, 0, 0}, {2, 0, 0}, {4.5, 0, 0}}, {1.0, 1.0, 1.0});
  ASSERT_EQ(component_count(p), 2);
  double longest = 0.0;
  EXPECT_EQ(join_components(&p, 0.01, &longest), 1);
  EXPECT_EQ(component_count(p), 1);
  EXPECT_NEAR(p.x[2][0], 3.99, 1e-14);
  EXPECT_NEAR(longest, 0.51, 1e-14);
  EXPECT_EQ(p.x[0][0], 0.0);
  EXPECT_EQ(p.x[1][0], 2.0);
  EXPECT_NEAR(largest_overlap(p, geometric_contacts(p)), 0.01, 1e-13);
}

TEST(PackJoin, NoPairOverlapsByMoreThanDelta) {
  // A row of spheres with growing gaps, and one off the row close to the mover's path: every
  // join leaves all pairs, old and new, overlapping by at most δ (relative: δ/r here).
  Packing p = spheres({{0, 0, 0}, {2.1, 0, 0}, {4.4, 0, 0}, {7.0, 0, 0}, {5.6, 1.9, 0}},
                      {1.0, 1.0, 1.0, 1.0, 1.0});
  const double delta = 0.005;
  double longest = 0.0;
  const PetscInt moves = join_components(&p, delta, &longest);
  EXPECT_GE(moves, 1);
  EXPECT_EQ(component_count(p), 1);
  EXPECT_LE(largest_overlap(p, geometric_contacts(p)), delta * (1 + 1e-12));
}

TEST(PackRelax, SeparatesOverlapsInThePeriodicCube) {
  // Two spheres half overlapping, and a pair overlapping across the periodic boundary.
  std::vector<Vec3> x = {{5, 5, 5}, {6, 5, 5}, {0.2, 2, 2}, {9.5, 2, 2}};
  const std::vector<double> r = {1.0, 1.0, 1.0, 1.0};
  const RelaxResult res = relax_overlaps(&x, r, 10.0, 1e-9, 100000);
  EXPECT_FALSE(res.jammed);
  EXPECT_LE(res.max_overlap, 1e-9);
  auto gap = [&](int i, int j) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) {
      double c = x[j][k] - x[i][k];
      c -= 10.0 * std::nearbyint(c / 10.0);
      d2 += c * c;
    }
    return std::sqrt(d2) - r[i] - r[j];
  };
  EXPECT_GE(gap(0, 1), -2e-9);
  EXPECT_GE(gap(2, 3), -2e-9);
}

TEST(PackRelax, ReportsJamming) {
  // 200 equal spheres at 0.72 (above random close packing, 0.64): a balanced state with
  // overlaps, from every start; generate_packing gives up after kPackAttempts. (In a cube a
  // few diameters wide, 60 spheres, a start can order instead: not a random packing.)
  std::mt19937_64 g(1);
  const double L = std::cbrt(200 * ball(1.0) / 0.72);
  std::vector<Vec3> x(200);
  for (auto& p : x)
    for (auto& c : p) c = L * static_cast<double>(g() >> 11) * 0x1.0p-53;
  const RelaxResult res = relax_overlaps(&x, std::vector<double>(200, 1.0), L, 1e-9, 1000000);
  EXPECT_TRUE(res.jammed);
  EXPECT_GT(res.max_overlap, 1e-3);
  PackSpec s;
  s.n = 200;
  s.fraction = 0.72;
  PackReport r;
  EXPECT_THROW(generate_packing(s, &r), InputError);
}

TEST(PackRelax, RetriesAStartThatJams) {
  // 100 equal spheres at 0.64 jam from half of the random starts (seed 1's first among them).
  PackSpec s;
  s.n = 100;
  s.fraction = 0.64;
  s.seed = 1;
  PackReport r;
  const Packing p = generate_packing(s, &r);
  EXPECT_GT(r.attempts, 1);
  EXPECT_EQ(component_count(p), 1);
  EXPECT_LE(largest_overlap(p, geometric_contacts(p)), kPackMaxOverlap);
}

TEST(PackRadii, EqualOrLognormalWithTheMeanKept) {
  const auto eq = draw_radii(50, 2.5, 0.0, 7);
  for (double v : eq) EXPECT_EQ(v, 2.5);
  const auto ln = draw_radii(20000, 3.0, 0.25, 7);
  double s = 0, s2 = 0;
  for (double v : ln) {
    s += v, s2 += v * v;
    EXPECT_GT(v, 0.0);
  }
  const double n = ln.size(), mean = s / n, cv = std::sqrt(s2 / n - mean * mean) / mean;
  EXPECT_NEAR(mean, 3.0, 1e-12);
  // Standard error of a lognormal sample's cv at n = 2e4: ≈ cv √((1 + 2cv²)/(2n)) = 1.3e-3.
  EXPECT_NEAR(cv, 0.25, 5e-3);
  EXPECT_EQ(draw_radii(100, 1.0, 0.25, 7), draw_radii(100, 1.0, 0.25, 7));
  EXPECT_NE(draw_radii(100, 1.0, 0.25, 7), draw_radii(100, 1.0, 0.25, 8));
}

TEST(PackGenerate, DenseConnectedBoundedOverlapAndReproducible) {
  PackSpec s;
  s.n = 300;
  s.fraction = 0.62;
  s.seed = 3;
  PackReport r;
  const Packing p = generate_packing(s, &r);
  ASSERT_EQ(p.size(), 300);
  const auto c = geometric_contacts(p);
  EXPECT_EQ(component_count(p), 1);
  EXPECT_LE(largest_overlap(p, c), kPackMaxOverlap);
  EXPECT_NEAR(r.fraction_bulk, 0.62, 1e-12);
  double v = 0;
  for (double ri : p.r) {
    v += ball(ri);
    EXPECT_EQ(ri, 1.0);
  }
  EXPECT_NEAR(v / std::pow(r.box, 3), 0.62, 1e-12);
  EXPECT_EQ(r.contacts, static_cast<PetscInt>(c.size()));
  EXPECT_GT(r.coordination_core, 4.5);  // a dense random packing, not a loose aggregate
  // Bit for bit again; another seed, another packing.
  PackReport r2;
  const Packing q = generate_packing(s, &r2);
  EXPECT_EQ(p.x, q.x);
  s.seed = 4;
  EXPECT_NE(generate_packing(s, &r2).x, p.x);
}

TEST(PackGenerate, ScalesToTheMeanRadius) {
  PackSpec s;
  s.n = 100;
  s.cv = 0.2;
  s.radius = 30.0;
  PackReport r;
  const Packing p = generate_packing(s, &r);
  double sum = 0;
  for (double v : p.r) sum += v;
  EXPECT_NEAR(sum / p.size(), 30.0, 1e-11);
  EXPECT_EQ(component_count(p), 1);
  EXPECT_LE(largest_overlap(p, geometric_contacts(p)), kPackMaxOverlap);
}

TEST(PackCloud, TextReadsBackBitForBit) {
  PackSpec s;
  s.n = 40;
  s.cv = 0.3;
  PackReport r;
  const Packing p = generate_packing(s, &r);
  // Per process: the 1- and 2-rank runs of this binary share the folder.
  const std::string path =
      std::string(PFS_TEST_TMP) + "/pack_roundtrip_" + std::to_string(getpid()) + ".cloud";
  {
    FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_TRUE(f);
    const std::string text = cloud_text(p, "test");
    EXPECT_EQ(text.rfind("# x,y,z,r  test\n", 0), 0u);
    std::fputs(text.c_str(), f);
    std::fclose(f);
  }
  const Packing q = read_cloud(path);
  std::remove(path.c_str());
  EXPECT_EQ(q.x, p.x);
  EXPECT_EQ(q.r, p.r);
}
