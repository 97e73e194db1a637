// Conservative advection of the grain slots and of the solid by the grains' rigid-body
// velocities (MODEL.md §3): finite-volume face fluxes v_f·q_f with a limited (MUSCL)
// reconstruction of q on the upwind side.
#pragma once
#include <algorithm>
#include <string>
#include <vector>

#include "pfsinter/grain_table.hpp"
#include "pfsinter/stencil.hpp"
#include "pfsinter/velocity_params.hpp"

namespace pfs {


// Limited slope from the backward and forward differences a, b.
inline double limited_slope(double a, double b, Limiter l) {
  if (l == Limiter::Upwind || a * b <= 0) return 0.0;
  if (l == Limiter::Minmod) return (a > 0) ? std::min(a, b) : std::max(a, b);
  if (l == Limiter::MC) {
    const double m = 0.5 * (a + b);
    return (a > 0) ? std::min({2 * a, 2 * b, m}) : std::max({2 * a, 2 * b, m});
  }
  return 2.0 * a * b / (a + b);  // van Leer: harmonic mean
}

// Face value reconstructed from the upwind cell u, its upstream neighbour uu and the
// downwind cell d: q_f = q_u + ½ slope(q_u − q_uu, q_d − q_u). has_uu = false at the
// domain boundary falls back to first order.
inline double face_value(double uu, double u, double d, bool has_uu, Limiter l) {
  if (!has_uu) return u;
  return u + 0.5 * limited_slope(u - uu, d - u, l);
}

// Grain velocities as the RHS sees them: per ghosted cell and slot the owning grain, and
// the grains' velocities. Empty (`active == false`) in the DO model.
struct AdvectionField {
  bool active = false;
  Limiter limiter = Limiter::VanLeer;
  int K = 0;
  std::vector<PetscInt> owner;  // [cell*K + s], grain id owning the cell in slot s (-1: none)
  std::vector<Vec3> velocity;   // per grain id
  const double* v(PetscInt cell, int s) const {
    const PetscInt g = owner[cell * K + s];
    return g < 0 ? kZero : velocity[g].data();
  }
  static constexpr double kZero[3] = {0, 0, 0};
};

// Owner of every ghosted cell in every slot: the slot's grain with the nearest barycentre.
PetscErrorCode advection_owner_map(const Grid& g, const GrainTable& t, AdvectionField* a);

// Divergence of the advective flux of one cell-centred quantity q (stride `stride`,
// offset `comp` in a per-cell array) for slot s at cell (i,j,k): Σ_faces ±v_f q_f / Δx.
double advective_divergence(const Grid& g, const Box& b, const Stencil& st,
                            const AdvectionField& a, int s, const double* q, int stride,
                            PetscInt i, PetscInt j, PetscInt k);

}  // namespace pfs
