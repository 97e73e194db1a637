#include "pfsinter/rhs.hpp"

#include <climits>
#include <vector>

#include "pfsinter/phases.hpp"

#include "pfsinter/model.hpp"

namespace pfs {

void cell_forces(const CellCache& cc, PetscInt cell, const FaceNeighbours& f, const int* active,
                 int na, double dx, const ModelParams& m, double* force) {
  std::vector<double> vals(static_cast<size_t>(na) * (1 + f.count)), grad(na);
  const double* pn[6];
  for (int i = 0; i < na; ++i) vals[i] = cc.phases(cell)[active[i]];
  for (int q = 0; q < f.count; ++q) {
    double* v = &vals[static_cast<size_t>(q + 1) * na];
    for (int i = 0; i < na; ++i) v[i] = cc.phases(f.idx[q])[active[i]];
    pn[q] = v;
  }
  model::listed_forces(vals.data(), pn, f.count, active, na, cc.mu[cell], 1.0 / dx, m, grad.data(),
                       force);
}

PetscErrorCode rhs_evaluate(const Grid& g, const ModelParams& m, Vec Uloc, Vec F, RhsWork* w,
                            const AdvectionField* adv, bool diffusion) {
  PetscFunctionBeginUser;
  PetscCall(rhs_sweep(g, m, Uloc, F, &w->sweep, adv, diffusion));
  PetscFunctionReturn(0);
}

namespace {

// A cell's non-zero phases (ascending phase index, so the vapour first) and their values.
struct Listed {
  int n = 0;
  int list[kMaxPhases + 1];
  double v[kMaxPhases + 1];
};

// The energy sums of one owned cell (its +x, +y, +z faces and its bulk terms), from a view that
// lists a cell's non-zero phases and gives its μ: the full cache (tests) or the stored lists.
struct EnergySums {
  double grad_e = 0, bulk_w = 0, bulk_psi = 0, bulk_f = 0;
  std::vector<int> list;
  std::vector<double> pc, pn;
  explicit EnergySums(int n) : list(n), pc(n), pn(n) {}
  // Compact vectors over the union of two cells' phases: vapour always at 0 (the model's pair
  // rules), then the grains of either side; zero phases add nothing to a face's energy.
  static int merged(const Listed& x, const Listed& y, double* px, double* py) {
    const bool xv = x.n > 0 && model::is_vapour(x.list[0]), yv = y.n > 0 && model::is_vapour(y.list[0]);
    px[0] = xv ? x.v[0] : 0.0;
    py[0] = yv ? y.v[0] : 0.0;
    int nc = 1, i = xv ? 1 : 0, j = yv ? 1 : 0;
    while (i < x.n || j < y.n) {
      const int a = i < x.n ? x.list[i] : INT_MAX, b = j < y.n ? y.list[j] : INT_MAX;
      px[nc] = a <= b ? x.v[i] : 0.0;
      py[nc] = b <= a ? y.v[j] : 0.0;
      if (a <= b) ++i;
      if (b <= a) ++j;
      ++nc;
    }
    return nc;
  }
  template <class V>
  void add(const Grid& g, const Stencil& st, const ModelParams& m, const V& v, PetscInt c,
           const PetscInt ijk[3]) {
    Listed lc, ln;
    v.listed(c, &lc);
    // Each face once: the one towards +x, +y, +z, over the phases non-zero on either side.
    for (int d = 0; d < g.dim; ++d)
      if (ijk[d] < g.N[d] - 1) {
        const PetscInt nb = c + st.stride(d);
        v.listed(nb, &ln);
        const int nc = merged(lc, ln, pc.data(), pn.data());
        const bool cv = lc.n > 0 && model::is_vapour(lc.list[0]), nv = ln.n > 0 && model::is_vapour(ln.list[0]);
        if (nc - 1 + ((cv || nv) ? 1 : 0) < 2) continue;  // one phase on both sides: no gradient energy
        grad_e += model::face_energy(pc.data(), pn.data(), nc, g.dx, m);
      }
    const int nc = merged(lc, lc, pc.data(), pn.data());
    bulk_w += model::w(pc.data(), nc, m);
    const double mu = v.mu(c);
    for (int a = 0; a < nc; ++a) bulk_psi += model::h(pc.data(), nc, a) * model::psi(m, a, mu);
    bulk_f += 0.5 * m.chi * mu * mu;
  }
  void result(const Grid& g, const ModelParams& m, double* grand_potential, double* free_energy) const {
    const double dv = g.cell_volume();
    *grand_potential = dv * (m.eps * grad_e + bulk_w / m.eps + bulk_psi);
    *free_energy = dv * (m.eps * grad_e + bulk_w / m.eps + bulk_f);
  }
};

struct CacheView {
  const CellCache& cc;
  void listed(PetscInt c, Listed* l) const {
    l->n = 0;
    const double* p = cc.phases(c);
    for (int a = 0; a < cc.n; ++a)
      if (p[a] > 0) l->list[l->n] = a, l->v[l->n++] = p[a];
  }
  double mu(PetscInt c) const { return cc.mu[c]; }
};

struct StoredView {
  const RingView r;
  void listed(PetscInt c, Listed* l) const {
    l->n = 0;
    const double pv = r.phi_v(c);
    if (pv > 0) l->list[l->n] = model::kVapour, l->v[l->n++] = pv;
    CellPhases p;
    read_cell(r.g, r.cell(c), &p);
    for (int e = 0; e < p.n; ++e)
      if (p.v[e] > 0) l->list[l->n] = 1 + p.id[e], l->v[l->n++] = p.v[e];
  }
  double mu(PetscInt c) const { return r.mu(c); }
};

}  // namespace

void local_energies(const Grid& g, const Box& b, const ModelParams& m, const CellCache& cc,
                    double* grand_potential, double* free_energy) {
  const Stencil st(g, b);
  EnergySums e(cc.n + 1);
  const CacheView v{cc};
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const PetscInt ijk[3] = {i, j, k};
        e.add(g, st, m, v, b.gindex(i, j, k), ijk);
      }
  e.result(g, m, grand_potential, free_energy);
}

PetscErrorCode ring_energies(const Grid& g, const ModelParams& m, const PetscScalar* u, const Box& b,
                             SweepWork* w, double* grand_potential, double* free_energy,
                             const std::function<void(PetscInt, PetscInt, PetscInt, PetscInt)>& also) {
  PetscFunctionBeginUser;
  const Stencil st(g, b);
  EnergySums e(2 * kMaxPhases + 2);
  const StoredView v{RingView{*w, g, u}};
  PetscCall(for_each_owned_cell(g, m, u, b, w, [&](PetscInt i, PetscInt j, PetscInt k, PetscInt c) {
    const PetscInt ijk[3] = {i, j, k};
    e.add(g, st, m, v, c, ijk);
    if (also) also(i, j, k, c);
  }));
  e.result(g, m, grand_potential, free_energy);
  PetscFunctionReturn(0);
}

PetscErrorCode discrete_energies(const Grid& g, const ModelParams& m, Vec Uloc,
                                 double* grand_potential, double* free_energy, RhsWork* w) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const PetscScalar* u;
  PetscCall(VecGetArrayRead(Uloc, &u));
  double loc[2], glob[2];
  PetscCall(ring_energies(g, m, u, b, &w->sweep, &loc[0], &loc[1], nullptr));
  PetscCall(VecRestoreArrayRead(Uloc, &u));
  PetscCallMPI(MPI_Allreduce(loc, glob, 2, MPI_DOUBLE, MPI_SUM, PetscObjectComm((PetscObject)g.da)));
  *grand_potential = glob[0];
  *free_energy = glob[1];
  PetscFunctionReturn(0);
}

}  // namespace pfs
