#include "pfsinter/output.hpp"

#include <fcntl.h>
#include <hdf5.h>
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
#include "pfsinter/phases.hpp"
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

void Output::open(MPI_Comm comm, const std::string& dir, OutputMode mode) {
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

namespace h5 {

namespace {

// The file access list of comm: MPI-IO on several ranks, the default (POSIX) driver on one.
bool file_access(MPI_Comm comm, Id* fapl) {
  int size = 1;
  MPI_Comm_size(comm, &size);
  fapl->assign(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  return fapl->ok() && (size == 1 || H5Pset_fapl_mpio(fapl->get(), comm, MPI_INFO_NULL) >= 0);
}

}  // namespace

hid_t create_file(MPI_Comm comm, const std::string& path) {
  Id fapl;
  if (!file_access(comm, &fapl)) return -1;
  return H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get());
}

hid_t open_file(MPI_Comm comm, const std::string& path) {
  Id fapl;
  if (!file_access(comm, &fapl)) return -1;
  return H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get());
}

hid_t transfer(MPI_Comm comm) {
  int size = 1;
  MPI_Comm_size(comm, &size);
  const hid_t x = H5Pcreate(H5P_DATASET_XFER);
  if (x >= 0 && size > 1 && H5Pset_dxpl_mpio(x, H5FD_MPIO_COLLECTIVE) < 0) {
    H5Pclose(x);
    return -1;
  }
  return x;
}

int cell_box(const Grid& g, const Box& b, int comps, hsize_t dims[4], hsize_t off[4],
             hsize_t cnt[4]) {
  int r = 0;
  for (int d = g.dim - 1; d >= 0; --d, ++r) {  // slowest first: (z,) y, x
    dims[r] = static_cast<hsize_t>(g.N[d]);
    off[r] = static_cast<hsize_t>(b.xs[d]);
    cnt[r] = static_cast<hsize_t>(b.xm[d]);
  }
  if (comps > 0) {
    dims[r] = cnt[r] = static_cast<hsize_t>(comps);
    off[r++] = 0;
  }
  return r;
}

hid_t create_dataset(hid_t file, const char* name, hid_t type, int rank, const hsize_t* dims) {
  Id space(H5Screate_simple(rank, dims, nullptr), H5Sclose);
  Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (!space.ok() || !dcpl.ok()) return -1;
  // No fill values: every element is written once, by the data.
  if (H5Pset_layout(dcpl.get(), H5D_CONTIGUOUS) < 0 ||
      H5Pset_alloc_time(dcpl.get(), H5D_ALLOC_TIME_EARLY) < 0 ||
      H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_NEVER) < 0)
    return -1;
  return H5Dcreate2(file, name, type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT);
}

herr_t write_attribute(hid_t obj, const char* name, hid_t type, const void* value) {
  Id space(H5Screate(H5S_SCALAR), H5Sclose);
  if (!space.ok()) return -1;
  Id attr(H5Acreate2(obj, name, type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.ok() || H5Awrite(attr.get(), type, value) < 0) return -1;
  return attr.reset();
}

herr_t read_attribute(hid_t obj, const char* name, hid_t type, void* value) {
  if (H5Aexists(obj, name) <= 0) return -1;
  Id attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  if (!attr.ok() || H5Aread(attr.get(), type, value) < 0) return -1;
  return attr.reset();
}

}  // namespace h5

namespace {

// Bytes per cell of a frame: label, φ_V, μ, c and the N_max (value, id) pairs.
double frame_bytes_per_cell(const Grid& g) { return 4.0 + 3 * 8.0 + g.nmax * 12.0; }

// One slab's worth of every dataset: units [u0, u0 + nu) of the rank's owned box, a unit
// being a z-plane (3D) or a y-row (2D) of it, so a slab's cells are contiguous in U.
struct FrameBuffers {
  std::vector<int> label, ids;
  std::vector<double> scalar[3], values;  // φ_V, μ, c; the pairs' values
};

void fill_slab(const Grid& g, const ModelParams& m, const PetscScalar* u, PetscInt c0, PetscInt nc,
               FrameBuffers* f) {
  const int dof = g.dof(), nmax = g.nmax;
  int ids[kMaxPhases];
  double ph[kMaxPhases + 1];
  for (PetscInt q = 0; q < nc; ++q) {
    const PetscScalar* uc = u + (c0 + q) * dof;
    const int n = read_ids(g, uc, ids);
    int label = -1;
    double best = 0;  // the largest φ > 0 (the first, i.e. lowest id, on a tie)
    ph[0] = vapour_fraction(uc, nmax);
    for (int k = 0; k < nmax; ++k) {
      const double v = uc[g.value(k)];
      f->values[q * nmax + k] = v;
      f->ids[q * nmax + k] = k < n ? ids[k] : -1;
      if (k < n) {
        ph[1 + k] = v;
        if (v > best) best = v, label = ids[k];
      }
    }
    f->label[q] = label;
    f->scalar[0][q] = ph[0];
    // Empty entries are 0 and add nothing to h_S: the entries in use suffice.
    f->scalar[1][q] = model::mu_from_c(m, uc[g.conc()], model::h_solid(ph, n + 1));
    f->scalar[2][q] = uc[g.conc()];
  }
}

// Writes rows [r0, r0 + nr) of the slowest dimension of this rank's box (nr = 0: nothing, but
// takes part in the collective write) of dataset `d` from `buf`.
herr_t write_slab(hid_t d, hid_t type, hid_t xfer, int rank, const hsize_t* off,
                  const hsize_t* cnt, hsize_t r0, hsize_t nr, const void* buf) {
  hsize_t o[4], c[4];
  for (int i = 0; i < rank; ++i) o[i] = off[i], c[i] = cnt[i];
  o[0] += r0;
  c[0] = nr;
  h5::Id fs(H5Dget_space(d), H5Sclose);
  if (!fs.ok()) return -1;
  if (nr == 0) {
    const hsize_t one = 1;
    h5::Id ms(H5Screate_simple(1, &one, nullptr), H5Sclose);
    if (!ms.ok() || H5Sselect_none(ms.get()) < 0 || H5Sselect_none(fs.get()) < 0) return -1;
    return H5Dwrite(d, type, ms.get(), fs.get(), xfer, buf);
  }
  h5::Id ms(H5Screate_simple(rank, c, nullptr), H5Sclose);
  if (!ms.ok() || H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, o, nullptr, c, nullptr) < 0)
    return -1;
  return H5Dwrite(d, type, ms.get(), fs.get(), xfer, buf);
}

}  // namespace

bool sync_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return false;
  const bool ok = fsync(fd) == 0;
  return ::close(fd) == 0 && ok;
}

PetscErrorCode Output::write_fields(const Grid& g, const ModelParams& m, PetscInt step, double t,
                                    Vec U) {
  PetscFunctionBeginUser;
  if (dir_.empty()) PetscFunctionReturn(0);
  const std::string name = step_name(step), path = dir_ + "/" + name, tmp = path + ".tmp";
  // HDF5 cannot be trusted to fail cleanly on a full disk (a file left open crashes
  // MPI_Finalize), so check the space first; quiet_write catches the rest.
  const double cells = static_cast<double>(g.N[0]) * g.N[1] * g.N[2];
  require_space(comm_, dir_, path, frame_bytes_per_cell(g) * cells * 1.05 + 65536.0);
  quiet_write(comm_, path, tmp, [&] { return write_fields_hdf5(g, m, t, U, tmp); });
  int ok = 1;
  if (rank_ == 0 && std::rename(tmp.c_str(), path.c_str()) != 0) ok = 0;
  PetscCallMPI(MPI_Bcast(&ok, 1, MPI_INT, 0, comm_));
  if (!ok) throw InputError("cannot rename '" + tmp + "' into place");
  frames_.emplace_back(t, name);
  if (rank_ == 0) write_xdmf(g);
  PetscFunctionReturn(0);
}

// The write path (issue 14). PETSc's VecView, used before, wrote each field as its own
// chunked dataset through MPI-IO (also on one rank) and flushed the file globally after each
// (H5Fflush → MPI_File_sync: K + 3 syncs a frame), each field first copied out of U into a
// 1-dof vector. Here: one pass over U fills slab buffers of all six datasets; each dataset is
// contiguous, allocated at creation without a fill pass, and written with one call per slab
// (collective MPI-IO on several ranks, plain POSIX writes on one); one fsync of the finished
// file, before the rename, keeps a frame under its final name durable.
PetscErrorCode Output::write_fields_hdf5(const Grid& g, const ModelParams& m, double t, Vec U,
                                         const std::string& tmp) {
  PetscFunctionBeginUser;
  Box b;
  PetscCall(grid_box(g, &b));
  // Slabs of whole units (z-planes in 3D, y-rows in 2D) of the owned box.
  const int slow = g.dim - 1;
  const PetscInt units = b.xm[slow], unit_cells = b.owned_cells() / std::max<PetscInt>(units, 1);
  const PetscInt per_slab = std::max<PetscInt>(1, kSlabCells / std::max<PetscInt>(unit_cells, 1));
  PetscInt slabs = (units + per_slab - 1) / per_slab;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &slabs, 1, MPIU_INT, MPI_MAX, comm_));
  const size_t cap = static_cast<size_t>(std::min(units, per_slab) * unit_cells);
  FrameBuffers f;
  f.label.resize(cap);
  for (auto& s : f.scalar) s.resize(cap);
  f.values.resize(cap * g.nmax);
  f.ids.resize(cap * g.nmax);

  hsize_t dims1[4], off1[4], cnt1[4], dimsP[4], offP[4], cntP[4];
  const int r1 = h5::cell_box(g, b, 0, dims1, off1, cnt1);
  const int rP = h5::cell_box(g, b, g.nmax, dimsP, offP, cntP);
  const PetscScalar* u = nullptr;
  PetscCall(VecGetArrayRead(U, &u));
  bool ok;
  {
    h5::Id file(h5::create_file(comm_, tmp), H5Fclose);
    h5::Id xfer(h5::transfer(comm_), H5Pclose);
    ok = file.ok() && xfer.ok();
    // Creation is collective: every rank creates every dataset and attribute, in one order.
    h5::Id dlabel, dscalar[3], dvalues, dids;
    if (ok) {
      dlabel.assign(h5::create_dataset(file.get(), FrameLayout::kLabel, H5T_NATIVE_INT, r1, dims1),
                    H5Dclose);
      for (int s = 0; s < 3; ++s)
        dscalar[s].assign(h5::create_dataset(file.get(), FrameLayout::kScalars[s],
                                             H5T_NATIVE_DOUBLE, r1, dims1), H5Dclose);
      dvalues.assign(h5::create_dataset(file.get(), FrameLayout::kValues, H5T_NATIVE_DOUBLE, rP,
                                        dimsP), H5Dclose);
      dids.assign(h5::create_dataset(file.get(), FrameLayout::kIds, H5T_NATIVE_INT, rP, dimsP),
                  H5Dclose);
      ok = dlabel.ok() && dscalar[0].ok() && dscalar[1].ok() && dscalar[2].ok() && dvalues.ok() &&
           dids.ok();
    }
    if (ok) {
      const int nmax = g.nmax;
      const long long ng = g.n_grains;
      const double dx = g.dx;
      ok = h5::write_attribute(file.get(), "time", H5T_NATIVE_DOUBLE, &t) >= 0 &&
           h5::write_attribute(file.get(), "nmax", H5T_NATIVE_INT, &nmax) >= 0 &&
           h5::write_attribute(file.get(), "n_grains", H5T_NATIVE_LLONG, &ng) >= 0 &&
           h5::write_attribute(file.get(), "dx", H5T_NATIVE_DOUBLE, &dx) >= 0;
    }
    // Every rank makes `slabs` rounds of collective writes (a rank whose box is used up
    // writes an empty selection), and a failed write does not end a rank's rounds early:
    // no rank may wait in a collective call that the others never make.
    bool wrote = ok;
    int all_ok = ok ? 1 : 0;
    MPI_Allreduce(MPI_IN_PLACE, &all_ok, 1, MPI_INT, MPI_MIN, comm_);
    ok = all_ok != 0;
    for (PetscInt k = 0; ok && k < slabs; ++k) {
      const PetscInt u0 = std::min(units, k * per_slab), nu = std::min(units, u0 + per_slab) - u0;
      fill_slab(g, m, u, u0 * unit_cells, nu * unit_cells, &f);
      const hsize_t r0 = static_cast<hsize_t>(u0), nr = static_cast<hsize_t>(nu);
      wrote = write_slab(dlabel.get(), H5T_NATIVE_INT, xfer.get(), r1, off1, cnt1, r0, nr,
                         f.label.data()) >= 0 && wrote;
      for (int s = 0; s < 3; ++s)
        wrote = write_slab(dscalar[s].get(), H5T_NATIVE_DOUBLE, xfer.get(), r1, off1, cnt1, r0,
                           nr, f.scalar[s].data()) >= 0 && wrote;
      wrote = write_slab(dvalues.get(), H5T_NATIVE_DOUBLE, xfer.get(), rP, offP, cntP, r0, nr,
                         f.values.data()) >= 0 && wrote;
      wrote = write_slab(dids.get(), H5T_NATIVE_INT, xfer.get(), rP, offP, cntP, r0, nr,
                         f.ids.data()) >= 0 && wrote;
    }
    // Close the datasets, then the file (collective); a failed close is a failed write.
    bool closed = dlabel.reset() >= 0;
    for (auto& d : dscalar) closed = d.reset() >= 0 && closed;
    closed = dvalues.reset() >= 0 && closed;
    closed = dids.reset() >= 0 && closed;
    closed = xfer.reset() >= 0 && closed;
    closed = file.reset() >= 0 && closed;
    ok = ok && wrote && closed;
  }
  PetscCall(VecRestoreArrayRead(U, &u));
  // One fsync of the finished file before it is renamed into place (rank 0; quiet_write
  // makes every rank fail with it).
  if (ok && rank_ == 0) ok = sync_file(tmp);
  PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write %s", tmp.c_str());
  PetscFunctionReturn(0);
}

void Output::write_xdmf(const Grid& g) const {
  std::ostringstream o;
  o.precision(17);
  // Cell data on a 3D co-rectilinear mesh, slowest index first (z y x): node dimensions are
  // cells + 1. A 2D grid is one node layer at z = 0 ("1 ny+1 nx+1"), its cells the ny × nx
  // of the 2D datasets: ParaView then shows it in the x–y plane (as 2DCoRectMesh it put the
  // first two of "ny+1 nx+1" on its y and z axes, the grid in the y–z plane).
  // Shown: the grains (label) and the surface (phi_vapour), μ and c; the stored pairs (phi,
  // grain: one more dimension) stay in the HDF5 files.
  const PetscInt nz = g.dim == 3 ? g.N[2] : 0;
  std::ostringstream dims, cdims;
  dims << nz + 1 << " " << g.N[1] + 1 << " " << g.N[0] + 1;
  if (g.dim == 3) cdims << g.N[2] << " ";
  cdims << g.N[1] << " " << g.N[0];
  struct Shown {
    const char* name;
    const char* type;
    int precision;
  };
  const Shown shown[] = {{FrameLayout::kLabel, "Int", 4},
                         {FrameLayout::kScalars[0], "Float", 8},
                         {FrameLayout::kScalars[1], "Float", 8},
                         {FrameLayout::kScalars[2], "Float", 8}};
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
    for (const auto& f : shown)
      o << "  <Attribute Name=\"" << f.name << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
        << "   <DataItem Format=\"HDF\" NumberType=\"" << f.type << "\" Precision=\""
        << f.precision << "\" Dimensions=\"" << cdims.str() << "\">" << fr.second << ":/"
        << f.name << "</DataItem>\n  </Attribute>\n";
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
