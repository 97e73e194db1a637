#include "pfsinter/projection.hpp"

#include <algorithm>

namespace pfs {

double project_cell(double* v, int K) {
  double sum = 0, worst = 0;
  for (int s = 0; s < K; ++s) {
    sum += v[s];
    worst = std::min(worst, v[s]);
  }
  const double vapour = 1.0 - sum;
  worst = std::min(worst, vapour);
  if (worst >= 0) return 0.0;  // on the simplex: untouched, bit for bit
  // Euclidean projection onto the simplex of all K+1 phases, the derived vapour included:
  // φ' = max(φ − θ, 0) with Σφ' = 1 (the KKT point of min |φ' − φ|²). Michelot's iteration
  // θ ← (Σ_{φ>θ} φ − 1)/#{φ > θ}: θ only grows and the set only shrinks, so it ends within
  // K+1 passes, when the set stops changing. θ ≥ 0 (Σφ = 1), so phases at 0 stay 0. The
  // values are shifted in place; the vapour follows as 1 − Σ values.
  double theta = 0;
  for (int count = -1;;) {
    double s1 = vapour > theta ? vapour : 0.0;
    int na = vapour > theta ? 1 : 0;
    for (int s = 0; s < K; ++s)
      if (v[s] > theta) s1 += v[s], ++na;
    if (na == count || na == 0) break;
    count = na;
    theta = std::max(theta, (s1 - 1.0) / na);
  }
  for (int s = 0; s < K; ++s) v[s] = std::max(v[s] - theta, 0.0);
  return -worst;
}

PetscErrorCode project_simplex(const Grid& g, Vec U, double* max_violation) {
  PetscFunctionBeginUser;
  PetscInt n;
  PetscScalar* u;
  PetscCall(VecGetLocalSize(U, &n));
  PetscCall(VecGetArray(U, &u));
  const int dof = g.dof();
  double viol = 0;
  for (PetscInt c = 0; c < n / dof; ++c) viol = std::max(viol, project_cell(u + c * dof, g.nmax));
  PetscCall(VecRestoreArray(U, &u));
  double gv;
  PetscCallMPI(MPI_Allreduce(&viol, &gv, 1, MPI_DOUBLE, MPI_MAX, PetscObjectComm((PetscObject)U)));
  if (max_violation) *max_violation = gv;
  PetscFunctionReturn(0);
}

}  // namespace pfs
