#include "pfsinter/interface_lanes.hpp"

#include <cmath>

#include "pfsinter/limiter_slope.hpp"
#include "pfsinter/model.hpp"

namespace pfs {

namespace {
using V = LaneV;
using M = LaneMask;

inline V splat(double a) { return V{} + a; }
inline V sel(M c, V a, V b) { return c ? a : b; }
inline V vmax(V a, V b) { return a > b ? a : b; }
inline V vmin(V a, V b) { return a < b ? a : b; }
inline bool any(M c) {
  long long r = 0;
  for (int x = 0; x < kLanes; ++x) r |= c[x];
  return r != 0;
}
inline bool all_true(M c) {
  long long r = -1;
  for (int x = 0; x < kLanes; ++x) r &= c[x];
  return r != 0;
}

// The limited face value of advection.cpp's face_values, lane by lane (the same slope_bf).
inline V lane_face(V uu, V u, V d, Limiter l) {
  switch (l) {
    case Limiter::Upwind:
      return u;
    case Limiter::Minmod:
      return u + 0.5 * slope_bf<Limiter::Minmod, V>(u - uu, d - u);
    case Limiter::MC:
      return u + 0.5 * slope_bf<Limiter::MC, V>(u - uu, d - u);
    case Limiter::VanLeer:
    default:
      return u + 0.5 * slope_bf<Limiter::VanLeer, V>(u - uu, d - u);
  }
}
}  // namespace

void lane_sort_slots(LaneBatch* b) {
  for (int s = 0; s < b->ns; ++s) b->order[s] = s;
  for (int x = 1; x < b->ns; ++x)
    for (int y = x; y > 0 && b->phase[b->order[y - 1]] > b->phase[b->order[y]]; --y) {
      const int t = b->order[y - 1];
      b->order[y - 1] = b->order[y], b->order[y] = t;
    }
}

void lane_interface_rates(LaneBatch* b, const ModelParams& m, double dx, bool advect, Limiter lim) {
  const int ns = b->ns, nf = 2 * b->dim;
  const int* ord = b->order;
  // The vapour's slot (it sorts first); grain slots are ord[g0 ..].
  const bool vs = ns > 0 && b->phase[ord[0]] == 0;
  const int g0 = vs ? 1 : 0, sv = vs ? ord[0] : -1;
  const double inv_dx = 1.0 / dx, inv_eps = 1.0 / m.eps;
  const double two_gb = 2.0 * m.gamma_gb, two_s = 2.0 * m.gamma_s;
  const V zero = V{};
  V n = zero;  // listed phases per lane
  for (int si = 0; si < ns; ++si) n += b->listed[ord[si]];
  const M vap = vs ? b->listed[sv] > 0 : zero > 0;  // lanes that list the vapour
  M in_list[kLaneSlots];
  for (int s = 0; s < ns; ++s) in_list[s] = b->listed[s] > 0;
  // A slot a lane does not list is zero there (the gather may have stored a value of the
  // batch's grain that this cell does not list, so the lane matches the scalar list exactly).
  for (int t = 0; t < 13; ++t)
    for (int s = 0; s < ns; ++s) b->v[t][s] = sel(in_list[s], b->v[t][s], zero);
  V grad[kLaneSlots], force[kLaneSlots], sup[kLaneSlots];
  for (int s = 0; s < ns; ++s) grad[s] = zero;
  const V* v0 = b->v[0];
  auto face_row = [&](int q) -> const V* { return b->v[1 + 4 * (q / 2) + (q % 2 ? 2 : 0)]; };

  // The face-energy gradient, face by face in the sweep's order (model::face_grad_add_listed;
  // a lane without the vapour holds 0 there, which adds exactly 0 to its vapour terms).
  for (int q = 0; q < nf; ++q) {
    const V* vn = face_row(q);
    V Sgg = zero, Smg = zero, Smm = zero, mv = zero, gv = zero, pv = zero;
    for (int si = g0; si < ns; ++si) {
      const int s = ord[si];
      const V mi = 0.5 * (v0[s] + vn[s]), gi = (vn[s] - v0[s]) * inv_dx;
      Sgg += gi * gi;
      Smg += mi * gi;
      Smm += mi * mi;
    }
    const V P = 0.5 * Sgg + Smg * inv_dx, Q = 0.5 * Smg + Smm * inv_dx;
    if (vs) {
      mv = 0.5 * (v0[sv] + vn[sv]);
      gv = (vn[sv] - v0[sv]) * inv_dx;
      pv = 0.5 * gv + mv * inv_dx;
      grad[sv] += two_s * (mv * P - gv * Q);
    }
    for (int si = g0; si < ns; ++si) {
      const int s = ord[si];
      const V mi = 0.5 * (v0[s] + vn[s]), gi = (vn[s] - v0[s]) * inv_dx;
      const V gb = two_gb * (mi * P - gi * Q);
      // A lane without the vapour: its grains' terms alone.
      grad[s] += sel(vap, gb + two_s * (mi * gv - mv * gi) * pv, gb);
    }
  }

  // The cell sums (model::cell_sums_values), the forces (listed_forces) and the support.
  V s1 = zero, sq = zero, T = zero, U = zero;
  for (int si = 0; si < ns; ++si) {
    const V p = v0[ord[si]];
    s1 += p;
    sq += p * p;
  }
  const V s2 = 0.5 * (s1 * s1 - sq), mu = b->mu;
  const V psv = -0.5 * m.chi * mu * mu - 0.0 * mu, pss = -0.5 * m.chi * mu * mu - m.c_solid_eq * mu;
  const V phv = vs ? v0[sv] : zero;  // φ_V where listed (0 in the other lanes)
  for (int si = 0; si < ns; ++si) {
    const int s = ord[si];
    const V pb = 2.0 * (s == sv ? psv : pss) * v0[s];
    T += pb * (s1 - v0[s]);
    U += pb;
  }
  const double k_dw = 16.0 / (M_PI * M_PI);
  for (int si = 0; si < ns; ++si) {
    const int s = ord[si];
    const bool isv = s == sv;
    const V pa = v0[s];
    const V pw = s2 - pa * (s1 - pa);
    const V lin = isv ? m.gamma_s * (s1 - phv) : m.gamma_s * phv + m.gamma_gb * (s1 - phv - pa);
    const V dw = k_dw * lin + m.gamma_triple * pw;
    const V psa = isv ? psv : pss;
    const V self = psa * (6 * pa - 6 * pa * pa + 2 * pw);
    const V fc = -(self + (T - 2 * psa * pa * (s1 - pa)) - pa * (U - 2 * psa * pa));
    force[s] = -m.eps * grad[s] - dw * inv_eps + fc;
    V su = pa;
    for (int q = 0; q < nf; ++q) su = vmax(face_row(q)[s], su);
    sup[s] = su;
  }

  // λ over the listed phases, a grain below the support held at 0 and λ taken over the others,
  // until none is held anew (model::listed_rates_supported): every lane recomputed each round,
  // which leaves a lane whose held set did not change with the same rates.
  M held[kLaneSlots];
  for (int s = 0; s < ns; ++s) held[s] = zero > 0;
  auto rates = [&]() {
    V lam = zero, k = zero;
    for (int si = 0; si < ns; ++si) {
      const int s = ord[si];
      const M in = in_list[s] & ~held[s];
      lam += sel(in, force[s], zero);
      k += sel(in, splat(1.0), zero);
    }
    lam /= k;
    for (int si = 0; si < ns; ++si) {
      const int s = ord[si];
      b->rate[s] = sel(in_list[s] & ~held[s], force[s] - lam, zero);
    }
  };
  rates();
  if (m.ghost_support > 0) {
    for (;;) {
      M changed = zero > 0;
      for (int si = g0; si < ns; ++si) {
        const int s = ord[si];
        const M hold = in_list[s] & ~held[s] & (b->rate[s] > 0) & (sup[s] < m.ghost_support);
        held[s] |= hold;
        changed |= hold;
      }
      if (!any(changed)) break;
      rates();
    }
  }

  // τ over the listed phases (model::tau_listed), then rate /= τε.
  {
    V sg = zero, gp = zero, suffix = zero;
    for (int si = g0; si < ns; ++si) sg += v0[ord[si]];
    for (int si = ns - 1; si >= g0; --si) {
      const V p = v0[ord[si]];
      gp += p * suffix;
      suffix += p;
    }
    const V vp = sel(vap, phv * sg, zero), den = vp + gp;
    const V npairs = 0.5 * n * (n - 1), nv = sel(vap, n - 1, zero);
    const V plain = (m.tau_s * nv + m.tau_gb * (npairs - nv)) / npairs;
    const V tau = sel(den > 1e-12, (m.tau_s * vp + m.tau_gb * gp) / den, plain);
    const V inv_te = 1.0 / (tau * m.eps);
    for (int si = 0; si < ns; ++si) b->rate[ord[si]] *= inv_te;
  }

  if (!advect) return;
  // The grains' advection (listed_advection, advective_rates_supported): each grain's faces in
  // the order of advective_divergence_pair, its φ and h reconstructed on the upwind side.
  // h of slot s at row t, 0 where φ is not positive (derive_cell's rule).
  auto h_at = [&](int t, int s) {
    const V p = b->v[t][s];
    return sel(p > 0, model::h_of_sums(b->s1[t], b->s2[t], p), zero);
  };
  V a_s[kLaneSlots];
  for (int si = g0; si < ns; ++si) {
    const int s = ord[si];
    V d1 = zero, d2 = zero;
    const double* vel = b->vel[s];
    for (int d = 0; vel && d < b->dim; ++d) {
      const double vf = vel[d];
      if (vf == 0.0) continue;
      const int m1 = 1 + 4 * d, m2 = m1 + 1, p1 = m1 + 2, p2 = m1 + 3;
      for (int side = -1; side <= 1; side += 2) {
        const int lo = side < 0 ? m1 : 0, hi = side < 0 ? 0 : p1;
        int tu, tuu, td;
        if (vf > 0)
          tu = lo, td = hi, tuu = side < 0 ? m2 : m1;
        else
          tu = hi, td = lo, tuu = side < 0 ? p1 : p2;
        const double w = side * vf;
        d1 += w * lane_face(b->v[tuu][s], b->v[tu][s], b->v[td][s], lim);
        d2 += w * lane_face(h_at(tuu, s), h_at(tu, s), h_at(td, s), lim);
      }
    }
    a_s[s] = d1 / dx;
    if (vel) b->dc -= sel(in_list[s], d2 / dx, zero);
  }
  // Ā = 0 where the vapour is listed, else the mean over the grains not held.
  M hold_a[kLaneSlots];
  V out[kLaneSlots];
  for (int si = g0; si < ns; ++si) hold_a[ord[si]] = ~in_list[ord[si]];
  for (;;) {
    V mean = zero, k = zero;
    for (int si = g0; si < ns; ++si) {
      const int s = ord[si];
      mean += sel(hold_a[s], zero, a_s[s]);
      k += sel(hold_a[s], zero, splat(1.0));
    }
    mean = sel(vap, zero, sel(k > 0, mean / k, zero));
    M changed = zero > 0;
    for (int si = g0; si < ns; ++si) {
      const int s = ord[si];
      out[s] = sel(hold_a[s], zero, -(a_s[s] - mean));
      if (m.ghost_support > 0) {
        const M hold = ~hold_a[s] & (out[s] > 0) & (sup[s] < m.ghost_support);
        hold_a[s] |= hold;
        changed |= hold;
      }
    }
    if (!any(changed)) break;
  }
  for (int si = g0; si < ns; ++si) b->rate[ord[si]] += out[ord[si]];
}

void lane_euler_update(const LaneBatch& b, const ModelParams& m, double dt, int nmax, LaneUpdate* out) {
  const int ns = b.ns;
  const int* ord = b.order;
  const bool vs = ns > 0 && b.phase[ord[0]] == 0;
  const int g0 = vs ? 1 : 0;
  const V zero = V{}, one = zero + 1.0;
  const M none = zero > 0;
  // φ + Δt rate of the listed grains in list order, their sum and the departure from the simplex.
  V sum = zero, viol = zero;
  M bad = none;
  for (int si = g0; si < ns; ++si) {
    const int s = ord[si];
    const M in = b.listed[s] > 0;
    const V v = sel(in, b.v[0][s] + dt * b.rate[s], zero);
    bad |= in & ~(v - v == 0);  // inf − inf and NaN − NaN are NaN
    viol = vmax(viol, vmax(-v, v - 1.0));
    sum += v;
    out->nv[s] = v;
  }
  out->viol = vmax(viol, sum - 1.0);
  out->nonfinite = bad;
  // The projection where a value or the vapour is negative (project_cell).
  const V vapour = 1.0 - sum;
  V worst = zero;
  for (int si = g0; si < ns; ++si) worst = vmin(worst, out->nv[ord[si]]);
  worst = vmin(worst, vapour);
  const M need = worst < 0;
  if (any(need)) {
    V theta = zero, count = zero - 1.0;
    M done = ~need;
    while (!all_true(done)) {
      V s1 = sel(vapour > theta, vapour, zero), na = sel(vapour > theta, one, zero);
      for (int si = g0; si < ns; ++si) {
        const V v = out->nv[ord[si]];
        const M above = v > theta;
        s1 += sel(above, v, zero);
        na += sel(above, one, zero);
      }
      done |= (na == count) | (na == 0);
      count = na;
      theta = sel(done, theta, vmax(theta, (s1 - 1.0) / na));
    }
    for (int si = g0; si < ns; ++si) {
      V& v = out->nv[ord[si]];
      v = sel(need, vmax(v - theta, zero), v);
    }
  }
  // The new state's reductions, as the next fill sees it (sweep.cpp cell_state): its grains
  // are the positive values; the vapour 1 − Σ of them, snapped, where positive.
  V vsum = zero, npos = zero;
  for (int si = g0; si < ns; ++si) {
    const V v = out->nv[ord[si]];
    vsum += sel(v > 0, v, zero);
    npos += sel(v > 0, one, zero);
  }
  out->overflow = npos > nmax;
  V pv = 1.0 - vsum;
  pv = sel((pv < 1e-14) & (pv > -1e-14), zero, pv);
  const M vap = pv > 0;
  pv = sel(vap, pv, zero);
  V ss = zero, sq = zero;
  for (int si = g0; si < ns; ++si) {
    const V v = vmax(out->nv[ord[si]], zero);
    ss += v;
    sq += v * v;
  }
  const V s1 = pv + ss;
  const V s2 = 0.5 * (s1 * s1 - (sq + pv * pv));
  V hs = zero;
  for (int si = g0; si < ns; ++si) {
    const V p = vmax(out->nv[ord[si]], zero);
    hs += sel(p > 0, 3 * p * p - 2 * p * p * p + 2 * p * (s2 - p * (s1 - p)), zero);
  }
  // mobility_from_sums(pv, sg = ss, sgq = sq, hs)
  out->mob = m.chi * (m.D_vol * hs + m.D_s * (4.0 * pv * ss) + m.D_gb * (2.0 * (ss * ss - sq)));
  // τ/γ_max over the new phases (tau_listed, gamma_max_listed) where they are ≥ 2.
  V gp = zero, suffix = zero;
  for (int si = ns - 1; si >= g0; --si) {
    const V p = vmax(out->nv[ord[si]], zero);
    gp += p * suffix;
    suffix += p;
  }
  const V n = npos + sel(vap, one, zero);
  const V vp = sel(vap, pv * ss, zero), den = vp + gp;
  const V npairs = 0.5 * n * (n - 1), nvp = sel(vap, n - 1, zero);
  const V plain = (m.tau_s * nvp + m.tau_gb * (npairs - nvp)) / npairs;
  const V tau = sel(den > 1e-12, (m.tau_s * vp + m.tau_gb * gp) / den, plain);
  const V gs = sel(vap, zero + m.gamma_s, zero), gg = sel(npos >= 2, zero + m.gamma_gb, zero);
  out->tau_gamma = sel(n >= 2, tau / vmax(gs, gg), zero + 1e300);
}

}  // namespace pfs
