#include "pfsinter/scene.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pfsinter/model.hpp"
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

// -slots: more slots than the colouring needs leave room for slot remapping (grains that
// approach a slot-mate move to a free slot); fewer cannot hold the grains apart.
void apply_slot_count(const Params& p, Scene* s) {
  if (p.run.slots <= 0) return;
  if (p.run.slots < s->K)
    throw InputError("option -slots = " + std::to_string(p.run.slots) + " is fewer than the " +
                     std::to_string(s->K) + " slots this scene's grains need");
  s->K = p.run.slots;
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
                           double p2, double phi_s, int dim, double eps, double* slots) {
  if (g2 < 0) {
    slots[grains[g1].slot] += phi_s;
    return;
  }
  double sep = 0;
  for (int d = 0; d < dim; ++d) {
    const double e = grains[g2].centre[d] - grains[g1].centre[d];
    sep += e * e;
  }
  const double bis = (p2 - p1) / (2.0 * std::sqrt(sep));  // > 0 on g1's side
  const double w1 = model::profile(bis, eps);
  slots[grains[g1].slot] += phi_s * w1;
  slots[grains[g2].slot] += phi_s * (1.0 - w1);
}

int colour_grains(std::vector<GrainSpec>* grains, double gap) {
  const size_t n = grains->size();
  int K = 0;
  for (size_t i = 0; i < n; ++i) {
    std::vector<char> used(n + 1, 0);
    for (size_t j = 0; j < i; ++j) {
      double d2 = 0;
      for (int d = 0; d < 3; ++d) {
        const double e = (*grains)[i].centre[d] - (*grains)[j].centre[d];
        d2 += e * e;
      }
      const double surface_gap = std::sqrt(d2) - (*grains)[i].radius - (*grains)[j].radius;
      if (surface_gap < gap) used[(*grains)[j].slot] = 1;
    }
    int s = 0;
    while (used[s]) ++s;
    (*grains)[i].slot = s;
    K = std::max(K, s + 1);
  }
  return K;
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
    apply_slot_count(p, &s);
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
  if (s.matrix) {
    s.grains[0].slot = 0;
    s.grains[1].slot = 1;
    s.K = 2;
  } else if (s.planar) {
    s.K = 1;
  } else {
    s.K = colour_grains(&s.grains, 2 * W);
  }
  apply_slot_count(p, &s);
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
  const int K = g.K, dof = g.dof(), n = K + 1;
  std::vector<double> slots(K), phases(n);
  const size_t ng = s.grains.size();
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const double x[3] = {g.x(0, i), g.x(1, j), g.dim == 3 ? g.x(2, k) : 0.0};
        std::fill(slots.begin(), slots.end(), 0.0);
        if (s.planar) {
          slots[0] = model::profile(s.grains[0].centre[0] - x[0], m.eps);
        } else {
          // Distance into the union of the grains, and the two nearest grains by power
          // distance |x − c|² − R²; their bisector carries the GB profile.
          double solid = -1e300;
          size_t g1 = 0, g2 = 0;
          double p1 = 1e300, p2 = 1e300;
          for (size_t q = s.matrix ? 1 : 0; q < ng; ++q) {
            double d2 = 0;
            for (int d = 0; d < g.dim; ++d) d2 += (x[d] - s.grains[q].centre[d]) * (x[d] - s.grains[q].centre[d]);
            const double pw = d2 - s.grains[q].radius * s.grains[q].radius;
            solid = std::max(solid, s.grains[q].inside_distance(x, g.dim));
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
            for (int d = 0; d < g.dim; ++d) d2 += (x[d] - pr.centre[d]) * (x[d] - pr.centre[d]);
            solid = std::min(solid, std::sqrt(d2) - pr.radius);
          }
          if (s.matrix) {
            const double inner = model::profile(solid, m.eps);
            slots[s.grains[1].slot] = inner;
            slots[s.grains[0].slot] = 1.0 - inner;
          } else {
            const double phi_s = model::profile(solid, m.eps);
            split_between_nearest(s.grains, static_cast<long>(g1), ng == 1 ? -1 : static_cast<long>(g2),
                                  p1, p2, phi_s, g.dim, m.eps, slots.data());
          }
        }
        PetscScalar* uc = u + b.oindex(i, j, k) * dof;
        phases[0] = 1.0;
        for (int q = 0; q < K; ++q) {
          uc[g.slot(q)] = slots[q];
          phases[1 + q] = slots[q];
          phases[0] -= slots[q];
        }
        if (phases[0] < 1e-14) phases[0] = 0.0;
        uc[g.conc()] = model::c_from_mu(m, s.mu0, model::h_solid(phases.data(), n));
      }
  PetscCall(VecRestoreArray(U, &u));
  PetscFunctionReturn(0);
}

}  // namespace pfs
