#include "pfsinter/ts_fused.hpp"

#include <petsc/private/tsimpl.h>

namespace pfs {

namespace {

struct FusedData {
  PetscErrorCode (*step)(TS, Vec, double, void*) = nullptr;
  void* ctx = nullptr;
};

PetscErrorCode TSStep_Fused(TS ts) {
  PetscFunctionBeginUser;
  auto* d = static_cast<FusedData*>(ts->data);
  PetscCheck(d->step, PetscObjectComm((PetscObject)ts), PETSC_ERR_ORDER,
             "ts_fused_set_step() was not called");
  PetscCall(TSPreStage(ts, ts->ptime));
  PetscCall(d->step(ts, ts->vec_sol, ts->time_step, d->ctx));
  ts->ptime += ts->time_step;
  PetscFunctionReturn(0);
}

PetscErrorCode TSDestroy_Fused(TS ts) {
  PetscFunctionBeginUser;
  delete static_cast<FusedData*>(ts->data);
  ts->data = nullptr;
  PetscFunctionReturn(0);
}

PetscErrorCode TSNoop_Fused(TS) { return 0; }

PetscErrorCode TSCreate_Fused(TS ts) {
  PetscFunctionBeginUser;
  ts->data = new FusedData;
  ts->ops->step = TSStep_Fused;
  ts->ops->destroy = TSDestroy_Fused;
  ts->ops->setup = TSNoop_Fused;
  ts->ops->reset = TSNoop_Fused;
  ts->usessnes = PETSC_FALSE;
  ts->default_adapt_type = TSADAPTNONE;
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode ts_fused_register() {
  PetscFunctionBeginUser;
  static bool done = false;
  if (!done) PetscCall(TSRegister(kTSFusedEuler, TSCreate_Fused));
  done = true;
  PetscFunctionReturn(0);
}

PetscErrorCode ts_fused_set_step(TS ts, PetscErrorCode (*step)(TS, Vec, double, void*), void* ctx) {
  PetscFunctionBeginUser;
  PetscBool is;
  PetscCall(PetscObjectTypeCompare((PetscObject)ts, kTSFusedEuler, &is));
  PetscCheck(is, PetscObjectComm((PetscObject)ts), PETSC_ERR_ARG_WRONG, "not a %s TS", kTSFusedEuler);
  auto* d = static_cast<FusedData*>(ts->data);
  d->step = step;
  d->ctx = ctx;
  PetscFunctionReturn(0);
}

}  // namespace pfs
