// A sum that carries its own rounding error (Neumaier's variant of Kahan summation): the
// diagnostics' ∫c and ∫h_S over 1e6–1e8 cells. A plain running sum rounds at every addition by
// up to half an ulp of the total, and the errors do not cancel when the terms are alike: ∫c of
// the same state differed by 2e-12 between 1 and 2 ranks (51 packing), which showed as a jump
// of the mass drift on a restart with another rank count. Compensated, the sum is exact to an
// ulp or two whatever the order, so the drift shows what the solver changes.
#pragma once
#include <cmath>

namespace pfs {

struct CompensatedSum {
  double sum = 0, carry = 0;
  void add(double x) {
    const double t = sum + x;
    carry += std::fabs(sum) >= std::fabs(x) ? (sum - t) + x : (x - t) + sum;
    sum = t;
  }
  double value() const { return sum + carry; }
};

}  // namespace pfs
