#include "pfsinter/grain_table.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pfs {

std::vector<std::vector<PetscInt>> grains_by_slot(const GrainTable& t, int K) {
  std::vector<std::vector<PetscInt>> by(static_cast<size_t>(K));
  for (const auto& gr : t.grains)
    if (gr.slot >= 0 && gr.slot < K) by[static_cast<size_t>(gr.slot)].push_back(gr.id);
  return by;
}

PetscInt nearest_grain(const GrainTable& t, const std::vector<PetscInt>& in_slot, const Vec3& p) {
  // Linear search: a slot holds N/K grains, and most cells see one or two slots at all.
  PetscInt best = -1;
  double best_d2 = std::numeric_limits<double>::max();
  for (PetscInt id : in_slot) {
    const Vec3& x = t.grains[static_cast<size_t>(id)].x;
    double d2 = 0.0;
    for (int d = 0; d < t.dim; ++d) d2 += (p[d] - x[d]) * (p[d] - x[d]);
    if (d2 < best_d2) best_d2 = d2, best = id;
  }
  return best;
}

void SlotIndex::build(const GrainTable& t, int K, const Grid& g, double h) {
  K_ = K;
  dim_ = g.dim;
  h_ = h;
  by_slot_ = grains_by_slot(t, K);
  for (int d = 0; d < 3; ++d)
    nb_[d] = d < g.dim ? std::max(1, static_cast<int>(std::ceil(g.extent(d) / h))) : 1;
  const size_t nbk = static_cast<size_t>(nb_[0]) * nb_[1] * nb_[2];
  start_.assign(nbk * K + 1, 0);
  // Two passes (count, fill) over the buckets each grain's h-neighbourhood meets.
  std::vector<int> fill;
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      for (size_t q = 0; q < nbk * K; ++q) start_[q + 1] += start_[q];
      items_.resize(start_[nbk * K]);
      fill.assign(start_.begin(), start_.end() - 1);
    }
    for (const auto& gr : t.grains) {
      if (gr.slot < 0 || gr.slot >= K) continue;
      int lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
      for (int d = 0; d < dim_; ++d) {
        lo[d] = std::max(0, static_cast<int>(std::floor((gr.x[d] - h) / h)));
        hi[d] = std::min(nb_[d] - 1, static_cast<int>(std::floor((gr.x[d] + h) / h)));
      }
      for (int z = lo[2]; z <= hi[2]; ++z)
        for (int y = lo[1]; y <= hi[1]; ++y)
          for (int x = lo[0]; x <= hi[0]; ++x) {
            const int c[3] = {x, y, z};
            double d2 = 0;  // distance² from the barycentre to the bucket's box
            for (int d = 0; d < dim_; ++d) {
              const double a = c[d] * h, e = std::max({a - gr.x[d], 0.0, gr.x[d] - a - h});
              d2 += e * e;
            }
            if (d2 > h * h) continue;
            const size_t q = ((static_cast<size_t>(z) * nb_[1] + y) * nb_[0] + x) * K + gr.slot;
            if (pass == 0) ++start_[q + 1];
            else items_[fill[q]++] = gr.id;
          }
    }
  }
}

PetscInt SlotIndex::nearest(const GrainTable& t, int s, const Vec3& p) const {
  int c[3] = {0, 0, 0};
  for (int d = 0; d < dim_; ++d)
    c[d] = std::min(nb_[d] - 1, std::max(0, static_cast<int>(std::floor(p[d] / h_))));
  const size_t q = ((static_cast<size_t>(c[2]) * nb_[1] + c[1]) * nb_[0] + c[0]) * K_ + s;
  PetscInt best = -1;
  double best_d2 = std::numeric_limits<double>::max();
  for (int it = start_[q]; it < start_[q + 1]; ++it) {
    const Vec3& x = t.grains[static_cast<size_t>(items_[it])].x;
    double d2 = 0.0;
    for (int d = 0; d < dim_; ++d) d2 += (p[d] - x[d]) * (p[d] - x[d]);
    // Ties: the lower id, as the full search in id order keeps the first.
    if (d2 < best_d2 || (d2 == best_d2 && items_[it] < best)) best_d2 = d2, best = items_[it];
  }
  if (best >= 0 && best_d2 <= h_ * h_) return best;
  return nearest_grain(t, by_slot_[static_cast<size_t>(s)], p);
}

double slot_index_reach(const GrainTable& t, const Grid& g) {
  double mmax = 0;
  for (const auto& gr : t.grains) mmax = std::max(mmax, gr.mass);
  const double r = g.dim == 2 ? std::sqrt(mmax / M_PI) : std::cbrt(3.0 * mmax / (4.0 * M_PI));
  return std::max(1.5 * r + 2 * g.dx, 4 * g.dx);
}

namespace {

// Local sums (mass, mass·x) per grain over the owned cells: 4 doubles per grain.
PetscErrorCode local_moments(const Grid& g, Vec state, const GrainTable& t,
                             std::vector<double>* sums) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  const PetscScalar* a = nullptr;
  PetscCall(VecGetArrayRead(state, &a));
  SlotIndex index;
  index.build(t, g.K, g, slot_index_reach(t, g));
  const double dv = g.cell_volume();
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const PetscScalar* cell = a + b.oindex(i, j, k) * g.dof();
        const Vec3 p = {g.x(0, i), g.x(1, j), g.dim == 3 ? g.x(2, k) : 0.0};
        for (int s = 0; s < g.K; ++s) {
          if (cell[g.slot(s)] <= 0.0) continue;
          PetscInt id = index.nearest(t, s, p);
          if (id < 0) continue;
          double* m = sums->data() + 4 * id;
          m[0] += cell[g.slot(s)] * dv;
          for (int d = 0; d < 3; ++d) m[1 + d] += cell[g.slot(s)] * dv * p[d];
        }
      }
  PetscCall(VecRestoreArrayRead(state, &a));
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode grain_table_update(const Grid& g, Vec state, GrainTable* t) {
  PetscFunctionBeginUser;
  std::vector<double> sums(4 * t->grains.size(), 0.0);
  PetscCall(local_moments(g, state, *t, &sums));
  MPI_Comm comm;
  PetscCall(PetscObjectGetComm(reinterpret_cast<PetscObject>(g.da), &comm));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, sums.data(), static_cast<int>(sums.size()),
                             MPI_DOUBLE, MPI_SUM, comm));
  for (auto& gr : t->grains) {
    const double* m = sums.data() + 4 * gr.id;
    gr.mass = m[0];
    // A vanished grain keeps its last barycentre so that ids stay stable.
    if (m[0] > 0.0)
      for (int d = 0; d < 3; ++d) gr.x[d] = m[1 + d] / m[0];
  }
  PetscFunctionReturn(0);
}

void grain_table_set_velocities(GrainTable* t, const std::vector<Vec3>& u, double dt) {
  for (size_t i = 0; i < t->grains.size(); ++i)
    for (int d = 0; d < 3; ++d) t->grains[i].v[d] = u[i][d] / dt;
}

}  // namespace pfs
