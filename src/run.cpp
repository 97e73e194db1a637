#include "pfsinter/run.hpp"

#include <petscts.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>

#include "pfsinter/checkpoint.hpp"
#include "pfsinter/grid_fit.hpp"
#include "pfsinter/params.hpp"
#include "pfsinter/scene.hpp"
#include "pfsinter/stepper.hpp"
#include "pfsinter/third_phase.hpp"

namespace pfs {

namespace {

// A third grain stays off a free surface only above a bound on γ_t that grows with the
// surface's μ (third_phase.hpp): said at start-up when the run is below it for the Gibbs–Thomson
// μ of its smallest grain and -ghost_support is off, because ghosts of other grains then grow on
// its free surfaces (with it on they cannot start far from their grains).
PetscErrorCode note_third_phase_bound(MPI_Comm comm, const Scene& scene, const ModelParams& m) {
  PetscFunctionBeginUser;
  if (scene.grains.size() < 2 || m.ghost_support > 0) PetscFunctionReturn(0);
  double r_min = 1e300;
  for (const GrainSpec& g : scene.grains) r_min = std::min(r_min, g.radius);
  const double mu = m.gamma_s * (scene.dim - 1) / r_min, bound = model::third_phase_gamma_min(m, mu);
  if (m.gamma_triple < bound) {
    char line[400];
    std::snprintf(line, sizeof line,
                  "pfsinter: note: -gamma_triple %g is below %.3g, the least that keeps a third grain "
                  "off a flat free surface at mu = %.3g (the smallest grain's Gibbs-Thomson mu): "
                  "grains will share surface cells (docs/validation.md, third-phase stability)\n",
                  m.gamma_triple, bound, mu);
    PetscCall(PetscPrintf(comm, "%s", line));
  }
  PetscFunctionReturn(0);
}

bool wants_help(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (!std::strcmp(argv[i], "-help") || !std::strcmp(argv[i], "--help") ||
        !std::strcmp(argv[i], "-h"))
      return true;
  return false;
}

// What the run holds per cell, for the memory estimate: read before the TS exists.
RunShape run_shape(const Scene& scene, const Params& p, int nmax) {
  RunShape r;
  r.cells = static_cast<double>(scene.n[0]) * scene.n[1] * (scene.dim == 3 ? scene.n[2] : 1);
  r.dof = state_dof(nmax);
  r.nmax = nmax;
  char type[64] = "euler";
  PetscOptionsGetString(nullptr, nullptr, "-ts_type", type, sizeof type, nullptr);
  r.ts_type = type;
  const MotionModel m = p.motion.model;
  r.motion = m == MotionModel::MDi ? "mdi" : m == MotionModel::AdvMu ? "advmu"
             : m == MotionModel::Imposed ? "imposed" : "do";
  r.output = !p.run.output.empty();
  r.substeps = p.run.diffusion_substeps > 1;
  return r;
}

// Everything after PetscInitialize; InputError escapes for a one-line report.
PetscErrorCode simulate(int* exit_code) {
  PetscFunctionBeginUser;
  MPI_Comm comm = PETSC_COMM_WORLD;
  const Options opts(pfsinter_option_table());
  const Params p = read_params(opts);
  const Scene scene = build_scene(p);
  // N_max from the initial state's grain lists (or -phases_max), before anything is allocated.
  const PhasesMax phases = scene_phases_max(comm, scene, p);
  const long long n[3] = {scene.n[0], scene.n[1], scene.n[2]};
  check_index_range(n, scene.dim, state_dof(phases.nmax));
  check_memory(comm, run_shape(scene, p, phases.nmax));

  // Limited advection reads two cells upstream: a wider ghost layer only when grains move.
  GrainMotion motion(comm, p.motion);
  Grid grid;
  PetscCall(grid_create(comm, scene.dim, scene.n, phases.nmax,
                        static_cast<PetscInt>(scene.grains.size()), p.model.dx,
                        motion.moves() ? 2 : 1, &grid));
  Stepper st;
  st.grid = &grid;
  st.scene = &scene;
  st.model = p.model;
  st.run = p.run;
  st.t_end = scene.t_end;
  PetscCall(stepper_setup(&st));
  st.settings = opts.values();
  PetscCall(stepper_scheme_settings(&st));
  Vec U;
  PetscCall(DMCreateGlobalVector(grid.da, &U));
  PetscCall(scene_initialise(scene, grid, p.model, U));
  PetscCall(motion.init(grid, scene, U));
  st.motion = &motion;
  // Every option has now been queried: a leftover is a misspelling.
  check_unused_options();

  Output out;
  out.open(comm, p.run.output,
           !p.run.restart.empty() ? OutputMode::Continue
           : p.run.output_clear   ? OutputMode::Clear
                                  : OutputMode::New);
  st.output = &out;
  if (!p.run.restart.empty()) {
    PetscInt step;
    double t;
    PetscCall(checkpoint_read(p.run.restart, &st, U, &step, &t));
    PetscCall(TSSetTime(st.ts, t));
    PetscCall(TSSetStepNumber(st.ts, step));
    st.restarted = true;
    st.at_start = {st.rhs_calls, st.time_lsqr, st.time_linear, st.lsqr_iterations};
    PetscCall(PetscPrintf(comm, "pfsinter: restarted from %s at step %lld, t = %.6g\n",
                          p.run.restart.c_str(), static_cast<long long>(step), t));
  }
  std::string grid_size = std::to_string(scene.n[0]) + " x " + std::to_string(scene.n[1]);
  if (scene.dim == 3) grid_size += " x " + std::to_string(scene.n[2]);
  PetscCall(PetscPrintf(comm, "pfsinter: scene %s, %dD grid %s, %s, %s, end time %s\n",
                        scene.kind.c_str(), scene.dim, grid_size.c_str(),
                        describe_phases_max(phases).c_str(),
                        count_of(static_cast<long long>(scene.grains.size()), "grain").c_str(),
                        format_number(st.t_end).c_str()));
  PetscCall(note_third_phase_bound(comm, scene, p.model));
  const auto t0 = std::chrono::steady_clock::now();
  PetscCall(stepper_solve(&st, U));
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  PetscInt steps;
  PetscReal t;
  PetscCall(TSGetStepNumber(st.ts, &steps));
  PetscCall(TSGetTime(st.ts, &t));
  if (!st.failure.empty()) {
    PetscCall(PetscFPrintf(comm, PETSC_STDERR, "pfsinter: error: %s\n", st.failure.c_str()));
    *exit_code = 2;
  } else {
    PetscCall(PetscPrintf(comm,
                          "pfsinter: done: %s to t = %.6g in %.2f s; max |mass drift| "
                          "%.3e; max simplex violation projected %.3e\n",
                          count_of(steps, "step").c_str(), t, wall, st.max_mass_drift,
                          st.max_violation));
    PetscCall(stepper_summary(st, wall));
    if (out.enabled())
      PetscCall(PetscPrintf(comm, "pfsinter: output in %s (fields.xmf, timeseries.csv)\n",
                            out.dir().c_str()));
  }
  PetscCall(VecDestroy(&U));
  PetscCall(stepper_destroy(&st));
  PetscCall(grid_destroy(&grid));
  PetscFunctionReturn(0);
}

}  // namespace

int run_pfsinter(int argc, char** argv) {
  // -help before PETSc, which would print its generic help first; once with mpirun -n P.
  if (wants_help(argc, argv)) {
    MPI_Init(&argc, &argv);
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (rank == 0) std::cout << pfsinter_help_text() << std::flush;
    MPI_Finalize();
    return 0;
  }
  try {
    check_options_files(argc, argv);
  } catch (const InputError& e) {
    std::fprintf(stderr, "pfsinter: error: %s\n", e.what());
    return 1;
  }
  if (PetscInitialize(&argc, &argv, nullptr, nullptr)) return 2;
  int code = 0;
  int rank = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  try {
    if (simulate(&code)) code = 2;
  } catch (const InputError& e) {
    if (rank == 0) std::fprintf(stderr, "pfsinter: error: %s\n", e.what());
    code = 1;
  }
  PetscFinalize();  // -log_view and friends report here
  return code;
}

}  // namespace pfs
