#include "pfsinter/scene_packing.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <sstream>
#include <tuple>
#include <unordered_map>

#include "pfsinter/model.hpp"
#include "pfsinter/packing.hpp"

namespace pfs {

namespace {

double interface_width(const ModelParams& m) { return M_PI * M_PI * m.eps / 4.0; }

// Greedy colouring in a given order: each grain takes the lowest slot its coloured
// neighbours leave free.
int greedy_in_order(const std::vector<std::vector<int>>& adj, const std::vector<int>& order,
                    std::vector<int>* colour) {
  const int n = static_cast<int>(adj.size());
  colour->assign(n, -1);
  int K = 0;
  std::vector<int> mark;
  for (const int v : order) {
    mark.assign(adj[v].size() + 1, 0);
    for (const int u : adj[v])
      if ((*colour)[u] >= 0 && (*colour)[u] <= static_cast<int>(adj[v].size())) mark[(*colour)[u]] = 1;
    int c = 0;
    while (mark[c]) ++c;
    (*colour)[v] = c;
    K = std::max(K, c + 1);
  }
  return K;
}

// Smallest-last order (repeatedly remove a grain of least remaining degree; colour in the
// reverse order): at most degeneracy + 1 colours. Bucket queue, O(N + E).
std::vector<int> smallest_last_order(const std::vector<std::vector<int>>& adj) {
  const int n = static_cast<int>(adj.size());
  std::vector<int> deg(n);
  int maxdeg = 0;
  for (int v = 0; v < n; ++v) maxdeg = std::max(maxdeg, deg[v] = static_cast<int>(adj[v].size()));
  std::vector<std::set<int>> bucket(maxdeg + 1);
  for (int v = 0; v < n; ++v) bucket[deg[v]].insert(v);
  std::vector<char> gone(n, 0);
  std::vector<int> removed;
  removed.reserve(n);
  int low = 0;
  for (int step = 0; step < n; ++step) {
    low = std::max(0, low - 1);
    while (bucket[low].empty()) ++low;
    const int v = *bucket[low].begin();
    bucket[low].erase(bucket[low].begin());
    gone[v] = 1;
    removed.push_back(v);
    for (const int u : adj[v])
      if (!gone[u]) {
        bucket[deg[u]].erase(u);
        bucket[--deg[u]].insert(u);
      }
  }
  std::reverse(removed.begin(), removed.end());
  return removed;
}

// DSATUR: colour next the grain with the most distinct neighbour colours (ties: most
// neighbours, then lowest index).
int dsatur(const std::vector<std::vector<int>>& adj, std::vector<int>* colour) {
  const int n = static_cast<int>(adj.size());
  colour->assign(n, -1);
  std::vector<std::set<int>> seen(n);
  using Key = std::tuple<int, int, int>;  // (−saturation, −degree, index)
  std::set<Key> queue;
  for (int v = 0; v < n; ++v) queue.insert({0, -static_cast<int>(adj[v].size()), v});
  int K = 0;
  while (!queue.empty()) {
    const int v = std::get<2>(*queue.begin());
    queue.erase(queue.begin());
    int c = 0;
    while (seen[v].count(c)) ++c;
    (*colour)[v] = c;
    K = std::max(K, c + 1);
    for (const int u : adj[v]) {
      if ((*colour)[u] >= 0 || seen[u].count(c)) continue;
      const int deg = -static_cast<int>(adj[u].size());
      queue.erase({-static_cast<int>(seen[u].size()), deg, u});
      seen[u].insert(c);
      queue.insert({-static_cast<int>(seen[u].size()), deg, u});
    }
  }
  return K;
}

// Culberson's iterated greedy: recolouring greedily in an order that keeps each colour class
// together never needs more colours, and often fewer. Class orders cycle through reversed,
// largest first and a fixed-seed shuffle, so the result is deterministic.
int iterated_greedy(const std::vector<std::vector<int>>& adj, int rounds, std::vector<int>* colour) {
  const int n = static_cast<int>(adj.size());
  int K = 0;
  for (const int c : *colour) K = std::max(K, c + 1);
  std::mt19937_64 rng(20240601ULL);
  std::vector<int> best = *colour, cur = *colour;
  int bestK = K;
  for (int it = 0; it < rounds; ++it) {
    int k = 0;
    for (const int c : cur) k = std::max(k, c + 1);
    std::vector<std::vector<int>> cls(k);
    for (int v = 0; v < n; ++v) cls[cur[v]].push_back(v);
    std::vector<int> perm(k);
    for (int c = 0; c < k; ++c) perm[c] = c;
    if (it % 3 == 0) {
      std::reverse(perm.begin(), perm.end());
    } else if (it % 3 == 1) {
      std::stable_sort(perm.begin(), perm.end(), [&](int a, int b) { return cls[a].size() > cls[b].size(); });
    } else {
      for (int c = k - 1; c > 0; --c) std::swap(perm[c], perm[static_cast<int>(rng() % (c + 1))]);
    }
    std::vector<int> order;
    order.reserve(n);
    for (const int c : perm) order.insert(order.end(), cls[c].begin(), cls[c].end());
    const int kk = greedy_in_order(adj, order, &cur);
    if (kk < bestK) {
      bestK = kk;
      best = cur;
    }
  }
  *colour = best;
  return bestK;
}

// Uniform bucket grid over the grains' centres for the proximity search.
struct CentreCells {
  double h = 1, lo[3] = {0, 0, 0};
  std::unordered_map<long long, std::vector<int>> cells;
  long long key(const int c[3]) const {
    return ((static_cast<long long>(c[2]) + 4096) * 8192 + (c[1] + 4096)) * 8192 + (c[0] + 4096);
  }
  void coords(const double* x, int c[3]) const {
    for (int d = 0; d < 3; ++d) c[d] = static_cast<int>(std::floor((x[d] - lo[d]) / h));
  }
};

std::string fmt(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

}  // namespace

double packing_slot_gap(const ModelParams& m) { return 2.0 * interface_width(m); }

std::vector<std::vector<int>> proximity_graph(const std::vector<GrainSpec>& grains, double gap) {
  const int n = static_cast<int>(grains.size());
  std::vector<std::vector<int>> adj(n);
  if (n == 0) return adj;
  CentreCells cl;
  double rmax = 0;
  for (int d = 0; d < 3; ++d) cl.lo[d] = 1e300;
  for (const auto& g : grains) {
    rmax = std::max(rmax, g.radius);
    for (int d = 0; d < 3; ++d) cl.lo[d] = std::min(cl.lo[d], g.centre[d]);
  }
  // Two grains can be closer than the gap only if their centres are within 2 r_max + gap.
  cl.h = std::max(2 * rmax + gap, 1e-12);
  for (int i = 0; i < n; ++i) {
    int c[3];
    cl.coords(grains[i].centre, c);
    cl.cells[cl.key(c)].push_back(i);
  }
  for (int i = 0; i < n; ++i) {
    int c[3];
    cl.coords(grains[i].centre, c);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nb[3] = {c[0] + dx, c[1] + dy, c[2] + dz};
          const auto it = cl.cells.find(cl.key(nb));
          if (it == cl.cells.end()) continue;
          for (const int j : it->second) {
            if (j == i) continue;
            double d2 = 0;
            for (int d = 0; d < 3; ++d) {
              const double e = grains[i].centre[d] - grains[j].centre[d];
              d2 += e * e;
            }
            if (std::sqrt(d2) - grains[i].radius - grains[j].radius < gap) adj[i].push_back(j);
          }
        }
    std::sort(adj[i].begin(), adj[i].end());
  }
  return adj;
}

int colour_packing(std::vector<GrainSpec>* grains, double gap) {
  const auto adj = proximity_graph(*grains, gap);
  std::vector<int> c1, c2;
  const int k1 = dsatur(adj, &c1);
  const int k2 = greedy_in_order(adj, smallest_last_order(adj), &c2);
  std::vector<int> best = k2 < k1 ? c2 : c1;
  const int K = iterated_greedy(adj, 300, &best);
  for (size_t i = 0; i < grains->size(); ++i) (*grains)[i].slot = best[i];
  return K;
}

void build_packing_scene(const Params& p, Scene* s) {
  const ModelParams& m = p.model;
  const RunParams& r = p.run;
  if (r.packing.empty())
    throw InputError("-scene packing needs option -packing FILE (a .cloud sphere packing)");
  // The packing scene is 3D; a default -dim (2) means "not given".
  if (r.dim != 3 && Options(pfsinter_option_table()).is_set("dim"))
    throw InputError("option -dim = " + std::to_string(r.dim) +
                     ": -scene packing is 3D (give -dim 3 or leave -dim out)");
  if (r.padding > 0 && r.padding < kPackingMarginVoxels)
    throw InputError("option -padding = " + fmt(r.padding) + " voxels: -scene packing keeps at least " +
                     fmt(kPackingMarginVoxels) + " voxels to the domain boundary");
  const Packing pk = read_cloud(r.packing);

  s->kind = "packing";
  s->dim = 3;
  s->matrix = s->planar = false;
  double mean_r = 0;
  for (const double ri : pk.r) mean_r += ri;
  mean_r /= static_cast<double>(pk.r.size());
  const double R = r.radius * m.dx, scale = R / mean_r;  // file units → length units
  // DEM spheres barely touch: without an initial neck no cell of a contact reaches
  // φ_aφ_b ≥ g_T and MDi finds no GB. Grow every sphere by the two-particle scene's overlap.
  const double neck = r.packing_neck >= 0 ? r.packing_neck * m.dx : M_PI * M_PI * m.eps / 24.0;
  s->grains.assign(pk.r.size(), GrainSpec{});
  for (size_t i = 0; i < pk.r.size(); ++i) {
    for (int d = 0; d < 3; ++d) s->grains[i].centre[d] = pk.x[i][d] * scale;
    s->grains[i].radius = pk.r[i] * scale + neck;
  }

  // Domain: bounding box of the grains plus half an interface, then the margin.
  const double half = 0.5 * interface_width(m), dx = m.dx;
  const double margin = (r.padding > 0 ? r.padding : kPackingMarginVoxels) * dx;
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (const auto& gr : s->grains)
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], gr.centre[d] - gr.radius - half);
      hi[d] = std::max(hi[d], gr.centre[d] + gr.radius + half);
    }
  const int user[3] = {r.nx, r.ny, r.nz};
  const char* names[3] = {"nx", "ny", "nz"};
  for (int d = 0; d < 3; ++d) {
    // In double first: a packing many radii across would overflow the cell counts.
    const double need_cells = std::ceil((hi[d] - lo[d]) / dx + 2 * kPackingMarginVoxels - 1e-9);
    const double auto_cells = std::ceil((hi[d] - lo[d] + 2 * margin) / dx - 1e-9);
    if (std::max(need_cells, auto_cells) > kMaxCellsPerDirection)
      throw InputError("the packing " + r.packing + " at -radius " + fmt(r.radius) + " spans " +
                       format_number(std::max(need_cells, auto_cells)) + " cells along " +
                       "xyz"[d] + ", more than " + format_number(kMaxCellsPerDirection) +
                       " (a smaller -radius, or a packing fewer radii across)");
    const PetscInt need = static_cast<PetscInt>(need_cells);
    const PetscInt auto_n = static_cast<PetscInt>(auto_cells);
    const PetscInt n = user[d] > 0 ? user[d] : auto_n;
    if (n < need)
      throw InputError("option -" + std::string(names[d]) + " = " + std::to_string(n) +
                       " is too small: the packing " + r.packing + " at -radius " + fmt(r.radius) +
                       " needs at least " + std::to_string(need) + " cells (" +
                       fmt(kPackingMarginVoxels) + " voxels margin per side)");
    s->n[d] = n;
    const double shift = 0.5 * (n * dx - (hi[d] - lo[d])) - lo[d];
    for (auto& gr : s->grains) gr.centre[d] += shift;
  }

  s->K = colour_packing(&s->grains, packing_slot_gap(m));
  // Gibbs–Thomson over the grains as built (neck included): 2γ_s⟨1/r⟩. With 2γ_s/R of the
  // -radius instead, the spheres (R + neck) start supersaturated; the surface relaxes first,
  // the GBs stay above μ̂ and MDi pushes every pair apart (two spheres: v reversed, ×10).
  double inv_r = 0;
  for (const auto& gr : s->grains) inv_r += 1.0 / gr.radius;
  inv_r /= static_cast<double>(s->grains.size());
  s->mu0 = r.mu_init == "zero" ? 0.0 : 2.0 * m.gamma_s * inv_r * r.mu_init_scale;
  s->t_end = 0.01;
  // Radii as scaled (mean = -radius) and as built (plus the neck): say which is which.
  double rmin = 1e300, rmax = 0;
  for (const auto& gr : s->grains) {
    rmin = std::min(rmin, gr.radius - neck);
    rmax = std::max(rmax, gr.radius - neck);
  }
  char radii[256];
  std::snprintf(radii, sizeof radii,
                "radii %.2f..%.2f voxels (mean %s = -radius) + neck %.2f = %.2f..%.2f as built",
                rmin / dx, rmax / dx, format_number(r.radius).c_str(), neck / dx,
                (rmin + neck) / dx, (rmax + neck) / dx);
  const long long cells = static_cast<long long>(s->n[0]) * s->n[1] * s->n[2];
  PetscPrintf(PETSC_COMM_WORLD,
              "pfsinter: packing %s: %s, %s, %s (gap %.2f voxels = 2 interface widths), %lld "
              "cells\n",
              r.packing.c_str(), count_of(static_cast<long long>(s->grains.size()), "grain").c_str(),
              radii, count_of(s->K, "slot").c_str(), packing_slot_gap(m) / dx, cells);
}

PetscErrorCode packing_initialise(const Scene& s, const Grid& g, const ModelParams& m, Vec U) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const int K = g.K, dof = g.dof(), n = K + 1;
  const double dx = g.dx, half = 0.5 * interface_width(m);
  // Grains a cell must consider: those whose surface is within two interface widths. Inside
  // that range are the grain whose obstacle profile is non-zero at the cell and the two
  // nearest by power distance wherever their bisector profile is not yet 0 or 1 (the power
  // plane of two close spheres lies midway in their gap, W/2 from the interface), so the
  // result equals the all-grains construction of scene_initialise (tested bitwise).
  const double reach = 4.0 * half;
  // Buckets of hb × hb × hb over this rank's owned box; each lists, in ascending grain index,
  // the grains whose reach sphere meets it.
  const PetscInt bc = 8;  // bucket edge in cells
  const double hb = bc * dx;
  double blo[3];
  int nb[3];
  for (int d = 0; d < 3; ++d) {
    blo[d] = b.xs[d] * dx;
    nb[d] = d < g.dim ? static_cast<int>((b.xm[d] + bc - 1) / bc) : 1;
    if (nb[d] < 1) nb[d] = 1;
  }
  const size_t nbuckets = static_cast<size_t>(nb[0]) * nb[1] * nb[2];
  std::vector<size_t> start(nbuckets + 1, 0);
  std::vector<int> items;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<size_t> fill(start.begin(), start.end() - 1);
    for (size_t q = 0; q < s.grains.size(); ++q) {
      const GrainSpec& gr = s.grains[q];
      const double rr = gr.radius + reach;
      int l[3], h[3];
      for (int d = 0; d < 3; ++d) {
        if (d >= g.dim) {
          l[d] = h[d] = 0;
          continue;
        }
        l[d] = std::max(0, static_cast<int>(std::floor((gr.centre[d] - rr - blo[d]) / hb)));
        h[d] = std::min(nb[d] - 1, static_cast<int>(std::floor((gr.centre[d] + rr - blo[d]) / hb)));
      }
      for (int z = l[2]; z <= h[2]; ++z)
        for (int y = l[1]; y <= h[1]; ++y)
          for (int x = l[0]; x <= h[0]; ++x) {
            const int c[3] = {x, y, z};
            double d2 = 0;  // distance² from the centre to the bucket's box
            for (int d = 0; d < g.dim; ++d) {
              const double a = blo[d] + c[d] * hb, e = std::max({a - gr.centre[d], 0.0, gr.centre[d] - a - hb});
              d2 += e * e;
            }
            if (d2 > rr * rr) continue;
            const size_t k = (static_cast<size_t>(z) * nb[1] + y) * nb[0] + x;
            if (pass == 0)
              ++start[k + 1];
            else
              items[fill[k]++] = static_cast<int>(q);
          }
    }
    if (pass == 0) {
      for (size_t k = 0; k < nbuckets; ++k) start[k + 1] += start[k];
      items.resize(start[nbuckets]);
    }
  }

  PetscScalar* u;
  PetscCall(VecGetArray(U, &u));
  std::vector<double> slots(K), phases(n);
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const double x[3] = {g.x(0, i), g.x(1, j), g.dim == 3 ? g.x(2, k) : 0.0};
        const PetscInt ijk[3] = {i, j, k};
        size_t bk = 0;
        for (int d = 2; d >= 0; --d) {
          const int c = d < g.dim ? static_cast<int>((ijk[d] - b.xs[d]) / bc) : 0;
          bk = bk * nb[d] + c;
        }
        // The same selection as scene_initialise, over the bucket's grains in index order.
        double solid = -1e300, p1 = 1e300, p2 = 1e300;
        int g1 = -1, g2 = -1;
        for (size_t it = start[bk]; it < start[bk + 1]; ++it) {
          const GrainSpec& gr = s.grains[items[it]];
          double d2 = 0;
          for (int d = 0; d < g.dim; ++d) d2 += (x[d] - gr.centre[d]) * (x[d] - gr.centre[d]);
          const double rq = std::sqrt(d2), pw = d2 - gr.radius * gr.radius;
          solid = std::max(solid, gr.radius - rq);
          if (pw < p1) {
            p2 = p1;
            g2 = g1;
            p1 = pw;
            g1 = items[it];
          } else if (pw < p2) {
            p2 = pw;
            g2 = items[it];
          }
        }
        std::fill(slots.begin(), slots.end(), 0.0);
        const double phi_s = model::profile(solid, m.eps);
        if (phi_s > 0 && g1 >= 0) {
          split_between_nearest(s.grains, static_cast<long>(g1),
                                (g2 < 0 || s.grains.size() == 1) ? -1 : static_cast<long>(g2), p1,
                                p2, phi_s, g.dim, m.eps, slots.data());
        }
        PetscScalar* uc = u + b.oindex(i, j, k) * dof;
        // h_S from the non-zero phases only (vapour first, slots ascending): zeros add
        // nothing to the sums, so this is h_solid of the full vector to the bit, in O(1).
        int nz = 1;
        phases[0] = 1.0;
        for (int q = 0; q < K; ++q) {
          uc[g.slot(q)] = slots[q];
          phases[0] -= slots[q];
          if (slots[q] != 0.0) phases[nz++] = slots[q];
        }
        if (phases[0] < 1e-14) phases[0] = 0.0;
        uc[g.conc()] = model::c_from_mu(m, s.mu0, model::h_solid(phases.data(), nz));
      }
  PetscCall(VecRestoreArray(U, &u));
  PetscFunctionReturn(0);
}

}  // namespace pfs
