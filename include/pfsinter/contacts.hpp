// The contact set (grain boundaries α<β by grain id) and the grain ownership over ranks.
//
// Memory is O(N + B): contacts are a list of pairs, never an N×N table. The full sorted list
// exists on every rank only transiently (to partition the graph with METIS and label the
// connected components); distribute() then keeps the rows a rank owns.
#pragma once
#include <petscsys.h>

#include <vector>

#include "pfsinter/grain_table.hpp"

namespace pfs {

struct Contact {
  PetscInt a = 0, b = 0;  // grain ids, a < b
  double V = 0.0;         // ∫_GB 4φ_aφ_b dV
  double A = 0.0;         // V / l0 (the model's area, truncated at g_T)
  double area = 0.0;      // V / l0,T: the diagnostic estimate of the true GB area
  Vec3 du = {0, 0, 0};    // displacement jump u_a − u_b across the boundary
  Vec3 nbar = {0, 0, 0};  // Σ_GB 4φ_aφ_b n̂ dV (mean normal direction, for "absorb only")
  double mean = 0.0;      // the GB-weighted mean of the density gb_contacts was given
};

// Sorts by (a, b) and checks a < b, no duplicates: the row order every rank agrees on.
void sort_contacts(std::vector<Contact>* c);

// Connected components of the contact graph; label = lowest grain id of the component.
std::vector<PetscInt> connected_components(PetscInt n_grains, const std::vector<Contact>& c);
// Writes the labels into the table.
void label_components(const std::vector<Contact>& c, GrainTable* t);

// Which rank owns which grain (a column of C) and at which position of the column order.
// A contact row is owned by the owner of its grain a.
struct Ownership {
  std::vector<int> rank_of;            // per grain
  std::vector<PetscInt> position;      // per grain: global column index in C
  std::vector<PetscInt> first;         // per rank (+1): first column index owned
};

// Contiguous blocks in id order (PETSc's default split).
Ownership ownership_natural(PetscInt n_grains, int nparts);
// METIS_PartGraphKway on the grain graph: touching grains land on the same rank.
Ownership ownership_metis(PetscInt n_grains, const std::vector<Contact>& c, int nparts);
// Nonzeros of C in a row owned by one rank but a column owned by another.
PetscInt offprocess_nonzeros(const std::vector<Contact>& c, const Ownership& own);

// The rows a rank owns, in the global row order (owner rank, then (a, b)).
struct ContactSet {
  int dim = 3;
  PetscInt n_global = 0;         // B
  PetscInt first_row = 0;        // global index of local[0]
  std::vector<Contact> local;    // rows owned here
};

// Keeps the contacts whose grain a this rank owns. `all` must be sorted and the same on
// every rank.
ContactSet distribute(MPI_Comm comm, int dim, const std::vector<Contact>& all,
                      const Ownership& own);

}  // namespace pfs
