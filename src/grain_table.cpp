#include "pfsinter/grain_table.hpp"

#include <limits>

namespace pfs {

std::vector<std::vector<PetscInt>> grains_by_slot(const GrainTable& t, int K) {
  std::vector<std::vector<PetscInt>> by(static_cast<size_t>(K));
  for (const auto& gr : t.grains)
    if (gr.slot >= 0 && gr.slot < K) by[static_cast<size_t>(gr.slot)].push_back(gr.id);
  return by;
}

PetscInt nearest_grain(const GrainTable& t, const std::vector<PetscInt>& in_slot, const Vec3& p) {
  // Linear search: a slot holds N/K grains, and most cells see one or two slots at all.
  PetscInt best = -1;
  double best_d2 = std::numeric_limits<double>::max();
  for (PetscInt id : in_slot) {
    const Vec3& x = t.grains[static_cast<size_t>(id)].x;
    double d2 = 0.0;
    for (int d = 0; d < t.dim; ++d) d2 += (p[d] - x[d]) * (p[d] - x[d]);
    if (d2 < best_d2) best_d2 = d2, best = id;
  }
  return best;
}

namespace {

// Local sums (mass, mass·x) per grain over the owned cells: 4 doubles per grain.
PetscErrorCode local_moments(const Grid& g, Vec state, const GrainTable& t,
                             std::vector<double>* sums) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const PetscScalar* a = nullptr;
  PetscCall(VecGetArrayRead(state, &a));
  const auto by = grains_by_slot(t, g.K);
  const double dv = g.cell_volume();
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const PetscScalar* cell = a + b.oindex(i, j, k) * g.dof();
        const Vec3 p = {g.x(0, i), g.x(1, j), g.dim == 3 ? g.x(2, k) : 0.0};
        for (int s = 0; s < g.K; ++s) {
          if (cell[g.slot(s)] <= 0.0) continue;
          PetscInt id = nearest_grain(t, by[static_cast<size_t>(s)], p);
          if (id < 0) continue;
          double* m = sums->data() + 4 * id;
          m[0] += cell[g.slot(s)] * dv;
          for (int d = 0; d < 3; ++d) m[1 + d] += cell[g.slot(s)] * dv * p[d];
        }
      }
  PetscCall(VecRestoreArrayRead(state, &a));
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode grain_table_update(const Grid& g, Vec state, GrainTable* t) {
  PetscFunctionBeginUser;
  std::vector<double> sums(4 * t->grains.size(), 0.0);
  PetscCall(local_moments(g, state, *t, &sums));
  MPI_Comm comm;
  PetscCall(PetscObjectGetComm(reinterpret_cast<PetscObject>(g.da), &comm));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, sums.data(), static_cast<int>(sums.size()),
                             MPI_DOUBLE, MPI_SUM, comm));
  for (auto& gr : t->grains) {
    const double* m = sums.data() + 4 * gr.id;
    gr.mass = m[0];
    // A vanished grain keeps its last barycentre so that ids stay stable.
    if (m[0] > 0.0)
      for (int d = 0; d < 3; ++d) gr.x[d] = m[1 + d] / m[0];
  }
  PetscFunctionReturn(0);
}

void grain_table_set_velocities(GrainTable* t, const std::vector<Vec3>& u, double dt) {
  for (size_t i = 0; i < t->grains.size(); ++i)
    for (int d = 0; d < 3; ++d) t->grains[i].v[d] = u[i][d] / dt;
}

}  // namespace pfs
