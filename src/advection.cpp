#include "pfsinter/advection.hpp"

#include "pfsinter/options.hpp"

namespace pfs {

Limiter parse_limiter(const std::string& s) {
  if (s == "upwind") return Limiter::Upwind;
  if (s == "minmod") return Limiter::Minmod;
  if (s == "vanleer") return Limiter::VanLeer;
  if (s == "mc") return Limiter::MC;
  throw InputError("option -advection: unknown value '" + s + "' (allowed: upwind|minmod|vanleer|mc)");
}

PetscErrorCode advection_owner_map(const Grid& g, const GrainTable& t, AdvectionField* a) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  a->K = g.K;
  a->owner.assign(static_cast<size_t>(b.ghosted_cells()) * g.K, -1);
  const auto by_slot = grains_by_slot(t, g.K);
  for (PetscInt k = b.gs[2]; k < b.gs[2] + b.gm[2]; ++k)
    for (PetscInt j = b.gs[1]; j < b.gs[1] + b.gm[1]; ++j)
      for (PetscInt i = b.gs[0]; i < b.gs[0] + b.gm[0]; ++i) {
        const Vec3 p = {g.x(0, i), g.x(1, j), g.dim == 3 ? g.x(2, k) : 0.0};
        const PetscInt c = b.gindex(i, j, k);
        for (int s = 0; s < g.K; ++s)
          a->owner[c * g.K + s] = by_slot[s].empty() ? -1 : nearest_grain(t, by_slot[s], p);
      }
  PetscFunctionReturn(0);
}

double advective_divergence(const Grid& g, const Box& b, const Stencil& st,
                            const AdvectionField& a, int s, const double* q, int stride,
                            PetscInt i, PetscInt j, PetscInt k) {
  const PetscInt c = b.gindex(i, j, k), ijk[3] = {i, j, k};
  double div = 0;
  for (int d = 0; d < g.dim; ++d) {
    const PetscInt e = st.stride(d);
    // The two faces of the cell in direction d: towards −d (sign −1) and +d (sign +1).
    for (int side = -1; side <= 1; side += 2) {
      const PetscInt nb_index = ijk[d] + side;
      if (nb_index < 0 || nb_index >= g.N[d]) continue;  // zero flux through the boundary
      const PetscInt lo = side < 0 ? c - e : c, hi = side < 0 ? c : c + e;  // lo → hi along +d
      const PetscInt lo_idx = side < 0 ? ijk[d] - 1 : ijk[d];
      const double vf = 0.5 * (a.v(lo, s)[d] + a.v(hi, s)[d]);
      if (vf == 0.0) continue;
      double qf;
      if (vf > 0) {
        const bool has = lo_idx - 1 >= 0;
        qf = face_value(has ? q[(lo - e) * stride] : 0.0, q[lo * stride], q[hi * stride], has, a.limiter);
      } else {
        const bool has = lo_idx + 2 < g.N[d];
        qf = face_value(has ? q[(hi + e) * stride] : 0.0, q[hi * stride], q[lo * stride], has, a.limiter);
      }
      div += side * vf * qf;
    }
  }
  return div / g.dx;
}

}  // namespace pfs
