// The grain table: one record per grain, replicated on every rank (O(N) memory per rank).
//
// Why replicated: any rank's cells can hold any grain, the contact solve needs the
// barycentres of both grains of every local contact, and N (grains) is small next to the
// field (10^4 grains against 10^8 cells). The contacts (B ≈ 3N) and the contact Mat are what
// is distributed, see contacts.hpp.
#pragma once
#include <petscsys.h>

#include <array>
#include <vector>

#include "pfsinter/grid.hpp"

namespace pfs {

using Vec3 = std::array<double, 3>;

struct Grain {
  PetscInt id = 0;         // == index in GrainTable::grains == the id stored in the cells
  double mass = 0.0;       // ∫φ_id dV (or a given mass)
  Vec3 x = {0, 0, 0};      // barycentre
  Vec3 v = {0, 0, 0};      // rigid-body velocity for the coming step
  PetscInt component = 0;  // connected component of the contact graph: its lowest grain id
};

struct GrainTable {
  int dim = 3;
  std::vector<Grain> grains;
  PetscInt size() const { return static_cast<PetscInt>(grains.size()); }
};

// Recomputes mass and barycentre of every grain from the stored (value, id) entries of
// `state`: each positive value counts for the grain its id names. The table holds the
// scene's g.n_grains grains. Collective.
PetscErrorCode grain_table_update(const Grid& g, Vec state, GrainTable* t);

// One cell's share of a grain's moment sums s[0..3] (Σ φ dV, Σ φ x_d dV): its value v, the cell
// volume dv, the cell centre x. The one expression of both passes that sum them.
inline void add_moment(double* s, double v, double dv, const Vec3& x) {
  s[0] += v * dv;
  for (int d = 0; d < 3; ++d) s[1 + d] += v * dv * x[d];
}

// Mass and barycentre of every grain from global sums [4 g]: Σ φ_g dV, [4 g + 1 + d]: Σ φ_g x_d dV
// (a vanished grain keeps its last barycentre).
void grain_table_set_moments(GrainTable* t, const std::vector<double>& sums);

// v_g = u_g / dt for all grains (MDi: the step's displacement as a velocity).
void grain_table_set_velocities(GrainTable* t, const std::vector<Vec3>& u, double dt);

}  // namespace pfs
