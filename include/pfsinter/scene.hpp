// Initial geometries (MODEL.md §6). A scene is a list of grains plus a domain; grain i of
// the list is stored with id i (grid.hpp). N_max, the (value, id) pairs per cell, follows from
// the grains the initial state holds near any cell (scene_phases_max), or -phases_max.
#pragma once
#include <mpi.h>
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
  bool matrix = false;   // embedded: grain 0 fills the domain outside the others (no vapour)
  bool planar = false;   // planar: grain 0 fills x < n[0]dx/2
  double mu0 = 0;        // initial chemical potential
  // The grains form a row along x (two particles, chains): the strain of the first and last
  // grain's barycentres means something; in packings and grids it does not (MODEL.md §7).
  bool is_row() const { return kind == "two_particle" || kind == "chain" || kind == "block_chain"; }
  double t_end = 0.02;   // default end time of this scene
};

// Builds the scene from the parameters; throws InputError when it cannot be built
// (grains outside the domain, overlapping so much that no GB profile exists, more grains than
// the stored ids allow (kMaxGrains), ...).
Scene build_scene(const Params& p);

// The grains of one point of the initial state: at most two (the solid is shared between the
// two nearest grains), ids (= indices in Scene::grains) ascending, every value > 0.
struct InitialPhases {
  int n = 0;
  int id[2] = {0, 0};
  double v[2] = {0, 0};
};

// Shares the solid fraction phi_s of a point between its two nearest grains g1, g2 (by power
// distance p = |x − c|² − R², p1 ≤ p2) with the GB profile across their power bisector;
// g2 < 0: all to g1. The grains' shares into *out (ascending ids, zero shares left out).
void split_between_nearest(const std::vector<GrainSpec>& grains, long g1, long g2, double p1,
                           double p2, double phi_s, int dim, double eps, InitialPhases* out);

// The initial phases at point x of a scene other than a packing, every grain considered
// (packings: PackingVoxeliser, scene_packing.hpp, gives the same from the grains near x).
void initial_phases(const Scene& s, const ModelParams& m, const double* x, InitialPhases* out);

// The stored solid amount of a cell with these phases: c(μ0, h_S(φ)).
double initial_conc(const Scene& s, const ModelParams& m, const InitialPhases& ph);

// Writes one cell of the state: the phases as (value, id) pairs (phases.hpp) and c.
void write_initial_cell(const Grid& g, const Scene& s, const ModelParams& m, const InitialPhases& ph,
                        PetscScalar* uc);

// N_max, the (value, id) pairs per cell the run stores.
struct PhasesMax {
  int nmax = 1;               // what the run uses
  int cell_max = 0;           // most grains at one cell of the initial state
  int near_max = 0;           // most grains at a cell and its face neighbours (the sweep's stencil)
  bool from_option = false;   // -phases_max set it
  bool all_grains = false;    // from the scene, capped at the number of grains
};
// From the initial state's grain lists, evaluated cell by cell without a grid (the cells are
// shared among the ranks of comm by planes; the result is the same on any number of ranks):
// near_max, capped at the number of grains and at kMaxPhases; -phases_max N (> 0) instead.
// InputError naming -phases_max when a cell of the initial state holds more than a given N.
// Collective.
PhasesMax scene_phases_max(MPI_Comm comm, const Scene& s, const Params& p);

// "N_max 6 (6 grains near a cell)" and the like, for the start-up line.
std::string describe_phases_max(const PhasesMax& pm);

// Fills U (global vector of the grid) with the scene's fields.
PetscErrorCode scene_initialise(const Scene& s, const Grid& g, const ModelParams& m, Vec U);

}  // namespace pfs
