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

void face_values(const double* uu, const double* u, const double* d, int n, Limiter l, double* f) {
  switch (l) {
    case Limiter::Upwind:
      for (int i = 0; i < n; ++i) f[i] = u[i];
      break;
    case Limiter::Minmod:
      for (int i = 0; i < n; ++i) {
        const double a = u[i] - uu[i], b = d[i] - u[i];
        const double s = a > 0 ? std::min(a, b) : std::max(a, b);
        f[i] = u[i] + 0.5 * (a * b <= 0 ? 0.0 : s);
      }
      break;
    case Limiter::MC:
      for (int i = 0; i < n; ++i) {
        const double a = u[i] - uu[i], b = d[i] - u[i], m = 0.5 * (a + b);
        const double s = a > 0 ? std::min(std::min(2 * a, 2 * b), m) : std::max(std::max(2 * a, 2 * b), m);
        f[i] = u[i] + 0.5 * (a * b <= 0 ? 0.0 : s);
      }
      break;
    case Limiter::VanLeer:
      for (int i = 0; i < n; ++i) {
        const double a = u[i] - uu[i], b = d[i] - u[i];
        const double s = 2.0 * a * b / (a + b);  // computed everywhere, used where a·b > 0
        f[i] = u[i] + 0.5 * (a * b <= 0 ? 0.0 : s);
      }
      break;
  }
}

double advective_divergence(const Grid& g, const Box& b, const Stencil& st,
                            const AdvectionField& a, int grain, const double* q, int stride,
                            PetscInt i, PetscInt j, PetscInt k) {
  return advective_divergence_of(g, b, st, a, grain, [&](PetscInt c) { return q[c * stride]; }, i, j, k);
}

}  // namespace pfs
