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
