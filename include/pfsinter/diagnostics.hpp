// Scalar diagnostics of a state (MODEL.md §7): solid amount, free energy, per-grain mass and
// barycentre, neck size and centre distance of two particles.
#pragma once
#include <array>
#include <vector>

#include "pfsinter/grain_table.hpp"
#include "pfsinter/rhs.hpp"
#include "pfsinter/scene.hpp"

namespace pfs {

struct Diagnostics {
  double solid_amount = 0;   // ∫c dV
  double free_energy = 0;    // ∫[ε a + w/ε + χμ²/2] dV
  double neck = 0;           // two particles: neck radius (2D: half width) at the mid plane
  double centre_distance = 0;  // two particles: distance of the grains' barycentres
  double mu_solid_mean = 0;  // h_S-weighted mean of μ (Gibbs–Thomson checks)
  double solid_volume = 0;   // ∫h_S dV
  double density = 0;        // solid_volume over the volume of the solid's bounding box,
                             // MODEL.md §7
  bool box_found = false;    // the bounding box: per axis the outermost crossings of h_S = ½
  Vec3 box_lo = {0, 0, 0}, box_hi = {0, 0, 0};  // (of the largest h_S over the other axes)
  // How many grains share cells (what a storage of the phases present must hold, and the
  // third-phase "ghosts" of docs/validation.md): the most grains with φ > 0 in one cell, and
  // the part of ∫Σφ_grains held by the grains after a cell's two largest.
  int phases_max = 0;
  double minor_fraction = 0;
  std::vector<double> grain_mass;                 // ∫φ_g dV per grain id
  std::vector<std::array<double, 3>> grain_bary;  // ∫φ_g x dV / ∫φ_g dV
};

// Per axis d, prof[d][i] = the largest h_S over the other axes at cell index i: the box is
// between the outermost crossings of `level`, interpolated linearly between cell centres (a
// crossing outside the first or last cell gives the domain's face). False when no cell
// reaches `level`. The same definition as python/pfsinter/measures.py: solid_bounding_box.
bool solid_box_from_profiles(const std::vector<std::vector<double>>& prof, double dx, double level,
                             Vec3* lo, Vec3* hi);

PetscErrorCode compute_diagnostics(const Grid& g, const Scene& s, const ModelParams& m, Vec Uloc,
                                   RhsWork* w, Diagnostics* out);

// Solid cross-section ∫(1 − φ_V) over the plane x = X (interpolated between cell columns).
PetscErrorCode solid_cross_section(const Grid& g, Vec U, double X, double* area);

}  // namespace pfs
