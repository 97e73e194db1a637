#include "pfsinter/params.hpp"

#include "pfsinter/grid.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace pfs {

double ModelParams::l0() const { return M_PI * M_PI * eps / 8.0; }

std::vector<OptionSpec> pfsinter_option_table() {
  using T = OptType;
  const double inf = 1e300;
  // Scenes whose start μ follows -mu_init (the flat ones start at μ = 0).
  const std::string curved = "scene=two_particle|chain|grid|single|packing";
  const std::string moving = "model=advmu|mdi or test_velocity=*";
  std::vector<OptionSpec> t;
  auto add = [&t](const std::string& group, std::vector<OptionSpec> specs) {
    for (auto& s : in_group(group, std::move(specs))) t.push_back(std::move(s));
  };
  add("Scene", {
      {"scene", T::Choice, "two_particle", 0, 0, "",
       "initial geometry: two sintering particles, a chain of discs, a chain of blocks with "
       "pores on the GBs, a grid of discs, one isolated particle, a circular grain inside "
       "another (no vapour), a planar interface, or a sphere packing",
       {"two_particle", "chain", "block_chain", "grid", "single", "embedded", "planar", "packing"}},
      {"packing", T::String, "", 0, 0, "",
       "sphere packing file (.cloud: x,y,z,r per line)", {}, "scene=packing"},
      {"packing_neck", T::Real, "-1", -1, 1e6, "voxels",
       "added to every scaled packing radius so touching spheres start with a GB (like the "
       "two-particle scene's 2R - pi^2 eps/12); -1 = pi^2 eps/24", {}, "scene=packing"},
      {"dim", T::Int, "2", 2, 3, "", "spatial dimension of the grid (-scene packing: 3)"},
      {"radius", T::Real, "10", 2, 512, "voxels",
       "particle radius (-scene packing: the mean radius the packing is scaled to)"},
      {"n_particles", T::Int, "4", 1, 4096, "", "number of grains in the chain",
       {}, "scene=chain|block_chain"},
      {"grid_n", T::Int, "2", 1, 64, "", "grains per direction in the grid scene", {}, "scene=grid"},
      {"phases_max", T::Int, "0", 0, kMaxPhases, "",
       "N_max, the (value, grain id) pairs stored per cell; 0 = from the scene (the most grains "
       "of the initial state at a cell and its face neighbours)"},
      {"distance", T::Real, "0", 0, inf, "voxels",
       "centre distance of neighbouring particles; 0 = 2R - pi^2 eps/12 (a GB from t = 0)",
       {}, "scene=two_particle|chain|grid"},
      {"block_length", T::Real, "0", 0, 1e6, "voxels", "grain length along the chain; 0 = 2R",
       {}, "scene=block_chain"},
      {"pore_radius", T::Real, "0", 0, 1e6, "voxels", "pore radius on each GB; 0 = R/4 (a ligament of 3R/4 on each side)", {},
       "scene=block_chain"},
      {"padding", T::Real, "0", 0, inf, "voxels",
       "vapour between grains and domain boundary; 0 = interface width + 4 voxels (-scene "
       "packing: 15 voxels, the least allowed)"},
      {"nx", T::Int, "0", 0, 1 << 20, "cells", "grid cells in x; 0 = fitted to the scene"},
      {"ny", T::Int, "0", 0, 1 << 20, "cells", "grid cells in y; 0 = fitted to the scene"},
      {"nz", T::Int, "0", 0, 1 << 20, "cells", "grid cells in z (3D); 0 = fitted to the scene"},
      {"mu_init", T::Choice, "gibbs_thomson", 0, 0, "",
       "initial chemical potential: gamma_s (d-1)/R (packing: 2 gamma_s <1/r> over the grains "
       "as built), or zero", {"gibbs_thomson", "zero"}, curved},
      {"mu_init_scale", T::Real, "1", 0, 100, "",
       "factor on the Gibbs-Thomson start (to test relaxation from off-equilibrium)", {}, curved},
  });
  add("Model and grain motion", {
      {"dx", T::Real, "0.1", 1e-6, 1e6, "l0", "grid spacing"},
      {"eps_cells", T::Real, "4", 1, 64, "cells", "interface parameter eps in grid cells"},
      {"gamma_s", T::Real, "2", 1e-12, 1e6, "E_s0", "surface energy"},
      {"gamma_gb", T::Real, "1", 0, 1e6, "E_s0", "grain-boundary energy"},
      {"gamma_triple", T::Real, "10", 0, 1e9, "E_s0", "third-order obstacle coefficient"},
      {"surface_gradient", T::Choice, "pairwise", 0, 0, "",
       "gradient energy of the free surface: a term per grain-vapour pair (the paper), or one "
       "for the solid as a whole (splitting a surface between grains then lowers no energy)",
       {"pairwise", "solid"}},
      {"ghost_support", T::Real, "1e-3", 0, 0.02, "",
       "a grain below this in a cell and all its face neighbours may not grow there, by the "
       "phase-field rate or by advective inflow (a ghost cannot start); 0: off, the paper"},
      {"chem_share", T::Choice, "equal", 0, 0, "",
       "the solid's chemical rate at a cell: shared equally by the active grains through lambda "
       "(the paper), or by their phase fraction there (a grain absent or faint gets none of it)",
       {"equal", "presence"}},
      {"chi", T::Real, "0.126", 1e-12, 1e6, "", "dc/dmu of the parabolic grand potentials"},
      {"tau_s", T::Real, "0.08", 1e-12, 1e12, "", "surface kinetic coefficient"},
      {"tau_gb", T::Real, "8", 1e-12, 1e12, "", "grain-boundary kinetic coefficient"},
      {"D_vol", T::Real, "1e-3", 0, 1e12, "D0", "volume diffusivity"},
      {"D_s", T::Real, "169", 0, 1e12, "D0", "surface diffusivity"},
      {"D_gb", T::Real, "55", 0, 1e12, "D0", "grain-boundary diffusivity"},
      {"model", T::Choice, "do", 0, 0, "",
       "grain velocity model: none (DO), Wang-type rigid-body motion (ADV-mu), the paper's MDi",
       {"do", "advmu", "mdi"}},
      {"kappa", T::Real, "3200", 0, 1e12, "", "ADV-mu stiffness of the GB force", {}, "model=advmu"},
      {"p_ext", T::Real, "0", -1e6, 1e6, "E_r0", "external isotropic pressure (a shift of mu_hat)",
       {}, "model=advmu|mdi"},
      {"velocity_interval", T::Int, "1", 1, 1e9, "steps", "steps between velocity updates", {},
       "model=advmu|mdi"},
      {"gb_vapour_max", T::Real, "1", 0, 1, "",
       "a cell of the GB region (phi_a phi_b >= g_T) counts only where the vapour fraction is at "
       "most this (1: every cell, the paper; 0: the GB core)", {}, "model=advmu|mdi"},
      {"disp_limit", T::Real, "0.5", 1e-3, 1, "cells",
       "largest grain displacement per step (MDi) / CFL number (ADV-mu, -test_velocity)", {}, moving},
      {"advection", T::Choice, "vanleer", 0, 0, "",
       "face reconstruction of the advective fluxes: first-order upwind, or MUSCL with the "
       "minmod, van Leer or monotonized-central limiter", {"upwind", "minmod", "vanleer", "mc"},
       moving},
  });
  add("MDi (-model mdi)", {
      {"t_r", T::Real, "1e-8", 1e-300, 1e300, "t0", "GB relaxation time (> 0)", {}, "model=mdi"},
      {"omega", T::Real, "1.22e-5", 1e-300, 1e300, "l0^3",
       "atomic volume; MDi uses Omega N_A / V_m (V_m = 7.1e-6 m^3/mol) to turn dc into Omega dn",
       {}, "model=mdi"},
      {"gb_response_floor", T::Real, "0.25", 0, 1, "",
       "constraint form: a boundary's measured response (deficit removed per unit jump) is at "
       "least this fraction of the mean of all boundaries' (a fresh contact inside the neck "
       "surface measures almost none and would jump cells in one step); 0: as measured", {},
       "model=mdi"},
      {"gb_response_interval", T::Int, "1", 1, 1e9, "updates",
       "constraint form: velocity updates between measurements of the boundaries' response (a "
       "trial contact solve and the grain sweep's response terms); in between every boundary reuses its "
       "last measured response, a new one the mean; 1: measured every update", {}, "model=mdi"},
      {"displacement", T::Choice, "lsqr", 0, 0, "",
       "contact solve: KSPLSQR, the linear-fit shortcut, or both (uses LSQR, logs RRMSE)",
       {"lsqr", "linear", "both"}, "model=mdi"},
      {"mu_hat", T::Choice, "boundary", 0, 0, "",
       "equilibrium mu: surface mean over the two grains of each boundary, or global",
       {"boundary", "global"}, "model=mdi"},
      {"absorb_only", T::Flag, "true", 0, 0, "",
       "a boundary whose jump would push its grains apart does not move them (free sintering "
       "loads no GB in tension); false lets a GB above its mu_hat emit", {}, "model=mdi"},
      {"absorption", T::Choice, "constraint", 0, 0, "",
       "absorption per step: each boundary's jump removes min(1, f_Omega (1 - exp(-dt/t_r))) "
       "of its deficit, using its measured response (constraint), or the paper's formula "
       "turned into a jump directly (relaxation; diverges once f_Omega G' > 2, e.g. 5x -omega)",
       {"constraint", "relaxation"}, "model=mdi"},
      {"mu_hat_region", T::Choice, "all", 0, 0, "",
       "surface mean mu_hat: weight 4 phi_V phi_a over all cells, or over the surface region "
       "phi_V phi_a >= g_T only (gT)", {"all", "gT"}, "model=mdi"},
  });
  add("Time stepping", {
      {"dt_factor", T::Real, "1", 1e-6, 100, "",
       "time step as a fraction of the computed explicit stable step"},
      {"ts_max_dt", T::Real, "1e300", 1e-300, inf, "t0", "upper bound on the time step"},
      {"diffusion_substeps", T::Int, "1", 1, 64, "",
       "-ts_type euler: a step may span up to this many explicit diffusion limits (capped by "
       "the phase-field limit); the mu diffusion of c is then sub-cycled after the phase step "
       "with phi fixed (splitting, first order; docs/tradeoff.md); 1: off"},
      {"imex_diffusion_factor", T::Real, "0", 0, 1e6, "",
       "the diffusion is implicit and does not limit the step; > 0 caps the step at this "
       "multiple of the explicit diffusion limit (-dt_factor applies to the phase-field limit)",
       {}, "ts_type=arkimex"},
      {"max_rejections", T::Int, "10", 0, 1e6, "",
       "rejected attempts of one step (non-finite values, simplex left by more than "
       "-reject_violation) before the run stops with the last good state written"},
      {"reject_violation", T::Real, "0.1", 1e-9, 1e3, "",
       "a step whose phases leave the simplex by more than this is rejected and retried with "
       "half the step"},
  });
  add("Output and restart", {
      {"output", T::String, "", 0, 0, "",
       "output directory (created); without -output nothing is written. A directory that "
       "holds another run's output is refused (see -output_clear, -restart)"},
      {"output_clear", T::Flag, "false", 0, 0, "",
       "first remove the files of an earlier run from the -output directory (fields_*.h5, "
       "fields.xmf, timeseries.csv, grains.csv, checkpoint*; nothing else)"},
      {"output_interval", T::Int, "100", 1, 1e9, "steps", "steps between field outputs"},
      {"series_interval", T::Int, "0", 0, 1e9, "steps",
       "steps between rows of timeseries.csv and grains.csv; 0 = with every field output"},
      {"series_dt", T::Real, "0", 0, 1e300, "t0",
       "time between rows of timeseries.csv and grains.csv, at t = k series_dt exactly (steps "
       "are shortened to land on them), so runs can be compared at common times; 0 = by steps "
       "(-series_interval)"},
      {"coord_margin", T::Real, "4", 0, 1e6, "radii",
       "coordination number: grains averaged inside the solid's bounding box shrunk by this "
       "many radii per side (4 = the paper's 32 dx R/8)"},
      {"checkpoint_interval", T::Int, "0", 0, 1e9, "steps",
       "steps between checkpoints (OUTPUT/checkpoint_<step>/, the newest kept); 0 = none"},
      {"restart", T::String, "", 0, 0, "",
       "continue from a checkpoint directory, or from an output directory's newest checkpoint"},
      {"monitor_interval", T::Int, "100", 1, 1e9, "steps", "steps between progress lines"},
  });
  add("Testing and checks", {
      {"test_nan_step", T::Int, "-1", -1, 1e9, "steps",
       "test only: put a NaN into one cell of the right-hand side at this step (-1: never)"},
      {"test_nan_repeat", T::Flag, "false", 0, 0, "",
       "test only: inject the NaN at every attempt of -test_nan_step and every later step"},
      {"test_noise", T::Real, "0", 0, 1e12, "1/t0",
       "test only: add A xi to the rate of every phase a cell stores, xi uniform in [-1, 1] per "
       "cell, phase and right-hand-side evaluation (xi-like noise; c untouched, so int c stays exact)"},
      {"test_velocity", T::String, "", 0, 0, "t0/l0",
       "test only: impose this velocity 'vx,vy[,vz]' on every grain (replaces -model)"},
      {"sweep_lanes", T::Flag, "true", 0, 0, "",
       "the sweep computes interior interface cells in vector lanes, 8 at a time with AVX-512 "
       "(4 AVX2, 2 SSE2), and the explicit update of them: the same results to round-off, "
       "the fields 1.8x faster on a 3D packing with AVX-512; false: one by one (to compare)"},
      {"sweep_strips", T::Flag, "true", 0, 0, "",
       "with -sweep_lanes, a batch of interface cells in a row along x (8 with AVX-512) filled from "
       "one gather of their x rows: the same results to round-off, the fields about 10 % faster "
       "on a 3D packing; false: cell by cell into the batch (to compare)"},
      {"allow_unused_options", T::Flag, "false", 0, 0, "",
       "do not fail on options that nothing reads or that have no effect in this run"},
  });
  return t;
}

std::vector<PrefixRule> pfsinter_petsc_prefixes() {
  return {
      {"ts_", "", "time stepping (PETSc TS): -ts_type euler, rk, ssp or arkimex (default euler), "
                  "-ts_max_time, -ts_max_steps, -ts_adapt_type, -ts_rk_type, ..."},
      {"contact_", "model=mdi", "the MDi contact solve (KSPLSQR): -contact_ksp_rtol, "
                                "-contact_ksp_max_it, -contact_ksp_converged_reason"},
      {"snes_", "ts_type=arkimex", "the implicit solve of -ts_type arkimex (Newton)"},
      {"ksp_", "ts_type=arkimex", "its linear solve (default CG)"},
      {"pc_", "ts_type=arkimex", "its preconditioner (default Jacobi)"},
  };
}

RunContext run_context(const Options& o) {
  return {{"scene", o.choice("scene")},
          {"model", o.choice("model")},
          {"test_velocity", o.is_set("test_velocity") ? o.str("test_velocity") : ""}};
}

std::string pfsinter_help_text() {
  std::ostringstream o;
  o << "pfsinter: phase-field simulation of solid-state sintering (grand-potential "
       "multi-phase-field model; grain motion DO, ADV-mu or MDi).\n"
       "Usage: [mpirun -n P] pfsinter [-options_file FILE] [-name value ...]; the command line "
       "overrides the file.\n\n"
    << Options(pfsinter_option_table()).help_text("pfsinter")
    << "\nPETSc options that apply (see the PETSc manual pages):\n";
  for (const auto& p : pfsinter_petsc_prefixes()) {
    o << "  -" << p.prefix << "*\n"
      << wrap_text(p.help + (p.when.empty() ? "" : " (only with " + describe_when(p.when) + ")"), 6);
  }
  o << "  -log_view\n" << wrap_text("where the time went, printed at the end of the run", 6)
    << "\n"
    << wrap_text("An option that nothing reads (a misspelling) is an error, and so is one that "
                 "has no effect in this run (an option of another scene or velocity model, "
                 "-contact_ksp_* without -model mdi); -allow_unused_options true runs anyway. "
                 "Scheme options are exempt, so that one options file serves every -ts_type: "
                 "the options of another TS type (-ts_rk_type with -ts_type euler), "
                 "-imex_diffusion_factor and -snes_*/-ksp_*/-pc_* are accepted with any "
                 "-ts_type; the values of -ts_rk_type, -ts_ssp_type and -ts_arkimex_type are "
                 "checked all the same.", 0)
    << wrap_text("-ts_max_time must be > 0; -ts_max_steps 0 writes the initial state only.", 0);
  return o.str();
}

Params read_params(const Options& o) {
  Params p;
  RunParams& r = p.run;
  r.scene = o.choice("scene");
  r.packing = o.str("packing");
  r.packing_neck = o.real("packing_neck");
  r.dim = static_cast<int>(o.integer("dim"));
  r.radius = o.real("radius");
  r.n_particles = static_cast<int>(o.integer("n_particles"));
  r.grid_n = static_cast<int>(o.integer("grid_n"));
  r.phases_max = static_cast<int>(o.integer("phases_max"));
  r.distance = o.real("distance");
  r.padding = o.real("padding");
  r.nx = static_cast<int>(o.integer("nx"));
  r.ny = static_cast<int>(o.integer("ny"));
  r.nz = static_cast<int>(o.integer("nz"));
  r.mu_init = o.choice("mu_init");
  r.mu_init_scale = o.real("mu_init_scale");
  r.output = o.str("output");
  r.output_clear = o.flag("output_clear");
  if (r.output_clear && r.output.empty())
    throw InputError("option -output_clear has no effect without -output");
  if (r.output_clear && o.is_set("restart"))
    throw InputError("option -output_clear: a -restart continues the output, it cannot clear it");
  r.output_interval = static_cast<int>(o.integer("output_interval"));
  r.series_interval = static_cast<int>(o.integer("series_interval"));
  r.series_dt = o.real("series_dt");
  if (r.series_dt > 0 && o.is_set("series_interval"))
    throw InputError("options -series_dt and -series_interval exclude each other (rows by time or by steps)");
  r.coord_margin = o.real("coord_margin");
  r.monitor_interval = static_cast<int>(o.integer("monitor_interval"));
  r.checkpoint_interval = static_cast<int>(o.integer("checkpoint_interval"));
  r.restart = o.str("restart");
  if (r.checkpoint_interval > 0 && r.output.empty())
    throw InputError("option -checkpoint_interval needs -output (checkpoints live in the output directory)");
  r.dt_factor = o.real("dt_factor");
  r.diffusion_substeps = static_cast<int>(o.integer("diffusion_substeps"));
  r.ts_max_dt = o.real("ts_max_dt");
  r.imex_diffusion_factor = o.real("imex_diffusion_factor");
  r.max_rejections = static_cast<int>(o.integer("max_rejections"));
  r.reject_violation = o.real("reject_violation");
  r.test_nan_step = static_cast<int>(o.integer("test_nan_step"));
  r.test_nan_repeat = o.flag("test_nan_repeat");
  r.test_noise = o.real("test_noise");
  o.flag("allow_unused_options");
  r.block_length = o.real("block_length");
  r.pore_radius = o.real("pore_radius");

  MotionParams& v = p.motion;
  const std::string model = o.choice("model");
  v.model = model == "advmu" ? MotionModel::AdvMu : model == "mdi" ? MotionModel::MDi : MotionModel::DO;
  v.kappa = o.real("kappa");
  v.t_r = o.real("t_r");
  v.omega = o.real("omega");
  v.p_ext = o.real("p_ext");
  v.displacement = parse_displacement_method(o.choice("displacement"));
  v.mu_hat_global = o.choice("mu_hat") == "global";
  v.absorb_only = o.flag("absorb_only");
  v.absorption = o.choice("absorption") == "relaxation" ? AbsorptionForm::Relaxation
                                                        : AbsorptionForm::Constraint;
  v.gb_vapour_max = o.real("gb_vapour_max");
  v.gb_response_floor = o.real("gb_response_floor");
  v.gb_response_interval = static_cast<int>(o.integer("gb_response_interval"));
  v.mu_hat_truncated = o.choice("mu_hat_region") == "gT";
  v.interval = static_cast<int>(o.integer("velocity_interval"));
  v.disp_limit = o.real("disp_limit");
  v.limiter = parse_limiter(o.choice("advection"));
  const std::string tv = o.str("test_velocity");
  if (!tv.empty()) {
    if (o.is_set("model"))
      throw InputError("option -model has no effect with -test_velocity (which replaces the velocity model)");
    v.model = MotionModel::Imposed;
    std::stringstream ss(tv);
    std::string part;
    int d = 0;
    while (std::getline(ss, part, ',')) {
      char* end = nullptr;
      const double x = std::strtod(part.c_str(), &end);
      if (d >= 3 || end == part.c_str() || *end != '\0' || !std::isfinite(x))
        throw InputError("option -test_velocity: '" + tv + "' is not 'vx,vy[,vz]'");
      v.imposed[d++] = x;
    }
    if (d < 2) throw InputError("option -test_velocity: '" + tv + "' is not 'vx,vy[,vz]'");
  }

  ModelParams& m = p.model;
  m.dx = o.real("dx");
  m.eps = o.real("eps_cells") * m.dx;
  m.gamma_s = o.real("gamma_s");
  m.gamma_gb = o.real("gamma_gb");
  m.gamma_triple = o.real("gamma_triple");
  m.chem_by_presence = o.choice("chem_share") == "presence";
  m.solid_surface = o.choice("surface_gradient") == "solid";
  m.ghost_support = o.real("ghost_support");
  m.sweep_lanes = o.flag("sweep_lanes");
  m.sweep_strips = o.flag("sweep_strips");
  m.chi = o.real("chi");
  m.tau_s = o.real("tau_s");
  m.tau_gb = o.real("tau_gb");
  m.D_vol = o.real("D_vol");
  m.D_s = o.real("D_s");
  m.D_gb = o.real("D_gb");
  if (r.dim == 2 && o.is_set("nz") && r.nz > 1)
    throw InputError("option -nz = " + std::to_string(r.nz) + " needs -dim 3");
  check_applicable(o, pfsinter_petsc_prefixes(), run_context(o));
  return p;
}

}  // namespace pfs
