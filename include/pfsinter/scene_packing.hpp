// -scene packing: a .cloud sphere packing scaled to -radius voxels, placed with a margin,
// slots by colouring, voxelised with the obstacle profile (issue 6).
//
// Everything here is O(N) in the number of grains (cell lists), and the voxelisation is
// O(cells · grains near a cell), so the 10 245-grain packing sets up like the 51-grain one.
#pragma once
#include <vector>

#include "pfsinter/scene.hpp"

namespace pfs {

// Voxels kept between the packing's bounding box (radii and half an interface included)
// and the domain boundary (MODEL.md §6).
constexpr double kPackingMarginVoxels = 15.0;
// The most cells along one direction a packing may span (the limit of -nx/-ny/-nz).
constexpr double kMaxCellsPerDirection = 1 << 20;

// Fills the scene (grains, domain, K, μ0, end time) from p.run.packing; InputError on bad input.
void build_packing_scene(const Params& p, Scene* s);
// Voxelises the packing into U: the same construction as scene_initialise (solid = profile of
// the distance into the union, split between the two nearest grains by power distance with
// the GB profile across their bisector), each cell looking only at the grains near it.
PetscErrorCode packing_initialise(const Scene& s, const Grid& g, const ModelParams& m, Vec U);

// Proximity graph: for every grain, the grains whose surfaces are closer than `gap`
// (ascending indices). Cell list, O(N).
std::vector<std::vector<int>> proximity_graph(const std::vector<GrainSpec>& grains, double gap);

// Proper colouring of the proximity graph at `gap` into slots (GrainSpec::slot); returns K.
// DSATUR and smallest-last greedy are both run and the one with fewer colours is kept
// (ties: DSATUR); deterministic.
int colour_packing(std::vector<GrainSpec>* grains, double gap);

// Two interface widths W = π²ε/4: the gap below which grains need different slots.
double packing_slot_gap(const ModelParams& m);

}  // namespace pfs
