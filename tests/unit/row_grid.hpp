// A row of cells (2D grid, ny = 1, one rank) with given stored lists: the unit tests' small
// states for the sweep and the passes built on it.
#pragma once
#include <petscdm.h>
#include <petscvec.h>

#include <vector>

#include "pfsinter/grid.hpp"
#include "pfsinter/params.hpp"
#include "pfsinter/phases.hpp"

struct RowGrid {
  pfs::Grid g;
  Vec U = nullptr, Ul = nullptr;
  pfs::ModelParams m;
  // nx cells of dx, N_max entries, `grains` grains in the scene, `width` ghost layers.
  int make(int nx, int nmax, PetscInt grains, double dx = 0.25, int width = 2) {
    const PetscInt n[3] = {nx, 1, 1};
    if (pfs::grid_create(PETSC_COMM_SELF, 2, n, nmax, grains, dx, width, &g)) return 1;
    if (DMCreateGlobalVector(g.da, &U) || DMCreateLocalVector(g.da, &Ul)) return 1;
    return VecSet(U, 0.0) ? 1 : 0;
  }
  void destroy() {
    VecDestroy(&U);
    VecDestroy(&Ul);
    pfs::grid_destroy(&g);
  }
  void set(int i, std::vector<int> ids, std::vector<double> v, double c) {
    PetscScalar* u;
    VecGetArray(U, &u);
    pfs::write_cell(g, u + i * g.dof(), ids.data(), v.data(), static_cast<int>(ids.size()));
    u[i * g.dof() + g.conc()] = c;
    VecRestoreArray(U, &u);
  }
  pfs::CellPhases get(int i) {
    const PetscScalar* u;
    VecGetArrayRead(U, &u);
    pfs::CellPhases p;
    pfs::read_cell(g, u + i * g.dof(), &p);
    VecRestoreArrayRead(U, &u);
    return p;
  }
  // Every double of the state, cell after cell.
  std::vector<double> values() {
    PetscInt n;
    VecGetLocalSize(U, &n);
    const PetscScalar* u;
    VecGetArrayRead(U, &u);
    std::vector<double> out(u, u + n);
    VecRestoreArrayRead(U, &u);
    return out;
  }
};
