// The only place that writes files. Every file is written to a temporary name and renamed
// into place, so a crash never leaves a half-written file under its final name.
#pragma once
#include <petscvec.h>
#include <petscviewer.h>

#include <array>
#include <functional>
#include <istream>
#include <string>
#include <vector>

#include "pfsinter/grid.hpp"
#include "pfsinter/params.hpp"

namespace pfs {

struct SeriesRow {
  PetscInt step = 0;
  double time = 0, dt = 0;
  std::string limit;
  double solid_amount = 0, mass_drift = 0, neck = 0, centre_distance = 0, free_energy = 0;
  double density = 0;                   // ∫h_S dV over the volume of the solid's bounding box
  double strain = 0, rigid_strain = 0;  // first–last barycentre distance; rigid part Σ v dt
  double max_speed = 0;                 // largest grain speed of the last velocity update
  std::array<double, 3> rrmse = {0, 0, 0};  // -displacement both
  PetscInt limited_steps = 0;           // MDi steps whose displacement was scaled down
  // Label-field contacts (MODEL.md §7, coordination.hpp): grains present, touching pairs,
  // mean coordination of the grains inside the shrunk box, and how many those are.
  PetscInt grains = 0, contacts = 0, coord_grains = 0;
  double coordination = 0;
  double box_strain = 0;                // (V_box/V_box0)^(1/d) − 1 of the density's box
  double solve_seconds = 0;             // contact solve so far (LSQR and/or linear fit)
  PetscInt lsqr_iterations = 0;         // LSQR iterations so far (all dimensions)
  double wall_seconds = 0;              // since the start of the time loop
  int phases_max = 0;                   // most grains with φ > 0 in one cell
  double minor_fraction = 0;            // ∫ of the grains after each cell's two largest / ∫Σφ
};

struct GrainRow {
  double time = 0;
  PetscInt id = 0;
  std::array<double, 3> x = {0, 0, 0}, v = {0, 0, 0};
  double mass = 0;
  PetscInt contacts = 0;
};

// Writes `text` to path atomically (rank-local; call on one rank).
void write_file_atomic(const std::string& path, const std::string& text);

// Throws InputError naming `target` when the file system of `dir` has less than `bytes` free.
void require_space(MPI_Comm comm, const std::string& dir, const std::string& target, double bytes);

// Runs a collective write with PETSc's and HDF5's error printing silenced; when it fails on
// any rank (disk full, device gone), removes `partial` and throws one InputError naming
// `target`, instead of a page of traces.
void quiet_write(MPI_Comm comm, const std::string& target, const std::string& partial,
                 const std::function<PetscErrorCode()>& write);

// How a run treats files of an earlier run in its output directory (fields_*.h5, fields.xmf,
// timeseries.csv, grains.csv, checkpoint*): a new run refuses them (New) or removes them
// first (Clear, -output_clear); a restart continues them.
enum class OutputMode { New, Clear, Continue };

class Output {
 public:
  // Creates the directory (throws InputError when it cannot be created or written, or when
  // it holds an earlier run's files and mode is New).
  void open(MPI_Comm comm, const std::string& dir, const Grid& g, OutputMode mode);
  bool enabled() const { return !dir_.empty(); }
  const std::string& dir() const { return dir_; }

  // fields_<step>.h5 with phi_<s>, phi_vapour, mu, c as separate datasets; then the XDMF
  // time series (fields.xmf) is rewritten.
  PetscErrorCode write_fields(const Grid& g, const ModelParams& m, PetscInt step, double t, Vec U);
  PetscErrorCode write_fields_hdf5(const Grid& g, const ModelParams& m, double t, Vec U,
                                   const std::string& tmp);
  // Datasets filled per pass over the state, each a 1-dof vector of 8 B per cell while a frame
  // is written (4 took the 212 packing's peak from 3.14 to 3.27 state vectors; 2: 3.18).
  static constexpr int kFieldGroup = 2;
  PetscErrorCode write_field_datasets(const Grid& g, const ModelParams& m, double t, Vec U,
                                      Vec f[kFieldGroup], PetscViewer v);
  // timeseries.csv, rewritten with all rows so far.
  void write_series(const SeriesRow& row);
  // grains.csv: one row per grain and output.
  void write_grains(const std::vector<GrainRow>& rows);
  // What a restart needs to continue the files exactly (checkpoint.hpp).
  std::string save_state() const;
  void load_state(std::istream& in, const std::string& file);

 private:
  void write_xdmf(const Grid& g) const;
  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0;
  std::string dir_;
  std::vector<std::pair<double, std::string>> frames_;  // (time, file name)
  std::vector<std::string> field_names_;
  std::string series_text_;  // timeseries.csv rows so far
  std::string grain_text_;   // grains.csv rows so far
};

}  // namespace pfs
