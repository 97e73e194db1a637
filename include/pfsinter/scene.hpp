// Initial geometries (MODEL.md §6). A scene is a list of grains plus a domain; the number
// of slots K follows from colouring the grains' proximity graph, never from a fixed cap.
#pragma once
#include <petscvec.h>

#include <string>
#include <vector>

#include "pfsinter/grid.hpp"
#include "pfsinter/params.hpp"

namespace pfs {

struct GrainSpec {
  double centre[3] = {0, 0, 0};  // length units
  double radius = 0;             // length units (a block: its half length along x)
  double half[3] = {0, 0, 0};    // block half extents; all zero = a disc / sphere
  bool open_lo = false, open_hi = false;  // block faces (−x, +x) shared with a neighbour
  int slot = 0;
  bool is_block() const { return half[0] > 0; }
  // Signed distance into the grain's shape (positive inside).
  double inside_distance(const double* x, int dim) const;
};

struct Pore {
  double centre[3] = {0, 0, 0};
  double radius = 0;
};

struct Scene {
  std::string kind;
  int dim = 2;
  PetscInt n[3] = {1, 1, 1};  // cells
  std::vector<GrainSpec> grains;
  std::vector<Pore> pores;  // vapour cut out of the solid (block_chain)
  int K = 0;
  bool matrix = false;   // embedded: grain 0 fills the domain outside the others (no vapour)
  bool planar = false;   // planar: grain 0 fills x < n[0]dx/2
  double mu0 = 0;        // initial chemical potential
  // The grains form a row along x (two particles, chains): the strain of the first and last
  // grain's barycentres means something; in packings and grids it does not (MODEL.md §7).
  bool is_row() const { return kind == "two_particle" || kind == "chain" || kind == "block_chain"; }
  double t_end = 0.02;   // default end time of this scene
};

// Builds the scene from the parameters; throws InputError when it cannot be built
// (grains outside the domain, overlapping so much that no GB profile exists, ...).
Scene build_scene(const Params& p);

// Greedy colouring of the grains' proximity graph: grains whose surfaces come closer than
// `gap` get different slots. Returns K.
int colour_grains(std::vector<GrainSpec>* grains, double gap);

// Shares the solid fraction phi_s of a point between its two nearest grains g1, g2 (by power
// distance p = |x − c|² − R², p1 ≤ p2) with the GB profile across their power bisector;
// g2 < 0: all to g1. Adds into slots[grain.slot].
void split_between_nearest(const std::vector<GrainSpec>& grains, long g1, long g2, double p1,
                           double p2, double phi_s, int dim, double eps, double* slots);

// Fills U (global vector of the grid) with the scene's fields.
PetscErrorCode scene_initialise(const Scene& s, const Grid& g, const ModelParams& m, Vec U);

}  // namespace pfs
