// Sphere packings (.cloud files) and regular lattices for the contact-system study
// (MODEL.md §5.4), and geometric contacts between their particles. Units are whatever the
// file uses (the shared packings are in micrometres); nothing here depends on them.
#pragma once
#include <petscsys.h>

#include <random>
#include <string>
#include <vector>

#include "pfsinter/contacts.hpp"

namespace pfs {

struct Packing {
  int dim = 3;
  std::vector<Vec3> x;
  std::vector<double> r;
  std::vector<long> line;  // line of each sphere in its file (empty for a lattice)
  PetscInt size() const { return static_cast<PetscInt>(r.size()); }
};

// Reads '#' header/comment lines, then one "x,y,z,r" a line, and checks the packing
// (check_packing). Throws InputError naming the file and line for a malformed line or a
// radius that is not positive, naming the file for a missing one, a directory, no spheres.
Packing read_cloud(const std::string& path);

// Coordinates and radii beyond this are not a packing in any unit (and squared distances of
// 1e300 overflow).
constexpr double kCloudMaxMagnitude = 1e15;

// Throws InputError naming `source` and the line(s) of the first sphere with a coordinate or
// radius beyond ±kCloudMaxMagnitude, of two spheres with the same centre (a duplicated line:
// NaN at the first step), or of a sphere inside another (d + r_small <= r_large). O(N).
void check_packing(const Packing& p, const std::string& source);

// square (2D, n×n), hex (2D triangular, n×n), cubic (3D, n³): spacing 1, neighbours touch.
Packing make_lattice(const std::string& kind, PetscInt n);

// Pairs with centre distance ≤ r_i + r_j, sorted by (a, b); a cell list keeps it O(N).
std::vector<Contact> geometric_contacts(const Packing& p);

// Grain table with mass ∝ r^dim (sphere volume / disc area) and barycentre = centre.
GrainTable packing_grains(const Packing& p);

// Standard normal samples, portable: std::mt19937_64 (fully specified by the standard) and a
// hand-written Box–Muller (std::normal_distribution is implementation-defined).
class NormalSampler {
 public:
  explicit NormalSampler(unsigned long long seed) : rng_(seed) {}
  double next();

 private:
  double uniform();  // [0, 1) from the top 53 bits
  std::mt19937_64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// The study's right-hand side: ξ_b ~ N(mean, sigma) drawn in row order (a, b), plus
// trend·(x_c − x_m)/L along x (x_c the contact midpoint, x_m the mass centre, L the x-extent
// of the packing), then Δu_b = ξ_b n̂_b with n̂ the unit vector from a to b.
void study_rhs(const Packing& p, double mean, double sigma, unsigned long long seed,
               double trend, std::vector<Contact>* c);

}  // namespace pfs
