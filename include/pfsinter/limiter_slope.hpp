// The limited slopes of advection.hpp's limited_slope written without branches (selects), for
// one value type T: double in the scalar loops (advection.cpp, where they vectorise) and the
// GCC lane vectors of interface_lanes.cpp, so that both evaluate one formula. The scalar
// limited_slope stays the independent reference the tests compare against.
#pragma once
#include "pfsinter/velocity_params.hpp"

namespace pfs {

namespace limiter_detail {
// std::min / std::max's selects, for doubles and lane vectors alike.
template <class T>
inline T lo(T a, T b) { return b < a ? b : a; }
template <class T>
inline T hi(T a, T b) { return a < b ? b : a; }
}  // namespace limiter_detail

// The slope where a·b > 0, else 0; L is not Upwind (its slope is 0: callers skip it).
template <Limiter L, class T>
inline T slope_bf(T a, T b) {
  using namespace limiter_detail;
  T s;
  if constexpr (L == Limiter::Minmod) {
    s = a > 0 ? lo(a, b) : hi(a, b);
  } else if constexpr (L == Limiter::MC) {
    const T m = 0.5 * (a + b);
    s = a > 0 ? lo(lo(2 * a, 2 * b), m) : hi(hi(2 * a, 2 * b), m);
  } else {
    s = 2.0 * a * b / (a + b);  // van Leer: computed everywhere, used where a·b > 0
  }
  return a * b <= 0 ? T{} : s;
}

}  // namespace pfs
