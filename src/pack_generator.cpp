#include "pfsinter/pack_generator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <utility>

#include "pfsinter/options.hpp"

namespace pfs {

namespace {

double uniform01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

Vec3 minus(const Vec3& b, const Vec3& a) { return {b[0] - a[0], b[1] - a[1], b[2] - a[2]}; }

// b − a in the periodic cube of edge L, the nearest image.
Vec3 min_image(const Vec3& a, const Vec3& b, double L) {
  Vec3 d = minus(b, a);
  for (auto& c : d) c -= L * std::nearbyint(c / L);
  return d;
}

double wrap(double v, double L) {
  const double w = v - L * std::floor(v / L);
  return w < L ? w : 0.0;  // v a hair below 0 rounds up to L
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// Cube root by Newton from above, in plain IEEE arithmetic (libm's cbrt may differ in the
// last bit between C libraries, and the relaxation would turn that into another packing).
double cube_root(double v) {
  double x = std::max(1.0, v);
  for (;;) {
    const double next = x - (x * x * x - v) / (3.0 * x * x);
    if (!(next < x)) return x;
    x = next;
  }
}

double ball_volume(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }

// Pairs whose surfaces are closer than `skin` (nearest image), for the Verlet list of the
// relaxation. Cells of edge ≥ 2 r_max + skin, 27 neighbours; all pairs when fewer than three
// cells fit across (then only the nearest image of a pair counts: the cut-out packing has no
// images, and its distances are never shorter than the nearest image's).
std::vector<std::pair<PetscInt, PetscInt>> near_pairs(const std::vector<Vec3>& x,
                                                      const std::vector<double>& r, double L,
                                                      double skin) {
  const PetscInt n = static_cast<PetscInt>(x.size());
  const double rmax = *std::max_element(r.begin(), r.end());
  const int nc = static_cast<int>(std::floor(L / (2.0 * rmax + skin)));
  std::vector<std::pair<PetscInt, PetscInt>> out;
  auto consider = [&](PetscInt i, PetscInt j) {
    const Vec3 d = min_image(x[i], x[j], L);
    const double reach = r[i] + r[j] + skin;
    if (dot(d, d) < reach * reach) out.emplace_back(i, j);
  };
  if (nc < 3) {
    for (PetscInt i = 0; i < n; ++i)
      for (PetscInt j = i + 1; j < n; ++j) consider(i, j);
    return out;
  }
  auto cell_index = [&](const Vec3& p, int c[3]) {
    for (int d = 0; d < 3; ++d) c[d] = std::min(nc - 1, static_cast<int>(wrap(p[d], L) / L * nc));
  };
  std::vector<std::vector<PetscInt>> cells(static_cast<size_t>(nc) * nc * nc);
  auto flat = [&](const int c[3]) { return (static_cast<size_t>(c[2]) * nc + c[1]) * nc + c[0]; };
  int c[3];
  for (PetscInt i = 0; i < n; ++i) cell_index(x[i], c), cells[flat(c)].push_back(i);
  for (PetscInt i = 0; i < n; ++i) {
    cell_index(x[i], c);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nb[3] = {(c[0] + dx + nc) % nc, (c[1] + dy + nc) % nc, (c[2] + dz + nc) % nc};
          for (PetscInt j : cells[flat(nb)])
            if (j > i) consider(i, j);
        }
  }
  return out;
}

}  // namespace

std::vector<double> draw_radii(PetscInt n, double mean, double cv, unsigned long long seed) {
  std::vector<double> r(static_cast<size_t>(n), mean);
  if (cv == 0.0) return r;
  const double sigma = std::sqrt(std::log1p(cv * cv));
  NormalSampler normal(seed);
  double sum = 0.0;
  for (auto& v : r) v = std::exp(sigma * normal.next()), sum += v;
  const double scale = mean * static_cast<double>(n) / sum;
  for (auto& v : r) v *= scale;
  return r;
}

RelaxResult relax_overlaps(std::vector<Vec3>* xp, const std::vector<double>& r, double L,
                           double tol, PetscInt max_iterations) {
  std::vector<Vec3>& x = *xp;
  const size_t n = x.size();
  // Unit stiffness and mass, lengths in mean radii: FIRE's usual constants (Bitzek et al.,
  // PRL 97, 170201, 2006); the largest step a ninth of a contact's period 2π/√2.
  const double dt0 = 0.05, dt_max = 0.5, alpha0 = 0.1, skin = 0.3;
  std::vector<Vec3> v(n, Vec3{0, 0, 0}), f(n), x_list = x;
  auto pairs = near_pairs(x, r, L, skin);
  double dt = dt0, alpha = alpha0;
  PetscInt uphill_free = 0;
  // Jammed: the energy has not halved in kStall iterations (unjammed, it halves within
  // ~1 500 even at 0.642), or the forces balance with overlaps left. The energy, not the largest
  // overlap: one pair's overlap jitters with FIRE's restarts.
  const PetscInt kStall = 5000;
  double energy_ref = std::numeric_limits<double>::infinity();
  PetscInt it_ref = 0;
  for (PetscInt it = 0; it < max_iterations; ++it) {
    double moved2 = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const Vec3 d = minus(x[i], x_list[i]);
      moved2 = std::max(moved2, dot(d, d));
    }
    if (4.0 * moved2 > skin * skin) pairs = near_pairs(x, r, L, skin), x_list = x;
    // Forces of ½ Σ δ², δ = r_i + r_j − d; the largest overlap relative to r_i + r_j.
    std::fill(f.begin(), f.end(), Vec3{0, 0, 0});
    double worst = 0.0, energy = 0.0;
    for (const auto& [i, j] : pairs) {
      const Vec3 d = min_image(x[i], x[j], L);
      const double dist = std::sqrt(dot(d, d)), sum = r[i] + r[j], overlap = sum - dist;
      if (overlap <= 0.0) continue;
      worst = std::max(worst, overlap / sum), energy += 0.5 * overlap * overlap;
      const Vec3 u = dist > 0.0 ? Vec3{d[0] / dist, d[1] / dist, d[2] / dist} : Vec3{1, 0, 0};
      for (int k = 0; k < 3; ++k) f[j][k] += overlap * u[k], f[i][k] -= overlap * u[k];
    }
    if (worst <= tol) return {it, worst, false};
    if (energy < 0.5 * energy_ref) energy_ref = energy, it_ref = it;
    if (it - it_ref > kStall) return {it, worst, true};
    double power = 0.0, fnorm2 = 0.0, vnorm2 = 0.0, fmax2 = 0.0;
    for (size_t i = 0; i < n; ++i) {
      power += dot(f[i], v[i]), fnorm2 += dot(f[i], f[i]), vnorm2 += dot(v[i], v[i]);
      fmax2 = std::max(fmax2, dot(f[i], f[i]));
    }
    if (std::sqrt(fmax2) < 1e-6 * worst) return {it, worst, true};
    if (power > 0.0) {
      const double mix = alpha * std::sqrt(vnorm2 / fnorm2);
      for (size_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) v[i][k] = (1.0 - alpha) * v[i][k] + mix * f[i][k];
      if (++uphill_free > 5) dt = std::min(1.1 * dt, dt_max), alpha *= 0.99;
    } else {
      std::fill(v.begin(), v.end(), Vec3{0, 0, 0});
      dt *= 0.5, alpha = alpha0, uphill_free = 0;
    }
    for (size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) v[i][k] += dt * f[i][k], x[i][k] += dt * v[i][k];
  }
  throw InputError("the overlaps did not relax within " + std::to_string(max_iterations) +
                   " iterations: -fraction is too close to jamming for these radii");
}

PetscInt join_components(Packing* p, double delta, double* largest) {
  const PetscInt n = p->size();
  PetscInt moves = 0;
  *largest = 0.0;
  for (;;) {
    const std::vector<PetscInt> label = connected_components(n, geometric_contacts(*p));
    std::vector<PetscInt> size(static_cast<size_t>(n), 0);
    for (PetscInt l : label) size[l]++;
    PetscInt smallest = -1, components = 0;
    for (PetscInt l = 0; l < n; ++l)
      if (size[l] > 0) {
        components++;
        if (smallest < 0 || size[l] < size[smallest]) smallest = l;
      }
    if (components <= 1) return moves;
    // The nearest pair (surface gap) between the smallest component and the rest.
    double gap = std::numeric_limits<double>::infinity();
    PetscInt from = -1, to = -1;
    for (PetscInt i = 0; i < n; ++i) {
      if (label[i] != smallest) continue;
      for (PetscInt j = 0; j < n; ++j) {
        if (label[j] == smallest) continue;
        const Vec3 d = minus(p->x[j], p->x[i]);
        const double g = std::sqrt(dot(d, d)) - p->r[i] - p->r[j];
        if (g < gap) gap = g, from = i, to = j;
      }
    }
    // Every other pair between the two sides is at least `gap` apart: moving by gap + delta
    // leaves none overlapping by more than delta.
    const Vec3 d = minus(p->x[to], p->x[from]);
    const double len = std::sqrt(dot(d, d)), step = gap + delta;
    for (PetscInt i = 0; i < n; ++i)
      if (label[i] == smallest)
        for (int k = 0; k < 3; ++k) p->x[i][k] += step * d[k] / len;
    *largest = std::max(*largest, step);
    moves++;
  }
}

double largest_overlap(const Packing& p, const std::vector<Contact>& c) {
  double worst = 0.0;
  for (const auto& k : c) {
    const Vec3 d = minus(p.x[k.b], p.x[k.a]);
    const double sum = p.r[k.a] + p.r[k.b];
    worst = std::max(worst, (sum - std::sqrt(dot(d, d))) / (0.5 * sum));
  }
  return worst;
}

double sphere_in_sphere_volume(double r, double R, double d) {
  if (d >= r + R) return 0.0;
  if (d + r <= R) return ball_volume(r);
  if (d + R <= r) return ball_volume(R);
  const double h = r + R - d;  // the lens of two balls at distance d
  return M_PI * h * h * (d * d + 2.0 * d * (r + R) - 3.0 * (r - R) * (r - R)) / (12.0 * d);
}

double fraction_in_sphere(const Packing& p, const Vec3& c, double R) {
  double v = 0.0;
  for (PetscInt i = 0; i < p.size(); ++i) {
    const Vec3 d = minus(p.x[i], c);
    v += sphere_in_sphere_volume(p.r[i], R, std::sqrt(dot(d, d)));
  }
  return v / ball_volume(R);
}

Packing generate_packing(const PackSpec& s, PackReport* rep) {
  if (s.n < 2) throw InputError("option -n = " + std::to_string(s.n) + ": need at least 2 spheres");
  if (!(s.fraction > 0.0 && s.fraction <= 0.74))
    throw InputError("option -fraction = " + fmt(s.fraction) + " is out of range (0, 0.74]");
  if (!(s.cv >= 0.0)) throw InputError("option -cv = " + fmt(s.cv) + " is negative");
  if (!(s.radius > 0.0)) throw InputError("option -radius = " + fmt(s.radius) + " is not positive");
  const double eta = kPackContraction;
  // Lengths in mean radii until the end; radii and centres from separate streams.
  const std::vector<double> r = draw_radii(s.n, 1.0, s.cv, s.seed ^ 0x9E3779B97F4A7C15ULL);
  double volume = 0.0;
  for (double v : r) volume += ball_volume(v);
  const double grown = cube_root(volume / s.fraction) * (1.0 + eta);  // step 1's cube
  // Near 0.64 a packing may jam, depending on its start: new random centres, from the same
  // stream. Small packings get more tries: their jamming fraction scatters more (~N^-1/2).
  const int attempts = s.n <= 1000 ? kPackAttempts : kPackAttemptsLarge;
  std::mt19937_64 rng(s.seed);
  std::vector<Vec3> x(r.size());
  RelaxResult relaxed;
  for (rep->attempts = 1;; rep->attempts++) {
    for (auto& p : x)
      for (auto& c : p) c = grown * uniform01(rng);
    relaxed = relax_overlaps(&x, r, grown, 1e-9, s.max_iterations);
    rep->iterations += relaxed.iterations;
    if (!relaxed.jammed) break;
    if (rep->attempts == attempts)
      throw InputError("-fraction " + fmt(s.fraction) + " is above jamming for these radii: " +
                       std::to_string(attempts) + " random starts jammed (largest overlap left " +
                       fmt(100.0 * relaxed.max_overlap) + " %); equal spheres jam near 0.64, " +
                       "wider size distributions (-cv) a little higher: ask for less");
  }

  // Steps 2 and 3 in file units: the cube cut out at the origin, contracted, scaled.
  const double box = grown / (1.0 + eta);
  Packing p;
  p.x.resize(x.size());
  p.r = r;
  const double inf = std::numeric_limits<double>::infinity();
  Vec3 lo = {inf, inf, inf};
  for (size_t i = 0; i < x.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      p.x[i][k] = wrap(x[i][k], grown) / (1.0 + eta);
      lo[k] = std::min(lo[k], p.x[i][k] - r[i]);
    }
  for (size_t i = 0; i < x.size(); ++i) {
    for (int k = 0; k < 3; ++k) p.x[i][k] = (p.x[i][k] - lo[k]) * s.radius;
    p.r[i] *= s.radius;
  }
  const double rmin = *std::min_element(p.r.begin(), p.r.end());
  const double rmax = *std::max_element(p.r.begin(), p.r.end());
  double largest = 0.0;
  rep->moves = join_components(&p, eta * rmin, &largest);
  rep->largest_move = largest / s.radius;

  // What a user measures: the sphere kept one largest diameter inside the cut faces (a point
  // there is covered only by spheres whose centres are in the cube), and the contacts.
  const std::vector<Contact> contacts = geometric_contacts(p);
  rep->box = box * s.radius;
  rep->fraction_bulk = volume / (box * box * box);
  rep->core_radius = std::max(0.0, 0.5 * rep->box - 2.0 * rmax);
  const Vec3 centre = {(0.5 * box - lo[0]) * s.radius, (0.5 * box - lo[1]) * s.radius,
                       (0.5 * box - lo[2]) * s.radius};
  rep->fraction_core = rep->core_radius > 0.0 ? fraction_in_sphere(p, centre, rep->core_radius)
                                              : std::nan("");
  Vec3 blo = p.x[0], bhi = p.x[0];
  for (PetscInt i = 0; i < p.size(); ++i)
    for (int k = 0; k < 3; ++k)
      blo[k] = std::min(blo[k], p.x[i][k] - p.r[i]), bhi[k] = std::max(bhi[k], p.x[i][k] + p.r[i]);
  rep->fraction_bbox = volume * std::pow(s.radius, 3) /
                       ((bhi[0] - blo[0]) * (bhi[1] - blo[1]) * (bhi[2] - blo[2]));
  std::vector<PetscInt> degree(static_cast<size_t>(p.size()), 0);
  for (const auto& k : contacts) degree[k.a]++, degree[k.b]++;
  PetscInt core = 0, core_degree = 0;
  for (PetscInt i = 0; i < p.size(); ++i) {
    const Vec3 d = minus(p.x[i], centre);
    if (dot(d, d) <= rep->core_radius * rep->core_radius) core++, core_degree += degree[i];
  }
  rep->contacts = static_cast<PetscInt>(contacts.size());
  rep->core_spheres = core;
  rep->coordination_all = 2.0 * static_cast<double>(contacts.size()) / static_cast<double>(p.size());
  rep->coordination_core = core > 0 ? static_cast<double>(core_degree) / core : std::nan("");
  rep->max_overlap = largest_overlap(p, contacts);
  if (rep->max_overlap > kPackMaxOverlap)  // steps 2 and 3 bound it; a failure is a bug
    throw std::logic_error("pack: largest overlap " + fmt(rep->max_overlap) +
                           " exceeds the bound " + fmt(kPackMaxOverlap));
  return p;
}

std::string cloud_text(const Packing& p, const std::string& comment) {
  std::string out = "# x,y,z,r" + (comment.empty() ? std::string() : "  " + comment) + "\n";
  char line[128];
  for (PetscInt i = 0; i < p.size(); ++i) {
    std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g\n", p.x[i][0], p.x[i][1], p.x[i][2],
                  p.r[i]);
    out += line;
  }
  return out;
}

}  // namespace pfs
