// Packings: .cloud parsing and its errors, geometric contacts against the source's own
// contact list and a brute-force search, the normal sampler, the study's right-hand side.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>

#include "pfsinter/options.hpp"
#include "pfsinter/packing.hpp"

using namespace pfs;

namespace {

// Per rank and rank count: the binary runs on 2 ranks at once, and ctest runs the 1- and
// 2-rank tests side by side in one folder; a file another process truncates reads as empty.
std::string write_temp(const std::string& name, const std::string& text) {
  int rank = 0, size = 1;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  const std::string path = std::string(PFS_TEST_TMP) + "/n" + std::to_string(size) + "r" +
                           std::to_string(rank) + "_" + name;
  std::ofstream(path) << text;
  return path;
}

std::string error_of(const std::string& path) {
  try {
    read_cloud(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Packing, ReadsCloudAndSkipsHeader) {
  const Packing p = read_cloud(write_temp("ok.cloud", "# x,y,z,r\n1,2,3,0.5\n\n4.5, 5 ,6,1e-1\n"));
  ASSERT_EQ(p.size(), 2);
  EXPECT_EQ(p.x[1][0], 4.5);
  EXPECT_EQ(p.x[1][1], 5.0);
  EXPECT_EQ(p.r[1], 0.1);
}

TEST(Packing, BadInputNamesFileAndLine) {
  const std::string bad = write_temp("bad.cloud", "# h\n1,2,3,0.5\n1,2,x,0.5\n");
  EXPECT_NE(error_of(bad).find("bad.cloud:3: malformed"), std::string::npos) << error_of(bad);
  const std::string extra = write_temp("extra.cloud", "1,2,3,0.5,7\n");
  EXPECT_NE(error_of(extra).find("extra.cloud:1: malformed"), std::string::npos);
  const std::string neg = write_temp("neg.cloud", "#\n1,2,3,0.5\n1,2,3,-0.5\n");
  EXPECT_NE(error_of(neg).find("neg.cloud:3: radius"), std::string::npos) << error_of(neg);
  EXPECT_NE(error_of("/nonexistent/x.cloud").find("cannot read"), std::string::npos);
  EXPECT_NE(error_of(write_temp("empty.cloud", "# only a header\n")).find("no particles"), std::string::npos);
}

TEST(Packing, ValidationNamesTheLines) {
  // A duplicated sphere gave NaN at the first step, a contained one passed silently.
  const std::string dup = error_of(write_temp("dup.cloud", "# h\n0,0,0,1\n1.9,0,0,1\n0,0,0,1\n"));
  EXPECT_NE(dup.find("dup.cloud: lines 2 and 4: two spheres with the same centre"), std::string::npos) << dup;
  // The same centre with another radius is a contained sphere.
  const std::string same = error_of(write_temp("same.cloud", "0,0,0,1\n0,0,0,0.5\n"));
  EXPECT_NE(same.find("same.cloud: lines 1 and 2: two spheres with the same centre"), std::string::npos) << same;
  const std::string in = error_of(write_temp("in.cloud", "0,0,0,1\n5,0,0,2\n5.5,0.5,0,1\n"));
  EXPECT_NE(in.find("in.cloud:3: the sphere lies inside the one of line 2"), std::string::npos) << in;
  // Touching inside (d + r_small = r_large) counts as inside; a hair less far does not.
  EXPECT_NE(error_of(write_temp("touch.cloud", "0,0,0,1\n0.5,0,0,0.5\n")).find("inside"), std::string::npos);
  EXPECT_EQ(error_of(write_temp("overlap.cloud", "0,0,0,1\n0.5000001,0,0,0.5\n")), "");
  const std::string huge = error_of(write_temp("huge.cloud", "0,0,0,1\n1e300,0,0,1\n"));
  EXPECT_NE(huge.find("huge.cloud:2: value 1e+300 is beyond 1e+15"), std::string::npos) << huge;
  EXPECT_NE(error_of(write_temp("bigr.cloud", "0,0,0,2e15\n")).find("bigr.cloud:1: value"), std::string::npos);
  // Several bad pairs: the first is named, the others counted.
  const std::string many = error_of(write_temp("many.cloud", "0,0,0,1\n0,0,0,1\n9,0,0,1\n9,0,0,1\n"));
  EXPECT_NE(many.find("lines 1 and 2"), std::string::npos) << many;
  EXPECT_NE(many.find("(and 1 more such pairs)"), std::string::npos) << many;
  // A directory is not a file with no particles.
  EXPECT_NE(error_of(PFS_TEST_TMP).find("is a directory"), std::string::npos) << error_of(PFS_TEST_TMP);
  // Lattices have no lines: spheres by index.
  Packing lat = make_lattice("square", 3);
  lat.x[4] = lat.x[0];
  try {
    check_packing(lat, "lattice");
    ADD_FAILURE() << "a duplicated lattice point passed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lattice: spheres 0 and 4"), std::string::npos) << e.what();
  }
}

TEST(Packing, SharedPackingsPassTheValidation) {
  for (const char* n : {"51", "212", "1037", "10245"})
    EXPECT_EQ(error_of(std::string(PFS_PACKINGS_DIR) + "/" + n + "particles.cloud"), "") << n;
}

TEST(Packing, ContactsMatchTheSourceList10245) {
  const std::string dir = PFS_PACKINGS_DIR;
  const Packing p = read_cloud(dir + "/10245particles.cloud");
  const std::vector<Contact> c = geometric_contacts(p);
  std::set<std::pair<long, long>> ours, theirs;
  for (const auto& k : c) ours.insert({k.a, k.b});
  std::ifstream f(dir + "/10245.contacts");
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    long a = 0, b = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%ld,%ld", &a, &b), 2);
    theirs.insert({std::min(a, b), std::max(a, b)});
  }
  EXPECT_EQ(theirs.size(), 31627u);
  EXPECT_EQ(ours, theirs);
}

TEST(Packing, CellListEqualsBruteForce) {
  const Packing p = read_cloud(std::string(PFS_PACKINGS_DIR) + "/1037particles.cloud");
  std::set<std::pair<PetscInt, PetscInt>> brute, fast;
  for (PetscInt i = 0; i < p.size(); ++i)
    for (PetscInt j = i + 1; j < p.size(); ++j) {
      double d2 = 0;
      for (int d = 0; d < 3; ++d) d2 += (p.x[i][d] - p.x[j][d]) * (p.x[i][d] - p.x[j][d]);
      if (d2 <= (p.r[i] + p.r[j]) * (p.r[i] + p.r[j])) brute.insert({i, j});
    }
  for (const auto& k : geometric_contacts(p)) fast.insert({k.a, k.b});
  EXPECT_GT(brute.size(), 1000u);
  EXPECT_EQ(fast, brute);
}

TEST(Packing, LatticeNeighbourCounts) {
  EXPECT_EQ(geometric_contacts(make_lattice("square", 5)).size(), 2u * 5 * 4);
  EXPECT_EQ(geometric_contacts(make_lattice("cubic", 4)).size(), 3u * 16 * 3);
  // Triangular n×n: n(n−1) along rows + (n−1)(2n−1) between neighbouring rows.
  EXPECT_EQ(geometric_contacts(make_lattice("hex", 6)).size(), 6u * 5 + 5u * 11);
}

TEST(Packing, NormalSamplerMomentsAndDeterminism) {
  NormalSampler a(42), b(42), c(43);
  const int n = 200000;
  double s = 0, s2 = 0;
  bool same = true, differs = false;
  for (int i = 0; i < n; ++i) {
    const double x = a.next(), y = b.next(), z = c.next();
    s += x, s2 += x * x;
    same = same && x == y;
    differs = differs || x != z;
  }
  EXPECT_TRUE(same);
  EXPECT_TRUE(differs);
  EXPECT_NEAR(s / n, 0.0, 5.0 / std::sqrt(double(n)));        // 5 standard errors
  EXPECT_NEAR(s2 / n, 1.0, 5.0 * std::sqrt(2.0 / double(n)));
}

TEST(Packing, StudyRhsIsXiAlongTheNormalFromLowToHigh) {
  Packing p;
  p.x = {{0, 0, 0}, {0.6, 0.8, 0}, {5, 0, 0}, {6, 0, 0}};
  p.r = {0.51, 0.51, 0.51, 0.51};  // 0–1 at distance 1 (rounding-safe), 2–3 too
  std::vector<Contact> c = geometric_contacts(p);
  ASSERT_EQ(c.size(), 2u);
  study_rhs(p, 2.0, 0.0, 1, 0.0, &c);
  EXPECT_NEAR(c[0].du[0], 2.0 * 0.6, 1e-14);
  EXPECT_NEAR(c[0].du[1], 2.0 * 0.8, 1e-14);
  // Trend: ξ += a (x_c − x_m)/L; x_m = 2.9 (equal masses), L = 6.51 − (−0.51) = 7.02.
  study_rhs(p, 2.0, 0.0, 1, 1.4, &c);
  EXPECT_NEAR(c[1].du[0], 2.0 + 1.4 * (5.5 - 2.9) / 7.02, 1e-14);
}
