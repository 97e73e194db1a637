// Small builders shared by the contact tests.
#pragma once
#include <petscsys.h>
#include <petscblaslapack.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "pfsinter/contact_solver.hpp"

namespace pfs::test {

inline int world_size() {
  int n = 1;
  MPI_Comm_size(PETSC_COMM_WORLD, &n);
  return n;
}

// Grains of unit mass at the given points; components from the contacts.
inline GrainTable table_at(int dim, const std::vector<Vec3>& x, const std::vector<Contact>& c) {
  GrainTable t;
  t.dim = dim;
  for (size_t i = 0; i < x.size(); ++i) {
    Grain g;
    g.id = static_cast<PetscInt>(i);
    g.x = x[i];
    g.mass = 1.0;
    t.grains.push_back(g);
  }
  label_components(c, &t);
  return t;
}

inline Contact pair(PetscInt a, PetscInt b, Vec3 du) {
  Contact c;
  c.a = a, c.b = b, c.du = du;
  return c;
}

// Distributes `all` over comm with the given ownership and solves.
inline PetscErrorCode solve_on(MPI_Comm comm, const GrainTable& t, const std::vector<Contact>& all,
                               const Ownership& own, DisplacementMethod m, Displacements* r) {
  PetscFunctionBeginUser;
  ContactSolver s(comm);
  const ContactSet cs = distribute(comm, t.dim, all, own);
  PetscCall(s.build(t, cs, own));
  PetscCall(s.solve(t, cs, m, r));
  PetscFunctionReturn(0);
}

// Independent reference: minimum-norm least squares of the dense matrix by LAPACK's SVD
// (dgelss), then the mass-weighted mean removed per component.
inline std::vector<double> dense_lsq(const GrainTable& t, const std::vector<double>& A_rowmajor,
                                     PetscBLASInt m, const std::vector<double>& rhs) {
  const PetscBLASInt n = static_cast<PetscBLASInt>(t.grains.size()), one = 1;
  const PetscBLASInt ldb = std::max(m, n);
  std::vector<double> A(static_cast<size_t>(m) * n), b(static_cast<size_t>(ldb), 0.0), s(n);
  for (PetscBLASInt i = 0; i < m; ++i)
    for (PetscBLASInt j = 0; j < n; ++j) A[i + static_cast<size_t>(j) * m] = A_rowmajor[i * static_cast<size_t>(n) + j];
  std::copy(rhs.begin(), rhs.end(), b.begin());
  const double rcond = 1e-10;
  PetscBLASInt rank = 0, info = 0, lwork = -1;
  double wq = 0;
  LAPACKgelss_(&m, &n, &one, A.data(), &m, b.data(), &ldb, s.data(), &rcond, &rank, &wq, &lwork, &info);
  lwork = static_cast<PetscBLASInt>(wq);
  std::vector<double> work(static_cast<size_t>(lwork));
  LAPACKgelss_(&m, &n, &one, A.data(), &m, b.data(), &ldb, s.data(), &rcond, &rank, work.data(), &lwork, &info);
  std::vector<double> u(b.begin(), b.begin() + n);
  if (info != 0) u.assign(n, NAN);
  remove_component_mean(t, &u);
  return u;
}

// Dense C of a contact list (+1 at a, −1 at b), row-major.
inline std::vector<double> dense_c(PetscInt n, const std::vector<Contact>& c) {
  std::vector<double> A(c.size() * static_cast<size_t>(n), 0.0);
  for (size_t i = 0; i < c.size(); ++i) A[i * n + c[i].a] = 1.0, A[i * n + c[i].b] = -1.0;
  return A;
}

inline double max_abs(const std::vector<Vec3>& u, int d) {
  double m = 0;
  for (const auto& v : u) m = std::max(m, std::fabs(v[d]));
  return m;
}

}  // namespace pfs::test
