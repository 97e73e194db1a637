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
// pfsinter -dim 3 -scene grid -radius 6 -nx n -ny n -nz n -ts_max_steps 1, 1 rank). The runs
// had the dense layout (K slots + c doubles per cell); the costs are per double of the state,
// so each case is the N_max whose state has as many doubles (1, 6 and 20 for 3, 9 and 28).
// The grain-motion runs also held the dense layout's owner map, 4 B per cell and slot, which
// the stored ids replace: it is taken off their peaks.
TEST(GridFit, EstimateFollowsTheMeasuredPeak) {
  struct Case {
    double cells;
    int dof;  // of the measured run: K + 1
    int nmax;
    const char* ts;
    const char* motion;
    bool output;
    double peak_kb;
  };
  const Case cases[] = {
      {64000, 3, 1, "euler", "do", false, 52040},          // 40^3, two particles
      {512000, 3, 1, "arkimex", "do", false, 625424},      // 80^3
      {1728000, 9, 6, "euler", "do", false, 407360},       // 120^3, grid_n 2
      {1728000, 9, 6, "rk", "do", false, 1500868},
      {1728000, 9, 6, "arkimex", "do", false, 4496200},
      {1728000, 9, 6, "euler", "mdi", false, 461748},
      {1728000, 9, 6, "euler", "do", true, 458604},
      {1728000, 28, 20, "euler", "do", false, 920320},     // grid_n 3
      {1728000, 28, 20, "ssp", "do", false, 2054328},
      {1728000, 28, 20, "euler", "advmu", false, 1102668},
  };
  for (const Case& c : cases) {
    ASSERT_EQ(state_dof(c.nmax), c.dof) << c.nmax;
    RunShape r;
    r.cells = c.cells;
    r.dof = state_dof(c.nmax);
    r.ts_type = c.ts;
    r.motion = c.motion;
    r.output = c.output;
    const double owner_map = std::string(c.motion) == "do" ? 0.0 : 4.0 * (c.dof - 1) * c.cells;
    const double est = estimate_run_bytes(r, 1), peak = c.peak_kb * 1024 - owner_map;
    EXPECT_NEAR(est / peak, 1.0, 0.15) << c.cells << " cells, dof " << c.dof << " " << c.ts << " " << c.motion;
    EXPECT_NEAR(estimate_bytes_per_cell(r) * c.cells + 50e6, est, 1e-6 * est);
  }
  RunShape r;
  r.cells = 1e6;
  r.dof = 9;
  EXPECT_NEAR(estimate_run_bytes(r, 2) - estimate_run_bytes(r, 1), 50e6, 1);  // a fixed part per rank
}

TEST(GridFit, MemAvailableIsRead) {
  EXPECT_GT(mem_available_bytes(), 1e6);
  EXPECT_EQ(format_bytes(1.23e9), "1.23 GB");
  EXPECT_EQ(format_bytes(5.4e7), "54 MB");
}
