#include "pfsinter/scene_packing.hpp"

namespace pfs {

void build_packing_scene(const Params&, Scene*) {
  throw InputError("-scene packing is not available in this build yet (issue 6)");
}

PetscErrorCode packing_initialise(const Scene&, const Grid&, const ModelParams&, Vec) {
  PetscFunctionBeginUser;
  SETERRQ(PETSC_COMM_SELF, PETSC_ERR_SUP, "-scene packing is not available yet");
}

}  // namespace pfs
