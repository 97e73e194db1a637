// Face neighbours of a cell on the ghosted local array, in one loop for 2D and 3D.
// Faces at the domain boundary do not exist: that is the zero-flux condition.
#pragma once
#include <cstdint>
#include <vector>

#include "pfsinter/grid.hpp"
#include "pfsinter/model.hpp"

namespace pfs {

struct FaceNeighbours {
  int count = 0;
  PetscInt idx[6];  // ghosted flat indices of the existing face neighbours
  int dir[6];       // 0,1,2 = x,y,z
};

class Stencil {
 public:
  Stencil(const Grid& g, const Box& b) : g_(g), b_(b) {
    stride_[0] = 1;
    stride_[1] = b.gm[0];
    stride_[2] = b.gm[0] * b.gm[1];
  }
  FaceNeighbours faces(PetscInt i, PetscInt j, PetscInt k) const {
    FaceNeighbours f;
    const PetscInt c = b_.gindex(i, j, k), ijk[3] = {i, j, k};
    for (int d = 0; d < g_.dim; ++d) {
      if (ijk[d] > 0) {
        f.idx[f.count] = c - stride_[d];
        f.dir[f.count++] = d;
      }
      if (ijk[d] < g_.N[d] - 1) {
        f.idx[f.count] = c + stride_[d];
        f.dir[f.count++] = d;
      }
    }
    return f;
  }
  PetscInt stride(int d) const { return stride_[d]; }

 private:
  const Grid& g_;
  const Box& b_;
  PetscInt stride_[3];
};

// Per ghosted cell: the full phase vector over every grain of the scene (vapour first, grain g
// at 1 + g), μ, the mobility M and a bit mask of the non-zero phases. n_grains + 1 wide: for
// small scenes only (the unit tests' plain references); the solver's passes read the stored
// (value, id) lists (phases.hpp) and the sweep's ring.
struct CellCache {
  int n = 0;                  // phases per cell, n_grains + 1
  int words = 1;              // 64-bit words per mask
  std::vector<double> phase;  // [cell*n + a]
  std::vector<double> mu, mob;
  std::vector<std::uint64_t> mask;  // [cell*words + w]: bit a of word a/64 set iff φ_a > 0
  bool want_h = false;        // also fill h_g per grain (the advected solid, MODEL.md §3)
  std::vector<double> hslot;  // [cell*(n-1) + g]
  const double* phases(PetscInt cell) const { return &phase[static_cast<size_t>(cell) * n]; }
  const std::uint64_t* bits(PetscInt cell) const { return &mask[static_cast<size_t>(cell) * words]; }
};

// Recomputes the masks from `phase` (for caches filled by hand, e.g. in tests).
void refresh_masks(CellCache* cc);

// Lists the phases whose bit is set in the OR of `ncells` masks (ascending); returns the count.
int phases_in_masks(const CellCache& cc, const PetscInt* cells, int ncells, int* list);

// Fills the cache from a ghosted local state array (layout of grid.hpp).
void fill_cell_cache(const Grid& g, const Box& b, const ModelParams& m, const PetscScalar* u,
                     CellCache* cache);

// Phases non-zero at the cell or at a face neighbour: the locally active set (from the masks).
int active_phases(const CellCache& cc, PetscInt cell, const FaceNeighbours& f, int* list);
// Phases non-zero at the cell itself.
int nonzero_phases(const CellCache& cc, PetscInt cell, int* list);

// φ_V = 1 − Σ of a cell's nmax stored values (empty entries are 0), with the round-off of the
// sum snapped to 0 so that grain interiors do not carry a spurious active vapour.
inline double vapour_fraction(const PetscScalar* values, int nmax) {
  double s = 0;
  for (int a = 0; a < nmax; ++a) s += values[a];
  const double v = 1.0 - s;
  return (v < 1e-14 && v > -1e-14) ? 0.0 : v;
}

}  // namespace pfs
