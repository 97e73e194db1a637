#include "pfsinter/mdi_absorption.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "pfsinter/model.hpp"
#include "pfsinter/rhs.hpp"

namespace pfs {

double absorbed_fraction(double dt, double t_r, double f_omega) {
  return std::min(1.0, -f_omega * std::expm1(-dt / t_r));
}

PetscErrorCode advection_mu_rate(const Grid& g, const CellCache& cc, const AdvectionField& adv,
                                 Vec rate) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const Stencil st(g, b);
  const int K = g.K, n = K + 1;
  std::vector<int> active(n);
  std::vector<double> a_s(K), pc(n), dphi(n);
  PetscScalar* r;
  PetscCall(VecGetArray(rate, &r));
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const PetscInt c = b.gindex(i, j, k);
        const int na = active_phases(cc, c, st.faces(i, j, k), active.data());
        double dc = 0;
        advect_cell(g, b, st, adv, cc, c, active.data(), na, i, j, k, a_s.data());
        // The active phases, vapour first (the model's pair rules), and their rates.
        const double* p = cc.phases(c);
        int nc = 1;
        pc[0] = p[model::kVapour];
        dphi[0] = 0;
        for (int q = 0; q < na; ++q) {
          if (model::is_vapour(active[q])) continue;
          const int s = active[q] - 1;
          pc[nc] = p[active[q]];
          dphi[nc] = -a_s[s];
          dphi[0] += a_s[s];  // the derived vapour takes the opposite of the grains' sum
          ++nc;
          dc -= advective_divergence(g, b, st, adv, s, &cc.hslot[s], K, i, j, k);
        }
        double dhs = 0;
        for (int a = 0; a < nc; ++a) dhs += model::dh_solid(pc.data(), nc, a) * dphi[a];
        r[b.oindex(i, j, k)] = dc - dhs;
      }
  PetscCall(VecRestoreArray(rate, &r));
  PetscFunctionReturn(0);
}

}  // namespace pfs
