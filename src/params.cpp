#include "pfsinter/params.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace pfs {

double ModelParams::l0() const { return M_PI * M_PI * eps / 8.0; }

std::vector<OptionSpec> pfsinter_option_table() {
  using T = OptType;
  const double inf = 1e300;
  return {
      {"scene", T::Choice, "two_particle", 0, 0, "",
       "initial geometry: two sintering particles, a chain of discs, a chain of blocks with "
       "pores on the GBs, a grid of discs, one isolated particle, a circular grain inside "
       "another (no vapour), a planar interface, or a sphere packing",
       {"two_particle", "chain", "block_chain", "grid", "single", "embedded", "planar", "packing"}},
      {"packing", T::String, "", 0, 0, "",
       "sphere packing file (.cloud: x,y,z,r per line) for -scene packing"},
      {"packing_neck", T::Real, "-1", -1, 1e6, "voxels",
       "added to every scaled packing radius so touching spheres start with a GB (like the "
       "two-particle scene's 2R - pi^2 eps/12); -1 = pi^2 eps/24"},
      {"dim", T::Int, "2", 2, 3, "", "spatial dimension of the grid"},
      {"radius", T::Real, "10", 2, 512, "voxels", "particle radius"},
      {"n_particles", T::Int, "4", 1, 4096, "", "number of discs in the chain scene"},
      {"slots", T::Int, "0", 0, 4096, "",
       "order-parameter slots; 0 = from colouring the grains' proximity graph (more slots leave "
       "room to move grains that approach a slot-mate)"},
      {"grid_n", T::Int, "2", 1, 64, "", "grains per direction in the grid scene"},
      {"distance", T::Real, "0", 0, inf, "voxels",
       "centre distance of neighbouring particles; 0 = 2R - pi^2 eps/12 (a GB from t = 0)"},
      {"padding", T::Real, "0", 0, inf, "voxels",
       "vapour between grains and domain boundary; 0 = interface width + 4 voxels"},
      {"nx", T::Int, "0", 0, 1 << 20, "cells", "grid cells in x; 0 = fitted to the scene"},
      {"ny", T::Int, "0", 0, 1 << 20, "cells", "grid cells in y; 0 = fitted to the scene"},
      {"nz", T::Int, "0", 0, 1 << 20, "cells", "grid cells in z (3D); 0 = fitted to the scene"},
      {"mu_init", T::Choice, "gibbs_thomson", 0, 0, "",
       "initial chemical potential: gamma_s (d-1)/R (packing: 2 gamma_s <1/r> over the grains as built), or zero", {"gibbs_thomson", "zero"}},
      {"mu_init_scale", T::Real, "1", 0, 100, "",
       "factor on the Gibbs-Thomson start (to test relaxation from off-equilibrium)"},
      {"output", T::String, "", 0, 0, "", "output directory (created); empty = no output"},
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
      {"dt_factor", T::Real, "1", 1e-6, 100, "",
       "time step as a fraction of the computed explicit stable step"},
      {"ts_max_dt", T::Real, "1e300", 1e-300, inf, "t0", "upper bound on the time step"},
      {"imex_diffusion_factor", T::Real, "0", 0, 1e6, "",
       "-ts_type arkimex: the diffusion is implicit and does not limit the step; > 0 caps the "
       "step at this multiple of the explicit diffusion limit (-dt_factor applies to the "
       "phase-field limit)"},
      {"max_rejections", T::Int, "10", 0, 1e6, "",
       "rejected attempts of one step (non-finite values, simplex left by more than "
       "-reject_violation) before the run stops with the last good state written"},
      {"reject_violation", T::Real, "0.1", 1e-9, 1e3, "",
       "a step whose slots leave the simplex by more than this is rejected and retried with "
       "half the step"},
      {"test_nan_step", T::Int, "-1", -1, 1e9, "steps",
       "test only: put a NaN into one cell of the right-hand side at this step (-1: never)"},
      {"test_noise", T::Real, "0", 0, 1e12, "1/t0",
       "test only: add A xi to every slot's rate, xi uniform in [-1, 1] per cell, slot and "
       "right-hand-side evaluation (xi-like noise; c untouched, so int c stays exact)"},
      {"test_nan_repeat", T::Flag, "false", 0, 0, "",
       "test only: inject the NaN at every attempt of -test_nan_step and every later step"},
      {"dx", T::Real, "0.1", 1e-6, 1e6, "l0", "grid spacing"},
      {"eps_cells", T::Real, "4", 1, 64, "cells", "interface parameter eps in grid cells"},
      {"gamma_s", T::Real, "2", 1e-12, 1e6, "E_s0", "surface energy"},
      {"gamma_gb", T::Real, "1", 0, 1e6, "E_s0", "grain-boundary energy"},
      {"gamma_triple", T::Real, "10", 0, 1e9, "E_s0", "third-order obstacle coefficient"},
      {"chi", T::Real, "0.126", 1e-12, 1e6, "", "dc/dmu of the parabolic grand potentials"},
      {"tau_s", T::Real, "0.08", 1e-12, 1e12, "", "surface kinetic coefficient"},
      {"tau_gb", T::Real, "8", 1e-12, 1e12, "", "grain-boundary kinetic coefficient"},
      {"D_vol", T::Real, "1e-3", 0, 1e12, "D0", "volume diffusivity"},
      {"D_s", T::Real, "169", 0, 1e12, "D0", "surface diffusivity"},
      {"D_gb", T::Real, "55", 0, 1e12, "D0", "grain-boundary diffusivity"},
      {"model", T::Choice, "do", 0, 0, "",
       "grain velocity model: none (DO), Wang-type rigid-body motion (ADV-mu), the paper's MDi",
       {"do", "advmu", "mdi"}},
      {"kappa", T::Real, "3200", 0, 1e12, "", "ADV-mu stiffness of the GB force"},
      {"t_r", T::Real, "1e-8", 1e-300, 1e300, "t0", "MDi GB relaxation time (> 0)"},
      {"omega", T::Real, "1.22e-5", 1e-300, 1e300, "l0^3",
       "atomic volume; MDi uses Omega N_A / V_m (V_m = 7.1e-6 m^3/mol) to turn dc into Omega dn"},
      {"p_ext", T::Real, "0", -1e6, 1e6, "E_r0", "external isotropic pressure (a shift of mu_hat)"},
      {"displacement", T::Choice, "lsqr", 0, 0, "",
       "MDi contact solve: KSPLSQR, the linear-fit shortcut, or both (uses LSQR, logs RRMSE)",
       {"lsqr", "linear", "both"}},
      {"mu_hat", T::Choice, "boundary", 0, 0, "",
       "MDi equilibrium mu: surface mean over the two grains of each boundary, or global",
       {"boundary", "global"}},
      {"absorb_only", T::Flag, "true", 0, 0, "",
       "MDi: a boundary whose jump would push its grains apart does not move them (free "
       "sintering loads no GB in tension); false lets a GB above its mu_hat emit"},
      {"absorption", T::Choice, "constraint", 0, 0, "",
       "MDi absorption per step: each boundary's jump removes min(1, f_Omega (1 - exp(-dt/t_r))) "
       "of its deficit, using its measured response (constraint), or the paper's formula "
       "turned into a jump directly (relaxation; diverges once f_Omega G' > 2, e.g. 5x -omega)",
       {"constraint", "relaxation"}},
      {"gb_vapour_max", T::Real, "1", 0, 1, "",
       "MDi and ADV-mu: a cell of the GB region (phi_a phi_b >= g_T) counts only where the "
       "vapour fraction is at most this (1: every cell, the paper; 0: the GB core)"},
      {"mu_hat_region", T::Choice, "all", 0, 0, "",
       "surface mean mu_hat: weight 4 phi_V phi_a over all cells, or over the surface region "
       "phi_V phi_a >= g_T only (gT)", {"all", "gT"}},
      {"velocity_interval", T::Int, "1", 1, 1e9, "steps", "steps between velocity updates"},
      {"disp_limit", T::Real, "0.5", 1e-3, 1, "cells",
       "largest grain displacement per step (MDi) / CFL number (ADV-mu)"},
      {"advection", T::Choice, "vanleer", 0, 0, "",
       "face reconstruction of the advective fluxes: first-order upwind, or MUSCL with the "
       "minmod, van Leer or monotonized-central limiter", {"upwind", "minmod", "vanleer", "mc"}},
      {"test_velocity", T::String, "", 0, 0, "t0/l0",
       "test only: impose this velocity 'vx,vy[,vz]' on every grain (replaces -model)"},
      {"block_length", T::Real, "0", 0, 1e6, "voxels",
       "block_chain: grain length along the chain; 0 = 2R"},
      {"pore_radius", T::Real, "0", 0, 1e6, "voxels", "block_chain: pore radius on each GB; 0 = R/4 (a ligament of 3R/4 on each side)"},
      {"allow_unused_options", T::Flag, "false", 0, 0, "",
       "do not fail on options that nothing reads"},
  };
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
  r.slots = static_cast<int>(o.integer("slots"));
  r.distance = o.real("distance");
  r.padding = o.real("padding");
  r.nx = static_cast<int>(o.integer("nx"));
  r.ny = static_cast<int>(o.integer("ny"));
  r.nz = static_cast<int>(o.integer("nz"));
  r.mu_init = o.choice("mu_init");
  r.mu_init_scale = o.real("mu_init_scale");
  r.output = o.str("output");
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
  v.mu_hat_truncated = o.choice("mu_hat_region") == "gT";
  v.interval = static_cast<int>(o.integer("velocity_interval"));
  v.disp_limit = o.real("disp_limit");
  v.limiter = parse_limiter(o.choice("advection"));
  const std::string tv = o.str("test_velocity");
  if (!tv.empty()) {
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
  m.chi = o.real("chi");
  m.tau_s = o.real("tau_s");
  m.tau_gb = o.real("tau_gb");
  m.D_vol = o.real("D_vol");
  m.D_s = o.real("D_s");
  m.D_gb = o.real("D_gb");
  if (r.dim == 2 && o.is_set("nz") && r.nz > 1)
    throw InputError("option -nz = " + std::to_string(r.nz) + " needs -dim 3");
  return p;
}

}  // namespace pfs
