// Coordination number from the label field (MODEL.md §7): a cell's label is the stored id of
// its largest phase (vapour: background), two grains touch when their labels share a cell
// face, and the mean number of touching grains is taken over the grains whose barycentre lies
// inside the solid's bounding box shrunk by `margin` per side (boundary grains have fewer
// neighbours).
#pragma once
#include <cmath>
#include <utility>
#include <vector>

#include "pfsinter/grain_table.hpp"
#include "pfsinter/grid.hpp"

namespace pfs {

struct Coordination {
  PetscInt grains = 0;    // grains that label at least one cell
  PetscInt contacts = 0;  // pairs of touching labels
  PetscInt inner = 0;     // grains inside the shrunk box (those averaged)
  double mean = NAN;      // mean contacts of the inner grains (NaN: none inside)
};

// Contacts per grain from the touching pairs, and the mean over the grains whose barycentre
// lies strictly inside [lo + margin, hi − margin] (first `dim` axes). Pure: unit-tested alone.
Coordination coordination_from_pairs(const std::vector<std::pair<PetscInt, PetscInt>>& pairs,
                                     const std::vector<char>& present, const GrainTable& t,
                                     const Vec3& lo, const Vec3& hi, double margin);

// Labels the ghosted state Uloc (stencil width ≥ 1), collects the touching pairs on all ranks,
// then the above with the solid's bounding box [lo, hi] (that of the density, diagnostics.hpp).
// Collective; the same on any number of ranks.
PetscErrorCode coordination_number(const Grid& g, Vec Uloc, const GrainTable& t, const Vec3& lo,
                                   const Vec3& hi, double margin, Coordination* out);

}  // namespace pfs
