// A small box of touching diffuse spheres (one rank): the unit tests' state with vapour, bulk
// and interface cells of every kind, for the sweep and the passes built on it.
#pragma once
#include <petscvec.h>

#include <algorithm>
#include <cmath>

#include "pfsinter/grid.hpp"
#include "pfsinter/phases.hpp"

// Grains 0 and 1 touching along x, grain 2 at their neck (3D: above it in z; 2D: in y), with a
// linear profile 3 cells wide, projected on the simplex; c = the solid share times a ripple, so
// that μ diffuses. All centres moved by `shift` (cells), e.g. so that a grain's bulk meets the
// domain's faces. U is g's global vector on PETSC_COMM_SELF.
inline void fill_sphere_box(const pfs::Grid& g, Vec U, const double shift[3] = nullptr) {
  double centre[3][3] = {{6, 8, 8}, {17, 8, 8}, {11.5, g.dim == 3 ? 8.0 : 13.0, 13}};
  const double radius[3] = {6, 6, 3};
  for (int a = 0; a < 3 && shift; ++a)
    for (int d = 0; d < 3; ++d) centre[a][d] += shift[d];
  PetscScalar* u;
  VecGetArray(U, &u);
  const int dof = g.dof();
  const PetscInt nz = g.dim == 3 ? g.N[2] : 1;
  for (PetscInt k = 0; k < nz; ++k)
    for (PetscInt j = 0; j < g.N[1]; ++j)
      for (PetscInt i = 0; i < g.N[0]; ++i) {
        double v[3], sum = 0;
        int ids[3], ns = 0;
        for (int a = 0; a < 3; ++a) {
          const double dz = g.dim == 3 ? k - centre[a][2] : 0.0;
          const double d = std::sqrt((i - centre[a][0]) * (i - centre[a][0]) + (j - centre[a][1]) * (j - centre[a][1]) + dz * dz);
          const double p = std::min(1.0, std::max(0.0, 0.5 - (d - radius[a]) / 3.0));  // 1 inside
          if (p > 1e-3) ids[ns] = a, v[ns++] = p, sum += p;
        }
        for (int e = 0; e < ns && sum > 1; ++e) v[e] /= sum;  // on the simplex
        PetscScalar* cell = u + ((k * g.N[1] + j) * g.N[0] + i) * dof;
        pfs::write_cell(g, cell, ids, v, ns);
        cell[g.conc()] = (sum > 1 ? 1.0 : sum) * (1.0 + 0.01 * std::sin(0.9 * i + 0.4 * j));
      }
  VecRestoreArray(U, &u);
}
