#include "pfsinter/slot_remap.hpp"

#include <cmath>

namespace pfs {

double grain_surface_gap(const GrainTable& t, PetscInt a, PetscInt b) {
  const Grain &ga = t.grains[a], &gb = t.grains[b];
  auto radius = [&](double m) {
    return t.dim == 2 ? std::sqrt(m / M_PI) : std::cbrt(3.0 * m / (4.0 * M_PI));
  };
  double d2 = 0;
  for (int d = 0; d < 3; ++d) d2 += (ga.x[d] - gb.x[d]) * (ga.x[d] - gb.x[d]);
  return std::sqrt(d2) - radius(ga.mass) - radius(gb.mass);
}

namespace {

// Lowest slot other than `from` with no grain (but `self`) within `gap` of grain `self`.
int free_slot(const GrainTable& t, int K, PetscInt self, int from, double gap) {
  for (int s = 0; s < K; ++s) {
    if (s == from) continue;
    bool ok = true;
    for (const auto& o : t.grains)
      if (o.id != self && o.slot == s && o.mass > 0 && grain_surface_gap(t, self, o.id) < gap) {
        ok = false;
        break;
      }
    if (ok) return s;
  }
  return -1;
}

// Moves grain `id`'s cells from slot `from` to slot `to` (the cells it owns in `from`).
PetscErrorCode move_field(const Grid& g, Vec U, const GrainTable& t, PetscInt id, int from, int to) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  PetscScalar* u;
  PetscCall(VecGetArray(U, &u));
  const auto by = grains_by_slot(t, g.K);
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        PetscScalar* cell = u + b.oindex(i, j, k) * g.dof();
        if (cell[g.slot(from)] <= 0) continue;
        const Vec3 p = {g.x(0, i), g.x(1, j), g.dim == 3 ? g.x(2, k) : 0.0};
        if (nearest_grain(t, by[from], p) != id) continue;
        cell[g.slot(to)] += cell[g.slot(from)];
        cell[g.slot(from)] = 0;
      }
  PetscCall(VecRestoreArray(U, &u));
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode remap_close_slot_mates(const Grid& g, Vec U, GrainTable* t, double gap,
                                      std::vector<RemapEvent>* events, int* unresolved,
                                      std::vector<CloseMates>* close) {
  PetscFunctionBeginUser;
  events->clear();
  *unresolved = 0;
  if (close) close->clear();
  const PetscInt n = t->size();
  for (PetscInt a = 0; a < n; ++a)
    for (PetscInt b = a + 1; b < n; ++b) {
      Grain &ga = t->grains[a], &gb = t->grains[b];
      if (ga.slot != gb.slot || ga.mass <= 0 || gb.mass <= 0) continue;
      const double ab = grain_surface_gap(*t, a, b);
      if (ab >= gap) continue;
      const int to = free_slot(*t, g.K, b, gb.slot, gap);
      if (to < 0) {
        ++*unresolved;
        if (close) close->push_back({a, b, ab});
        continue;
      }
      // The move uses the ownership of the slot before the change (b still in `from`).
      PetscCall(move_field(g, U, *t, b, gb.slot, to));
      events->push_back({b, gb.slot, to});
      gb.slot = to;
    }
  PetscFunctionReturn(0);
}

}  // namespace pfs
