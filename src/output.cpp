#include "pfsinter/output.hpp"

#include <hdf5.h>
#include <petscviewerhdf5.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "pfsinter/model.hpp"
#include "pfsinter/stencil.hpp"

namespace pfs {

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw InputError("cannot write '" + tmp + "': " + std::strerror(errno));
  const size_t n = std::fwrite(text.data(), 1, text.size(), f);
  const bool ok = n == text.size() && std::fflush(f) == 0 && fsync(fileno(f)) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) {
    std::remove(tmp.c_str());
    throw InputError("cannot write '" + path + "': " + std::strerror(errno));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw InputError("cannot rename '" + tmp + "' to '" + path + "': " + std::strerror(errno));
  }
}

namespace {

void make_dirs(const std::string& dir) {
  std::string partial;
  std::stringstream ss(dir);
  std::string part;
  if (!dir.empty() && dir[0] == '/') partial = "/";
  while (std::getline(ss, part, '/')) {
    if (part.empty()) continue;
    partial += part + "/";
    if (mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST)
      throw InputError("option -output: cannot create directory '" + partial + "': " +
                       std::strerror(errno));
    struct stat st;
    if (stat(partial.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
      partial.pop_back();
      throw InputError("option -output: '" + partial + "' exists and is not a directory");
    }
  }
  if (access(dir.c_str(), W_OK) != 0)
    throw InputError("option -output: directory '" + dir + "' is not writable");
}

// The files a pfsinter run writes into its output directory (and their temporaries).
bool is_run_output(const std::string& name) {
  auto starts = [&](const char* p) { return name.rfind(p, 0) == 0; };
  auto ends = [&](const std::string& e) {
    return name.size() >= e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0;
  };
  const std::string base = ends(".tmp") ? name.substr(0, name.size() - 4) : name;
  return (starts("fields_") && (ends(".h5") || ends(".h5.tmp"))) || base == "fields.xmf" ||
         base == "timeseries.csv" || base == "grains.csv" || starts("checkpoint");
}

// A new run must not mix with another run's files: refuse, or remove them (-output_clear).
void claim_dir(const std::string& dir, bool clear) {
  namespace fs = std::filesystem;
  std::vector<fs::path> found;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (is_run_output(it->path().filename().string())) found.push_back(it->path());
  if (ec) throw InputError("option -output: cannot list '" + dir + "': " + ec.message());
  if (found.empty()) return;
  if (!clear) {
    std::sort(found.begin(), found.end());
    throw InputError("option -output: '" + dir + "' holds the output of an earlier run (" +
                     count_of(static_cast<long long>(found.size()), "file") + ", e.g. " +
                     found.front().filename().string() +
                     "); give a new directory, -output_clear to remove those files first, "
                     "or -restart to continue that run");
  }
  for (const auto& f : found) {
    fs::remove_all(f, ec);
    if (ec)
      throw InputError("option -output_clear: cannot remove '" + f.string() + "': " + ec.message());
  }
}

std::string step_name(PetscInt step) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "fields_%08lld.h5", static_cast<long long>(step));
  return buf;
}

}  // namespace

void Output::open(MPI_Comm comm, const std::string& dir, const Grid& g, OutputMode mode) {
  comm_ = comm;
  MPI_Comm_rank(comm, &rank_);
  dir_ = dir;
  if (dir_.empty()) return;
  // Rank 0 creates; every rank learns whether it worked, so all fail together.
  std::string err;
  if (rank_ == 0) {
    try {
      make_dirs(dir_);
      if (mode != OutputMode::Continue) claim_dir(dir_, mode == OutputMode::Clear);
    } catch (const InputError& e) {
      err = e.what();
    }
  }
  int len = static_cast<int>(err.size());
  MPI_Bcast(&len, 1, MPI_INT, 0, comm);
  err.resize(len);
  MPI_Bcast(err.data(), len, MPI_CHAR, 0, comm);
  if (!err.empty()) throw InputError(err);
  field_names_.clear();
  for (int s = 0; s < g.K; ++s) field_names_.push_back("phi_" + std::to_string(s));
  field_names_.push_back("phi_vapour");
  field_names_.push_back("mu");
  field_names_.push_back("c");
}

void require_space(MPI_Comm comm, const std::string& dir, const std::string& target, double bytes) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  double avail = 0;
  if (rank == 0) {
    struct statvfs st;
    avail = statvfs(dir.c_str(), &st) == 0 ? static_cast<double>(st.f_bavail) * st.f_frsize : 1e300;
  }
  MPI_Bcast(&avail, 1, MPI_DOUBLE, 0, comm);
  if (avail < bytes) {
    char buf[160];
    std::snprintf(buf, sizeof buf, " (disk full: %.0f bytes free, about %.0f needed); the files "
                  "already written are complete", avail, bytes);
    throw InputError("cannot write " + target + buf);
  }
}

void quiet_write(MPI_Comm comm, const std::string& target, const std::string& partial,
                 const std::function<PetscErrorCode()>& write) {
  H5E_auto2_t old_func = nullptr;
  void* old_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &old_func, &old_data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  const PetscErrorCode ierr = write();
  PetscPopErrorHandler();
  H5Eset_auto2(H5E_DEFAULT, old_func, old_data);
  int bad = ierr != 0, any = 0;
  MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, comm);
  if (!any) return;
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  if (rank == 0) std::remove(partial.c_str());
  throw InputError("cannot write " + target + " (disk full or the device failed); the files "
                   "already written are complete");
}

PetscErrorCode Output::write_fields(const Grid& g, const ModelParams& m, PetscInt step, double t,
                                    Vec U) {
  PetscFunctionBeginUser;
  if (dir_.empty()) PetscFunctionReturn(0);
  const std::string name = step_name(step), path = dir_ + "/" + name, tmp = path + ".tmp";
  // HDF5 cannot be trusted to fail cleanly on a full disk (a file left open crashes
  // MPI_Finalize), so check the space first; quiet_write catches the rest.
  const double cells = static_cast<double>(g.N[0]) * g.N[1] * g.N[2];
  require_space(comm_, dir_, path, 8.0 * cells * field_names_.size() * 1.05 + 65536.0);
  quiet_write(comm_, path, tmp, [&] { return write_fields_hdf5(g, m, t, U, tmp); });
  int ok = 1;
  if (rank_ == 0 && std::rename(tmp.c_str(), path.c_str()) != 0) ok = 0;
  PetscCallMPI(MPI_Bcast(&ok, 1, MPI_INT, 0, comm_));
  if (!ok) throw InputError("cannot rename '" + tmp + "' into place");
  frames_.emplace_back(t, name);
  if (rank_ == 0) write_xdmf(g);
  PetscFunctionReturn(0);
}

PetscErrorCode Output::write_fields_hdf5(const Grid& g, const ModelParams& m, double t, Vec U,
                                         const std::string& tmp) {
  PetscFunctionBeginUser;
  DM da1;
  Vec f[kFieldGroup];
  PetscCall(DMDACreateCompatibleDMDA(g.da, 1, &da1));
  for (Vec& x : f) PetscCall(DMCreateGlobalVector(da1, &x));
  PetscViewer v;
  PetscCall(PetscViewerHDF5Open(comm_, tmp.c_str(), FILE_MODE_WRITE, &v));
  // The file is closed on every path: an HDF5 file left open after a failed write (disk
  // full) makes MPI_Finalize crash when HDF5 tries to flush it there.
  PetscErrorCode ierr = write_field_datasets(g, m, t, U, f, v);
  const PetscErrorCode close = PetscViewerDestroy(&v);
  for (Vec& x : f) PetscCall(VecDestroy(&x));
  PetscCall(DMDestroy(&da1));
  PetscCall(ierr);
  PetscCall(close);
  PetscCallMPI(MPI_Barrier(comm_));
  PetscFunctionReturn(0);
}

PetscErrorCode Output::write_field_datasets(const Grid& g, const ModelParams& m, double t, Vec U,
                                            Vec f[kFieldGroup], PetscViewer v) {
  PetscFunctionBeginUser;
  const int K = g.K, n = K + 1, dof = g.dof();
  PetscInt nloc;
  PetscCall(VecGetLocalSize(f[0], &nloc));
  std::vector<double> ph(n);
  // The K slots, then the vapour, μ and c, kFieldGroup datasets per pass over the state: one
  // field per pass read every cache line of U for each of K + 3 fields (a frame of the 212
  // packing spent 0.7 s in these copies).
  const size_t nf = field_names_.size();
  for (size_t q0 = 0; q0 < nf; q0 += kFieldGroup) {
    const size_t nq = std::min<size_t>(kFieldGroup, nf - q0);
    const bool derived = q0 + nq > static_cast<size_t>(K);
    const PetscScalar* u;
    PetscScalar* a[kFieldGroup];
    PetscCall(VecGetArrayRead(U, &u));
    for (size_t r = 0; r < nq; ++r) PetscCall(VecGetArray(f[r], &a[r]));
    for (PetscInt c = 0; c < nloc; ++c) {
      const PetscScalar* uc = u + c * dof;
      double pv = 0, mu = 0;
      if (derived) {
        ph[0] = pv = vapour_fraction(uc, K);
        for (int s = 0; s < K; ++s) ph[1 + s] = uc[g.slot(s)];
        mu = model::mu_from_c(m, uc[g.conc()], model::h_solid(ph.data(), n));
      }
      for (size_t r = 0; r < nq; ++r) {
        const size_t q = q0 + r;
        a[r][c] = q < static_cast<size_t>(K) ? uc[g.slot(static_cast<int>(q))]
                  : q == static_cast<size_t>(K)     ? pv
                  : q == static_cast<size_t>(K) + 1 ? mu
                                                    : uc[g.conc()];
      }
    }
    PetscCall(VecRestoreArrayRead(U, &u));
    for (size_t r = 0; r < nq; ++r) {
      PetscCall(VecRestoreArray(f[r], &a[r]));
      PetscCall(PetscObjectSetName((PetscObject)f[r], field_names_[q0 + r].c_str()));
      PetscCall(VecView(f[r], v));
    }
  }
  PetscCall(PetscViewerHDF5WriteAttribute(v, nullptr, "time", PETSC_DOUBLE, &t));
  PetscFunctionReturn(0);
}

void Output::write_xdmf(const Grid& g) const {
  std::ostringstream o;
  o.precision(17);
  // Cell data on a 3D co-rectilinear mesh, slowest index first (z y x): node dimensions are
  // cells + 1. A 2D grid is one node layer at z = 0 ("1 ny+1 nx+1"), its cells the ny × nx
  // of the 2D datasets: ParaView then shows it in the x–y plane (as 2DCoRectMesh it put the
  // first two of "ny+1 nx+1" on its y and z axes, the grid in the y–z plane).
  const PetscInt nz = g.dim == 3 ? g.N[2] : 0;
  std::ostringstream dims, cdims;
  dims << nz + 1 << " " << g.N[1] + 1 << " " << g.N[0] + 1;
  if (g.dim == 3) cdims << g.N[2] << " ";
  cdims << g.N[1] << " " << g.N[0];
  o << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n"
    << "<Grid Name=\"fields\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto& fr : frames_) {
    o << " <Grid Name=\"mesh\" GridType=\"Uniform\">\n  <Time Value=\"" << fr.first << "\"/>\n"
      << "  <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"" << dims.str() << "\"/>\n"
      << "  <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n"
      << "   <DataItem Format=\"XML\" Dimensions=\"3\">0 0 0</DataItem>\n"
      << "   <DataItem Format=\"XML\" Dimensions=\"3\">" << g.dx << " " << g.dx << " " << g.dx
      << "</DataItem>\n"
      << "  </Geometry>\n";
    for (const auto& f : field_names_)
      o << "  <Attribute Name=\"" << f << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
        << "   <DataItem Format=\"HDF\" NumberType=\"Float\" Precision=\"8\" Dimensions=\""
        << cdims.str() << "\">" << fr.second << ":/" << f << "</DataItem>\n  </Attribute>\n";
    o << " </Grid>\n";
  }
  o << "</Grid>\n</Domain>\n</Xdmf>\n";
  write_file_atomic(dir_ + "/fields.xmf", o.str());
}

void Output::write_series(const SeriesRow& r) {
  if (dir_.empty()) return;
  std::ostringstream o;
  o.precision(17);
  o << r.step << "," << r.time << "," << r.dt << "," << r.limit << "," << r.solid_amount << ","
    << r.mass_drift << "," << r.neck << "," << r.centre_distance << "," << r.free_energy << ","
    << r.strain << "," << r.rigid_strain << "," << r.max_speed << "," << r.rrmse[0] << ","
    << r.rrmse[1] << "," << r.rrmse[2] << "," << r.limited_steps << "," << r.density << "," << r.grains << ","
    << r.contacts << "," << r.coordination << "," << r.coord_grains << "," << r.box_strain << ","
    << r.solve_seconds << "," << r.lsqr_iterations << "," << r.wall_seconds << ","
    << r.phases_max << "," << r.minor_fraction << "\n";
  series_text_ += o.str();
  if (rank_ != 0) return;
  write_file_atomic(dir_ + "/timeseries.csv",
                    "step,time,dt,dt_limit,solid_amount,mass_drift,neck,centre_distance,free_energy,"
                    "strain,rigid_strain,max_speed,rrmse_x,rrmse_y,rrmse_z,limited_steps,density,"
                    "grains,contacts,coordination,coord_grains,box_strain,solve_seconds,lsqr_iterations,"
                    "wall_seconds,phases_max,minor_fraction\n" +
                        series_text_);
}

std::string Output::save_state() const {
  std::ostringstream o;
  o.precision(17);
  o << "frames " << frames_.size() << "\n";
  for (const auto& f : frames_) o << f.first << " " << f.second << "\n";
  o << "series " << series_text_.size() << "\n" << series_text_;
  o << "grains " << grain_text_.size() << "\n" << grain_text_;
  return o.str();
}

void Output::load_state(std::istream& in, const std::string& file) {
  auto block = [&](const char* key, std::string* text) {
    std::string k;
    size_t n = 0;
    if (!(in >> k >> n) || k != key) throw InputError("checkpoint " + file + ": no '" + key + "' block");
    in.get();
    text->assign(n, '\0');
    if (n && !in.read(&(*text)[0], static_cast<std::streamsize>(n)))
      throw InputError("checkpoint " + file + ": '" + key + "' block truncated");
  };
  std::string k;
  size_t nf = 0;
  if (!(in >> k >> nf) || k != "frames") throw InputError("checkpoint " + file + ": no 'frames' block");
  frames_.clear();
  for (size_t i = 0; i < nf; ++i) {
    double t;
    std::string name;
    if (!(in >> t >> name)) throw InputError("checkpoint " + file + ": 'frames' block truncated");
    frames_.emplace_back(t, name);
  }
  block("series", &series_text_);
  block("grains", &grain_text_);
}

void Output::write_grains(const std::vector<GrainRow>& rows) {
  if (dir_.empty() || rank_ != 0) return;
  std::ostringstream o;
  o.precision(17);
  for (const auto& r : rows)
    o << r.time << "," << r.id << "," << r.x[0] << "," << r.x[1] << "," << r.x[2] << "," << r.v[0]
      << "," << r.v[1] << "," << r.v[2] << "," << r.mass << "," << r.contacts << "\n";
  grain_text_ += o.str();
  write_file_atomic(dir_ + "/grains.csv", "time,id,x,y,z,vx,vy,vz,mass,contacts\n" + grain_text_);
}

}  // namespace pfs
