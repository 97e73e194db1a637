// Checkpoint/restart (-checkpoint_interval, -restart). A checkpoint is a directory
// OUT/checkpoint_<step>/ holding state.h5 (the whole state vector: dataset "state", float64
// [(N2,) N1, N0, dof] with the ids packed as grid.hpp says, attributes nmax and n_grains) and
// meta.txt (version 3: time, step, grid, layout = N_max, grain count and dof, the run's
// settings, the stepper's counters, the grain table, the output written so far).
// It is written as a temporary directory and renamed into place, then OUT/checkpoint.latest
// is replaced atomically; older checkpoints are removed. A restarted run continues the files
// of its output directory and ends bit-identical to the uninterrupted run (explicit and
// non-adaptive TS; an adaptive controller's history is not saved).
#pragma once
#include <string>

#include "pfsinter/stepper.hpp"

namespace pfs {

PetscErrorCode checkpoint_write(Stepper* s, Vec U, PetscInt step, double t);

// Reads DIR (a checkpoint directory, or an output directory with checkpoint.latest) into U and
// the stepper; InputError (one line naming the file) when it is missing or malformed, for
// another grid, another layout (N_max, grain count) or the dense layout (version 2 and older).
PetscErrorCode checkpoint_read(const std::string& dir, Stepper* s, Vec U, PetscInt* step, double* t);

}  // namespace pfs
