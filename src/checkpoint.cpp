#include "pfsinter/checkpoint.hpp"

#include <hdf5.h>
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "pfsinter/phases.hpp"

namespace pfs {

namespace {

// 2: the run's settings (a restart must keep the physics), the contact-solve totals.
// 3: the compact layout (issue 14): per cell N_max (value, grain id) pairs, the ids packed in
//    doubles (grid.hpp), and c; meta.txt's 'layout' line and state.h5's attributes name N_max,
//    the grain count and the dof. Version 2 and older stored K dense slots per cell.
constexpr int kCheckpointVersion = 3;
constexpr const char* kStateName = "state";

std::string step_dir(PetscInt step) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "checkpoint_%08lld", static_cast<long long>(step));
  return buf;
}

void remove_tree(const std::string& dir) {
  // Only our own two files live in a checkpoint directory.
  std::remove((dir + "/state.h5").c_str());
  std::remove((dir + "/meta.txt").c_str());
  std::remove(dir.c_str());
}

// Doubles are written with %.17g and read back with strtod, so NaN and inf survive (an
// istream cannot read "nan" back).
std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

double read_num(std::istream& in, const std::string& file, const char* what) {
  std::string tok;
  if (!(in >> tok)) throw InputError("checkpoint " + file + ": '" + what + "' is truncated");
  char* end = nullptr;
  const double v = std::strtod(tok.c_str(), &end);
  if (end == tok.c_str() || *end != '\0')
    throw InputError("checkpoint " + file + ": '" + what + "' holds '" + tok + "', not a number");
  return v;
}

std::string stepper_state(const Stepper& s, PetscInt step, double t) {
  std::ostringstream o;
  o << "pfsinter_checkpoint " << kCheckpointVersion << "\n"
    << "time " << num(t) << "\nstep " << step << "\n"
    << "grid " << s.grid->N[0] << " " << s.grid->N[1] << " " << s.grid->N[2] << " "
    << s.grid->dim << "\n"
    << "layout " << s.grid->nmax << " " << s.grid->n_grains << " " << s.grid->dof() << "\n";
  // The settings that made the run: a restart must not change the physics.
  o << "settings " << s.settings.size() << "\n";
  for (const auto& [name, value] : s.settings) o << name << " " << value.size() << " " << value << "\n";
  o << "counters " << num(s.solid0) << " " << num(s.max_mass_drift) << " " << num(s.max_violation)
    << " " << s.last_output_step << " " << num(s.L0) << " " << num(s.axis0[0]) << " "
    << num(s.axis0[1]) << " " << num(s.axis0[2]) << " " << s.limited_steps << " "
    << s.total_rejections << " " << num(s.reject_scale) << " " << s.rhs_calls << " "
    << (s.nan_injected ? 1 : 0) << " " << num(s.box0) << " " << num(s.time_lsqr) << " "
    << num(s.time_linear) << " " << s.lsqr_iterations << " " << num(s.rrmse_max[0]) << " "
    << num(s.rrmse_max[1]) << " " << num(s.rrmse_max[2]) << "\n"
    << "motion_report " << num(s.motion_report.max_speed) << " "
    << num(s.motion_report.limit_factor) << " " << num(s.motion_report.rrmse[0]) << " "
    << num(s.motion_report.rrmse[1]) << " " << num(s.motion_report.rrmse[2]) << "\n";
  return o.str();
}

template <class T>
void need(std::istream& in, const std::string& file, const char* key, T* first) {
  std::string k;
  if (!(in >> k) || k != key || !(in >> *first))
    throw InputError("checkpoint " + file + ": missing or malformed '" + key + "' line");
}

void need_key(std::istream& in, const std::string& file, const char* key) {
  std::string k;
  if (!(in >> k) || k != key)
    throw InputError("checkpoint " + file + ": missing or malformed '" + key + "' line");
}

// Options a restart may change: when the run ends, what it writes and how often. Everything
// else (scene, model, numerics) must equal the checkpoint's, or the series would continue
// with other physics.
bool may_change_on_restart(const std::string& name) {
  static const char* safe[] = {"ts_max_time", "ts_max_steps", "output", "output_clear",
                               "output_interval", "series_interval", "series_dt",
                               "monitor_interval", "checkpoint_interval", "restart",
                               "allow_unused_options"};
  for (const char* s : safe)
    if (name == s) return true;
  return false;
}

// A setting as a person reads it: numbers (stored with 17 digits) in the shortest form, or
// with all 17 where the short form would not show a difference (32/12 against 2.66667).
std::string shown(const std::string& v, bool all_digits = false) {
  if (v.empty()) return "\"\"";
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (end == v.c_str() || *end != '\0') return v;
  char buf[40];
  std::snprintf(buf, sizeof buf, all_digits ? "%.17g" : "%g", x);
  return buf;
}

void check_settings(std::istream& in, const std::string& file, const Stepper& s) {
  size_t n = 0;
  need(in, file, "settings", &n);
  for (size_t i = 0; i < n; ++i) {
    std::string name;
    size_t len = 0;
    if (!(in >> name >> len) || in.get() != ' ')
      throw InputError("checkpoint " + file + ": settings record " + std::to_string(i) + " is malformed");
    std::string value(len, '\0');
    if (len && !in.read(&value[0], static_cast<std::streamsize>(len)))
      throw InputError("checkpoint " + file + ": settings record " + std::to_string(i) + " is truncated");
    if (may_change_on_restart(name)) continue;
    for (const auto& [now_name, now_value] : s.settings)
      if (now_name == name && now_value != value) {
        const bool all = shown(value) == shown(now_value);
        throw InputError("option -restart: the checkpoint was written with -" + name + " " +
                         shown(value, all) + ", this run has -" + name + " " + shown(now_value, all) +
                         "; a restart keeps the physics (it may change -ts_max_time, "
                         "-ts_max_steps and the output, series, monitor and checkpoint intervals)");
      }
  }
}

// state.h5: the state vector as one float64 dataset "state" [(N2,) N1, N0, dof] (this rank's
// owned box written straight from U, collectively on several ranks), attributes nmax and
// n_grains; one fsync before the directory is renamed into place.
PetscErrorCode write_state(const Grid& g, Vec U, const std::string& path) {
  PetscFunctionBeginUser;
  MPI_Comm comm = PetscObjectComm((PetscObject)U);
  int rank;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  Box b;
  PetscCall(grid_box(g, &b));
  hsize_t dims[4], off[4], cnt[4];
  const int r = h5::cell_box(g, b, g.dof(), dims, off, cnt);
  const PetscScalar* u;
  PetscCall(VecGetArrayRead(U, &u));
  bool ok;
  {
    h5::Id file(h5::create_file(comm, path), H5Fclose);
    h5::Id xfer(h5::transfer(comm), H5Pclose);
    h5::Id d;
    ok = file.ok() && xfer.ok();
    if (ok) {
      d.assign(h5::create_dataset(file.get(), kStateName, H5T_NATIVE_DOUBLE, r, dims), H5Dclose);
      const int nmax = g.nmax;
      const long long ng = g.n_grains;
      ok = d.ok() && h5::write_attribute(file.get(), "nmax", H5T_NATIVE_INT, &nmax) >= 0 &&
           h5::write_attribute(file.get(), "n_grains", H5T_NATIVE_LLONG, &ng) >= 0;
    }
    int all = ok ? 1 : 0;  // the write is collective: all ranks make it, or none
    MPI_Allreduce(MPI_IN_PLACE, &all, 1, MPI_INT, MPI_MIN, comm);
    ok = all != 0;
    if (ok) {
      h5::Id fs(H5Dget_space(d.get()), H5Sclose), ms(H5Screate_simple(r, cnt, nullptr), H5Sclose);
      ok = fs.ok() && ms.ok() &&
           H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, off, nullptr, cnt, nullptr) >= 0 &&
           H5Dwrite(d.get(), H5T_NATIVE_DOUBLE, ms.get(), fs.get(), xfer.get(), u) >= 0;
    }
    bool closed = d.reset() >= 0;
    closed = xfer.reset() >= 0 && closed;
    closed = file.reset() >= 0 && closed;
    ok = ok && closed;
  }
  PetscCall(VecRestoreArrayRead(U, &u));
  if (ok && rank == 0) ok = sync_file(path);
  PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write %s", path.c_str());
  PetscFunctionReturn(0);
}

// Reads state.h5 into U: InputError naming the file when it cannot be read, when its dataset is
// not [(N2,) N1, N0, dof] of this layout, when a value is not finite, or when its cells' grain
// ids are not a layout's (not whole, not ascending, or not grains of this scene).
PetscErrorCode read_state(const Grid& g, Vec U, const std::string& path) {
  PetscFunctionBeginUser;
  MPI_Comm comm = PetscObjectComm((PetscObject)U);
  Box b;
  PetscCall(grid_box(g, &b));
  hsize_t dims[4], off[4], cnt[4];
  const int r = h5::cell_box(g, b, g.dof(), dims, off, cnt);
  std::string why;  // the same on every rank: each step below is collective
  PetscScalar* u;
  PetscCall(VecGetArray(U, &u));
  H5E_auto2_t old_func = nullptr;
  void* old_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &old_func, &old_data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  {
    h5::Id file(h5::open_file(comm, path), H5Fclose);
    h5::Id xfer(h5::transfer(comm), H5Pclose);
    h5::Id d;
    if (!file.ok() || !xfer.ok()) why = "not an HDF5 file";
    if (why.empty() && H5Lexists(file.get(), kStateName, H5P_DEFAULT) <= 0)
      why = "no dataset 'state'";
    if (why.empty()) {
      d.assign(H5Dopen2(file.get(), kStateName, H5P_DEFAULT), H5Dclose);
      h5::Id fs(H5Dget_space(d.get()), H5Sclose);
      hsize_t have[8] = {0};
      const int hr = fs.ok() ? H5Sget_simple_extent_ndims(fs.get()) : -1;
      if (hr >= 0 && hr <= 8) H5Sget_simple_extent_dims(fs.get(), have, nullptr);
      bool same = hr == r;
      for (int i = 0; same && i < r; ++i) same = have[i] == dims[i];
      int nmax = -1;
      long long ng = -1;
      h5::read_attribute(file.get(), "nmax", H5T_NATIVE_INT, &nmax);
      h5::read_attribute(file.get(), "n_grains", H5T_NATIVE_LLONG, &ng);
      if (!same || nmax != g.nmax || ng != static_cast<long long>(g.n_grains)) {
        std::ostringstream o;
        o << "its state is ";
        for (int i = 0; i < hr && i < 8; ++i) o << (i ? "x" : "") << have[i];
        o << " values";
        if (nmax >= 0) o << " (N_max " << nmax << ", " << ng << " grains)";
        else o << " without N_max (a dense-layout state)";
        o << ", not the " << g.dof() << " dof per cell of N_max " << g.nmax << " and " << g.n_grains
          << " grains";
        why = o.str();
      }
    }
    if (why.empty()) {
      h5::Id fs(H5Dget_space(d.get()), H5Sclose), ms(H5Screate_simple(r, cnt, nullptr), H5Sclose);
      const bool ok = fs.ok() && ms.ok() &&
                      H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, off, nullptr, cnt, nullptr) >= 0 &&
                      H5Dread(d.get(), H5T_NATIVE_DOUBLE, ms.get(), fs.get(), xfer.get(), u) >= 0;
      int all = ok ? 1 : 0;
      MPI_Allreduce(MPI_IN_PLACE, &all, 1, MPI_INT, MPI_MIN, comm);
      if (!all) why = "its state cannot be read (truncated?)";
    }
  }
  H5Eset_auto2(H5E_DEFAULT, old_func, old_data);
  if (why.empty()) {
    // A non-finite state (its ids could not even be decoded) is refused here, before any use.
    long long bad = 0;
    const PetscInt nloc = b.owned_cells() * g.dof();
    for (PetscInt i = 0; i < nloc; ++i) bad += !std::isfinite(u[i]);
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPI_LONG_LONG, MPI_SUM, comm));
    if (bad) why = "its state is not finite (" + count_of(bad, "value") + ")";
  }
  if (why.empty()) {
    // Every id word whole (up to an implicit solve's round-off) and below 2^51; the ids it
    // decodes ascending and among the scene's grains.
    const int dof = g.dof(), W = g.id_words();
    long long bad = 0;
    for (PetscInt c = 0; c < b.owned_cells(); ++c) {
      const PetscScalar* uc = u + c * dof;
      bool ok = true;
      for (int w = 0; w < W && ok; ++w) {
        const double x = uc[g.id_word(w)];
        ok = x >= 0 && x < 2251799813685248.0 && std::fabs(x - std::rint(x)) < 0.25;
      }
      if (ok) {
        int ids[kMaxPhases];
        const int n = read_ids(g, uc, ids);
        for (int k = 0; k < n && ok; ++k) ok = ids[k] < g.n_grains && (k == 0 || ids[k] > ids[k - 1]);
      }
      bad += !ok;
    }
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPI_LONG_LONG, MPI_SUM, comm));
    if (bad)
      why = count_of(bad, "cell") + " hold grain ids that are not this layout's (not whole, not "
            "ascending, or not among the scene's " + std::to_string(g.n_grains) + " grains)";
  }
  PetscCall(VecRestoreArray(U, &u));
  if (!why.empty()) throw InputError("option -restart: " + path + ": " + why);
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode checkpoint_write(Stepper* s, Vec U, PetscInt step, double t) {
  PetscFunctionBeginUser;
  const std::string& out = s->output->dir();
  if (out.empty()) PetscFunctionReturn(0);
  MPI_Comm comm = PetscObjectComm((PetscObject)U);
  int rank;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  const std::string name = step_dir(step), final_dir = out + "/" + name, tmp = final_dir + ".tmp";
  int ok = 1;
  if (rank == 0) {
    remove_tree(tmp);
    ok = mkdir(tmp.c_str(), 0755) == 0;
  }
  PetscCallMPI(MPI_Bcast(&ok, 1, MPI_INT, 0, comm));
  if (!ok) throw InputError("cannot create the checkpoint directory " + tmp);
  PetscInt nglob;
  PetscCall(VecGetSize(U, &nglob));
  require_space(comm, out, final_dir, 8.0 * nglob * 1.05 + 65536.0);
  quiet_write(comm, final_dir, tmp + "/state.h5",
              [&]() -> PetscErrorCode { return write_state(*s->grid, U, tmp + "/state.h5"); });
  if (rank == 0) {
    std::string meta = stepper_state(*s, step, t);
    if (s->motion) meta += s->motion->save_state();
    meta += s->output->save_state();
    write_file_atomic(tmp + "/meta.txt", meta);
    // Rename the finished directory into place, then point checkpoint.latest at it.
    remove_tree(final_dir);
    if (std::rename(tmp.c_str(), final_dir.c_str()) != 0)
      throw InputError("cannot rename " + tmp + " to " + final_dir);
    std::string previous;
    std::ifstream latest(out + "/checkpoint.latest");
    if (latest) std::getline(latest, previous);
    write_file_atomic(out + "/checkpoint.latest", name + "\n");
    if (!previous.empty() && previous != name) remove_tree(out + "/" + previous);
  }
  PetscCallMPI(MPI_Barrier(comm));
  PetscFunctionReturn(0);
}

PetscErrorCode checkpoint_read_impl(const std::string& dir_in, Stepper* s, Vec U, PetscInt* step,
                                   double* t);

PetscErrorCode checkpoint_read(const std::string& dir, Stepper* s, Vec U, PetscInt* step, double* t) {
  PetscFunctionBeginUser;
  try {
    PetscCall(checkpoint_read_impl(dir, s, U, step, t));
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.rfind("option -restart", 0) == 0) throw;
    throw InputError("option -restart: " + what);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode checkpoint_read_impl(const std::string& dir_in, Stepper* s, Vec U, PetscInt* step,
                                   double* t) {
  PetscFunctionBeginUser;
  std::string dir = dir_in;
  {
    std::ifstream latest(dir + "/checkpoint.latest");
    std::string name;
    if (latest && std::getline(latest, name) && !name.empty()) dir += "/" + name;
  }
  const std::string meta_file = dir + "/meta.txt", state_file = dir + "/state.h5";
  std::ifstream in(meta_file);
  if (!in) throw InputError("option -restart: cannot read checkpoint " + meta_file);
  std::string magic;
  int version = 0;
  if (!(in >> magic >> version) || magic != "pfsinter_checkpoint")
    throw InputError("option -restart: " + meta_file + " is not a pfsinter checkpoint");
  if (version < kCheckpointVersion && version >= 1)
    throw InputError("option -restart: " + meta_file + " is a version " + std::to_string(version) +
                     " checkpoint of the dense layout (K slots per cell); this pfsinter stores "
                     "(value, grain id) pairs per cell and reads version " +
                     std::to_string(kCheckpointVersion) + " only");
  if (version != kCheckpointVersion)
    throw InputError("option -restart: " + meta_file + " is a version " + std::to_string(version) +
                     " checkpoint; this pfsinter reads version " + std::to_string(kCheckpointVersion));
  need_key(in, meta_file, "time");
  *t = read_num(in, meta_file, "time");
  need(in, meta_file, "step", step);
  PetscInt n[3];
  int dim;
  need(in, meta_file, "grid", &n[0]);
  if (!(in >> n[1] >> n[2] >> dim)) throw InputError("checkpoint " + meta_file + ": malformed 'grid' line");
  const Grid& g = *s->grid;
  if (n[0] != g.N[0] || n[1] != g.N[1] || n[2] != g.N[2] || dim != g.dim) {
    std::ostringstream o;
    o << "option -restart: " << meta_file << " is for a " << dim << "D " << n[0] << "x" << n[1]
      << "x" << n[2] << " grid; this run has a " << g.dim << "D " << g.N[0] << "x" << g.N[1]
      << "x" << g.N[2] << " grid";
    throw InputError(o.str());
  }
  int nmax = 0, dof = 0;
  PetscInt grains = 0;
  need(in, meta_file, "layout", &nmax);
  if (!(in >> grains >> dof)) throw InputError("checkpoint " + meta_file + ": malformed 'layout' line");
  if (nmax != g.nmax || grains != g.n_grains || dof != g.dof()) {
    std::ostringstream o;
    o << "option -restart: " << meta_file << " stores N_max " << nmax << " (value, grain) pairs per "
      << "cell for " << grains << " grains (" << dof << " dof); this run has N_max " << g.nmax
      << " for " << g.n_grains << " grains (" << g.dof() << " dof)";
    throw InputError(o.str());
  }
  check_settings(in, meta_file, *s);
  need_key(in, meta_file, "counters");
  const char* c = "counters";
  s->solid0 = read_num(in, meta_file, c);
  s->max_mass_drift = read_num(in, meta_file, c);
  s->max_violation = read_num(in, meta_file, c);
  in >> s->last_output_step;
  s->L0 = read_num(in, meta_file, c);
  for (int d = 0; d < 3; ++d) s->axis0[d] = read_num(in, meta_file, c);
  int nan_injected = 0;
  in >> s->limited_steps >> s->total_rejections;
  s->reject_scale = read_num(in, meta_file, c);
  in >> s->rhs_calls >> nan_injected;
  s->nan_injected = nan_injected != 0;
  s->box0 = read_num(in, meta_file, c);
  s->time_lsqr = read_num(in, meta_file, c);
  s->time_linear = read_num(in, meta_file, c);
  in >> s->lsqr_iterations;
  for (int d = 0; d < 3; ++d) s->rrmse_max[d] = read_num(in, meta_file, c);
  need_key(in, meta_file, "motion_report");
  const char* mr = "motion_report";
  s->motion_report.max_speed = read_num(in, meta_file, mr);
  s->motion_report.limit_factor = read_num(in, meta_file, mr);
  for (int d = 0; d < 3; ++d) s->motion_report.rrmse[d] = read_num(in, meta_file, mr);
  if (!in) throw InputError("checkpoint " + meta_file + ": malformed counters");
  if (s->motion) PetscCall(s->motion->load_state(in, meta_file));
  s->output->load_state(in, meta_file);
  if (!std::ifstream(state_file)) throw InputError("option -restart: cannot read " + state_file);
  PetscCall(read_state(g, U, state_file));
  PetscFunctionReturn(0);
}

}  // namespace pfs
