#include "pfsinter/third_phase.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "pfsinter/model.hpp"

namespace pfs::model {

double third_phase_drive(const ModelParams& m, double mu, double offset) {
  // The profile spans π²ε/4: enough cells either side that the outermost ones are pure phases.
  const int half = static_cast<int>(std::ceil(M_PI * M_PI * m.eps / 8.0 / m.dx)) + 2;
  const int n = 2 * half + 1;
  std::vector<double> grain(n);
  for (int i = 0; i < n; ++i) grain[i] = profile((i - half + offset) * m.dx, m.eps);
  const int list[3] = {kVapour, 1, 2};  // the vapour, the interface's grain, the third grain
  double worst = -1e300;
  for (int i = 1; i + 1 < n; ++i) {
    if (grain[i] <= 0 || grain[i] >= 1) continue;  // one phase: the third meets no interface
    const double pc[3] = {1 - grain[i], grain[i], 0};
    const double lo[3] = {1 - grain[i - 1], grain[i - 1], 0}, hi[3] = {1 - grain[i + 1], grain[i + 1], 0};
    const double* pn[2] = {lo, hi};
    double scratch[3], force[3], chem[3], rate[3];
    listed_forces(pc, pn, 2, list, 3, mu, 1.0 / m.dx, m, scratch, force, chem);
    listed_rates(pc, list, 3, force, chem, m, rate);
    worst = std::max(worst, rate[2]);
  }
  return worst;
}

double third_phase_gamma_min(const ModelParams& m, double mu_max) {
  const double offsets[4] = {0.0, 0.25, 0.5, 0.75};
  const auto enters = [&](double gamma_t) {
    ModelParams q = m;
    q.gamma_triple = gamma_t;
    for (const double o : offsets)
      for (const double mu : {-mu_max, 0.0, mu_max})
        if (third_phase_drive(q, mu, o) > 0) return true;
    return false;
  };
  // The drive falls linearly with γ_t: bisection between a value that lets it in and one that does not.
  double lo = 0, hi = 1;
  if (!enters(lo)) return 0;
  while (enters(hi)) hi *= 2;
  while (hi - lo > 1e-6 * hi) {
    const double mid = 0.5 * (lo + hi);
    (enters(mid) ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace pfs::model
