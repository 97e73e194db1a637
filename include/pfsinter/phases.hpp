// A cell's phases as stored (grid.hpp): up to N_max (value, grain id) pairs, in use first with
// ascending ids. The only code that knows how ids are packed; everyone else reads a cell
// through read_ids / read_cell and writes through write_cell.
#pragma once
#include <petscsys.h>

#include <cstdint>

#include "pfsinter/grid.hpp"

namespace pfs {

// The ids of a cell's entries in use (ascending) into ids[0..n); returns n.
inline int read_ids(const Grid& g, const PetscScalar* uc, int* ids) {
  int n = 0;
  const int W = g.id_words();
  for (int w = 0; w < W; ++w) {
    // + 0.5: an implicit solve may leave round-off on the word (its rate is 0, not its update).
    std::uint64_t word = static_cast<std::uint64_t>(uc[g.id_word(w)] + 0.5);
    for (int q = 0; q < kIdsPerWord && word; ++q, word >>= kIdBits) {
      const int code = static_cast<int>(word & ((std::uint64_t(1) << kIdBits) - 1));
      if (code == 0) return n;
      ids[n++] = code - 1;
    }
    if (n < (w + 1) * kIdsPerWord) return n;
  }
  return n;
}

// Entries in use: ids and values (values of empty entries are 0 and not read).
struct CellPhases {
  int n = 0;
  int id[kMaxPhases];
  double v[kMaxPhases];
};
inline void read_cell(const Grid& g, const PetscScalar* uc, CellPhases* p) {
  p->n = read_ids(g, uc, p->id);
  for (int k = 0; k < p->n; ++k) p->v[k] = uc[g.value(k)];
}

// The value of grain `grain` at the cell: 0 where it is not listed.
inline double value_of(const Grid& g, const PetscScalar* uc, int grain) {
  int ids[kMaxPhases];
  const int n = read_ids(g, uc, ids);
  for (int k = 0; k < n && ids[k] <= grain; ++k)
    if (ids[k] == grain) return uc[g.value(k)];
  return 0.0;
}

// Writes n ≤ N_max entries (ids ascending, each once) and empties the rest; c is untouched.
inline void write_cell(const Grid& g, PetscScalar* uc, const int* ids, const double* v, int n) {
  for (int k = 0; k < g.nmax; ++k) uc[g.value(k)] = k < n ? v[k] : 0.0;
  const int W = g.id_words();
  for (int w = 0; w < W; ++w) {
    std::uint64_t word = 0;
    for (int q = kIdsPerWord - 1; q >= 0; --q) {
      const int k = w * kIdsPerWord + q;
      word = (word << kIdBits) | static_cast<std::uint64_t>(k < n ? ids[k] + 1 : 0);
    }
    uc[g.id_word(w)] = static_cast<double>(word);
  }
}

// Σ of the stored values (the solid's share of the phases); the vapour is 1 minus it.
inline double grains_sum(const Grid& g, const PetscScalar* uc) {
  double s = 0;
  for (int k = 0; k < g.nmax; ++k) s += uc[g.value(k)];
  return s;
}

}  // namespace pfs
