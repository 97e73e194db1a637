#include "pfsinter/rhs.hpp"

#include <vector>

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

// Lists the phases whose bit is set in the OR of the given masks (ascending).
int listed(const std::uint64_t* const* masks, int nm, int words, int* list) {
  int n = 0;
  for (int q = 0; q < words; ++q) {
    std::uint64_t bits = 0;
    for (int e = 0; e < nm; ++e) bits |= masks[e][q];
    for (; bits; bits &= bits - 1) list[n++] = 64 * q + __builtin_ctzll(bits);
  }
  return n;
}

// The energy sums of one owned cell (its +x, +y, +z faces and its bulk terms), from a view that
// gives a cell's phase values, mask and μ: the full cache (tests) or the sweep's ring.
struct EnergySums {
  double grad_e = 0, bulk_w = 0, bulk_psi = 0, bulk_f = 0;
  std::vector<int> list;
  std::vector<double> pc, pn;
  explicit EnergySums(int n) : list(n), pc(n), pn(n) {}
  // Compact vectors: vapour always at 0 (the model's pair rules), then the listed grains; zero
  // phases add nothing to w, ψ or a face's energy.
  template <class V>
  int compact(const V& v, PetscInt c, int nl, double* out) const {
    int nc = 1;
    out[0] = v.value(c, model::kVapour);
    for (int i = 0; i < nl; ++i)
      if (!model::is_vapour(list[i])) out[nc++] = v.value(c, list[i]);
    return nc;
  }
  template <class V>
  void add(const Grid& g, const Stencil& st, const ModelParams& m, const V& v, PetscInt c,
           const PetscInt ijk[3]) {
    // Each face once: the one towards +x, +y, +z, over the phases non-zero on either side.
    for (int d = 0; d < g.dim; ++d)
      if (ijk[d] < g.N[d] - 1) {
        const PetscInt nb = c + st.stride(d);
        const std::uint64_t* two[2] = {v.bits(c), v.bits(nb)};
        const int nl = listed(two, 2, v.words(), list.data());
        if (nl < 2) continue;  // one phase on both sides: no gradient energy
        const int nc = compact(v, c, nl, pc.data());
        compact(v, nb, nl, pn.data());
        grad_e += model::face_energy(pc.data(), pn.data(), nc, g.dx, m);
      }
    const std::uint64_t* one[1] = {v.bits(c)};
    const int nl = listed(one, 1, v.words(), list.data());
    const int nc = compact(v, c, nl, pc.data());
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
  double value(PetscInt c, int a) const { return cc.phases(c)[a]; }
  const std::uint64_t* bits(PetscInt c) const { return cc.bits(c); }
  int words() const { return cc.words; }
  double mu(PetscInt c) const { return cc.mu[c]; }
};

}  // namespace

void local_energies(const Grid& g, const Box& b, const ModelParams& m, const CellCache& cc,
                    double* grand_potential, double* free_energy) {
  const Stencil st(g, b);
  EnergySums e(cc.n);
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
  EnergySums e(g.K + 1);
  const RingView v{*w, u, g.dof()};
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
