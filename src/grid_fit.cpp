#include "pfsinter/grid_fit.hpp"

#include <petscsys.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "pfsinter/grid.hpp"
#include "pfsinter/options.hpp"
#include "pfsinter/output.hpp"

namespace pfs {

namespace {

// Peak RSS per cell = a + b·dof [bytes], dof the doubles per cell of the state (state_dof), from
// 3D runs of 0.064e6, 0.51e6 and 1.73e6 cells at dof 3, 9 and 28 (-scene grid, -ts_max_steps 1,
// /usr/bin/time -v; 2026-12-16, compact storage, after the DMDA's unused coordinates went):
// Euler holds the state and its ghosted copy (16 B per dof), the DMDA's scatter and
// local-to-global map and the sweep's ring (32 B); the other types their stages and work
// vectors; arkimex the Jacobian. Default variant of each type (rk 3bs, ssp rks2, arkimex 3);
// rk types with more stages need more.
struct PerCell {
  double a, b;
};

PerCell scheme_cost(const std::string& ts_type) {
  if (ts_type == "rk") return {32, 88};
  if (ts_type == "ssp") return {32, 40};
  if (ts_type == "arkimex") return {340, 243};
  return {32, 16};  // euler (fused)
}

// Grain motion adds nothing per cell: the velocities are per grain, and the stored ids name
// every phase's grain (the dense layout's owner map, 4 B per cell and slot, is gone).
PerCell motion_cost(const std::string& /*motion*/) { return {0, 0}; }

constexpr double kFixedPerRank = 44e6;    // PETSc, MPI, HDF5 and the program (measured)
// -diffusion_substeps: μ global and ghosted, M ghosted, μ before the substeps (8 B each), and
// the 1-dof DMDA's scatter and map (measured 52 B per cell in all, whatever the dof of the state).
constexpr double kSubstepsPerCell = 52;

// A frame write's buffers: one slab of at most Output::kSlabCells of the rank's cells.
double output_bytes_per_rank(const RunShape& r, int ranks) {
  if (!r.output) return 0;
  const double cells = std::min(r.cells / ranks, static_cast<double>(Output::kSlabCells));
  return cells * (28.0 + 12.0 * r.nmax);
}

}  // namespace

int state_dof(int nmax) {
  Grid g;
  g.nmax = nmax;
  return g.dof();
}

double estimate_bytes_per_cell(const RunShape& r) {
  const PerCell s = scheme_cost(r.ts_type), m = motion_cost(r.motion);
  return s.a + m.a + (s.b + m.b) * r.dof + (r.substeps ? kSubstepsPerCell : 0.0);
}

double estimate_run_bytes(const RunShape& r, int ranks) {
  return r.cells * estimate_bytes_per_cell(r) + (kFixedPerRank + output_bytes_per_rank(r, ranks)) * ranks;
}

double mem_available_bytes() {
  std::ifstream f("/proc/meminfo");
  std::string key;
  double kb = 0;
  std::string unit;
  while (f >> key >> kb) {
    std::getline(f, unit);
    if (key == "MemAvailable:") return kb * 1024.0;
  }
  return -1;
}

std::string format_bytes(double bytes) {
  char buf[64];
  if (bytes >= 1e9) std::snprintf(buf, sizeof buf, "%.3g GB", bytes / 1e9);
  else std::snprintf(buf, sizeof buf, "%.3g MB", bytes / 1e6);
  return buf;
}

void check_index_range(const long long n[3], int dim, int dof) {
  double cells = 1;
  for (int d = 0; d < dim; ++d) cells *= static_cast<double>(n[d]);
  const double unknowns = cells * dof;
  if (unknowns <= static_cast<double>(PETSC_MAX_INT)) return;
  std::ostringstream o;
  o << "the grid " << n[0] << " x " << n[1];
  if (dim == 3) o << " x " << n[2];
  o << " cells with " << dof << " fields per cell has " << format_number(unknowns)
    << " unknowns, more than PETSc's 32-bit indices allow (" << PETSC_MAX_INT
    << "): use smaller -nx/-ny" << (dim == 3 ? "/-nz" : "") << " or -radius";
  throw InputError(o.str());
}

void check_memory(MPI_Comm comm, const RunShape& r) {
  int size = 1, rank = 0;
  MPI_Comm_size(comm, &size);
  MPI_Comm_rank(comm, &rank);
  // The ranks of one node share its memory: compare each node's share with its MemAvailable.
  MPI_Comm node;
  MPI_Comm_split_type(comm, MPI_COMM_TYPE_SHARED, rank, MPI_INFO_NULL, &node);
  int node_size = 1, node_rank = 0;
  MPI_Comm_size(node, &node_size);
  MPI_Comm_rank(node, &node_rank);
  double avail = node_rank == 0 ? mem_available_bytes() : 0;
  MPI_Bcast(&avail, 1, MPI_DOUBLE, 0, node);
  MPI_Comm_free(&node);
  const double total = estimate_run_bytes(r, size);
  const double share = total * node_size / size;
  // The node with the least to spare speaks for all: every rank gets the same answer.
  struct {
    double v;
    int r;
  } in = {avail >= 0 ? share - avail : -1e300, rank}, out;
  MPI_Allreduce(&in, &out, 1, MPI_DOUBLE_INT, MPI_MAXLOC, comm);
  double worst[2] = {share, avail};
  MPI_Bcast(worst, 2, MPI_DOUBLE, out.r, comm);
  std::string where = size > 1 ? " for " + count_of(size, "rank") : "";
  PetscPrintf(comm,
              "pfsinter: memory: about %s estimated%s (%.0f B per cell, %d doubles of state; "
              "-ts_type %s); %s available\n",
              format_bytes(total).c_str(), where.c_str(), estimate_bytes_per_cell(r), r.dof,
              r.ts_type.c_str(), worst[1] >= 0 ? format_bytes(worst[1]).c_str() : "unknown");
  if (out.v > 0)
    throw InputError("the grid does not fit in memory: about " + format_bytes(worst[0]) +
                     " needed on one node, " + format_bytes(worst[1]) +
                     " available (MemAvailable); use a smaller grid (-radius, -nx/-ny/-nz) or "
                     "more nodes");
}

}  // namespace pfs
