// Whether a grid can be made at all, checked before anything large is allocated: PETSc's
// 32-bit indices and the memory of the node (one line instead of a trace or the OOM killer).
#pragma once
#include <mpi.h>

#include <string>

namespace pfs {

// What a run holds per cell beyond the state: by time-stepping scheme, grain motion, output.
struct RunShape {
  double cells = 0;          // global cells
  int dof = 1;               // doubles per cell of the state: state_dof(N_max)
  int nmax = 1;              // N_max (a frame write's buffers hold N_max pairs per cell)
  std::string ts_type = "euler";
  std::string motion = "do";  // do | advmu | mdi | imposed
  bool output = false;
  bool substeps = false;     // -diffusion_substeps > 1: μ and M fields and their 1-dof DMDA
};

// The state's doubles per cell for N_max pairs (grid.hpp: N_max values, ⌈N_max/3⌉ packed id
// words, c), before a Grid exists.
int state_dof(int nmax);

// Estimated peak memory of the whole run [bytes]: cells · (a + b·dof) with a, b from measured
// peak RSS (docs/performance.md), plus a fixed part per rank and, with output, one slab of a
// frame write's buffers per rank.
double estimate_run_bytes(const RunShape& r, int ranks);
// The part per cell of it, a + b·dof [bytes] (without output's slab).
double estimate_bytes_per_cell(const RunShape& r);

// MemAvailable of /proc/meminfo [bytes]; < 0 when it cannot be read.
double mem_available_bytes();

// InputError when cells · dof exceeds PetscInt (names -nx/-ny/-nz and the counts).
void check_index_range(const long long n[3], int dim, int dof);

// Prints the estimate; InputError with the estimate and what is available when a node's share
// exceeds its MemAvailable. Collective.
void check_memory(MPI_Comm comm, const RunShape& r);

// "1.23 GB", "512 MB".
std::string format_bytes(double bytes);

}  // namespace pfs
