#include "pfsinter/mdi_absorption.hpp"

#include <algorithm>
#include <cmath>

namespace pfs {

double absorbed_fraction(double dt, double t_r, double f_omega) {
  return std::min(1.0, -f_omega * std::expm1(-dt / t_r));
}

std::vector<double> boundary_responses(const std::vector<double>& resp, const std::vector<double>& jump,
                                       const std::vector<double>& asked, double l0, double floor,
                                       ResponseCounts* counts) {
  const size_t n = resp.size();
  std::vector<double> R(n, 0.0);
  std::vector<char> ok(n, 0);
  double rsum = 0;
  int nok = 0;
  for (size_t q = 0; q < n; ++q)
    if (jump[q] * asked[q] >= 0.1 * l0 && resp[q] / jump[q] > 0) {
      R[q] = resp[q] / jump[q];
      ok[q] = 1;
      rsum += R[q];
      ++nok;
    }
  const double mean = nok > 0 ? rsum / nok : 1.0 / l0;  // the sharp GB: ΔD = δ/l0
  const double least = floor * mean;
  *counts = ResponseCounts{};
  counts->mean = mean;
  for (size_t q = 0; q < n; ++q) {
    if (!ok[q]) {
      R[q] = mean;
      ++counts->unmeasured;
    } else if (R[q] < least) {
      R[q] = least;
      ++counts->floored;
    }
  }
  return R;
}

std::vector<double> reused_responses(const std::vector<BoundaryKey>& boundaries,
                                     const std::map<BoundaryKey, double>& last, double mean,
                                     ResponseCounts* counts) {
  *counts = ResponseCounts{};
  counts->mean = mean;
  std::vector<double> R(boundaries.size(), mean);
  for (size_t q = 0; q < boundaries.size(); ++q) {
    const auto it = last.find(boundaries[q]);
    if (it != last.end())
      R[q] = it->second;
    else
      ++counts->unmeasured;
  }
  return R;
}

}  // namespace pfs
