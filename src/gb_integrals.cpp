#include "pfsinter/gb_integrals.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "pfsinter/allgather.hpp"
#include "pfsinter/phases.hpp"
#include "pfsinter/stencil.hpp"

namespace pfs {

double gb_l0(double eps) { return M_PI * M_PI * eps / 8.0; }

double gb_l0_truncated(double eps, double g_T) {
  const double th = std::acos(2.0 * std::sqrt(g_T));
  return M_PI * eps / 4.0 * (th + 0.5 * std::sin(2.0 * th));
}

PetscErrorCode gb_jump_dm(const Grid& g, DM* dm1) {
  PetscFunctionBeginUser;
  PetscCall(DMDACreateCompatibleDMDA(g.da, 1, dm1));
  PetscFunctionReturn(0);
}

namespace {

// Partial sums of one pair on one rank; packed as 10 doubles for the exchange.
struct PairSum {
  double V = 0.0;
  double S = 0.0;            // Σ w s dV
  double J[3] = {0, 0, 0};   // Σ w s n̂ dV
  double nb[3] = {0, 0, 0};  // Σ w n̂ dV
};
using PairMap = std::map<std::pair<PetscInt, PetscInt>, PairSum>;
constexpr int kPacked = 10;

// Ghosted view of the state: value of grain `grain` at global cell (i, j, k).
struct StateView {
  const Grid& g;
  const Box& b;
  const PetscScalar* a;
  const PetscScalar* cell(PetscInt i, PetscInt j, PetscInt k) const {
    return a + b.gindex(i, j, k) * g.dof();
  }
  double at(PetscInt i, PetscInt j, PetscInt k, int grain) const {
    return value_of(g, cell(i, j, k), grain);
  }
};

// ∇(φ_ga − φ_gb) by central differences; a neighbour outside the domain is the mirror image
// of the cell itself (zero-flux boundary), so the one-sided difference is halved there.
Vec3 grad_difference(const StateView& v, PetscInt i, PetscInt j, PetscInt k, int ga, int gb) {
  Vec3 gr = {0, 0, 0};
  const PetscInt c[3] = {i, j, k};
  for (int d = 0; d < v.g.dim; ++d) {
    PetscInt lo[3] = {i, j, k}, hi[3] = {i, j, k};
    lo[d] = std::max<PetscInt>(c[d] - 1, 0);
    hi[d] = std::min<PetscInt>(c[d] + 1, v.g.N[d] - 1);
    const double fh = v.at(hi[0], hi[1], hi[2], ga) - v.at(hi[0], hi[1], hi[2], gb);
    const double fl = v.at(lo[0], lo[1], lo[2], ga) - v.at(lo[0], lo[1], lo[2], gb);
    gr[d] = (fh - fl) / (2.0 * v.g.dx);
  }
  return gr;
}

// Adds one GB cell of the pair ga < gb to the sums.
void add_gb_cell(const StateView& v, PetscInt i, PetscInt j, PetscInt k, int ga, int gb,
                 double w, double jump, PairMap* sums) {
  const Vec3 gr = grad_difference(v, i, j, k, ga, gb);
  const double len = std::sqrt(gr[0] * gr[0] + gr[1] * gr[1] + gr[2] * gr[2]);
  PairSum& p = (*sums)[{ga, gb}];
  const double dv = v.g.cell_volume();
  p.V += w * dv;
  p.S += w * jump * dv;
  if (len == 0.0) return;  // no direction here: counts in V only
  for (int d = 0; d < 3; ++d) {
    const double n = -gr[d] / len;
    p.J[d] += w * jump * n * dv;
    p.nb[d] += w * n * dv;
  }
}

// Sweeps the owned cells: every pair of stored grains with φ_aφ_b ≥ g_T is a GB cell of
// theirs (where the vapour fraction is at most prm.vapour_max).
PetscErrorCode local_gb_sums(const Grid& g, const StateView& v, const PetscScalar* jump,
                             const GbParams& prm, PairMap* sums) {
  PetscFunctionBeginUser;
  const double g_T = prm.g_T;
  const Box& b = v.b;
  CellPhases ph;
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const PetscScalar* uc = v.cell(i, j, k);
        read_cell(g, uc, &ph);
        // φ_aφ_b ≥ g_T needs φ_a ≥ g_T: keep those (ascending ids, so pairs come as a < b).
        int na = 0;
        for (int e = 0; e < ph.n; ++e)
          if (ph.v[e] >= g_T) ph.id[na] = ph.id[e], ph.v[na++] = ph.v[e];
        if (na < 2) continue;
        if (vapour_fraction(uc, g.nmax) > prm.vapour_max) continue;
        const double sj = jump ? jump[b.oindex(i, j, k)] : 0.0;
        for (int x = 0; x < na; ++x)
          for (int y = x + 1; y < na; ++y) {
            const double gg = ph.v[x] * ph.v[y];
            if (gg < g_T) continue;
            add_gb_cell(v, i, j, k, ph.id[x], ph.id[y], 4.0 * gg, sj, sums);
          }
      }
  PetscFunctionReturn(0);
}

// All ranks' partial sums, summed in rank order (a fixed order for a given rank count).
PetscErrorCode reduce_pairs(MPI_Comm comm, const PairMap& local, PairMap* total) {
  PetscFunctionBeginUser;
  std::vector<double> mine;
  for (const auto& [key, p] : local) {
    const double rec[kPacked] = {double(key.first), double(key.second), p.V, p.J[0], p.J[1],
                                 p.J[2], p.nb[0], p.nb[1], p.nb[2], p.S};
    mine.insert(mine.end(), rec, rec + kPacked);
  }
  std::vector<double> all;
  PetscCall(allgather_concat(comm, mine, MPI_DOUBLE, &all));
  for (size_t r = 0; r < all.size(); r += kPacked) {
    PairSum& p = (*total)[{static_cast<PetscInt>(all[r]), static_cast<PetscInt>(all[r + 1])}];
    p.V += all[r + 2];
    for (int d = 0; d < 3; ++d) p.J[d] += all[r + 3 + d], p.nb[d] += all[r + 6 + d];
    p.S += all[r + 9];
  }
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode gb_contacts(const Grid& g, Vec state, Vec jump, const GbParams& prm,
                           std::vector<Contact>* all) {
  PetscFunctionBeginUser;
  PetscCheck(g.stencil_width >= 1, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "GB normals need ghosts");
  Box b;
  PetscCall(grid_box(g, &b));
  Vec loc;
  PetscCall(DMGetLocalVector(g.da, &loc));
  PetscCall(DMGlobalToLocalBegin(g.da, state, INSERT_VALUES, loc));
  PetscCall(DMGlobalToLocalEnd(g.da, state, INSERT_VALUES, loc));
  const PetscScalar *a = nullptr, *s = nullptr;
  PetscCall(VecGetArrayRead(loc, &a));
  if (jump) PetscCall(VecGetArrayRead(jump, &s));
  PairMap local, total;
  PetscCall(local_gb_sums(g, StateView{g, b, a}, s, prm, &local));
  if (jump) PetscCall(VecRestoreArrayRead(jump, &s));
  PetscCall(VecRestoreArrayRead(loc, &a));
  PetscCall(DMRestoreLocalVector(g.da, &loc));
  MPI_Comm comm;
  PetscCall(PetscObjectGetComm(reinterpret_cast<PetscObject>(g.da), &comm));
  PetscCall(reduce_pairs(comm, local, &total));
  const double l0 = gb_l0(prm.eps), l0T = gb_l0_truncated(prm.eps, prm.g_T);
  all->clear();
  for (const auto& [key, p] : total) {  // std::map: already sorted by (a, b)
    Contact c{key.first, key.second, p.V, p.V / l0, p.V / l0T};
    for (int d = 0; d < 3; ++d) c.du[d] = l0 * p.J[d] / p.V, c.nbar[d] = p.nb[d];
    c.mean = p.S / p.V;
    all->push_back(c);
  }
  PetscFunctionReturn(0);
}

}  // namespace pfs
