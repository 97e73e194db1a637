// -scene packing: a .cloud sphere packing scaled to -radius voxels, placed with a margin,
// slots by colouring, voxelised with the obstacle profile (issue 6).
#pragma once
#include "pfsinter/scene.hpp"

namespace pfs {

// Fills the scene (grains, domain, K, μ0, end time) from p.run.packing; InputError on bad input.
void build_packing_scene(const Params& p, Scene* s);
// Voxelises the packing into U.
PetscErrorCode packing_initialise(const Scene& s, const Grid& g, const ModelParams& m, Vec U);

}  // namespace pfs
