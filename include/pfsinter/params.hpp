// Validated run parameters: the model's (MODEL.md §2) and the run's. Built once from the
// options table; everything downstream reads these structs, never the options database.
#pragma once
#include <string>
#include <vector>

#include "pfsinter/options.hpp"
#include "pfsinter/velocity_params.hpp"

namespace pfs {

// Nondimensional model parameters (paper's Table "params", MODEL.md §2).
struct ModelParams {
  double dx = 0.1;            // grid spacing
  double eps = 0.4;           // interface parameter ε (= eps_cells · dx)
  double gamma_s = 2.0;       // surface energy γ_αV
  double gamma_gb = 1.0;      // grain-boundary energy γ_αβ
  double gamma_triple = 10.0; // third-order obstacle γ_αβδ (suppresses ghost phases)
  bool solid_surface = false;     // one gradient term γ_s|q_SV|² for the solid's surface (§2.1)
  bool chem_by_presence = false;  // the solid's chemical rate goes to the grains by φ (§3.2)
  double ghost_support = 1e-3;    // a grain below this in a cell's stencil may not grow (§3.2)
  bool sweep_lanes = true;        // numerics: the sweep's interface cells 8 at a time (interface_lanes.hpp)
  bool sweep_strips = true;       // numerics: runs of 8 along x batched from one gather (sweep.cpp)
  double chi = 0.126;         // ∂c/∂μ of the parabolic grand potentials
  double tau_s = 0.08;        // surface kinetic coefficient τ_αV
  double tau_gb = 8.0;        // grain-boundary kinetic coefficient τ_αβ
  double D_vol = 1e-3, D_s = 169.0, D_gb = 55.0;  // diffusivities
  double c_solid_eq = 1.0;    // c_S^eq (c_V^eq = 0)
  double l0() const;          // GB width π²ε/8 used for A = V/l0
};

struct RunParams {
  std::string scene = "two_particle";
  std::string packing;        // .cloud file for -scene packing
  double packing_neck = -1;   // [voxels] added to packing radii; -1 = π²ε/24
  int dim = 2;
  double radius = 10;         // particle radius [voxels]
  int n_particles = 4;        // chain length
  int grid_n = 2;             // grid scene: grid_n^dim grains
  int phases_max = 0;         // N_max, (value, id) pairs per cell (0: from the scene)
  double distance = 0;        // centre distance [voxels], 0 = 2R − π²ε/12
  double padding = 0;         // vapour around the grains [voxels], 0 = automatic
  int nx = 0, ny = 0, nz = 0; // grid size, 0 = from the scene
  std::string mu_init = "gibbs_thomson";
  double mu_init_scale = 1.0;  // multiplies the Gibbs–Thomson start (relaxation tests)
  std::string output;         // directory ("" = no output)
  bool output_clear = false;  // remove an earlier run's files from it first
  int output_interval = 100;  // steps between outputs
  int series_interval = 0;    // steps between time-series rows (0: with the outputs)
  double series_dt = 0;       // time between time-series rows, landed on exactly (0: by steps)
  double coord_margin = 4;    // coordination: box shrink per side [radii]
  int monitor_interval = 100; // steps between log lines
  int checkpoint_interval = 0; // steps between checkpoints (0: none)
  std::string restart;        // checkpoint (or output) directory to continue from
  double dt_factor = 1.0;     // fraction of the computed stable step
  int diffusion_substeps = 1; // euler: diffusion limits a step may span, sub-cycled (1: off)
  double ts_max_dt = 1e300;   // user cap on the step
  double imex_diffusion_factor = 0;  // IMEX: cap at this multiple of the diffusion limit (0: none)
  int max_rejections = 10;    // consecutive rejected attempts of a step before the run stops
  double reject_violation = 0.1;  // a step whose phases leave the simplex by more is rejected
  int test_nan_step = -1;     // test only: a NaN in one cell of the RHS at this step (-1: never)
  bool test_nan_repeat = false;   // test only: at every attempt of that step and after
  double test_noise = 0;      // test only: amplitude of a xi-like noise on the phases' rates
  double t_end = 0.02;        // default -ts_max_time
  double block_length = 0;    // block_chain: grain length [voxels], 0 = 2R
  double pore_radius = 0;     // block_chain: pore radius [voxels], 0 = R/4
};

struct Params {
  ModelParams model;
  RunParams run;
  MotionParams motion;
};

std::vector<OptionSpec> pfsinter_option_table();
// PETSc's option prefixes pfsinter passes on, and when each applies (-contact_*: MDi).
std::vector<PrefixRule> pfsinter_petsc_prefixes();
// What decides whether an option has an effect: -scene, -model, -test_velocity. The scheme
// (-ts_type) is not in it: scheme options may be shared by one options file (pfsinter -help).
RunContext run_context(const Options& o);
// The whole -help: the grouped table, the PETSc prefixes, the rules.
std::string pfsinter_help_text();

// Reads and validates every option of the table (InputError on bad input), then checks that
// every option the user gave has an effect in this run (check_applicable).
Params read_params(const Options& opts);

}  // namespace pfs
