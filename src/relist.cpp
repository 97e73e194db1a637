#include "pfsinter/relist.hpp"

#include <algorithm>

#include "pfsinter/phases.hpp"
#include "pfsinter/stencil.hpp"

namespace pfs {

PetscErrorCode relist_state(const Grid& g, Vec U, Vec Uloc, double* short_cells) {
  PetscFunctionBeginUser;
  PetscCall(DMGlobalToLocal(g.da, U, INSERT_VALUES, Uloc));
  Box b;
  PetscCall(grid_box(g, &b));
  const Stencil st(g, b);
  const PetscScalar* u;
  PetscScalar* out;
  PetscCall(VecGetArrayRead(Uloc, &u));
  PetscCall(VecGetArray(U, &out));
  const int dof = g.dof();
  double shortage = 0;
  struct Cand {
    int id;
    double v;     // the cell's own value (> 0) or 0
    double near;  // the largest value at the cell or a face neighbour: the priority
  };
  Cand cand[7 * kMaxPhases];
  CellPhases p;
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const PetscInt c = b.gindex(i, j, k);
        const FaceNeighbours f = st.faces(i, j, k);
        int nc = 0;
        auto add = [&](int id, double own, double near) {
          for (int q = 0; q < nc; ++q)
            if (cand[q].id == id) {
              cand[q].v = std::max(cand[q].v, own);
              cand[q].near = std::max(cand[q].near, near);
              return;
            }
          cand[nc++] = Cand{id, own, near};
        };
        read_cell(g, u + c * dof, &p);
        for (int e = 0; e < p.n; ++e)
          if (p.v[e] > 0) add(p.id[e], p.v[e], 2.0 + p.v[e]);  // own grains first, always kept
        for (int q = 0; q < f.count; ++q) {
          read_cell(g, u + f.idx[q] * dof, &p);
          for (int e = 0; e < p.n; ++e)
            if (p.v[e] > 0) add(p.id[e], 0.0, p.v[e]);
        }
        if (nc > g.nmax) {
          shortage += 1;
          std::partial_sort(cand, cand + g.nmax, cand + nc,
                            [](const Cand& x, const Cand& y) { return x.near > y.near || (x.near == y.near && x.id < y.id); });
          nc = g.nmax;
        }
        std::sort(cand, cand + nc, [](const Cand& x, const Cand& y) { return x.id < y.id; });
        int ids[kMaxPhases];
        double vals[kMaxPhases];
        for (int q = 0; q < nc; ++q) ids[q] = cand[q].id, vals[q] = cand[q].v;
        write_cell(g, out + b.oindex(i, j, k) * dof, ids, vals, nc);
      }
  PetscCall(VecRestoreArrayRead(Uloc, &u));
  PetscCall(VecRestoreArray(U, &out));
  PetscCallMPI(MPI_Allreduce(&shortage, short_cells, 1, MPI_DOUBLE, MPI_SUM, PetscObjectComm((PetscObject)g.da)));
  PetscFunctionReturn(0);
}

}  // namespace pfs
