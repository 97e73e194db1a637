#include "pfsinter/coordination.hpp"

#include <algorithm>

#include "pfsinter/allgather.hpp"
#include "pfsinter/phases.hpp"
#include "pfsinter/stencil.hpp"

namespace pfs {

Coordination coordination_from_pairs(const std::vector<std::pair<PetscInt, PetscInt>>& pairs,
                                     const std::vector<char>& present, const GrainTable& t,
                                     const Vec3& lo, const Vec3& hi, double margin) {
  Coordination c;
  std::vector<PetscInt> count(t.grains.size(), 0);
  for (const auto& [a, b] : pairs) ++count[a], ++count[b];
  c.contacts = static_cast<PetscInt>(pairs.size());
  double sum = 0;
  for (size_t q = 0; q < t.grains.size(); ++q) {
    if (!present[q]) continue;
    ++c.grains;
    bool inside = true;
    for (int d = 0; d < t.dim; ++d) {
      const double x = t.grains[q].x[d];
      inside = inside && x > lo[d] + margin && x < hi[d] - margin;
    }
    if (!inside) continue;
    ++c.inner;
    sum += static_cast<double>(count[q]);
  }
  c.mean = c.inner > 0 ? sum / static_cast<double>(c.inner) : NAN;
  return c;
}

namespace {

// Grain of the cell's largest phase (the lowest id on ties), -1 for vapour.
PetscInt cell_label(const Grid& g, const PetscScalar* uc) {
  CellPhases ph;
  read_cell(g, uc, &ph);
  double best = vapour_fraction(uc, g.nmax);
  PetscInt grain = -1;
  for (int e = 0; e < ph.n; ++e)
    if (ph.v[e] > best) best = ph.v[e], grain = ph.id[e];
  return grain;
}

}  // namespace

PetscErrorCode coordination_number(const Grid& g, Vec Uloc, const GrainTable& t, const Vec3& lo,
                                   const Vec3& hi, double margin, Coordination* out) {
  PetscFunctionBeginUser;
  MPI_Comm comm = PetscObjectComm(reinterpret_cast<PetscObject>(g.da));
  PetscCheck(t.size() == g.n_grains, comm, PETSC_ERR_ARG_SIZ, "grain table of %lld grains for a grid of %lld",
             static_cast<long long>(t.size()), static_cast<long long>(g.n_grains));
  Box b;
  PetscCall(grid_box(g, &b));
  const PetscScalar* u;
  PetscCall(VecGetArrayRead(Uloc, &u));
  // Labels of the owned cells and of the +x/+y/+z ghost layer (each face once, from its lower cell).
  std::vector<PetscInt> label(static_cast<size_t>(b.ghosted_cells()), -2);
  auto lab = [&](PetscInt i, PetscInt j, PetscInt k) {
    const PetscInt c = b.gindex(i, j, k);
    if (label[c] == -2) label[c] = cell_label(g, u + c * g.dof());
    return label[c];
  };
  std::vector<std::pair<PetscInt, PetscInt>> pairs;
  std::vector<char> present(t.grains.size(), 0);
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const PetscInt a = lab(i, j, k), ijk[3] = {i, j, k};
        if (a < 0) continue;
        present[static_cast<size_t>(a)] = 1;
        for (int d = 0; d < g.dim; ++d) {
          if (ijk[d] + 1 >= g.N[d]) continue;
          PetscInt n[3] = {i, j, k};
          ++n[d];
          const PetscInt c2 = lab(n[0], n[1], n[2]);
          if (c2 >= 0 && c2 != a) pairs.emplace_back(std::min(a, c2), std::max(a, c2));
        }
      }
  PetscCall(VecRestoreArrayRead(Uloc, &u));
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  // All ranks' pairs (a few per grain), then the union.
  std::vector<long long> mine, all;
  for (const auto& [a, c] : pairs) mine.push_back(a), mine.push_back(c);
  PetscCall(allgather_concat(comm, mine, MPI_LONG_LONG, &all));
  pairs.clear();
  for (size_t q = 0; q + 1 < all.size(); q += 2)
    pairs.emplace_back(static_cast<PetscInt>(all[q]), static_cast<PetscInt>(all[q + 1]));
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, present.data(), static_cast<int>(present.size()), MPI_CHAR,
                             MPI_MAX, comm));
  *out = coordination_from_pairs(pairs, present, t, lo, hi, margin);
  PetscFunctionReturn(0);
}

}  // namespace pfs
