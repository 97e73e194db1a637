#include "pfsinter/run.hpp"

#include <petscts.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>

#include "pfsinter/checkpoint.hpp"
#include "pfsinter/params.hpp"
#include "pfsinter/scene.hpp"
#include "pfsinter/stepper.hpp"

namespace pfs {

namespace {

const char* kHelp = "pfsinter: phase-field simulation of solid-state sintering.\n";

bool wants_help(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (!std::strcmp(argv[i], "-help") || !std::strcmp(argv[i], "--help") ||
        !std::strcmp(argv[i], "-h"))
      return true;
  return false;
}

// Everything after PetscInitialize; InputError escapes for a one-line report.
PetscErrorCode simulate(int* exit_code) {
  PetscFunctionBeginUser;
  MPI_Comm comm = PETSC_COMM_WORLD;
  const Options opts(pfsinter_option_table());
  const Params p = read_params(opts);
  const Scene scene = build_scene(p);

  // Limited advection reads two cells upstream: a wider ghost layer only when grains move.
  GrainMotion motion(comm, p.motion);
  Grid grid;
  PetscCall(grid_create(comm, scene.dim, scene.n, scene.K, p.model.dx, motion.moves() ? 2 : 1, &grid));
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
  out.open(comm, p.run.output, grid);
  st.output = &out;
  if (!p.run.restart.empty()) {
    PetscInt step;
    double t;
    PetscCall(checkpoint_read(p.run.restart, &st, U, &step, &t));
    PetscCall(TSSetTime(st.ts, t));
    PetscCall(TSSetStepNumber(st.ts, step));
    st.restarted = true;
    PetscCall(PetscPrintf(comm, "pfsinter: restarted from %s at step %lld, t = %.6g\n",
                          p.run.restart.c_str(), static_cast<long long>(step), t));
  }
  PetscCall(PetscPrintf(comm,
                        "pfsinter: scene %s, %dD grid %lld x %lld x %lld, %d slots, %zu grains, "
                        "end time %g\n",
                        scene.kind.c_str(), scene.dim, static_cast<long long>(scene.n[0]),
                        static_cast<long long>(scene.n[1]), static_cast<long long>(scene.n[2]),
                        scene.K, scene.grains.size(), st.t_end));
  const auto t0 = std::chrono::steady_clock::now();
  PetscCall(stepper_solve(&st, U));
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  PetscInt steps;
  PetscReal t;
  PetscCall(TSGetStepNumber(st.ts, &steps));
  PetscCall(TSGetTime(st.ts, &t));
  if (!st.failure.empty()) {
    PetscCall(PetscPrintf(comm, "pfsinter: error: %s\n", st.failure.c_str()));
    *exit_code = 2;
  } else {
    PetscCall(PetscPrintf(comm,
                          "pfsinter: done: %lld steps to t = %.6g in %.2f s; max |mass drift| "
                          "%.3e; max simplex violation projected %.3e\n",
                          static_cast<long long>(steps), t, wall, st.max_mass_drift,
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
  try {
    check_options_files(argc, argv);
  } catch (const InputError& e) {
    std::fprintf(stderr, "pfsinter: error: %s\n", e.what());
    return 1;
  }
  if (PetscInitialize(&argc, &argv, nullptr, kHelp)) return 2;
  int code = 0;
  int rank = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  if (wants_help(argc, argv)) {
    if (rank == 0) std::cout << Options(pfsinter_option_table()).help_text("pfsinter");
    PetscOptionsClear(nullptr);
    PetscFinalize();
    return 0;
  }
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
