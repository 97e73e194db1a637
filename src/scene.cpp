#include "pfsinter/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <sstream>

#include "pfsinter/model.hpp"
#include "pfsinter/phases.hpp"
#include "pfsinter/scene_packing.hpp"

namespace pfs {

namespace {

double interface_width(const ModelParams& m) { return M_PI * M_PI * m.eps / 4.0; }

// Places the grains' bounding boxes (plus half an interface and the padding) in the domain.
void fit_domain(const Params& p, Scene* s, double pad) {
  const double dx = p.model.dx, half = 0.5 * interface_width(p.model);
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (const auto& gr : s->grains)
    for (int d = 0; d < s->dim; ++d) {
      const double ext = gr.is_block() ? gr.half[d] : gr.radius;
      lo[d] = std::min(lo[d], gr.centre[d] - ext - half);
      hi[d] = std::max(hi[d], gr.centre[d] + ext + half);
    }
  const int user[3] = {p.run.nx, p.run.ny, p.run.nz};
  const char* names[3] = {"nx", "ny", "nz"};
  for (int d = 0; d < s->dim; ++d) {
    const PetscInt need = static_cast<PetscInt>(std::ceil((hi[d] - lo[d]) / dx - 1e-9));
    const PetscInt auto_n = static_cast<PetscInt>(std::ceil((hi[d] - lo[d] + 2 * pad) / dx - 1e-9));
    PetscInt n = user[d] > 0 ? user[d] : auto_n;
    if (n < need) {
      std::ostringstream o;
      o << "the grains do not fit in the domain: option -" << names[d] << " = " << n << " but the "
        << s->kind << " scene needs at least " << need << " cells";
      throw InputError(o.str());
    }
    s->n[d] = n;
    // Centre the grains in the domain.
    const double shift = 0.5 * (n * dx - (hi[d] - lo[d])) - lo[d];
    for (auto& gr : s->grains) gr.centre[d] += shift;
    for (auto& pr : s->pores) pr.centre[d] += shift;
  }
}

void add_disc_row(Scene* s, int count, double radius, double spacing) {
  for (int i = 0; i < count; ++i) {
    GrainSpec gr;
    gr.centre[0] = i * spacing;
    gr.radius = radius;
    s->grains.push_back(gr);
  }
}

double default_spacing(const Params& p) {
  const double R = p.run.radius * p.model.dx;
  return p.run.distance > 0 ? p.run.distance * p.model.dx : 2 * R - M_PI * M_PI * p.model.eps / 12;
}

void check_spacing(const Params& p, double spacing) {
  const double R = p.run.radius * p.model.dx;
  if (spacing <= 0.5 * R) {
    std::ostringstream o;
    o << "option -distance = " << spacing / p.model.dx << " voxels puts the centres within half a "
      << "radius (" << p.run.radius << "): the particles overlap too much for a grain boundary";
    throw InputError(o.str());
  }
}

// Grain i is stored with id i: the ids' 17 bits bound the scene.
void check_grain_count(const Scene& s) {
  if (static_cast<PetscInt>(s.grains.size()) <= kMaxGrains) return;
  throw InputError("the " + s.kind + " scene has " + std::to_string(s.grains.size()) +
                   " grains, more than the " + std::to_string(kMaxGrains) +
                   " that the stored grain ids allow");
}

}  // namespace

double GrainSpec::inside_distance(const double* x, int dim) const {
  if (!is_block()) {
    double d2 = 0;
    for (int d = 0; d < dim; ++d) d2 += (x[d] - centre[d]) * (x[d] - centre[d]);
    return radius - std::sqrt(d2);
  }
  // Box: minus the usual signed distance (outside: Euclidean distance to the box). A face
  // shared with the next block is open, so the union of the blocks has no seam there.
  double out2 = 0, in = -1e300;
  for (int d = 0; d < dim; ++d) {
    double lo = x[d] - (centre[d] - half[d]), hi = (centre[d] + half[d]) - x[d];
    if (d == 0 && open_lo) lo += half[0];  // reach into the neighbour, which covers the rest
    if (d == 0 && open_hi) hi += half[0];
    const double q = -std::min(lo, hi);
    if (q > 0) out2 += q * q;
    in = std::max(in, q);
  }
  return out2 > 0 ? -std::sqrt(out2) : -in;
}

void split_between_nearest(const std::vector<GrainSpec>& grains, long g1, long g2, double p1,
                           double p2, double phi_s, int dim, double eps, InitialPhases* out) {
  out->n = 0;
  auto add = [out](long id, double v) {
    if (!(v > 0)) return;
    out->id[out->n] = static_cast<int>(id);
    out->v[out->n++] = v;
  };
  if (g2 < 0) {
    add(g1, phi_s);
    return;
  }
  double sep = 0;
  for (int d = 0; d < dim; ++d) {
    const double e = grains[g2].centre[d] - grains[g1].centre[d];
    sep += e * e;
  }
  const double bis = (p2 - p1) / (2.0 * std::sqrt(sep));  // > 0 on g1's side
  const double w1 = model::profile(bis, eps);
  const double v1 = phi_s * w1, v2 = phi_s * (1.0 - w1);
  if (g1 < g2) {
    add(g1, v1);
    add(g2, v2);
  } else {
    add(g2, v2);
    add(g1, v1);
  }
}

Scene build_scene(const Params& p) {
  Scene s;
  s.kind = p.run.scene;
  s.dim = p.run.dim;
  const ModelParams& m = p.model;
  const double R = p.run.radius * m.dx, W = interface_width(m);
  const double pad = p.run.padding > 0 ? p.run.padding * m.dx : W + 4 * m.dx;
  const double gt = m.gamma_s * (s.dim - 1) / R;  // Gibbs–Thomson μ of one particle
  if (s.kind == "packing") {
    build_packing_scene(p, &s);
    check_grain_count(s);
    return s;
  }
  if (s.kind == "two_particle" || s.kind == "chain") {
    const int count = s.kind == "two_particle" ? 2 : p.run.n_particles;
    if (s.kind == "chain" && count < 2) throw InputError("option -n_particles must be >= 2 for -scene chain");
    const double spacing = default_spacing(p);
    check_spacing(p, spacing);
    add_disc_row(&s, count, R, spacing);
    s.t_end = 0.02;
  } else if (s.kind == "block_chain") {
    // n blocks in a row, touching, a circular pore on every GB, free flat surfaces across the
    // chain (docs/model.md: why not blocks filling the domain like MD's periodic box).
    const int count = p.run.n_particles;
    if (count < 2) throw InputError("option -n_particles must be >= 2 for -scene block_chain");
    const double len = (p.run.block_length > 0 ? p.run.block_length * m.dx : 2 * R);
    const double rp = p.run.pore_radius > 0 ? p.run.pore_radius * m.dx : 0.25 * R;
    if (rp >= R) throw InputError("option -pore_radius must be smaller than -radius (the block's half height)");
    if (rp >= 0.5 * len) throw InputError("option -pore_radius must be smaller than half of -block_length");
    for (int i = 0; i < count; ++i) {
      GrainSpec gr;
      gr.centre[0] = i * len;
      gr.radius = 0.5 * len;
      gr.half[0] = 0.5 * len;
      gr.half[1] = gr.half[2] = R;
      gr.open_lo = i > 0;
      gr.open_hi = i + 1 < count;
      s.grains.push_back(gr);
    }
    for (int i = 0; i + 1 < count; ++i) {
      Pore pore;
      pore.centre[0] = (i + 0.5) * len;
      pore.radius = rp;
      s.pores.push_back(pore);
    }
    s.t_end = 0.02;
  } else if (s.kind == "grid") {
    const double spacing = default_spacing(p);
    check_spacing(p, spacing);
    const int n = p.run.grid_n, nz = s.dim == 3 ? n : 1;
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          GrainSpec gr;
          gr.centre[0] = i * spacing;
          gr.centre[1] = j * spacing;
          gr.centre[2] = k * spacing;
          gr.radius = R;
          s.grains.push_back(gr);
        }
    s.t_end = 0.02;
  } else if (s.kind == "single") {
    add_disc_row(&s, 1, R, 0);
    s.t_end = 0.02;
  } else if (s.kind == "embedded") {
    // A circular grain inside a matrix grain that fills the domain: pure GB motion.
    GrainSpec matrix;  // stands for the whole domain; its radius only sizes the box
    matrix.radius = R + W;
    s.grains.push_back(matrix);
    GrainSpec inner;
    inner.radius = R;
    s.grains.push_back(inner);
    s.matrix = true;
    s.t_end = 0.5 * R * R * m.tau_gb / (2 * (s.dim - 1) * m.gamma_gb);  // half the area
  } else if (s.kind == "planar") {
    // A 1D-like slab: solid (grain 0) for x < L/2, vapour beyond; ny (nz) default 4 cells.
    GrainSpec gr;
    gr.radius = R;
    s.grains.push_back(gr);
    s.planar = true;
    s.t_end = 0.05;
  }
  check_grain_count(s);
  fit_domain(p, &s, pad);
  if (s.planar) {
    for (int d = 1; d < s.dim; ++d) {
      const int user = d == 1 ? p.run.ny : p.run.nz;
      s.n[d] = user > 0 ? user : 4;
    }
    s.grains[0].centre[0] = 0.5 * s.n[0] * m.dx;
  }
  // Flat-sided blocks have no single curvature: start them at μ = 0.
  const bool flat = s.matrix || s.planar || s.kind == "block_chain";
  s.mu0 = (p.run.mu_init == "zero" || flat) ? 0.0 : gt * p.run.mu_init_scale;
  return s;
}

void initial_phases(const Scene& s, const ModelParams& m, const double* x, InitialPhases* out) {
  out->n = 0;
  if (s.planar) {
    const double v = model::profile(s.grains[0].centre[0] - x[0], m.eps);
    if (v > 0) {
      out->id[0] = 0;
      out->v[out->n++] = v;
    }
    return;
  }
  // Distance into the union of the grains, and the two nearest grains by power distance
  // |x − c|² − R²; their bisector carries the GB profile.
  const size_t ng = s.grains.size();
  double solid = -1e300;
  size_t g1 = 0, g2 = 0;
  double p1 = 1e300, p2 = 1e300;
  for (size_t q = s.matrix ? 1 : 0; q < ng; ++q) {
    double d2 = 0;
    for (int d = 0; d < s.dim; ++d) d2 += (x[d] - s.grains[q].centre[d]) * (x[d] - s.grains[q].centre[d]);
    const double pw = d2 - s.grains[q].radius * s.grains[q].radius;
    solid = std::max(solid, s.grains[q].inside_distance(x, s.dim));
    if (pw < p1) {
      p2 = p1;
      g2 = g1;
      p1 = pw;
      g1 = q;
    } else if (pw < p2) {
      p2 = pw;
      g2 = q;
    }
  }
  for (const auto& pr : s.pores) {
    double d2 = 0;
    for (int d = 0; d < s.dim; ++d) d2 += (x[d] - pr.centre[d]) * (x[d] - pr.centre[d]);
    solid = std::min(solid, std::sqrt(d2) - pr.radius);
  }
  if (s.matrix) {
    // Grain 0 (the matrix) holds what the inner grain 1 leaves.
    const double inner = model::profile(solid, m.eps), outer = 1.0 - inner;
    if (outer > 0) {
      out->id[out->n] = 0;
      out->v[out->n++] = outer;
    }
    if (inner > 0) {
      out->id[out->n] = 1;
      out->v[out->n++] = inner;
    }
    return;
  }
  const double phi_s = model::profile(solid, m.eps);
  split_between_nearest(s.grains, static_cast<long>(g1), ng == 1 ? -1 : static_cast<long>(g2), p1,
                        p2, phi_s, s.dim, m.eps, out);
}

double initial_conc(const Scene& s, const ModelParams& m, const InitialPhases& ph) {
  // h_S from the phases present (vapour first, then the grains by ascending id): the
  // absent ones add nothing to its sums.
  double phases[3];
  phases[0] = 1.0;
  for (int q = 0; q < ph.n; ++q) {
    phases[1 + q] = ph.v[q];
    phases[0] -= ph.v[q];
  }
  if (phases[0] < 1e-14) phases[0] = 0.0;
  return model::c_from_mu(m, s.mu0, model::h_solid(phases, 1 + ph.n));
}

void write_initial_cell(const Grid& g, const Scene& s, const ModelParams& m, const InitialPhases& ph,
                        PetscScalar* uc) {
  write_cell(g, uc, ph.id, ph.v, ph.n);
  uc[g.conc()] = initial_conc(s, m, ph);
}

namespace {

// A cell's grains as one number: 0 none, else code(id0) | code(id1) << 20 (code = id + 1).
std::uint64_t list_code(const InitialPhases& ph) {
  std::uint64_t c = 0;
  for (int q = ph.n - 1; q >= 0; --q) c = (c << 20) | static_cast<std::uint64_t>(ph.id[q] + 1);
  return c;
}

// The cells that can hold a grain: within half an interface (plus a cell) of a grain's shape;
// the matrix and the planar slab fill the domain. Inclusive ranges per direction.
void solid_cell_range(const Scene& s, const ModelParams& m, PetscInt lo[3], PetscInt hi[3]) {
  const double dx = m.dx, half = M_PI * M_PI * m.eps / 8.0;
  for (int d = 0; d < 3; ++d) {
    lo[d] = 0;
    hi[d] = d < s.dim ? s.n[d] - 1 : 0;
  }
  if (s.matrix || s.planar) return;
  for (int d = 0; d < s.dim; ++d) {
    double a = 1e300, b = -1e300;
    for (const GrainSpec& gr : s.grains) {
      const double ext = gr.is_block() ? gr.half[d] : gr.radius;
      a = std::min(a, gr.centre[d] - ext - half);
      b = std::max(b, gr.centre[d] + ext + half);
    }
    // Cell i's centre is (i + ½)Δx.
    lo[d] = std::max<PetscInt>(lo[d], static_cast<PetscInt>(std::floor(a / dx - 0.5)) - 1);
    hi[d] = std::min<PetscInt>(hi[d], static_cast<PetscInt>(std::ceil(b / dx - 0.5)) + 1);
  }
}

}  // namespace

PhasesMax scene_phases_max(MPI_Comm comm, const Scene& s, const Params& p) {
  const ModelParams& m = p.model;
  const int dim = s.dim, outer = dim - 1;  // planes of constant y (2D) or z (3D)
  // Planes are (u, w) with u = x and w = y (3D) or nothing (2D).
  PetscInt lo[3], hi[3];
  solid_cell_range(s, m, lo, hi);
  const bool empty = lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2];
  const PetscInt nu = empty ? 0 : hi[0] - lo[0] + 1, nw = (dim == 3 && !empty) ? hi[1] - lo[1] + 1 : 1;
  const PetscInt w0 = dim == 3 ? lo[1] : 0;
  const PetscInt np = empty ? 0 : hi[outer] - lo[outer] + 1;
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  // This rank's planes [p0, p1) of the range, and their lists with one plane either side.
  const PetscInt p0 = lo[outer] + np * rank / size, p1 = lo[outer] + np * (rank + 1) / size;
  const PetscInt e0 = std::max(lo[outer], p0 - 1), e1 = std::min(lo[outer] + np, p1 + 1);
  int local[2] = {0, 0};  // most grains at a cell, at a cell and its face neighbours
  if (p1 > p0) {
    std::unique_ptr<PackingVoxeliser> vox;
    if (s.kind == "packing") {
      PetscInt blo[3] = {lo[0], lo[1], lo[2]}, bm[3] = {nu, nw, 1};
      blo[outer] = e0;
      bm[outer] = e1 - e0;
      vox.reset(new PackingVoxeliser(s, m, dim, m.dx, blo, bm));
    }
    const size_t plane = static_cast<size_t>(nu) * nw;
    std::vector<std::uint64_t> win[3];  // planes pl − 1, pl, pl + 1 (empty vector: outside)
    auto fill = [&](PetscInt pl, std::vector<std::uint64_t>* buf) {
      buf->assign(plane, 0);
      InitialPhases ph;
      for (PetscInt w = 0; w < nw; ++w)
        for (PetscInt u = 0; u < nu; ++u) {
          const PetscInt i = lo[0] + u, j = dim == 3 ? w0 + w : pl, k = dim == 3 ? pl : 0;
          const double x[3] = {(i + 0.5) * m.dx, (j + 0.5) * m.dx, dim == 3 ? (k + 0.5) * m.dx : 0.0};
          if (vox) vox->at(i, j, k, x, &ph);
          else initial_phases(s, m, x, &ph);
          local[0] = std::max(local[0], ph.n);
          (*buf)[static_cast<size_t>(w) * nu + u] = list_code(ph);
        }
    };
    if (p0 - 1 >= e0) fill(p0 - 1, &win[0]);
    fill(p0, &win[1]);
    for (PetscInt pl = p0; pl < p1; ++pl) {
      if (pl + 1 < e1) fill(pl + 1, &win[2]);
      else win[2].clear();
      for (PetscInt w = 0; w < nw; ++w)
        for (PetscInt u = 0; u < nu; ++u) {
          const size_t c = static_cast<size_t>(w) * nu + u;
          const std::uint64_t centre = win[1][c];
          // The face neighbours (the sweep's stencil: what can enter the cell in one step).
          std::uint64_t nb[7];
          int nn = 0;
          nb[nn++] = centre;
          if (u > 0) nb[nn++] = win[1][c - 1];
          if (u + 1 < nu) nb[nn++] = win[1][c + 1];
          if (dim == 3 && w > 0) nb[nn++] = win[1][c - nu];
          if (dim == 3 && w + 1 < nw) nb[nn++] = win[1][c + nu];
          if (!win[0].empty()) nb[nn++] = win[0][c];
          if (!win[2].empty()) nb[nn++] = win[2][c];
          int count = 0, ids[14];
          for (int q = 0; q < nn; ++q)
            for (std::uint64_t x = nb[q]; x; x >>= 20) {
              const int id = static_cast<int>(x & 0xFFFFF);
              bool seen = false;
              for (int r = 0; r < count && !seen; ++r) seen = ids[r] == id;
              if (!seen) ids[count++] = id;
            }
          local[1] = std::max(local[1], count);
        }
      std::swap(win[0], win[1]);
      std::swap(win[1], win[2]);
    }
  }
  int global[2];
  MPI_Allreduce(local, global, 2, MPI_INT, MPI_MAX, comm);
  PhasesMax pm;
  pm.cell_max = global[0];
  pm.near_max = global[1];
  if (p.run.phases_max > 0) {
    pm.from_option = true;
    pm.nmax = p.run.phases_max;
    if (pm.cell_max > pm.nmax)
      throw InputError("option -phases_max = " + std::to_string(pm.nmax) + " is below the " +
                       std::to_string(pm.cell_max) + " grains that a cell of the initial state holds");
    return pm;
  }
  // The grains near a cell, not at it: a cell holds at most 2 at t = 0, its stencil up to 6 or 7
  // in a packing, the margin for the junctions that form (docs/performance.md: with N_max = 6 a
  // developed 212 packing drops 1e-7 of its solid, counted and reported).
  pm.nmax = pm.near_max;
  const int grains = static_cast<int>(std::min<size_t>(s.grains.size(), 1u << 30));
  if (pm.nmax > grains) {
    pm.nmax = grains;
    pm.all_grains = true;
  }
  if (pm.nmax > kMaxPhases) {
    pm.nmax = kMaxPhases;
    pm.all_grains = false;
  }
  pm.nmax = std::max(1, pm.nmax);
  return pm;
}

std::string describe_phases_max(const PhasesMax& pm) {
  const std::string near = count_of(pm.near_max, "grain") + " near a cell";
  std::string why;
  if (pm.from_option) why = "-phases_max; the initial state has " + near;
  else if (pm.all_grains) why = "every grain of the scene";
  else if (pm.nmax < pm.near_max) why = "the largest allowed; the initial state has " + near;
  else why = near;
  return "N_max " + std::to_string(pm.nmax) + " (" + why + ")";
}

PetscErrorCode scene_initialise(const Scene& s, const Grid& g, const ModelParams& m, Vec U) {
  PetscFunctionBeginUser;
  if (s.kind == "packing") {
    PetscCall(packing_initialise(s, g, m, U));
    PetscFunctionReturn(0);
  }
  Box b;
  PetscCall(grid_box(g, &b));
  PetscScalar* u;
  PetscCall(VecGetArray(U, &u));
  const int dof = g.dof();
  InitialPhases ph;
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const double x[3] = {g.x(0, i), g.x(1, j), g.dim == 3 ? g.x(2, k) : 0.0};
        initial_phases(s, m, x, &ph);
        PetscCheck(ph.n <= g.nmax, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
                   "scene_initialise: a cell holds %d grains, the grid N_max = %d", ph.n, g.nmax);
        write_initial_cell(g, s, m, ph, u + b.oindex(i, j, k) * dof);
      }
  PetscCall(VecRestoreArray(U, &u));
  PetscFunctionReturn(0);
}

}  // namespace pfs
