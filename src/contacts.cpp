#include "pfsinter/contacts.hpp"

#include <metis.h>

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

namespace pfs {

void sort_contacts(std::vector<Contact>* c) {
  std::sort(c->begin(), c->end(), [](const Contact& x, const Contact& y) {
    return x.a != y.a ? x.a < y.a : x.b < y.b;
  });
  for (size_t i = 0; i < c->size(); ++i) {
    const Contact& k = (*c)[i];
    if (!(k.a < k.b)) throw std::logic_error("contact with a >= b");
    if (i && (*c)[i - 1].a == k.a && (*c)[i - 1].b == k.b)
      throw std::logic_error("duplicate contact " + std::to_string(k.a) + "-" + std::to_string(k.b));
  }
}

namespace {
// Union-find root with path halving; the smaller id wins so labels are deterministic.
PetscInt find_root(std::vector<PetscInt>& parent, PetscInt i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}
}  // namespace

std::vector<PetscInt> connected_components(PetscInt n, const std::vector<Contact>& c) {
  std::vector<PetscInt> parent(static_cast<size_t>(n));
  std::iota(parent.begin(), parent.end(), PetscInt(0));
  for (const auto& k : c) {
    PetscInt ra = find_root(parent, k.a), rb = find_root(parent, k.b);
    if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
  }
  for (PetscInt i = 0; i < n; ++i) parent[i] = find_root(parent, i);
  return parent;
}

void label_components(const std::vector<Contact>& c, GrainTable* t) {
  auto comp = connected_components(t->size(), c);
  for (auto& g : t->grains) g.component = comp[static_cast<size_t>(g.id)];
}

Ownership ownership_natural(PetscInt n, int nparts) {
  Ownership o;
  o.rank_of.resize(static_cast<size_t>(n));
  o.position.resize(static_cast<size_t>(n));
  o.first.assign(static_cast<size_t>(nparts) + 1, 0);
  for (int r = 0; r < nparts; ++r)  // PETSc's PETSC_DECIDE split: the first n % p get one more
    o.first[r + 1] = o.first[r] + n / nparts + (r < n % nparts ? 1 : 0);
  for (int r = 0; r < nparts; ++r)
    for (PetscInt i = o.first[r]; i < o.first[r + 1]; ++i) o.rank_of[i] = r, o.position[i] = i;
  return o;
}

namespace {
// Ownership from a part label per grain: parts in rank order, grains in id order inside.
Ownership ownership_from_parts(const std::vector<idx_t>& part, int nparts) {
  const PetscInt n = static_cast<PetscInt>(part.size());
  Ownership o;
  o.rank_of.resize(part.size());
  o.position.resize(part.size());
  o.first.assign(static_cast<size_t>(nparts) + 1, 0);
  for (PetscInt i = 0; i < n; ++i) o.first[part[i] + 1]++;
  for (int r = 0; r < nparts; ++r) o.first[r + 1] += o.first[r];
  std::vector<PetscInt> next(o.first.begin(), o.first.end() - 1);
  for (PetscInt i = 0; i < n; ++i) {
    o.rank_of[i] = static_cast<int>(part[i]);
    o.position[i] = next[part[i]]++;
  }
  return o;
}
}  // namespace

Ownership ownership_metis(PetscInt n, const std::vector<Contact>& c, int nparts) {
  if (nparts <= 1 || n <= nparts) return ownership_natural(n, nparts);
  // Symmetric CSR of the grain graph, as METIS wants it.
  std::vector<idx_t> xadj(static_cast<size_t>(n) + 1, 0), adj(2 * c.size());
  for (const auto& k : c) xadj[k.a + 1]++, xadj[k.b + 1]++;
  for (PetscInt i = 0; i < n; ++i) xadj[i + 1] += xadj[i];
  std::vector<idx_t> fill(xadj.begin(), xadj.end() - 1);
  for (const auto& k : c) adj[fill[k.a]++] = static_cast<idx_t>(k.b), adj[fill[k.b]++] = static_cast<idx_t>(k.a);
  idx_t nv = static_cast<idx_t>(n), ncon = 1, np = nparts, cut = 0;
  idx_t opts[METIS_NOPTIONS];
  METIS_SetDefaultOptions(opts);
  opts[METIS_OPTION_SEED] = 1;  // same partition on every rank and every run
  std::vector<idx_t> part(static_cast<size_t>(n), 0);
  int rc = METIS_PartGraphKway(&nv, &ncon, xadj.data(), adj.data(), nullptr, nullptr, nullptr,
                               &np, nullptr, nullptr, opts, &cut, part.data());
  if (rc != METIS_OK) throw std::runtime_error("METIS_PartGraphKway failed: " + std::to_string(rc));
  return ownership_from_parts(part, nparts);
}

PetscInt offprocess_nonzeros(const std::vector<Contact>& c, const Ownership& own) {
  PetscInt n = 0;
  for (const auto& k : c) n += own.rank_of[k.a] != own.rank_of[k.b] ? 1 : 0;
  return n;
}

ContactSet distribute(MPI_Comm comm, int dim, const std::vector<Contact>& all,
                      const Ownership& own) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  ContactSet s;
  s.dim = dim;
  s.n_global = static_cast<PetscInt>(all.size());
  for (const auto& k : all) {
    const int r = own.rank_of[k.a];
    if (r < rank) s.first_row++;
    if (r == rank) s.local.push_back(k);
  }
  return s;
}

}  // namespace pfs
