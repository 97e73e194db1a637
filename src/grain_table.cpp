#include "pfsinter/grain_table.hpp"

#include "pfsinter/phases.hpp"

namespace pfs {

namespace {

// Local sums (mass, mass·x) per grain over the owned cells: 4 doubles per grain.
PetscErrorCode local_moments(const Grid& g, Vec state, std::vector<double>* sums) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const PetscScalar* a = nullptr;
  PetscCall(VecGetArrayRead(state, &a));
  const double dv = g.cell_volume();
  CellPhases ph;
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        read_cell(g, a + b.oindex(i, j, k) * g.dof(), &ph);
        const Vec3 p = {g.x(0, i), g.x(1, j), g.dim == 3 ? g.x(2, k) : 0.0};
        for (int e = 0; e < ph.n; ++e) {
          if (ph.v[e] <= 0.0) continue;
          add_moment(sums->data() + 4 * static_cast<size_t>(ph.id[e]), ph.v[e], dv, p);
        }
      }
  PetscCall(VecRestoreArrayRead(state, &a));
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode grain_table_update(const Grid& g, Vec state, GrainTable* t) {
  PetscFunctionBeginUser;
  MPI_Comm comm;
  PetscCall(PetscObjectGetComm(reinterpret_cast<PetscObject>(g.da), &comm));
  PetscCheck(t->size() == g.n_grains, comm, PETSC_ERR_ARG_SIZ,
             "grain table of %lld grains for a grid of %lld", static_cast<long long>(t->size()),
             static_cast<long long>(g.n_grains));
  std::vector<double> sums(4 * t->grains.size(), 0.0);
  PetscCall(local_moments(g, state, &sums));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, sums.data(), static_cast<int>(sums.size()),
                             MPI_DOUBLE, MPI_SUM, comm));
  grain_table_set_moments(t, sums);
  PetscFunctionReturn(0);
}

void grain_table_set_moments(GrainTable* t, const std::vector<double>& sums) {
  for (auto& gr : t->grains) {
    const double* m = sums.data() + 4 * gr.id;
    gr.mass = m[0];
    if (m[0] > 0.0)
      for (int d = 0; d < 3; ++d) gr.x[d] = m[1 + d] / m[0];
  }
}

void grain_table_set_velocities(GrainTable* t, const std::vector<Vec3>& u, double dt) {
  for (size_t i = 0; i < t->grains.size(); ++i)
    for (int d = 0; d < 3; ++d) t->grains[i].v[d] = u[i][d] / dt;
}

}  // namespace pfs
