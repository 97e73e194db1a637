#include "pfsinter/projection.hpp"

#include <algorithm>

namespace pfs {

double project_cell(double* slots, int K) {
  double sum = 0, viol = 0;
  for (int s = 0; s < K; ++s) {
    if (slots[s] < 0) {
      viol = std::max(viol, -slots[s]);
      slots[s] = 0;
    }
    sum += slots[s];
  }
  // With the vapour clipped at 0, the slots alone must sum to at most 1.
  if (sum > 1.0) {
    viol = std::max(viol, sum - 1.0);
    for (int s = 0; s < K; ++s) slots[s] /= sum;
  }
  return viol;
}

PetscErrorCode project_simplex(const Grid& g, Vec U, double* max_violation) {
  PetscFunctionBeginUser;
  PetscInt n;
  PetscScalar* u;
  PetscCall(VecGetLocalSize(U, &n));
  PetscCall(VecGetArray(U, &u));
  const int dof = g.dof();
  double viol = 0;
  for (PetscInt c = 0; c < n / dof; ++c) viol = std::max(viol, project_cell(u + c * dof, g.K));
  PetscCall(VecRestoreArray(U, &u));
  double gv;
  PetscCallMPI(MPI_Allreduce(&viol, &gv, 1, MPI_DOUBLE, MPI_MAX, PetscObjectComm((PetscObject)U)));
  if (max_violation) *max_violation = gv;
  PetscFunctionReturn(0);
}

}  // namespace pfs
