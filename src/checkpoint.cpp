#include "pfsinter/checkpoint.hpp"

#include <petscviewerhdf5.h>
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <sstream>

namespace pfs {

namespace {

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

std::string stepper_state(const Stepper& s, PetscInt step, double t) {
  std::ostringstream o;
  o.precision(17);
  o << "pfsinter_checkpoint 1\n"
    << "time " << t << "\nstep " << step << "\n"
    << "grid " << s.grid->N[0] << " " << s.grid->N[1] << " " << s.grid->N[2] << " " << s.grid->K
    << " " << s.grid->dim << "\n"
    << "counters " << s.solid0 << " " << s.max_mass_drift << " " << s.max_violation << " "
    << s.last_output_step << " " << s.L0 << " " << s.axis0[0] << " " << s.axis0[1] << " "
    << s.axis0[2] << " " << s.limited_steps << " " << s.total_rejections << " " << s.reject_scale
    << " " << s.rhs_calls << " " << (s.nan_injected ? 1 : 0) << "\n"
    << "motion_report " << s.motion_report.max_speed << " " << s.motion_report.limit_factor << " "
    << s.motion_report.rrmse[0] << " " << s.motion_report.rrmse[1] << " "
    << s.motion_report.rrmse[2] << "\n";
  return o.str();
}

template <class T>
void need(std::istream& in, const std::string& file, const char* key, T* first) {
  std::string k;
  if (!(in >> k) || k != key || !(in >> *first))
    throw InputError("checkpoint " + file + ": missing or malformed '" + key + "' line");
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
  if (!(in >> magic >> version) || magic != "pfsinter_checkpoint" || version != 1)
    throw InputError("option -restart: " + meta_file + " is not a pfsinter checkpoint");
  need(in, meta_file, "time", t);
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
  int nan_injected = 0;
  need(in, meta_file, "counters", &s->solid0);
  in >> s->max_mass_drift >> s->max_violation >> s->last_output_step >> s->L0 >> s->axis0[0] >>
      s->axis0[1] >> s->axis0[2] >> s->limited_steps >> s->total_rejections >> s->reject_scale >>
      s->rhs_calls >> nan_injected;
  s->nan_injected = nan_injected != 0;
  need(in, meta_file, "motion_report", &s->motion_report.max_speed);
  in >> s->motion_report.limit_factor >> s->motion_report.rrmse[0] >> s->motion_report.rrmse[1] >>
      s->motion_report.rrmse[2];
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
