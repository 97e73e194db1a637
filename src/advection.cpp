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

double advective_divergence(const Grid& g, const Box& b, const Stencil& st,
                            const AdvectionField& a, int grain, const double* q, int stride,
                            PetscInt i, PetscInt j, PetscInt k) {
  return advective_divergence_of(g, b, st, a, grain, [&](PetscInt c) { return q[c * stride]; }, i, j, k);
}

}  // namespace pfs
