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

void ListedFaces::resize(int n) {
  const size_t faces = 6 * static_cast<size_t>(n);  // ≤ 2·dim faces per phase
  w.resize(faces);
  uu.resize(2 * faces), u.resize(2 * faces), d.resize(2 * faces), f.resize(2 * faces);
  first.resize(static_cast<size_t>(n) + 1);
  owner.resize(faces);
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
  // listed_advection's faces with v_d = +1 (σ = 0) and −1 (σ = 1): the same upwind cells.
  int ni = 0;
  for (int a = 0; a < n; ++a)
    for (int d = 0; d < g.dim; ++d) {
      const int m1 = 1 + 4 * d, m2 = m1 + 1, p1 = m1 + 2, p2 = m1 + 3;
      for (int sg = 0; sg < 2; ++sg)
        for (int side = -1; side <= 1; side += 2) {
          const PetscInt nb_index = ijk[d] + side;
          if (nb_index < 0 || nb_index >= g.N[d]) continue;
          const int lo = side < 0 ? m1 : 0, hi = side < 0 ? 0 : p1;
          const PetscInt lo_idx = side < 0 ? ijk[d] - 1 : ijk[d];
          int tu, tuu, td;
          if (sg == 0) {
            tu = lo, td = hi, tuu = lo_idx - 1 >= 0 ? (side < 0 ? m2 : m1) : lo;
          } else {
            tu = hi, td = lo, tuu = lo_idx + 2 < g.N[d] ? (side < 0 ? p1 : p2) : hi;
          }
          const size_t su = static_cast<size_t>(tu) * stride + a, suu = static_cast<size_t>(tuu) * stride + a,
                       sd = static_cast<size_t>(td) * stride + a;
          s->w[ni] = side;
          s->owner[ni] = 6 * a + 2 * d + sg;
          s->uu[2 * ni] = tab_v[suu], s->u[2 * ni] = tab_v[su], s->d[2 * ni] = tab_v[sd];
          s->uu[2 * ni + 1] = tab_h[suu], s->u[2 * ni + 1] = tab_h[su], s->d[2 * ni + 1] = tab_h[sd];
          ++ni;
        }
    }
  face_values(s->uu.data(), s->u.data(), s->d.data(), 2 * ni, l, s->f.data());
  for (int q = 0; q < 6 * n; ++q) Fv[q] = 0.0, Fh[q] = 0.0;
  for (int t = 0; t < ni; ++t) {
    Fv[s->owner[t]] += s->w[t] * s->f[2 * t];
    Fh[s->owner[t]] += s->w[t] * s->f[2 * t + 1];
  }
}

double advective_divergence(const Grid& g, const Box& b, const Stencil& st,
                            const AdvectionField& a, int grain, const double* q, int stride,
                            PetscInt i, PetscInt j, PetscInt k) {
  return advective_divergence_of(g, b, st, a, grain, [&](PetscInt c) { return q[c * stride]; }, i, j, k);
}

}  // namespace pfs
