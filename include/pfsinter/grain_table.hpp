// The grain table: one record per grain, replicated on every rank (O(N) memory per rank).
//
// Why replicated: any rank's cells can belong to any grain, the contact solve needs the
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
  PetscInt id = 0;         // == index in GrainTable::grains
  int slot = 0;            // order-parameter slot holding the grain
  double mass = 0.0;       // ∫φ_slot dV over the cells the grain owns (or a given mass)
  Vec3 x = {0, 0, 0};      // barycentre
  Vec3 v = {0, 0, 0};      // rigid-body velocity for the coming step
  PetscInt component = 0;  // connected component of the contact graph: its lowest grain id
};

struct GrainTable {
  int dim = 3;
  std::vector<Grain> grains;
  PetscInt size() const { return static_cast<PetscInt>(grains.size()); }
};

// The grains each slot holds, so that a cell can be matched to its nearest grain.
std::vector<std::vector<PetscInt>> grains_by_slot(const GrainTable& t, int K);

// Grain of slot s at point p: the slot's grain with the nearest barycentre (grains in one
// slot never touch, so the nearest one is the one the cell belongs to). -1 if none.
PetscInt nearest_grain(const GrainTable& t, const std::vector<PetscInt>& in_slot, const Vec3& p);

// "The grain of slot s at point p" (the slot's grain with the nearest barycentre) without a
// search over all of the slot's grains (O(N/K) per query; 400 grains a slot at 10 245 grains):
// buckets of edge h list, per slot, the grains whose barycentre is within h of the bucket. The
// nearest candidate is the nearest of all when it lies within h (a nearer one would be a
// candidate too); otherwise (far from every grain of the slot) the full search decides.
class SlotIndex {
 public:
  // h: a length a grain's cells lie within of its barycentre (a few radii); any positive h is
  // exact, the cost is lowest near the grains' size.
  void build(const GrainTable& t, int K, const Grid& g, double h);
  // `t` must be the table it was built from (or one with the same grains and barycentres).
  PetscInt nearest(const GrainTable& t, int s, const Vec3& p) const;

 private:
  int K_ = 0, dim_ = 3;
  double h_ = 1;
  int nb_[3] = {1, 1, 1};
  std::vector<int> start_;  // [bucket * K + s] .. [+1]: candidates in items_
  std::vector<PetscInt> items_;
  std::vector<std::vector<PetscInt>> by_slot_;
};

// A bucket edge for SlotIndex from the grains' masses: 1.5 equivalent radii of the largest
// grain plus two cells.
double slot_index_reach(const GrainTable& t, const Grid& g);

// Recomputes mass and barycentre of every grain from the slot fields of `state`, assigning
// each cell of slot s to the slot's grain nearest to the previous barycentre. Collective.
PetscErrorCode grain_table_update(const Grid& g, Vec state, GrainTable* t);

// v_g = u_g / dt for all grains (MDi: the step's displacement as a velocity).
void grain_table_set_velocities(GrainTable* t, const std::vector<Vec3>& u, double dt);

}  // namespace pfs
