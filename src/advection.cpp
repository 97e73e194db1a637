#include "pfsinter/advection.hpp"

#include "pfsinter/limiter_slope.hpp"
#include "pfsinter/options.hpp"

namespace pfs {

Limiter parse_limiter(const std::string& s) {
  if (s == "upwind") return Limiter::Upwind;
  if (s == "minmod") return Limiter::Minmod;
  if (s == "vanleer") return Limiter::VanLeer;
  if (s == "mc") return Limiter::MC;
  throw InputError("option -advection: unknown value '" + s + "' (allowed: upwind|minmod|vanleer|mc)");
}

namespace {
template <Limiter L>
void face_values_of(const double* uu, const double* u, const double* d, int n, double* f) {
  for (int i = 0; i < n; ++i) f[i] = u[i] + 0.5 * slope_bf<L, double>(u[i] - uu[i], d[i] - u[i]);
}

template <Limiter L>
void slopes_of(const double* a, const double* b, int n, double* s) {
  for (int i = 0; i < n; ++i) s[i] = slope_bf<L, double>(a[i], b[i]);
}
}  // namespace

void face_values(const double* uu, const double* u, const double* d, int n, Limiter l, double* f) {
  switch (l) {
    case Limiter::Upwind:
      for (int i = 0; i < n; ++i) f[i] = u[i];
      break;
    case Limiter::Minmod:
      face_values_of<Limiter::Minmod>(uu, u, d, n, f);
      break;
    case Limiter::MC:
      face_values_of<Limiter::MC>(uu, u, d, n, f);
      break;
    case Limiter::VanLeer:
      face_values_of<Limiter::VanLeer>(uu, u, d, n, f);
      break;
  }
}

// n limited slopes of the backward and forward differences a, b (limited_slope, branch-free).
void limited_slopes(const double* a, const double* b, int n, Limiter l, double* s) {
  switch (l) {
    case Limiter::Upwind:
      for (int i = 0; i < n; ++i) s[i] = 0.0;
      break;
    case Limiter::Minmod:
      slopes_of<Limiter::Minmod>(a, b, n, s);
      break;
    case Limiter::MC:
      slopes_of<Limiter::MC>(a, b, n, s);
      break;
    case Limiter::VanLeer:
      slopes_of<Limiter::VanLeer>(a, b, n, s);
      break;
  }
}

void ListedFaces::resize(int n) {
  const size_t faces = 6 * static_cast<size_t>(n);  // ≤ 2·dim faces per phase
  w.resize(faces);
  uu.resize(2 * faces), u.resize(2 * faces), d.resize(2 * faces), f.resize(2 * faces);
  first.resize(static_cast<size_t>(n) + 1);
}

void listed_advection(const Grid& g, const PetscInt ijk[3], const double* tab_v, const double* tab_h,
                      int stride, int n, const double* const* vel, Limiter l, ListedFaces* s,
                      double* sum_v, double* sum_h) {
  // Every face of every advected phase (φ and h: two reconstructions) into one table.
  int ni = 0;
  for (int a = 0; a < n; ++a) {
    s->first[a] = ni;
    if (!vel[a]) continue;
    for (int d = 0; d < g.dim; ++d) {
      const double vf = vel[a][d];
      if (vf == 0.0) continue;
      const int m1 = 1 + 4 * d, m2 = m1 + 1, p1 = m1 + 2, p2 = m1 + 3;
      for (int side = -1; side <= 1; side += 2) {
        const PetscInt nb_index = ijk[d] + side;
        if (nb_index < 0 || nb_index >= g.N[d]) continue;
        const int lo = side < 0 ? m1 : 0, hi = side < 0 ? 0 : p1;
        const PetscInt lo_idx = side < 0 ? ijk[d] - 1 : ijk[d];
        // Upwind cell, its upstream neighbour (the upwind cell itself where that is outside
        // the domain: first order) and the downwind cell.
        int tu, tuu, td;
        if (vf > 0) {
          tu = lo, td = hi, tuu = lo_idx - 1 >= 0 ? (side < 0 ? m2 : m1) : lo;
        } else {
          tu = hi, td = lo, tuu = lo_idx + 2 < g.N[d] ? (side < 0 ? p1 : p2) : hi;
        }
        const size_t su = static_cast<size_t>(tu) * stride + a, suu = static_cast<size_t>(tuu) * stride + a,
                     sd = static_cast<size_t>(td) * stride + a;
        s->w[ni] = side * vf;
        s->uu[2 * ni] = tab_v[suu], s->u[2 * ni] = tab_v[su], s->d[2 * ni] = tab_v[sd];
        s->uu[2 * ni + 1] = tab_h[suu], s->u[2 * ni + 1] = tab_h[su], s->d[2 * ni + 1] = tab_h[sd];
        ++ni;
      }
    }
  }
  s->first[n] = ni;
  face_values(s->uu.data(), s->u.data(), s->d.data(), 2 * ni, l, s->f.data());
  for (int a = 0; a < n; ++a) {
    if (!vel[a]) continue;
    double d1 = 0, d2 = 0;
    for (int t = s->first[a]; t < s->first[a + 1]; ++t) {
      d1 += s->w[t] * s->f[2 * t];
      d2 += s->w[t] * s->f[2 * t + 1];
    }
    sum_v[a] = d1;
    sum_h[a] = d2;
  }
}

void listed_advection_unit(const Grid& g, const PetscInt ijk[3], const double* tab_v, const double* tab_h,
                           int stride, int n, Limiter l, ListedFaces* s, double* Fv, double* Fh) {
  // listed_advection's faces for v_d = +1 (σ = 0) and −1 (σ = 1) need three slopes per phase,
  // axis and field: at the −1 cell (σ = 0, the face towards the cell), at the cell (σ = 0
  // towards +1, and σ = 1 towards −1: the limiters are odd, slope(−b, −a) = −slope(a, b) to
  // the bit) and at the +1 cell (σ = 1, towards the cell). A slope whose upstream cell lies
  // outside the domain is 0 (first order), as face_values' uu = u gives.
  double *A = s->uu.data(), *B = s->d.data(), *S = s->f.data();
  int ns = 0;
  for (int a = 0; a < n; ++a)
    for (int d = 0; d < g.dim; ++d) {
      const int m1 = 1 + 4 * d, m2 = m1 + 1, p1 = m1 + 2, p2 = m1 + 3;
      const bool hm1 = ijk[d] >= 1, hm2 = ijk[d] >= 2, hp1 = ijk[d] + 1 < g.N[d], hp2 = ijk[d] + 2 < g.N[d];
      for (const double* tab : {tab_v, tab_h}) {
        auto q = [&](int t) { return tab[static_cast<size_t>(t) * stride + a]; };
        const double q0 = q(0);
        A[ns] = hm2 ? q(m1) - q(m2) : 0.0, B[ns++] = hm2 ? q0 - q(m1) : 0.0;
        A[ns] = hm1 && hp1 ? q0 - q(m1) : 0.0, B[ns++] = hm1 && hp1 ? q(p1) - q0 : 0.0;
        A[ns] = hp2 ? q(p1) - q(p2) : 0.0, B[ns++] = hp2 ? q0 - q(p1) : 0.0;
      }
    }
  limited_slopes(A, B, ns, l, S);
  for (int q = 0; q < 6 * n; ++q) Fv[q] = 0.0, Fh[q] = 0.0;
  int k = 0;
  for (int a = 0; a < n; ++a)
    for (int d = 0; d < g.dim; ++d) {
      const int m1 = 1 + 4 * d, p1 = m1 + 2;
      const bool hm1 = ijk[d] >= 1, hp1 = ijk[d] + 1 < g.N[d];
      for (double* F : {Fv, Fh}) {
        const double* tab = F == Fv ? tab_v : tab_h;
        auto q = [&](int t) { return tab[static_cast<size_t>(t) * stride + a]; };
        const double sm = S[k], s0 = S[k + 1], sp = S[k + 2];
        k += 3;
        double f0 = 0.0, f1 = 0.0;  // Σ side · q_f for σ = 0 and σ = 1
        if (hm1) f0 -= q(m1) + 0.5 * sm, f1 -= q(0) + 0.5 * -s0;
        if (hp1) f0 += q(0) + 0.5 * s0, f1 += q(p1) + 0.5 * sp;
        F[6 * a + 2 * d] = f0, F[6 * a + 2 * d + 1] = f1;
      }
    }
}

double advective_divergence(const Grid& g, const Box& b, const Stencil& st,
                            const AdvectionField& a, int grain, const double* q, int stride,
                            PetscInt i, PetscInt j, PetscInt k) {
  return advective_divergence_of(g, b, st, a, grain, [&](PetscInt c) { return q[c * stride]; }, i, j, k);
}

}  // namespace pfs
