#include "pfsinter/checkpoint.hpp"

#include <petscviewerhdf5.h>
#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace pfs {

namespace {

// 2: the run's settings (a restart must keep the physics), the contact-solve totals.
constexpr int kCheckpointVersion = 2;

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
    << "grid " << s.grid->N[0] << " " << s.grid->N[1] << " " << s.grid->N[2] << " " << s.grid->K
    << " " << s.grid->dim << "\n";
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

// A setting as a person reads it: numbers (stored with 17 digits) in the shortest form.
std::string shown(const std::string& v) {
  if (v.empty()) return "\"\"";
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (end == v.c_str() || *end != '\0') return v;
  char buf[40];
  std::snprintf(buf, sizeof buf, "%g", x);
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
      if (now_name == name && now_value != value)
        throw InputError("option -restart: the checkpoint was written with -" + name + " " +
                         shown(value) + ", this run has -" + name + " " + shown(now_value) +
                         "; a restart keeps the physics (it may change -ts_max_time, "
                         "-ts_max_steps and the output, series, monitor and checkpoint intervals)");
  }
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
  quiet_write(comm, final_dir, tmp + "/state.h5", [&]() -> PetscErrorCode {
    PetscFunctionBeginUser;
    PetscViewer v;
    PetscCall(PetscViewerHDF5Open(comm, (tmp + "/state.h5").c_str(), FILE_MODE_WRITE, &v));
    PetscCall(PetscObjectSetName((PetscObject)U, "state"));
    PetscCall(VecView(U, v));
    PetscCall(PetscViewerDestroy(&v));
    PetscFunctionReturn(0);
  });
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
  if (version != kCheckpointVersion)
    throw InputError("option -restart: " + meta_file + " is a version " + std::to_string(version) +
                     " checkpoint; this pfsinter reads version " + std::to_string(kCheckpointVersion));
  need_key(in, meta_file, "time");
  *t = read_num(in, meta_file, "time");
  need(in, meta_file, "step", step);
  PetscInt n[3];
  int K, dim;
  need(in, meta_file, "grid", &n[0]);
  if (!(in >> n[1] >> n[2] >> K >> dim)) throw InputError("checkpoint " + meta_file + ": malformed 'grid' line");
  const Grid& g = *s->grid;
  if (n[0] != g.N[0] || n[1] != g.N[1] || n[2] != g.N[2] || K != g.K || dim != g.dim) {
    std::ostringstream o;
    o << "option -restart: " << meta_file << " is for a " << n[0] << "x" << n[1] << "x" << n[2]
      << " grid with " << K << " slots; this run has " << g.N[0] << "x" << g.N[1] << "x" << g.N[2]
      << " with " << g.K;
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
  if (s->motion) PetscCall(s->motion->load_state(in, meta_file, g));
  s->output->load_state(in, meta_file);
  if (!std::ifstream(state_file)) throw InputError("option -restart: cannot read " + state_file);
  PetscViewer v;
  PetscCall(PetscViewerHDF5Open(PetscObjectComm((PetscObject)U), state_file.c_str(), FILE_MODE_READ, &v));
  PetscCall(PetscObjectSetName((PetscObject)U, "state"));
  PetscCall(VecLoad(U, v));
  PetscCall(PetscViewerDestroy(&v));
  PetscFunctionReturn(0);
}

}  // namespace pfs
