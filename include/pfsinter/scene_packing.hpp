// -scene packing: a .cloud sphere packing scaled to -radius voxels, placed with a margin,
// voxelised with the obstacle profile (issue 6); sphere i is grain id i.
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

// Fills the scene (grains, domain, μ0, end time) from p.run.packing; InputError on bad input.
void build_packing_scene(const Params& p, Scene* s);

// The packing's initial phases at the cells of a box of global cell indices: the same
// construction as initial_phases (solid = profile of the distance into the union, split
// between the two nearest grains by power distance with the GB profile across their
// bisector), each cell looking only at the grains near it (buckets of 8³ cells over the box,
// each listing in ascending index the grains within two interface widths). The result does
// not depend on the box (bit for bit).
class PackingVoxeliser {
 public:
  // Cells lo[d] <= i < lo[d] + m[d] (d < dim) of spacing dx.
  PackingVoxeliser(const Scene& s, const ModelParams& m, int dim, double dx, const PetscInt lo[3],
                   const PetscInt m_cells[3]);
  // The phases of global cell (i, j, k) of the box, at its centre x.
  void at(PetscInt i, PetscInt j, PetscInt k, const double* x, InitialPhases* out) const;

 private:
  const Scene* s_;
  const ModelParams* m_;
  int dim_;
  double dx_;
  PetscInt lo_[3];
  int nb_[3];
  std::vector<size_t> start_;
  std::vector<int> items_;
};

// Voxelises the packing into U (PackingVoxeliser over the rank's owned box).
PetscErrorCode packing_initialise(const Scene& s, const Grid& g, const ModelParams& m, Vec U);

// Proximity graph: for every grain, the grains whose surfaces are closer than `gap`
// (ascending indices). Cell list, O(N).
std::vector<std::vector<int>> proximity_graph(const std::vector<GrainSpec>& grains, double gap);

}  // namespace pfs
