#include "pfsinter/scene_packing.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_map>

#include "pfsinter/model.hpp"
#include "pfsinter/packing.hpp"

namespace pfs {

namespace {

double interface_width(const ModelParams& m) { return M_PI * M_PI * m.eps / 4.0; }

constexpr PetscInt kBucketCells = 8;  // bucket edge of PackingVoxeliser in cells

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
  PetscPrintf(PETSC_COMM_WORLD, "pfsinter: packing %s: %s, %s, %lld cells\n", r.packing.c_str(),
              count_of(static_cast<long long>(s->grains.size()), "grain").c_str(), radii, cells);
}

PackingVoxeliser::PackingVoxeliser(const Scene& s, const ModelParams& m, int dim, double dx,
                                   const PetscInt lo[3], const PetscInt m_cells[3])
    : s_(&s), m_(&m), dim_(dim), dx_(dx) {
  // Grains a cell must consider: those whose surface is within two interface widths. Inside
  // that range are the grain whose obstacle profile is non-zero at the cell and the two
  // nearest by power distance wherever their bisector profile is not yet 0 or 1 (the power
  // plane of two close spheres lies midway in their gap, W/2 from the interface), so the
  // result equals the all-grains construction of initial_phases (tested).
  const double reach = 4.0 * 0.5 * interface_width(m);
  // Buckets of hb × hb × hb over the box; each lists, in ascending grain index, the grains
  // whose reach sphere meets it.
  const double hb = kBucketCells * dx;
  double blo[3];
  for (int d = 0; d < 3; ++d) {
    lo_[d] = d < dim ? lo[d] : 0;
    blo[d] = lo_[d] * dx;
    nb_[d] = d < dim ? static_cast<int>((m_cells[d] + kBucketCells - 1) / kBucketCells) : 1;
    if (nb_[d] < 1) nb_[d] = 1;
  }
  const size_t nbuckets = static_cast<size_t>(nb_[0]) * nb_[1] * nb_[2];
  start_.assign(nbuckets + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<size_t> fill(start_.begin(), start_.end() - 1);
    for (size_t q = 0; q < s.grains.size(); ++q) {
      const GrainSpec& gr = s.grains[q];
      const double rr = gr.radius + reach;
      int l[3], h[3];
      for (int d = 0; d < 3; ++d) {
        if (d >= dim) {
          l[d] = h[d] = 0;
          continue;
        }
        l[d] = std::max(0, static_cast<int>(std::floor((gr.centre[d] - rr - blo[d]) / hb)));
        h[d] = std::min(nb_[d] - 1, static_cast<int>(std::floor((gr.centre[d] + rr - blo[d]) / hb)));
      }
      for (int z = l[2]; z <= h[2]; ++z)
        for (int y = l[1]; y <= h[1]; ++y)
          for (int x = l[0]; x <= h[0]; ++x) {
            const int c[3] = {x, y, z};
            double d2 = 0;  // distance² from the centre to the bucket's box
            for (int d = 0; d < dim; ++d) {
              const double a = blo[d] + c[d] * hb, e = std::max({a - gr.centre[d], 0.0, gr.centre[d] - a - hb});
              d2 += e * e;
            }
            if (d2 > rr * rr) continue;
            const size_t k = (static_cast<size_t>(z) * nb_[1] + y) * nb_[0] + x;
            if (pass == 0)
              ++start_[k + 1];
            else
              items_[fill[k]++] = static_cast<int>(q);
          }
    }
    if (pass == 0) {
      for (size_t k = 0; k < nbuckets; ++k) start_[k + 1] += start_[k];
      items_.resize(start_[nbuckets]);
    }
  }
}

void PackingVoxeliser::at(PetscInt i, PetscInt j, PetscInt k, const double* x, InitialPhases* out) const {
  const PetscInt ijk[3] = {i, j, k};
  size_t bk = 0;
  for (int d = 2; d >= 0; --d) {
    const int c = d < dim_ ? static_cast<int>((ijk[d] - lo_[d]) / kBucketCells) : 0;
    bk = bk * nb_[d] + c;
  }
  // The same selection as initial_phases, over the bucket's grains in index order.
  const std::vector<GrainSpec>& grains = s_->grains;
  double solid = -1e300, p1 = 1e300, p2 = 1e300;
  int g1 = -1, g2 = -1;
  for (size_t it = start_[bk]; it < start_[bk + 1]; ++it) {
    const GrainSpec& gr = grains[items_[it]];
    double d2 = 0;
    for (int d = 0; d < dim_; ++d) d2 += (x[d] - gr.centre[d]) * (x[d] - gr.centre[d]);
    const double rq = std::sqrt(d2), pw = d2 - gr.radius * gr.radius;
    solid = std::max(solid, gr.radius - rq);
    if (pw < p1) {
      p2 = p1;
      g2 = g1;
      p1 = pw;
      g1 = items_[it];
    } else if (pw < p2) {
      p2 = pw;
      g2 = items_[it];
    }
  }
  out->n = 0;
  const double phi_s = model::profile(solid, m_->eps);
  if (phi_s > 0 && g1 >= 0)
    split_between_nearest(grains, static_cast<long>(g1),
                          (g2 < 0 || grains.size() == 1) ? -1 : static_cast<long>(g2), p1, p2,
                          phi_s, dim_, m_->eps, out);
}

PetscErrorCode packing_initialise(const Scene& s, const Grid& g, const ModelParams& m, Vec U) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const PackingVoxeliser vox(s, m, g.dim, g.dx, b.xs, b.xm);
  const int dof = g.dof();
  PetscScalar* u;
  PetscCall(VecGetArray(U, &u));
  InitialPhases ph;
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const double x[3] = {g.x(0, i), g.x(1, j), g.dim == 3 ? g.x(2, k) : 0.0};
        vox.at(i, j, k, x, &ph);
        PetscCheck(ph.n <= g.nmax, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
                   "packing_initialise: a cell holds %d grains, the grid N_max = %d", ph.n, g.nmax);
        write_initial_cell(g, s, m, ph, u + b.oindex(i, j, k) * dof);
      }
  PetscCall(VecRestoreArray(U, &u));
  PetscFunctionReturn(0);
}

}  // namespace pfs
