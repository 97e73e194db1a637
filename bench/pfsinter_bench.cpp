// pfsinter-bench: measurements for docs/performance.md (issue 6). Every ratio it prints is
// between numbers measured in the same run (and on the same ranks).
//
//   pfsinter-bench scenes FILE...        N_max, grid and memory estimate of packings at -radius 8
//   pfsinter-bench stream                STREAM triad bandwidth (all ranks at once, summed)
//   pfsinter-bench rhs PACKINGS_DIR      RHS throughput: 2D two particles, 3D packing at its
//                                        N_max and at N_max 8/12, and N_max 12 vs 2 with two
//                                        grains; ratio to STREAM
//   pfsinter-bench rhs1 FILE [MIN_S]      RHS time of one packing at its own N_max (profiling)
//   pfsinter-bench fused FILE [REPS]      the fused Euler step alone (ghost exchange + sweep),
//                                        best of REPS, against STREAM
//   pfsinter-bench roofline [MIN_S]       the same lattice of spheres in cache and in memory:
//                                        time per cell of each (what bounds the RHS)
//   pfsinter-bench contacts FILE         contact update (integrals + LSQR) and linear fit
//                                        against one RHS evaluation, 212-grain packing
#include <petscdmda.h>
#include <petsctime.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "pfsinter/diffusion_substeps.hpp"
#include "pfsinter/contact_solver.hpp"
#include "pfsinter/contacts.hpp"
#include "pfsinter/gb_integrals.hpp"
#include "pfsinter/grain_table.hpp"
#include "pfsinter/grid_fit.hpp"
#include "pfsinter/phases.hpp"
#include "pfsinter/rhs.hpp"
#include "pfsinter/scene.hpp"
#include "pfsinter/scene_packing.hpp"
#include "pfsinter/sweep.hpp"

namespace pfs {
namespace {

MPI_Comm comm = MPI_COMM_WORLD;
int nranks = 1, myrank = 0;

double now() {
  MPI_Barrier(comm);
  return MPI_Wtime();
}

// STREAM triad a = b + s c on 3 arrays of n doubles per rank, all ranks at once; best of
// `reps`; 24 bytes per element (STREAM's count). Returns the summed bandwidth [B/s].
double stream_triad(size_t n, int reps) {
  std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
  double best = 1e300;
  for (int r = 0; r < reps; ++r) {
    const double t0 = now();
    const double s = 3.0 + r;
    double* pa = a.data();
    const double *pb = b.data(), *pc = c.data();
    for (size_t i = 0; i < n; ++i) pa[i] = pb[i] + s * pc[i];
    const double t = now() - t0;
    best = std::min(best, t);
  }
  volatile double sink = a[n / 2];
  (void)sink;
  return 24.0 * static_cast<double>(n) * nranks / best;
}

Params packing_params(const std::string& file, double radius) {
  Params p;
  p.run.scene = "packing";
  p.run.packing = file;
  p.run.dim = 3;
  p.run.radius = radius;
  return p;
}

struct State {
  Grid g;
  Vec U = nullptr, Uloc = nullptr, F = nullptr;
  ~State() {
    VecDestroy(&U);
    VecDestroy(&Uloc);
    VecDestroy(&F);
    grid_destroy(&g);
  }
};

// N_max of the scene as the program chooses it (no -phases_max).
int scene_nmax(const Scene& s, const ModelParams& m) {
  Params p;
  p.model = m;
  return scene_phases_max(comm, s, p).nmax;
}

PetscErrorCode make_state(const Scene& s, const ModelParams& m, int nmax, State* st) {
  PetscFunctionBeginUser;
  PetscCall(grid_create(comm, s.dim, s.n, nmax, static_cast<PetscInt>(s.grains.size()), m.dx, 1, &st->g));
  PetscCall(DMCreateGlobalVector(st->g.da, &st->U));
  PetscCall(DMCreateLocalVector(st->g.da, &st->Uloc));
  PetscCall(VecDuplicate(st->U, &st->F));
  PetscCall(scene_initialise(s, st->g, m, st->U));
  PetscCall(DMGlobalToLocal(st->g.da, st->U, INSERT_VALUES, st->Uloc));
  PetscFunctionReturn(0);
}

// Mean number of locally active phases per cell (the grains stored at the cell or a face
// neighbour, and the vapour where any of them holds it) and the share of cells with ≥ 2.
void active_stats(const State& st, double* mean_active, double* interface_share) {
  Box b;
  grid_box(st.g, &b);
  const PetscScalar* u;
  VecGetArrayRead(st.Uloc, &u);
  const Stencil sten(st.g, b);
  const int dof = st.g.dof();
  double loc[3] = {0, 0, 0}, glob[3];
  for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
    for (PetscInt j = b.xs[1]; j < b.xs[1] + b.xm[1]; ++j)
      for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i) {
        const PetscInt c = b.gindex(i, j, k);
        const FaceNeighbours f = sten.faces(i, j, k);
        int list[7 * kMaxPhases], n = 0, ids[kMaxPhases];
        bool vapour = false;
        for (int q = -1; q < f.count; ++q) {
          const PetscScalar* uc = u + (q < 0 ? c : f.idx[q]) * dof;
          vapour = vapour || vapour_fraction(uc, st.g.nmax) > 0;
          const int m = read_ids(st.g, uc, ids);
          for (int e = 0; e < m; ++e) {
            bool seen = false;
            for (int r = 0; r < n && !seen; ++r) seen = list[r] == ids[e];
            if (!seen) list[n++] = ids[e];
          }
        }
        const int na = n + (vapour ? 1 : 0);
        loc[0] += na;
        loc[1] += na >= 2;
        loc[2] += 1;
      }
  VecRestoreArrayRead(st.Uloc, &u);
  MPI_Allreduce(loc, glob, 3, MPI_DOUBLE, MPI_SUM, comm);
  *mean_active = glob[0] / glob[2];
  *interface_share = glob[1] / glob[2];
}

// Seconds per rhs_evaluate (ghost update excluded), repeated to at least `min_s`.
double time_rhs(State* st, const ModelParams& m, double min_s) {
  RhsWork w;
  rhs_evaluate(st->g, m, st->Uloc, st->F, &w);  // warm-up: sizes the cache
  int reps = 0;
  const double t0 = now();
  double t = 0;
  do {
    rhs_evaluate(st->g, m, st->Uloc, st->F, &w);
    ++reps;
    t = now() - t0;
  } while (t < min_s || reps < 2);
  return t / reps;
}

double cells_of(const Scene& s) { return static_cast<double>(s.n[0]) * s.n[1] * s.n[2]; }

// nmax 0: the scene's own N_max.
void report_rhs(const char* name, const Scene& s, const ModelParams& m, double stream_bw, double min_s,
                double* per_cell_out = nullptr, int nmax = 0) {
  State st;
  if (nmax <= 0) nmax = scene_nmax(s, m);
  if (make_state(s, m, nmax, &st)) return;
  double na, iface;
  active_stats(st, &na, &iface);
  const double t = time_rhs(&st, m, min_s), cells = cells_of(s), dof = st.g.dof();
  const double ups = cells / t, bw = ups * 2 * 8 * dof;
  PetscPrintf(comm,
              "rhs %-28s ranks=%d N_max=%2d dof=%2d cells=%.3g active/cell=%.2f interface=%.1f%% "
              "s/eval=%.4g cell_updates/s=%.3g ns/cell/rank=%.1f eff_GB/s=%.3f eff/stream=%.3f\n",
              name, nranks, nmax, st.g.dof(), cells, na, 100 * iface, t, ups, 1e9 * t * nranks / cells,
              bw / 1e9, stream_bw > 1 ? bw / stream_bw : 0.0);
  if (per_cell_out) *per_cell_out = t / cells;
}

int cmd_scenes(int argc, char** argv) {
  PetscPrintf(comm, "| grains | grains near a cell | N_max | dof | grid | cells | B/cell (euler) | est. MiB (euler) |\n");
  for (int i = 0; i < argc; ++i) {
    Scene s;
    const Params p = packing_params(argv[i], 8);
    build_packing_scene(p, &s);
    const PhasesMax pm = scene_phases_max(comm, s, p);
    RunShape r;
    r.cells = cells_of(s);
    r.dof = state_dof(pm.nmax);
    r.nmax = pm.nmax;
    PetscPrintf(comm, "| %zu | %d | %d | %d | %lld x %lld x %lld | %.3g | %.0f | %.0f |\n", s.grains.size(),
                pm.near_max, pm.nmax, r.dof, (long long)s.n[0], (long long)s.n[1], (long long)s.n[2],
                r.cells, estimate_bytes_per_cell(r), estimate_run_bytes(r, nranks) / 1048576.0);
  }
  return 0;
}

int cmd_rhs(const std::string& dir, double min_s) {
  const double bw = stream_triad(static_cast<size_t>(4e7) / nranks, 8);
  PetscPrintf(comm, "stream triad ranks=%d GB/s=%.3f\n", nranks, bw / 1e9);
  // 2D, two particles of radius 200 voxels in a 1200 x 900 domain.
  {
    Params p;
    p.run.scene = "two_particle";
    p.run.dim = 2;
    p.run.radius = 200;
    p.run.nx = 1200;
    p.run.ny = 900;
    const Scene s = build_scene(p);
    report_rhs("2D two_particle R=200", s, p.model, bw, min_s);
  }
  // 3D: the 212-grain packing at radius 8 at its own N_max, then with more (empty) entries.
  const std::string f212 = dir + "/212particles.cloud";
  const Params p = packing_params(f212, 8);
  Scene base;
  build_packing_scene(p, &base);
  report_rhs("3D packing212", base, p.model, bw, min_s);
  for (const int nmax : {8, 12}) report_rhs("3D packing212 wider", base, p.model, bw, min_s, nullptr, nmax);
  // Two grains, N_max = 2 against N_max = 12: the same two spheres, entries 2..11 empty.
  {
    Params q;
    q.run.scene = "two_particle";
    q.run.dim = 3;
    q.run.radius = 24;
    const Scene s2 = build_scene(q);
    double c2 = 0, c12 = 0;
    report_rhs("3D two spheres R=24 (2 grains)", s2, q.model, bw, min_s, &c2, 2);
    report_rhs("3D two spheres R=24 (2 grains)", s2, q.model, bw, min_s, &c12, 12);
    PetscPrintf(comm, "two grains: cost per cell N_max=12 / N_max=2 = %.2f (dof ratio %.2f)\n", c12 / c2,
                static_cast<double>(state_dof(12)) / state_dof(2));
  }
  return 0;
}

// What bounds the RHS: the same periodic structure (a lattice of spheres R = 10, touching as the
// two-particle scene's; its own N_max) on a domain small enough for its working set to stay in
// cache and on one 4³ = 64 times larger, which streams from memory. The two have the same
// share of interface cells; equal time per cell means memory bandwidth is not what limits it.
Scene lattice_scene(int per_axis, const ModelParams& m) {
  Scene s;
  s.kind = "lattice";
  s.dim = 3;
  const double R = 10 * m.dx, d = 2 * R - M_PI * M_PI * m.eps / 12;  // the two-particle overlap
  const PetscInt n = static_cast<PetscInt>(std::lround(per_axis * d / m.dx));
  for (int q = 0; q < 3; ++q) s.n[q] = n;
  for (int k = 0; k < per_axis; ++k)
    for (int j = 0; j < per_axis; ++j)
      for (int i = 0; i < per_axis; ++i) {
        GrainSpec g;
        g.centre[0] = (i + 0.5) * d, g.centre[1] = (j + 0.5) * d, g.centre[2] = (k + 0.5) * d;
        g.radius = R;
        s.grains.push_back(g);
      }
  return s;
}

int cmd_roofline(double min_s) {
  const double bw = stream_triad(static_cast<size_t>(4e7) / nranks, 8);
  PetscPrintf(comm, "stream triad ranks=%d GB/s=%.3f\n", nranks, bw / 1e9);
  ModelParams m;
  double small = 0, large = 0;
  report_rhs("lattice 2^3 (in cache)", lattice_scene(2, m), m, bw, min_s, &small);
  report_rhs("lattice 8^3 (in memory)", lattice_scene(8, m), m, bw, min_s, &large);
  PetscPrintf(comm, "roofline: time per cell, memory-resident / cache-resident = %.2f\n", large / small);
  return 0;
}

// A packing at R = 8 voxels and its initial state at the scene's N_max (0 when made).
int packing_state(const std::string& file, Params* p, Scene* s, State* st, int* nmax) {
  *p = packing_params(file, 8);
  build_packing_scene(*p, s);
  *nmax = scene_nmax(*s, p->model);
  return make_state(*s, p->model, *nmax, st) ? 2 : 0;
}

// The fused explicit step alone (DO, no output): ghost exchange and sweep, best of the
// repetitions (the least disturbed by other load), per cell; and STREAM in the same run.
int cmd_fused(const std::string& file, int reps) {
  Params p;
  Scene s;
  State st;
  int nmax;
  if (packing_state(file, &p, &s, &st, &nmax)) return 2;
  const double bw = stream_triad(size_t(1) << 25, 5);
  SweepWork w;
  StepReductions r;
  double best_sweep = 1e300, best_scatter = 1e300;
  for (int i = 0; i < reps; ++i) {
    double t0 = now();
    DMGlobalToLocal(st.g.da, st.U, INSERT_VALUES, st.Uloc);
    const double t1 = now();
    fused_euler_step(st.g, p.model, st.Uloc, st.U, 1e-12, &w, nullptr, SweepExtras{}, &r);
    const double t2 = now();
    best_scatter = std::min(best_scatter, t1 - t0);
    best_sweep = std::min(best_sweep, t2 - t1);
  }
  const double cells = cells_of(s), dof = st.g.dof();
  PetscPrintf(comm,
              "fused ranks=%d N_max=%d cells=%.3g stream_GB/s=%.2f ns/cell/rank: ghost exchange %.2f "
              "sweep %.2f step %.2f (state vector %.0f B/cell: one pass at STREAM %.2f ns)\n",
              nranks, nmax, cells, bw / 1e9, 1e9 * best_scatter * nranks / cells,
              1e9 * best_sweep * nranks / cells, 1e9 * (best_scatter + best_sweep) * nranks / cells,
              8 * dof, 1e9 * 8 * dof / (bw / nranks));
  return 0;
}

// -diffusion_substeps' parts on a packing (DO, best of `reps`): the fused sweep with its
// diffusion, and the split step (the sweep without it, then 4 substeps) two ways, alternated:
// the substeps' start (M, μ of each new cell) written by the sweep as the stepper runs it, or
// derived by a pass over the new state (fill_start); and one substep alone, per cell.
int cmd_substeps(const std::string& file, int reps) {
  Params p;
  Scene s;
  State st;
  int nmax;
  if (packing_state(file, &p, &s, &st, &nmax)) return 2;
  SweepWork w;
  StepReductions r;
  DiffusionSubsteps sub;
  if (sub.setup(st.g)) return 2;
  double best_with = 1e300, best_kept = 1e300, best_pass = 1e300, best_one = 1e300, bad = 0;
  const int n = 4;
  NewStateFields start;
  for (int i = 0; i < reps; ++i) {
    DMGlobalToLocal(st.g.da, st.U, INSERT_VALUES, st.Uloc);
    const double t0 = now();
    fused_euler_step(st.g, p.model, st.Uloc, st.U, 1e-12, &w, nullptr, SweepExtras{}, &r, true);
    const double t1 = now();
    DMGlobalToLocal(st.g.da, st.U, INSERT_VALUES, st.Uloc);
    const double t2 = now();
    sub.open_start(st.g, &start.mob, &start.mu);
    fused_euler_step(st.g, p.model, st.Uloc, st.U, 1e-12, &w, nullptr, SweepExtras{}, &r, false, start);
    sub.close_start();
    sub.apply(st.g, p.model, st.U, 1e-12, n, &bad);
    const double t3 = now();
    DMGlobalToLocal(st.g.da, st.U, INSERT_VALUES, st.Uloc);
    const double t4 = now();
    fused_euler_step(st.g, p.model, st.Uloc, st.U, 1e-12, &w, nullptr, SweepExtras{}, &r, false);
    sub.fill_start(st.g, p.model, st.U);
    sub.apply(st.g, p.model, st.U, 1e-12, n, &bad);
    const double t5 = now();
    sub.apply(st.g, p.model, st.U, 1e-12, 1, &bad);
    const double t6 = now();
    best_with = std::min(best_with, t1 - t0);
    best_kept = std::min(best_kept, t3 - t2);
    best_pass = std::min(best_pass, t5 - t4);
    best_one = std::min(best_one, t6 - t5);
  }
  sub.destroy();
  const double per = 1e9 * nranks / cells_of(s);
  PetscPrintf(comm,
              "substeps ranks=%d N_max=%d ns/cell/rank: fused sweep %.2f; the sweep without its "
              "diffusion and %d substeps: the start written by the sweep %.2f, derived by a pass "
              "%.2f; one substep from its start %.2f\n",
              nranks, nmax, best_with * per, n, best_kept * per, best_pass * per, best_one * per);
  return 0;
}

int cmd_stream() {
  for (const size_t n : {static_cast<size_t>(2e6), static_cast<size_t>(4e7)}) {
    const double bw = stream_triad(n / nranks, 10);
    PetscPrintf(comm, "stream triad ranks=%d doubles/array=%.3g GB/s=%.3f\n", nranks, double(n), bw / 1e9);
  }
  return 0;
}

PetscErrorCode cmd_contacts(const std::string& file, double min_s) {
  PetscFunctionBeginUser;
  const Params p = packing_params(file, 8);
  Scene s;
  build_packing_scene(p, &s);
  // The DEM packing barely touches (lenses 0.01 % of the volume): at t = 0 no cell has
  // φ_aφ_b ≥ g_T, so there are no contacts yet. Give every contact a GB as the two-particle
  // scene does (centre distance ≤ r_a + r_b − π²ε/12): radii + π²ε/24.
  for (auto& g : s.grains) g.radius += M_PI * M_PI * p.model.eps / 24;
  State st;
  PetscCall(make_state(s, p.model, scene_nmax(s, p.model), &st));
  const double t_rhs = time_rhs(&st, p.model, min_s);
  GrainTable t;
  t.dim = 3;
  for (size_t a = 0; a < s.grains.size(); ++a) {
    Grain gr;
    gr.id = static_cast<PetscInt>(a);
    gr.x = {s.grains[a].centre[0], s.grains[a].centre[1], s.grains[a].centre[2]};
    t.grains.push_back(gr);
  }
  // A jump density that varies in space, so that Δu is inconsistent and LSQR iterates as in
  // a run: s(x) = 1e-3 (1 + 0.5 sin(x/L) cos(y/L)).
  DM dm1;
  Vec jump;
  PetscCall(gb_jump_dm(st.g, &dm1));
  PetscCall(DMCreateGlobalVector(dm1, &jump));
  {
    Box b;
    PetscCall(grid_box(st.g, &b));
    PetscScalar* j;
    PetscCall(VecGetArray(jump, &j));
    for (PetscInt k = b.xs[2]; k < b.xs[2] + b.xm[2]; ++k)
      for (PetscInt jj = b.xs[1]; jj < b.xs[1] + b.xm[1]; ++jj)
        for (PetscInt i = b.xs[0]; i < b.xs[0] + b.xm[0]; ++i)
          j[b.oindex(i, jj, k)] = 1e-3 * (1 + 0.5 * std::sin(st.g.x(0, i) / 3.0) * std::cos(st.g.x(1, jj) / 3.0));
    PetscCall(VecRestoreArray(jump, &j));
  }
  const int reps = 3;
  double t_table = 0, t_integrals = 0, t_setup = 0, t_lsqr = 0, t_linear = 0;
  size_t ncontacts = 0;
  PetscInt its = 0;
  for (int r = 0; r < reps; ++r) {
    double t0 = now();
    PetscCall(grain_table_update(st.g, st.U, &t));
    double t1 = now();
    std::vector<Contact> all;
    PetscCall(gb_contacts(st.g, st.U, jump, {p.model.eps, 0.14}, &all));
    double t2 = now();
    label_components(all, &t);
    const Ownership own = ownership_metis(t.size(), all, nranks);
    const ContactSet rows = distribute(comm, 3, all, own);
    ContactSolver solver(comm);
    PetscCall(solver.build(t, rows, own));
    double t3 = now();
    Displacements u;
    PetscCall(solver.solve(t, rows, DisplacementMethod::Lsqr, &u));
    double t4 = now();
    Displacements ul;
    PetscCall(solver.solve(t, rows, DisplacementMethod::Linear, &ul));
    double t5 = now();
    t_table += t1 - t0, t_integrals += t2 - t1, t_setup += t3 - t2, t_lsqr += t4 - t3, t_linear += t5 - t4;
    ncontacts = all.size();
    its = u.lsqr_iterations[0] + u.lsqr_iterations[1] + u.lsqr_iterations[2];
  }
  t_table /= reps, t_integrals /= reps, t_setup /= reps, t_lsqr /= reps, t_linear /= reps;
  const double update = t_table + t_integrals + t_setup + t_lsqr;
  PetscPrintf(comm,
              "contacts ranks=%d grains=%zu N_max=%d cells=%.3g contacts=%zu lsqr_its(3 dims)=%lld\n"
              "  rhs s/eval=%.4g | grain table %.4g s (%.3f of rhs) | gb integrals %.4g s (%.3f) | "
              "components+metis+C %.4g s (%.3f) | lsqr %.4g s (%.4f) | linear fit %.4g s (%.5f)\n"
              "  contact update (table+integrals+setup+lsqr) = %.4g s = %.3f of one rhs; "
              "linear fit instead of lsqr = %.4g s = %.3f of one rhs\n",
              nranks, s.grains.size(), st.g.nmax, cells_of(s), ncontacts, (long long)its, t_rhs, t_table,
              t_table / t_rhs, t_integrals, t_integrals / t_rhs, t_setup, t_setup / t_rhs, t_lsqr,
              t_lsqr / t_rhs, t_linear, t_linear / t_rhs, update, update / t_rhs,
              update - t_lsqr + t_linear, (update - t_lsqr + t_linear) / t_rhs);
  PetscCall(VecDestroy(&jump));
  PetscCall(DMDestroy(&dm1));
  PetscFunctionReturn(0);
}

}  // namespace
}  // namespace pfs

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: pfsinter-bench scenes FILE... | stream | rhs DIR [MIN_S] | contacts FILE | "
                         "fused FILE [REPS] | substeps FILE [REPS]\n");
    return 1;
  }
  const std::string cmd = argv[1];
  int pargc = 1;  // PETSc sees no arguments: the benchmark has none of its options
  if (PetscInitialize(&pargc, &argv, nullptr, nullptr)) return 2;
  MPI_Comm_size(pfs::comm, &pfs::nranks);
  MPI_Comm_rank(pfs::comm, &pfs::myrank);
  int rc = 0;
  try {
    if (cmd == "scenes") rc = pfs::cmd_scenes(argc - 2, argv + 2);
    else if (cmd == "stream") rc = pfs::cmd_stream();
    else if (cmd == "rhs" && argc >= 3) rc = pfs::cmd_rhs(argv[2], argc >= 4 ? std::atof(argv[3]) : 1.0);
    else if (cmd == "rhs1" && argc >= 3) {  // one packing at its own N_max (for profiling)
      const pfs::Params p = pfs::packing_params(argv[2], 8);
      pfs::Scene s;
      pfs::build_packing_scene(p, &s);
      pfs::report_rhs("3D packing", s, p.model, 1.0, argc >= 4 ? std::atof(argv[3]) : 1.0);
    } else if (cmd == "fused" && argc >= 3) rc = pfs::cmd_fused(argv[2], argc >= 4 ? std::atoi(argv[3]) : 10);
    else if (cmd == "substeps" && argc >= 3) rc = pfs::cmd_substeps(argv[2], argc >= 4 ? std::atoi(argv[3]) : 5);
    else if (cmd == "roofline") rc = pfs::cmd_roofline(argc >= 3 ? std::atof(argv[2]) : 1.0);
    else if (cmd == "contacts" && argc >= 3) rc = pfs::cmd_contacts(argv[2], 1.0) ? 2 : 0;
    else {
      std::fprintf(stderr, "pfsinter-bench: unknown command %s\n", cmd.c_str());
      rc = 1;
    }
  } catch (const pfs::InputError& e) {
    std::fprintf(stderr, "pfsinter-bench: error: %s\n", e.what());
    rc = 1;
  }
  PetscFinalize();
  return rc;
}
