#include "reference_mu_rate.hpp"

#include <vector>

#include "pfsinter/model.hpp"

namespace pfs {

PetscErrorCode advection_mu_rate(const Grid& g, const CellCache& cc, const AdvectionField& adv,
                                 Vec rate) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const Stencil st(g, b);
  const int K = static_cast<int>(g.n_grains), n = K + 1;  // the cache is n_grains + 1 wide
  std::vector<int> active(n);
  std::vector<double> pc(n), dphi(n);
  PetscScalar* r;
  PetscCall(VecGetArray(rate, &r));
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const PetscInt c = b.gindex(i, j, k);
        const int na = active_phases(cc, c, st.faces(i, j, k), active.data());
        // The advection rule of the right-hand side (sweep.cpp): each active grain's divergence
        // A_g outside λ; the derived vapour takes −ΣA_g where it is active, else the grains'
        // mean is removed so that Σφ stays 1; the solid moves with J = Σ h_g v_g. One grain
        // alone in the stencil has no net advection (a constant field).
        const double* p = cc.phases(c);
        int nc = 1;
        bool vapour = false;
        double dc = 0, mean = 0;
        pc[0] = p[model::kVapour];
        dphi[0] = 0;
        for (int q = 0; q < na; ++q) {
          if (model::is_vapour(active[q])) {
            vapour = true;
            continue;
          }
          const int s = active[q] - 1;
          pc[nc] = p[active[q]];
          dphi[nc] = -advective_divergence(g, b, st, adv, s, &cc.phase[1 + s], n, i, j, k);
          mean += dphi[nc];
          dc -= advective_divergence(g, b, st, adv, s, &cc.hslot[s], K, i, j, k);
          ++nc;
        }
        if (na < 2) {
          r[b.oindex(i, j, k)] = 0;
          continue;
        }
        mean = (!vapour && nc > 1) ? mean / (nc - 1) : 0.0;
        for (int a = 1; a < nc; ++a) {
          dphi[a] -= mean;
          dphi[0] -= dphi[a];  // the vapour, derived
        }
        double dhs = 0;
        for (int a = 0; a < nc; ++a) dhs += model::dh_solid(pc.data(), nc, a) * dphi[a];
        r[b.oindex(i, j, k)] = dc - dhs;
      }
  PetscCall(VecRestoreArray(rate, &r));
  PetscFunctionReturn(0);
}

}  // namespace pfs
