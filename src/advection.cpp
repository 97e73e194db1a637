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
  PetscCall(grid_box(g, &a->box_));
  a->K = g.K;
  a->dx_ = g.dx;
  a->dim_ = g.dim;
  a->table_ = t;
  a->index_.build(a->table_, g.K, g, slot_index_reach(a->table_, g));
  PetscCheck(t.grains.size() < AdvectionField::kIdMask, PETSC_COMM_SELF, PETSC_ERR_SUP,
             "the owner map holds grain ids below 2^24");
  const size_t n = static_cast<size_t>(a->box_.ghosted_cells()) * g.K;
  if (a->owner_.size() != n || ++a->epoch_ == 256) {
    a->owner_.assign(n, 0);  // epoch 0 is never current
    a->epoch_ = 1;
  }
  PetscFunctionReturn(0);
}

PetscInt AdvectionField::find_owner(PetscInt cell, int s) const {
  const Box& b = box_;
  const PetscInt i = cell % b.gm[0] + b.gs[0], j = (cell / b.gm[0]) % b.gm[1] + b.gs[1],
                 k = cell / (b.gm[0] * b.gm[1]) + b.gs[2];
  const auto x = [&](PetscInt q) { return (static_cast<double>(q) + 0.5) * dx_; };  // Grid::x
  const Vec3 p = {x(i), x(j), dim_ == 3 ? x(k) : 0.0};
  return index_.nearest(table_, s, p);
}

double advective_divergence(const Grid& g, const Box& b, const Stencil& st,
                            const AdvectionField& a, int s, const double* q, int stride,
                            PetscInt i, PetscInt j, PetscInt k) {
  return advective_divergence_of(g, b, st, a, s, [&](PetscInt c) { return q[c * stride]; }, i, j, k);
}

}  // namespace pfs
