// Keeping slot-mates apart during a run (MODEL.md §6, issue 6): when two grains of one slot
// come closer than the safety gap, one of them moves to a slot that has no grain near it —
// its field is copied cell by cell and cleared in the old slot, so every grain keeps its
// ∫φ exactly and Σφ of every cell is unchanged.
#pragma once
#include <vector>

#include "pfsinter/grain_table.hpp"

namespace pfs {

struct RemapEvent {
  PetscInt grain = 0;
  int from = 0, to = 0;
};

// Surface gap estimate of two grains from barycentres and equivalent radii (from the mass).
double grain_surface_gap(const GrainTable& t, PetscInt a, PetscInt b);

// Two slot-mates closer than the gap for which no slot was free.
struct CloseMates {
  PetscInt a = 0, b = 0;
  double gap = 0;  // surface gap estimate
};

// Remaps every grain that is closer than `gap` to a slot-mate (the one with the higher id
// moves, to the lowest slot with no grain within `gap`). Grains with no free slot are
// counted in *unresolved and stay (listed in *close when given). Updates the table's slots.
// Collective.
PetscErrorCode remap_close_slot_mates(const Grid& g, Vec U, GrainTable* t, double gap,
                                      std::vector<RemapEvent>* events, int* unresolved,
                                      std::vector<CloseMates>* close = nullptr);

}  // namespace pfs
