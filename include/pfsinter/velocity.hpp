// Grain velocities (MODEL.md §5): the velocity models behind one interface. They read the
// fields and write only the grain table and the advection field the RHS uses.
//   DO      v = 0
//   ADV-μ   v_g = F_g/m_g, F_g = κ ∫_GB χ(μ − μ̂ − p_ext)(∇φ_g − ∇φ_β) dV (Wang-type)
//   MDi     per-boundary vacancy absorption → displacement jumps Δu_ab → C u = Δu → v = u/Δt
//   imposed a constant velocity for every grain (-test_velocity; tests of the advection)
#pragma once
#include <cmath>
#include <istream>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "pfsinter/advection.hpp"
#include "pfsinter/contact_solver.hpp"
#include "pfsinter/contacts.hpp"
#include "pfsinter/gb_integrals.hpp"
#include "pfsinter/mdi_absorption.hpp"
#include "pfsinter/params.hpp"
#include "pfsinter/velocity_params.hpp"
#include "pfsinter/grain_sweep.hpp"
#include "pfsinter/scene.hpp"
#include "pfsinter/stencil.hpp"

namespace pfs {

// Weight of a cell in the surface mean μ̂ for grain g: 4φ_Vφ_g over every cell (default;
// smooth in time), or only on the surface region φ_Vφ_g ≥ g_T (`truncated`, -mu_hat_region gT).
double surface_weight(double phi_v, double phi_g, bool truncated, double g_T);

// Ω N_A / V_m with Ω in units of l0³ = 1e-24 m³ and V_m = 7.1e-6 m³/mol (paper, Table 1).
double vacancy_volume_factor(double omega);

// What one velocity update found, for the log and the time series.
struct MotionReport {
  bool updated = false;
  double max_speed = 0;       // max |v_g|
  double limit_factor = 1;    // MDi: factor applied to u by the displacement limit (1: none)
  PetscInt contacts = 0;
  std::array<double, 3> rrmse = {NAN, NAN, NAN};  // -displacement both: LSQR vs linear fit (NaN: undefined)
  PetscInt lsqr_iterations = 0;
  double lsqr_seconds = 0;    // wall time of the contact solve by KSPLSQR (all dimensions)
  double linear_seconds = 0;  // ... and by the linear fit
  // MDi, constraint form: the range of the boundaries' measured response G' = R_b l0 (the
  // fraction of a jump's deficit-equivalent the advection fills) and how many boundaries had
  // none (the contact solve could not realise their trial jump; they take the mean).
  double gb_response_min = 0, gb_response_max = 0;
  PetscInt unmeasured = 0;
  PetscInt floored = 0;       // boundaries measured below -gb_response_floor × the mean
  bool calibrated = false;    // constraint form: jumps set from responses R_b ...
  bool measured = false;      // ... measured on this update (not reused, -gb_response_interval)
  std::string failure;        // non-empty: the run cannot go on (contact solve failed,
                              // MDi's absorption oscillates)
};

class GrainMotion {
 public:
  GrainMotion(MPI_Comm comm, const MotionParams& p) : comm_(comm), p_(p), solver_(comm) {}
  ~GrainMotion();
  GrainMotion(const GrainMotion&) = delete;
  GrainMotion& operator=(const GrainMotion&) = delete;
  bool moves() const { return p_.model != MotionModel::DO; }
  const MotionParams& params() const { return p_; }

  // Grain table from the scene (ids, first barycentres), then masses from the fields.
  PetscErrorCode init(const Grid& g, const Scene& s, Vec U);
  // Velocities for a step of length dt from the state U (Uloc: a ghosted work vector).
  PetscErrorCode update(const Grid& g, const ModelParams& m, Vec U, Vec Uloc, double dt,
                        MotionReport* rep);
  // Largest step the advection allows with the current velocities (ADV-μ, imposed).
  double cfl_step(const Grid& g) const;
  // Accumulates the rigid displacement of the step just taken.
  void advance(double dt);
  PetscErrorCode refresh_table(const Grid& g, Vec U);  // masses and barycentres only

  // What a restart needs: per grain mass, component, barycentre, velocity, accumulated
  // displacement.
  std::string save_state() const;
  PetscErrorCode load_state(std::istream& in, const std::string& file);

  const GrainTable& table() const { return table_; }
  const AdvectionField& field() const { return field_; }
  const std::vector<Vec3>& displacement() const { return total_u_; }  // Σ v dt per grain
  const std::vector<PetscInt>& contact_count() const { return ncontacts_; }

 private:
  void advmu_velocities(const ModelParams& m);
  PetscErrorCode mdi_velocities(const Grid& g, const ModelParams& m, double dt, MotionReport* rep);
  // C u = Δu for the jumps in `all` (method -displacement), replicated u per grain.
  PetscErrorCode solve_contacts(const Grid& g, const std::vector<Contact>& all,
                                std::vector<Vec3>* u, MotionReport* rep);
  // Constraint form: every boundary's jump a·D_b/R_b along its normal, R_b measured from the
  // advection of a trial displacement (mdi_absorption.hpp, grain_sweep.hpp: gb_response).
  PetscErrorCode calibrate_jumps(const Grid& g, const GbParams& gp, double a, const std::vector<double>& deficit,
                                 std::vector<Contact>* all, MotionReport* rep);
  // The trial solve and its response (the grain sweep's terms): R_b of every boundary in `all`
  // (its du overwritten).
  PetscErrorCode measure_responses(const Grid& g, const GbParams& gp,
                                   const std::vector<double>& deficit, std::vector<Contact>* all,
                                   std::vector<double>* R, ResponseCounts* counts, MotionReport* rep);
  void count_contacts(const std::vector<Contact>& all);

  MPI_Comm comm_;
  MotionParams p_;
  GrainTable table_;
  AdvectionField field_;
  ContactSolver solver_;
  std::vector<Vec3> total_u_;
  std::vector<PetscInt> ncontacts_;
  SweepWork sweep_;        // the ring of the grain sweeps (no field-sized buffer)
  GrainSweepSums sums_;    // of the last update
  // Normal jumps per boundary of the last accepted update and of the pending one (the
  // oscillation check compares them).
  struct Jump {
    double j = 0;           // (u_a − u_b)·n̂
    int growing_flips = 0;  // updates in a row on which it flipped sign and grew
  };
  std::map<std::pair<PetscInt, PetscInt>, Jump> last_jumps_, pending_jumps_;
  bool has_pending_ = false;
  // -gb_response_interval > 1: the last measured R_b per boundary, their mean, and the updates
  // since that measurement (checkpointed, so that a restart measures when the run would).
  std::map<BoundaryKey, double> last_responses_;
  double response_mean_ = 0;
  int updates_since_response_ = 0;
  bool has_responses_ = false;
  // The last contact graph, its partition and components: C is rebuilt only when it changes.
  std::vector<std::pair<PetscInt, PetscInt>> last_pairs_;
  Ownership own_;
  std::vector<PetscInt> components_;
};

}  // namespace pfs
