#include "pfsinter/stencil.hpp"

#include "pfsinter/phases.hpp"

namespace pfs {

namespace {
inline void set_bit(std::uint64_t* mask, int a) { mask[a >> 6] |= std::uint64_t(1) << (a & 63); }
}  // namespace

void fill_cell_cache(const Grid& g, const Box& b, const ModelParams& m, const PetscScalar* u,
                     CellCache* cc) {
  const int K = static_cast<int>(g.n_grains), n = K + 1, dof = g.dof();
  const PetscInt cells = b.ghosted_cells();
  cc->n = n;
  cc->words = (n + 63) / 64;
  cc->phase.resize(static_cast<size_t>(cells) * n);
  cc->mu.resize(cells);
  cc->mob.resize(cells);
  cc->mask.assign(static_cast<size_t>(cells) * cc->words, 0);
  if (cc->want_h) cc->hslot.assign(static_cast<size_t>(cells) * K, 0.0);
  for (PetscInt c = 0; c < cells; ++c) {
    const PetscScalar* uc = u + c * dof;
    double* p = &cc->phase[static_cast<size_t>(c) * n];
    std::uint64_t* mk = &cc->mask[static_cast<size_t>(c) * cc->words];
    p[model::kVapour] = vapour_fraction(uc, g.nmax);
    for (int s = 0; s < K; ++s) p[1 + s] = 0.0;
    int ids[kMaxPhases];
    const int ni = read_ids(g, uc, ids);
    for (int e = 0; e < ni; ++e) p[1 + ids[e]] = uc[g.value(e)];
    // One pass for the sums and the mask; h_S, M and h_s then visit the non-zero grains only
    // (a zero phase adds exactly nothing to any of them).
    model::Sums sm;
    double sq = 0;
    for (int a = 0; a < n; ++a) {
      sm.s1 += p[a];
      sq += p[a] * p[a];
      if (p[a] > 0) set_bit(mk, a);
    }
    sm.s2 = 0.5 * (sm.s1 * sm.s1 - sq);
    double hs = 0, sg = 0, sgq = 0;
    for (int w = 0; w < cc->words; ++w)
      for (std::uint64_t bits = mk[w] & (w == 0 ? ~std::uint64_t(1) : ~std::uint64_t(0)); bits;
           bits &= bits - 1) {
        const int a = 64 * w + __builtin_ctzll(bits);
        const double q = p[a];
        const double h = model::h_from_sums(sm, q);
        hs += h;
        sg += q;
        sgq += q * q;
        if (cc->want_h) cc->hslot[static_cast<size_t>(c) * K + (a - 1)] = h;
      }
    cc->mu[c] = model::mu_from_c(m, uc[g.conc()], hs);
    cc->mob[c] = model::mobility_from_sums(m, p[model::kVapour], sg, sgq, hs);
  }
}

void refresh_masks(CellCache* cc) {
  const size_t cells = cc->phase.size() / cc->n;
  cc->words = (cc->n + 63) / 64;
  cc->mask.assign(cells * cc->words, 0);
  for (size_t c = 0; c < cells; ++c)
    for (int a = 0; a < cc->n; ++a)
      if (cc->phase[c * cc->n + a] > 0) set_bit(&cc->mask[c * cc->words], a);
}

int phases_in_masks(const CellCache& cc, const PetscInt* cells, int ncells, int* list) {
  int na = 0;
  for (int w = 0; w < cc.words; ++w) {
    std::uint64_t bits = 0;
    for (int q = 0; q < ncells; ++q) bits |= cc.bits(cells[q])[w];
    for (; bits; bits &= bits - 1) list[na++] = 64 * w + __builtin_ctzll(bits);
  }
  return na;
}

int active_phases(const CellCache& cc, PetscInt cell, const FaceNeighbours& f, int* list) {
  PetscInt cells[7];
  cells[0] = cell;
  for (int q = 0; q < f.count; ++q) cells[1 + q] = f.idx[q];
  return phases_in_masks(cc, cells, 1 + f.count, list);
}

int nonzero_phases(const CellCache& cc, PetscInt cell, int* list) {
  return phases_in_masks(cc, &cell, 1, list);
}

}  // namespace pfs
