// Random dense sphere packings (green bodies) at a prescribed packing fraction, for
// pfsinter-pack and `pfsinter -scene packing`.
//
// The method, in three steps (docs/user-guide.md, "Making a green body"):
//  1. N spheres at uniformly random centres in a periodic cube whose edge gives the fraction
//     φ/(1+η)³; their overlaps relaxed to zero by FIRE minimisation of a harmonic overlap
//     energy (the "infinite-temperature quench" that makes random close packings). Below
//     jamming (≈ 0.64 for equal spheres) the minimiser stops on the first overlap-free state,
//     and there the pairs that were pushed apart sit at contact: about six per sphere at
//     0.62 within a small fraction of a percent of a radius. A start that jams is retried
//     from new random centres.
//  2. Every centre is scaled by 1/(1+η): the cube shrinks to the target fraction φ, and the
//     pairs that touched overlap by η(r_i + r_j)/(1+η). η = 0.005: at most 1 % of the pair's
//     mean radius.
//  3. The cube is cut out (its periodic images dropped: a free surface like a packing cut out
//     of a larger one), and the few spheres or clusters that touch nobody else (rattlers, and
//     surface spheres whose neighbours were images) are moved, smallest component first, rigidly
//     towards their nearest sphere until they overlap it by η·r_min: one component, and no
//     other pair overlaps by more than that.
// All arithmetic is serial and in a fixed order: the same inputs give the same bits.
#pragma once
#include <petscsys.h>

#include <string>
#include <vector>

#include "pfsinter/packing.hpp"

namespace pfs {

// Centres are scaled by 1/(1+η) after the relaxation (step 2): touching pairs overlap by
// η(r_i + r_j)/(1+η), i.e. 0.995 % of the pair's mean radius.
constexpr double kPackContraction = 0.005;
// What every output pair obeys: (r_i + r_j − d)/((r_i + r_j)/2) ≤ this.
constexpr double kPackMaxOverlap = 0.01;
// Random starts tried before a jammed fraction is an error (more than 1 000 spheres: fewer).
constexpr int kPackAttempts = 10;
constexpr int kPackAttemptsLarge = 3;

struct PackSpec {
  PetscInt n = 0;                // spheres
  double fraction = 0.62;        // target packing fraction (periodic bulk, before the cut)
  double cv = 0.0;               // coefficient of variation of the radii; 0: all equal
  double radius = 1.0;           // mean radius (file units)
  unsigned long long seed = 1;   // one seed for radii and centres
  PetscInt max_iterations = 1000000;  // FIRE iterations before giving up
};

struct PackReport {
  double box = 0.0;              // edge of the cube the packing was cut from
  double fraction_bulk = 0.0;    // Σ (4/3)π r³ / box³ (= the target up to rounding)
  double core_radius = 0.0;      // the measuring sphere: box/2 − 2 r_max about the cube centre
  double fraction_core = 0.0;    // sphere volume inside it over its volume
  double fraction_bbox = 0.0;    // sphere volume over the volume of the bounding box
  double coordination_core = 0.0;  // mean contacts of the spheres whose centre is in the core
  double coordination_all = 0.0;   // 2 · contacts / N
  PetscInt contacts = 0;
  PetscInt core_spheres = 0;
  double max_overlap = 0.0;      // largest (r_i + r_j − d)/((r_i + r_j)/2)
  PetscInt iterations = 0;       // FIRE iterations of step 1, all attempts
  int attempts = 0;              // random starts (more than one where one jammed)
  PetscInt moves = 0;            // components moved in step 3
  double largest_move = 0.0;     // longest such move, in mean radii
};

// cv = 0: n radii equal to `mean`. Else lognormal with that cv (σ² = ln(1 + cv²)), the
// sample scaled so that its mean is `mean` exactly. Portable: NormalSampler(seed).
std::vector<double> draw_radii(PetscInt n, double mean, double cv, unsigned long long seed);

// Step 1: FIRE minimisation of ½ Σ (r_i + r_j − d_ij)₊² over the centres in the periodic cube
// [0, box)³ (minimum image) until no pair overlaps by more than tol·(r_i + r_j), or until the
// spheres jam (the energy stalls: not halved in 5 000 iterations, or the forces balance with
// overlaps left; the fraction is above what this random start reaches). Throws InputError
// when neither happens within max_iterations.
struct RelaxResult {
  PetscInt iterations = 0;
  double max_overlap = 0.0;  // largest (r_i + r_j − d)/(r_i + r_j) at the end
  bool jammed = false;
};
RelaxResult relax_overlaps(std::vector<Vec3>* x, const std::vector<double>& r, double box,
                           double tol, PetscInt max_iterations);

// Step 3: while the contact graph (centre distance ≤ r_i + r_j) has more than one component,
// moves the smallest one (ties: lowest sphere id) rigidly along the line to the nearest
// sphere of another component by their gap + delta. A pair that did not touch overlaps by at
// most delta afterwards. Returns the number of moves; *largest gets the longest move.
PetscInt join_components(Packing* p, double delta, double* largest);

// Largest (r_i + r_j − d)/((r_i + r_j)/2) over the contacts (0 without any).
double largest_overlap(const Packing& p, const std::vector<Contact>& c);

// Volume of a sphere of radius r whose centre lies at distance d from the centre of a sphere
// of radius R, inside that sphere (the lens of the two).
double sphere_in_sphere_volume(double r, double R, double d);

// Σ_i |sphere_i ∩ ball(c, R)| / |ball(c, R)|: the packing fraction measured in a ball.
// Overlapping pairs count their lens twice (≤ 1e-4 of the volume at the overlaps above).
double fraction_in_sphere(const Packing& p, const Vec3& c, double R);

// Steps 1–3 and the measurements. InputError for a spec the method cannot meet.
Packing generate_packing(const PackSpec& s, PackReport* report);

// The .cloud text: "# x,y,z,r" and `comment` on the first line, then "x,y,z,r" a sphere with
// 17 significant digits (read back bit for bit).
std::string cloud_text(const Packing& p, const std::string& comment);

}  // namespace pfs
