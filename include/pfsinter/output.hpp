// The only place that writes files. Every file is written to a temporary name and renamed
// into place, so a crash never leaves a half-written file under its final name.
#pragma once
#include <hdf5.h>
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

// A frame, fields_<step>.h5 (docs/user-guide.md, "What a run writes"): cell arrays in (z,) y, x
// order (x fastest), the same whatever the number of ranks; contiguous datasets (no chunks,
// filters or fill values), each written by one collective call per slab of cells:
//   label       int32   [(N2,) N1, N0]         grain id of the largest stored φ (the lowest id
//                                              on a tie); −1 where no grain has φ > 0
//   phi_vapour  float64 [(N2,) N1, N0]         φ_V = 1 − Σφ
//   mu          float64 [(N2,) N1, N0]         μ from c and h_S (model.hpp)
//   c           float64 [(N2,) N1, N0]         the stored solid amount
//   phi         float64 [(N2,) N1, N0, N_max]  the stored values: entries in use first, by
//                                              ascending grain id; 0 in an empty entry
//   grain       int32   [(N2,) N1, N0, N_max]  their grain ids; −1 in an empty entry
// Root attributes: time (float64), nmax (int32), n_grains (int64), dx (float64).
struct FrameLayout {
  static constexpr const char* kScalars[] = {"phi_vapour", "mu", "c"};  // float64 cell fields
  static constexpr const char* kLabel = "label";
  static constexpr const char* kValues = "phi";
  static constexpr const char* kIds = "grain";
};

// Small HDF5 helpers shared by the frame and checkpoint writers (all collective over comm).
namespace h5 {
// An HDF5 id, closed by its destructor: every path of a write closes what it opened (an HDF5
// file left open after a failed write makes MPI_Finalize crash).
class Id {
 public:
  Id() = default;
  Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  ~Id() { reset(); }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }
  void assign(hid_t id, herr_t (*close)(hid_t)) {
    reset();
    id_ = id;
    close_ = close;
  }
  herr_t reset() {  // closes now; < 0 when closing failed
    const herr_t r = id_ >= 0 && close_ ? close_(id_) : 0;
    id_ = -1;
    return r;
  }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};
// A new file (truncating) or an existing one read-only, shared by comm's ranks: the MPI-IO
// driver on more than one rank, the POSIX driver on one. Close its objects (Ids declared after
// the file's Id are destroyed first) before the file: on several ranks that close is collective.
hid_t create_file(MPI_Comm comm, const std::string& path);
hid_t open_file(MPI_Comm comm, const std::string& path);
// Data transfer properties: collective MPI-IO on more than one rank.
hid_t transfer(MPI_Comm comm);
// This rank's owned box in a dataset of the grid's cells with `comps` values per cell (comps 0:
// a scalar field, no last dimension): fills the file dims, the box's offset and count; returns
// the dataset's rank.
int cell_box(const Grid& g, const Box& b, int comps, hsize_t dims[4], hsize_t off[4],
             hsize_t cnt[4]);
// A contiguous dataset without fill values, allocated at creation.
hid_t create_dataset(hid_t file, const char* name, hid_t type, int rank, const hsize_t* dims);
// Scalar attributes on an object (the file: its root group).
herr_t write_attribute(hid_t obj, const char* name, hid_t type, const void* value);
herr_t read_attribute(hid_t obj, const char* name, hid_t type, void* value);
}  // namespace h5

// fsync of a closed file (rank-local); false when it cannot be opened or synced.
bool sync_file(const std::string& path);

// How a run treats files of an earlier run in its output directory (fields_*.h5, fields.xmf,
// timeseries.csv, grains.csv, checkpoint*): a new run refuses them (New) or removes them
// first (Clear, -output_clear); a restart continues them.
enum class OutputMode { New, Clear, Continue };

class Output {
 public:
  // Creates the directory (throws InputError when it cannot be created or written, or when
  // it holds an earlier run's files and mode is New).
  void open(MPI_Comm comm, const std::string& dir, OutputMode mode);
  bool enabled() const { return !dir_.empty(); }
  const std::string& dir() const { return dir_; }

  // fields_<step>.h5 (datasets: FrameLayout below), then the XDMF time series (fields.xmf,
  // showing label, phi_vapour, mu and c) is rewritten.
  PetscErrorCode write_fields(const Grid& g, const ModelParams& m, PetscInt step, double t, Vec U);
  PetscErrorCode write_fields_hdf5(const Grid& g, const ModelParams& m, double t, Vec U,
                                   const std::string& tmp);
  // Cells filled per pass of a frame write (each pass fills all datasets' buffers for a slab of
  // whole z-planes (3D) or y-rows (2D) and writes it): a bound on the frame's extra memory,
  // (28 + 12 N_max) B per cell of the slab (26 MB at N_max 6), whatever the grid's size.
  static constexpr PetscInt kSlabCells = 1 << 18;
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
  std::string series_text_;  // timeseries.csv rows so far
  std::string grain_text_;   // grains.csv rows so far
};

}  // namespace pfs
