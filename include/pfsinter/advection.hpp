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
//
// The owner (the slot's grain with the nearest barycentre) is found on first use and kept
// until the next owner map: only cells near a slot's support ever ask, and a search over the
// slot's grains at every ghosted cell and slot was O(N) per cell (most of a velocity update).
struct AdvectionField {
  bool active = false;
  Limiter limiter = Limiter::VanLeer;
  int K = 0;
  std::vector<Vec3> velocity;  // per grain id
  PetscInt owner_of(PetscInt cell, int s) const {
    PetscInt& o = owner_[static_cast<size_t>(cell) * K + s];
    if (o == kUnknown) o = find_owner(cell, s);
    return o;
  }
  const double* v(PetscInt cell, int s) const {
    const PetscInt g = owner_of(cell, s);
    return g < 0 ? kZero : velocity[g].data();
  }
  static constexpr double kZero[3] = {0, 0, 0};

 private:
  friend PetscErrorCode advection_owner_map(const Grid&, const GrainTable&, AdvectionField*);
  static constexpr PetscInt kUnknown = -2;
  PetscInt find_owner(PetscInt cell, int s) const;
  mutable std::vector<PetscInt> owner_;         // [cell*K + s]: grain id, -1 none, -2 not yet found
  std::vector<std::vector<PetscInt>> by_slot_;  // grain ids per slot
  GrainTable table_;                            // barycentres at the time of the map
  Box box_{};
  double dx_ = 1;
  int dim_ = 3;
};

// Owner of every ghosted cell in every slot (found lazily, see AdvectionField), from the
// grain table's current barycentres.
PetscErrorCode advection_owner_map(const Grid& g, const GrainTable& t, AdvectionField* a);

// Divergence of the advective flux of one cell-centred quantity q (stride `stride`,
// offset `comp` in a per-cell array) for slot s at cell (i,j,k): Σ_faces ±v_f q_f / Δx.
double advective_divergence(const Grid& g, const Box& b, const Stencil& st,
                            const AdvectionField& a, int s, const double* q, int stride,
                            PetscInt i, PetscInt j, PetscInt k);

}  // namespace pfs
