// The contact system C u_d = Δu_d (MODEL.md §5.3): LSQR on the distributed Mat and the
// linear-fit shortcut, both followed by momentum conservation per connected component.
#pragma once
#include <petscksp.h>

#include <cmath>
#include <string>
#include <vector>

#include "pfsinter/contacts.hpp"

namespace pfs {

enum class DisplacementMethod { Lsqr, Linear, Both };
// "lsqr" | "linear" | "both"; throws InputError otherwise.
DisplacementMethod parse_displacement_method(const std::string& s);

struct Displacements {
  int dim = 3;
  DisplacementMethod method = DisplacementMethod::Both;
  std::vector<Vec3> lsqr, linear;  // per grain, replicated (empty when not computed)
  std::array<PetscInt, 3> lsqr_iterations = {0, 0, 0};
  std::array<double, 3> lsqr_seconds = {0, 0, 0}, linear_seconds = {0, 0, 0};
  std::array<double, 3> slope = {0, 0, 0};        // m_d of the linear fit
  std::array<double, 3> rmse = {NAN, NAN, NAN}, rrmse = {NAN, NAN, NAN};  // only for Both
  // Why LSQR did not converge ("" when it did): a result, not a PETSc error, so that a time
  // step can stop the run cleanly. The displacements are then incomplete: do not use them.
  std::string failure;
  // The displacement the time loop uses: LSQR unless only the linear fit was asked for.
  const std::vector<Vec3>& used() const { return method == DisplacementMethod::Linear ? linear : lsqr; }
};

// Reads the -contact_* options into a probe KSP and throws InputError (naming the option) for
// a bad value or a type that cannot take the rectangular C: -contact_ksp_type must be lsqr,
// -contact_pc_type none. Before a run, so that no PETSc error comes from the first solve.
void check_contact_ksp_options(MPI_Comm comm);

// Owns C (B×N, MPIAIJ), the KSP (prefix "contact_", type lsqr, pc none) and the vectors.
// build() once per contact set, solve() per right-hand side.
class ContactSolver {
 public:
  explicit ContactSolver(MPI_Comm comm) : comm_(comm) {}
  ~ContactSolver();
  ContactSolver(const ContactSolver&) = delete;
  ContactSolver& operator=(const ContactSolver&) = delete;

  PetscErrorCode build(const GrainTable& t, const ContactSet& c, const Ownership& own);
  // `floor`: displacement ranges at or below it leave the RRMSE undefined (rmse_rrmse).
  // Non-convergence of LSQR is reported in out->failure (PETSc errors only for real errors).
  PetscErrorCode solve(const GrainTable& t, const ContactSet& c, DisplacementMethod m,
                       Displacements* out, double floor = 0.0);
  Mat matrix() const { return C_; }

 private:
  PetscErrorCode destroy();
  PetscErrorCode solve_lsqr(const GrainTable& t, const ContactSet& c, Displacements* out);
  PetscErrorCode solve_lsqr_dim(const ContactSet& c, int d, std::vector<double>* u, PetscInt* its,
                                std::string* failure);
  PetscErrorCode solve_linear(const GrainTable& t, const ContactSet& c, Displacements* out);

  MPI_Comm comm_;
  Mat C_ = nullptr;
  KSP ksp_ = nullptr;
  Vec x_ = nullptr, b_ = nullptr, xall_ = nullptr;
  VecScatter toall_ = nullptr;
  Ownership own_;
};

// Subtracts the mass-weighted mean of u_d per connected component (momentum); grains of
// one-grain components are set to zero (no contacts: they do not move).
void remove_component_mean(const GrainTable& t, std::vector<double>* u);
// Coordinate d of the mass-weighted centre of every grain's component (indexed by grain):
// the x_m of the linear fit, per component so that each one conserves its own momentum.
std::vector<double> component_centres(const GrainTable& t, int d);
// RMSE = sqrt(mean (a−b)²) and RRMSE = RMSE / (max a − min a) in dimension d. RRMSE is NaN
// (undefined) where that range is at most kRrmseRangeFloor times the largest |a| in any
// dimension (a dimension the scene does not move in, a chain's y, holds round-off only) or at
// most `floor` (a length below which a displacement is no displacement, e.g. 1e-12 Δx).
constexpr double kRrmseRangeFloor = 1e-9;
void rmse_rrmse(const std::vector<Vec3>& a, const std::vector<Vec3>& b, int d, double* rmse,
                double* rrmse, double floor = 0.0);

}  // namespace pfs
