// The fused explicit Euler step as a PETSc TS type ("pfsinter_euler", TSRegister): TSSolve's
// loop, pre-/post-step hooks, step numbers, end time and rejection all stay PETSc's and the
// stepper's, but the step itself is one sweep (sweep.hpp: fused_euler_step) instead of TSEULER's
// right-hand side, AYPX, domain check and copy.
#pragma once
#include <petscts.h>

namespace pfs {

constexpr const char* kTSFusedEuler = "pfsinter_euler";

// Registers the type (once per process).
PetscErrorCode ts_fused_register();

// The function the type's step calls: it must advance the TS's solution by the TS's time step
// (the type then advances the time). `ctx` is handed back.
PetscErrorCode ts_fused_set_step(TS ts, PetscErrorCode (*step)(TS ts, Vec U, double dt, void* ctx),
                                 void* ctx);

}  // namespace pfs
