#include "pfsinter/stencil.hpp"

namespace pfs {

void fill_cell_cache(const Grid& g, const Box& b, const ModelParams& m, const PetscScalar* u,
                     CellCache* cc) {
  const int K = g.K, n = K + 1, dof = g.dof();
  const PetscInt cells = b.ghosted_cells();
  cc->n = n;
  cc->phase.resize(static_cast<size_t>(cells) * n);
  cc->mu.resize(cells);
  cc->mob.resize(cells);
  if (cc->want_h) cc->hslot.resize(static_cast<size_t>(cells) * K);
  for (PetscInt c = 0; c < cells; ++c) {
    const PetscScalar* uc = u + c * dof;
    double* p = &cc->phase[c * n];
    p[model::kVapour] = vapour_fraction(uc, K);
    for (int s = 0; s < K; ++s) p[1 + s] = uc[g.slot(s)];
    const double hs = model::h_solid(p, n);
    cc->mu[c] = model::mu_from_c(m, uc[g.conc()], hs);
    cc->mob[c] = model::mobility(p, n, m, hs);
    if (cc->want_h)
      for (int s = 0; s < K; ++s) cc->hslot[c * K + s] = model::h(p, n, 1 + s);
  }
}

int active_phases(const CellCache& cc, PetscInt cell, const FaceNeighbours& f, int* list) {
  const int n = cc.n;
  int na = 0;
  const double* pc = cc.phases(cell);
  for (int a = 0; a < n; ++a) {
    bool on = pc[a] > 0;
    for (int q = 0; q < f.count && !on; ++q) on = cc.phases(f.idx[q])[a] > 0;
    if (on) list[na++] = a;
  }
  return na;
}

}  // namespace pfs
