// The pfsinter program: options → params → scene → grid → TS loop → output.
#pragma once

namespace pfs {

// Runs the program; returns the process exit code (0 ok, 1 bad input, 2 run failed).
// PetscInitialize/Finalize happen inside.
int run_pfsinter(int argc, char** argv);

}  // namespace pfs
