// Conservative advection of the grains' order parameters and of the solid by the grains' rigid-body
// velocities (MODEL.md §3): finite-volume face fluxes v_f·q_f with a limited (MUSCL)
// reconstruction of q on the upwind side.
#pragma once
#include <algorithm>
#include <cstdint>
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

// face_value of n reconstructions at once, the upstream cell present (where it is missing the
// caller passes uu = u: a zero backward difference gives the first-order value, as
// face_value's has_uu = false does). Equal to face_value element by element; written without
// branches so that the loop vectorises (the sweep's advection: 12 faces per grain and cell).
void face_values(const double* uu, const double* u, const double* d, int n, Limiter l, double* f);
// n limited slopes of backward and forward differences a, b: limited_slope, branch-free.
void limited_slopes(const double* a, const double* b, int n, Limiter l, double* s);

// Scratch of listed_advection for up to n listed phases, sized once (nothing allocated per cell).
struct ListedFaces {
  std::vector<double> w, uu, u, d, f;
  std::vector<int> first;
  void resize(int n);
};

// The advective flux sums Σ_faces ±v q_f (the caller divides by Δx) of n listed phases' φ and
// h at cell ijk, read from 13-row tables: phase a's value in row t at tab[t * stride + a], row
// 0 the cell, 1 + 4d + {0, 1, 2, 3} the cells −1, −2, +1, +2 along d (rows outside the domain
// are not read). vel[a] is phase a's velocity, nullptr for one that is not advected (the
// vapour: its sums are not written). advective_divergence_pair's faces, order and arithmetic
// (to round-off: the compiler contracts into FMAs differently), the reconstructions of all
// phases in one branch-free pass (face_values): the fused sweep's cells outside the vector
// lanes (MDi's response uses the per-unit-velocity form below).
void listed_advection(const Grid& g, const PetscInt ijk[3], const double* tab_v, const double* tab_h,
                      int stride, int n, const double* const* vel, Limiter l, ListedFaces* s,
                      double* sum_v, double* sum_h);

// listed_advection's sums per unit velocity, for both upwind directions of every axis at once:
// what MDi's response needs before the velocities are known (grain_sweep.cpp). For phase a,
// axis d and direction σ (0: v_d > 0, 1: v_d < 0), F[6a + 2d + σ] = Σ_faces side · q_f over
// the faces of axis d with that upwind side, so that listed_advection's sum is
// Σ_d v_d F[6a + 2d + σ(v_d)] (to round-off: v_d is factored out). Fv for φ, Fh for h; the
// axes beyond g.dim are 0. `s` is scratch, sized for 2n phases (ListedFaces::resize(2 n)).
void listed_advection_unit(const Grid& g, const PetscInt ijk[3], const double* tab_v, const double* tab_h,
                           int stride, int n, Limiter l, ListedFaces* s, double* Fv, double* Fh);

// Grain velocities as the RHS sees them: per grain id (the stored ids name the grain of every
// phase, so no owner lookup). Empty (`active == false`) in the DO model.
struct AdvectionField {
  bool active = false;
  Limiter limiter = Limiter::VanLeer;
  std::vector<Vec3> velocity;  // per grain id
  const double* v(int grain) const { return velocity[static_cast<size_t>(grain)].data(); }
};

// Divergence of the advective flux of one cell-centred quantity moving with grain `grain` at
// cell (i,j,k): Σ_faces ±v q_f / Δx, v the grain's velocity, q(c) its value at ghosted cell c
// (a functor, so that it can be read from the state or the sweep's ring).
template <class Q>
double advective_divergence_of(const Grid& g, const Box& b, const Stencil& st,
                               const AdvectionField& a, int grain, const Q& q, PetscInt i, PetscInt j,
                               PetscInt k) {
  const PetscInt c = b.gindex(i, j, k), ijk[3] = {i, j, k};
  const double* v = a.v(grain);
  double div = 0;
  for (int d = 0; d < g.dim; ++d) {
    const PetscInt e = st.stride(d);
    // The two faces of the cell in direction d: towards −d (sign −1) and +d (sign +1).
    for (int side = -1; side <= 1; side += 2) {
      const PetscInt nb_index = ijk[d] + side;
      if (nb_index < 0 || nb_index >= g.N[d]) continue;  // zero flux through the boundary
      const PetscInt lo = side < 0 ? c - e : c, hi = side < 0 ? c : c + e;  // lo → hi along +d
      const PetscInt lo_idx = side < 0 ? ijk[d] - 1 : ijk[d];
      const double vf = v[d];
      if (vf == 0.0) continue;
      double qf;
      if (vf > 0) {
        const bool has = lo_idx - 1 >= 0;
        qf = face_value(has ? q(lo - e) : 0.0, q(lo), q(hi), has, a.limiter);
      } else {
        const bool has = lo_idx + 2 < g.N[d];
        qf = face_value(has ? q(hi + e) : 0.0, q(hi), q(lo), has, a.limiter);
      }
      div += side * vf * qf;
    }
  }
  return div / g.dx;
}

// The same for two quantities advected by one grain's velocity (its φ and its share of the
// solid h_s): the face velocities and upwind sides are found once for both, each result equal
// to the bit to advective_divergence_of of that quantity alone.
template <class Q1, class Q2>
void advective_divergence_pair(const Grid& g, const Box& b, const Stencil& st,
                               const AdvectionField& a, int grain, const Q1& q1, const Q2& q2,
                               PetscInt i, PetscInt j, PetscInt k, double* div1, double* div2) {
  const PetscInt c = b.gindex(i, j, k), ijk[3] = {i, j, k};
  const double* v = a.v(grain);
  double d1 = 0, d2 = 0;
  for (int d = 0; d < g.dim; ++d) {
    const PetscInt e = st.stride(d);
    for (int side = -1; side <= 1; side += 2) {
      const PetscInt nb_index = ijk[d] + side;
      if (nb_index < 0 || nb_index >= g.N[d]) continue;
      const PetscInt lo = side < 0 ? c - e : c, hi = side < 0 ? c : c + e;
      const PetscInt lo_idx = side < 0 ? ijk[d] - 1 : ijk[d];
      const double vf = v[d];
      if (vf == 0.0) continue;
      double f1, f2;
      if (vf > 0) {
        const bool has = lo_idx - 1 >= 0;
        f1 = face_value(has ? q1(lo - e) : 0.0, q1(lo), q1(hi), has, a.limiter);
        f2 = face_value(has ? q2(lo - e) : 0.0, q2(lo), q2(hi), has, a.limiter);
      } else {
        const bool has = lo_idx + 2 < g.N[d];
        f1 = face_value(has ? q1(hi + e) : 0.0, q1(hi), q1(lo), has, a.limiter);
        f2 = face_value(has ? q2(hi + e) : 0.0, q2(hi), q2(lo), has, a.limiter);
      }
      d1 += side * vf * f1;
      d2 += side * vf * f2;
    }
  }
  *div1 = d1 / g.dx;
  *div2 = d2 / g.dx;
}


// The same for a quantity stored in a per-cell array (q[c * stride]).
double advective_divergence(const Grid& g, const Box& b, const Stencil& st,
                            const AdvectionField& a, int grain, const double* q, int stride,
                            PetscInt i, PetscInt j, PetscInt k);

}  // namespace pfs
