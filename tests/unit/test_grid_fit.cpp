// Whether a grid can be made: the index range and the memory estimate (grid_fit.hpp).
#include <gtest/gtest.h>

#include <string>

#include "pfsinter/grid.hpp"
#include "pfsinter/grid_fit.hpp"
#include "pfsinter/options.hpp"

using namespace pfs;

TEST(GridFit, IndexRangeIsCheckedBeforeTheDMDA) {
  const long long small[3] = {1000, 1000, 700}, big[3] = {100000, 100000, 100000};
  EXPECT_NO_THROW(check_index_range(small, 3, 3));  // 2.1e9 unknowns: just inside
  try {
    check_index_range(big, 3, 3);
    ADD_FAILURE() << "1e15 cells passed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("-nx/-ny/-nz"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("2147483647"), std::string::npos) << e.what();
  }
  const long long flat[3] = {100000, 100000, 1};  // 2D: z does not count
  EXPECT_THROW(check_index_range(flat, 2, 3), InputError);
  const long long ok2d[3] = {20000, 20000, 100000};
  EXPECT_NO_THROW(check_index_range(ok2d, 2, 3));
}

// The state's doubles per cell follow the layout of grid.hpp: N_max values, the ids packed
// three to a double, c.
TEST(GridFit, StateDofFollowsTheLayout) {
  for (int n = 1; n <= kMaxPhases; ++n) {
    Grid g;
    g.nmax = n;
    EXPECT_EQ(state_dof(n), n + (n + 2) / 3 + 1) << n;
    EXPECT_EQ(state_dof(n), g.dof()) << n;
  }
  EXPECT_EQ(state_dof(2), 4);  // two particles: φ_0, φ_1, one id word, c
}

// The estimate against peak RSS measured after it was calibrated (/usr/bin/time -v,
// pfsinter -dim 3 -scene grid -grid_n G -radius 6 -nx n -ny n -nz n -ts_max_steps 1, 1 rank;
// 2026-12-16, compact storage; -phases_max 20 for the dof-28 cases; output: -output DIR).
// The last case: -diffusion_substeps 4.
TEST(GridFit, EstimateFollowsTheMeasuredPeak) {
  struct Case {
    double cells;
    int nmax;
    const char* ts;
    const char* motion;
    bool output;
    double peak_kb;
    bool substeps = false;
  };
  const Case cases[] = {
      {64000, 1, "euler", "do", false, 48028},           // 40^3, grid_n 1, dof 3
      {512000, 1, "arkimex", "do", false, 579164},       // 80^3
      {1728000, 6, "euler", "do", false, 339792},        // 120^3, grid_n 2, dof 9
      {1728000, 6, "rk", "do", false, 1433144},
      {1728000, 6, "arkimex", "do", false, 4313788},
      {1728000, 6, "euler", "mdi", false, 340272},
      {1728000, 6, "euler", "do", true, 360960},
      {1728000, 20, "euler", "do", false, 852760},       // grid_n 3, dof 28
      {1728000, 20, "ssp", "do", false, 1986848},
      {1728000, 20, "euler", "advmu", false, 852632},
      {1728000, 6, "euler", "do", false, 441012, true},  // -diffusion_substeps 4
  };
  for (const Case& c : cases) {
    RunShape r;
    r.cells = c.cells;
    r.nmax = c.nmax;
    r.dof = state_dof(c.nmax);
    r.ts_type = c.ts;
    r.motion = c.motion;
    r.output = c.output;
    r.substeps = c.substeps;
    const double est = estimate_run_bytes(r, 1), peak = c.peak_kb * 1024;
    EXPECT_NEAR(est / peak, 1.0, 0.05) << c.cells << " cells, dof " << r.dof << " " << c.ts << " " << c.motion;
    if (!c.output) EXPECT_NEAR(estimate_bytes_per_cell(r) * c.cells + 44e6, est, 1e-6 * est);
  }
  RunShape r;
  r.cells = 1e6;
  r.dof = 9;
  EXPECT_NEAR(estimate_run_bytes(r, 2) - estimate_run_bytes(r, 1), 44e6, 1);  // a fixed part per rank
}

TEST(GridFit, MemAvailableIsRead) {
  EXPECT_GT(mem_available_bytes(), 1e6);
  EXPECT_EQ(format_bytes(1.23e9), "1.23 GB");
  EXPECT_EQ(format_bytes(5.4e7), "54 MB");
}
