// pfsinter-contacts: the paper's contact-system study (MODEL.md §5.4), no fields.
//
// Reads a packing (or makes a lattice), finds the touching pairs, draws the jump ξ per
// contact, solves C u_d = ξ n̂_d by LSQR and by the linear fit and prints, per dimension,
// how far apart the two are. Reads top to bottom: options → packing → contacts → RHS →
// ownership → solve → report.
#include <petscksp.h>

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "pfsinter/contact_solver.hpp"
#include "pfsinter/options.hpp"
#include "pfsinter/tool_main.hpp"
#include "pfsinter/packing.hpp"

namespace {

using namespace pfs;

const char* kProgram = "pfsinter-contacts";

std::vector<OptionSpec> option_table() {
  return {
      {"packing", OptType::String, "", -1e300, 1e300, "", ".cloud file (x,y,z,r a line, '#' header); 3D"},
      {"lattice", OptType::Choice, "none", -1e300, 1e300, "", "regular lattice instead of -packing: square, hex (2D) or cubic (3D)",
       {"none", "square", "hex", "cubic"}},
      {"lattice_n", OptType::Int, "8", 2, 1000, "", "lattice particles per direction"},
      {"xi_mean", OptType::Real, "1", -1e300, 1e300, "length", "mean of the jump ξ per contact"},
      {"xi_sigma", OptType::Real, "0", 0, 1e300, "length", "standard deviation of ξ"},
      {"xi_trend", OptType::Real, "0", -1e300, 1e300, "length", "adds xi_trend·(x_c − x_m)/L to ξ (x_c: contact midpoint, L: x-extent)"},
      {"seed", OptType::Int, "1", 0, 9.2e18, "", "seed of the mt19937_64 stream for ξ"},
      {"displacement", OptType::Choice, "both", -1e300, 1e300, "", "solver: lsqr, linear or both (both: compare; LSQR is the result)",
       {"both", "lsqr", "linear"}},
      {"partition", OptType::Choice, "metis", -1e300, 1e300, "", "grain ownership over ranks: metis or natural (id blocks)",
       {"metis", "natural"}},
      {"partition_report", OptType::Int, "0", 0, 4096, "", "if P > 1: print off-process nonzeros of C for 2..P parts, natural vs METIS"},
      {"output", OptType::String, "", -1e300, 1e300, "", "CSV of per-grain positions and both displacements (written atomically)"},
  };
}

struct Study {
  Packing packing;
  GrainTable grains;
  std::vector<Contact> contacts;  // all, sorted
  std::string source;
};

Study load(const Options& o) {
  Study s;
  const std::string lattice = o.choice("lattice");
  const std::string file = o.str("packing");
  if (lattice == "none" && file.empty()) throw InputError("give -packing FILE or -lattice square|hex|cubic");
  if (lattice != "none" && !file.empty()) throw InputError("give either -packing or -lattice, not both");
  s.packing = file.empty() ? make_lattice(lattice, o.integer("lattice_n")) : read_cloud(file);
  s.source = file.empty() ? lattice + "-" + std::to_string(o.integer("lattice_n")) : file;
  s.contacts = geometric_contacts(s.packing);
  if (s.contacts.empty()) throw InputError("packing '" + s.source + "' has no contacts (no two particles touch)");
  study_rhs(s.packing, o.real("xi_mean"), o.real("xi_sigma"),
            static_cast<unsigned long long>(o.integer("seed")), o.real("xi_trend"), &s.contacts);
  s.grains = packing_grains(s.packing);
  label_components(s.contacts, &s.grains);
  return s;
}

// Components and isolated grains: what the mean removal and the linear fit work per.
void print_summary(const Study& s, int size) {
  PetscInt ncomp = 0, isolated = 0;
  std::vector<PetscInt> count(s.grains.grains.size(), 0);
  for (const auto& g : s.grains.grains) count[g.component]++;
  for (const auto& g : s.grains.grains)
    if (g.component == g.id) ncomp++, isolated += count[g.id] == 1 ? 1 : 0;
  PetscPrintf(PETSC_COMM_WORLD, "source=%s grains=%" PetscInt_FMT " contacts=%zu components=%" PetscInt_FMT
              " isolated=%" PetscInt_FMT " ranks=%d\n", s.source.c_str(), s.grains.size(),
              s.contacts.size(), ncomp, isolated, size);
}

void print_partition_report(const Study& s, PetscInt pmax) {
  for (int p = 2; p <= pmax; p *= 2) {
    const PetscInt nat = offprocess_nonzeros(s.contacts, ownership_natural(s.grains.size(), p));
    const PetscInt met = offprocess_nonzeros(s.contacts, ownership_metis(s.grains.size(), s.contacts, p));
    PetscPrintf(PETSC_COMM_WORLD, "partition parts=%d nnz=%zu natural_offproc=%" PetscInt_FMT
                " metis_offproc=%" PetscInt_FMT "\n", p, 2 * s.contacts.size(), nat, met);
  }
}

void print_results(const Displacements& r) {
  for (int d = 0; d < r.dim; ++d) {
    std::ostringstream o;
    o << std::setprecision(10) << "dim=" << d;
    if (r.method == DisplacementMethod::Both) o << " rmse=" << r.rmse[d] << " rrmse=" << r.rrmse[d];
    if (r.method != DisplacementMethod::Linear)
      o << " lsqr_iterations=" << r.lsqr_iterations[d] << " lsqr_seconds=" << r.lsqr_seconds[d];
    if (r.method != DisplacementMethod::Lsqr)
      o << " linear_seconds=" << r.linear_seconds[d] << " slope=" << r.slope[d];
    PetscPrintf(PETSC_COMM_WORLD, "%s\n", o.str().c_str());
  }
}

// Rank 0 writes FILE.tmp and renames it: a reader never sees half a file.
void write_csv(const std::string& path, const Study& s, const Displacements& r) {
  int rank = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  if (rank != 0) return;
  const std::string tmp = path + ".tmp";
  std::ofstream f(tmp);
  if (!f) throw InputError("cannot write '" + tmp + "'");
  const char* ax = "xyz";
  f << "id,x,y,z,r,component";
  for (const char* m : {"lsqr", "lin"})
    for (int d = 0; d < r.dim; ++d) f << ",u_" << m << "_" << ax[d];
  f << "\n" << std::setprecision(17);
  for (const auto& g : s.grains.grains) {
    f << g.id << "," << g.x[0] << "," << g.x[1] << "," << g.x[2] << "," << s.packing.r[g.id] << "," << g.component;
    for (const auto* u : {&r.lsqr, &r.linear})
      for (int d = 0; d < r.dim; ++d) f << "," << (u->empty() ? 0.0 : (*u)[g.id][d]);
    f << "\n";
  }
  f.close();
  if (!f || std::rename(tmp.c_str(), path.c_str()) != 0) throw InputError("cannot write '" + path + "'");
}

PetscErrorCode run(const Options& o) {
  PetscFunctionBeginUser;
  int size = 1, rank = 0;
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  check_contact_ksp_options(PETSC_COMM_WORLD);  // a bad -contact_* is one line, before any output
  const Study s = load(o);
  const auto method = parse_displacement_method(o.choice("displacement"));
  const Ownership own = o.choice("partition") == "metis" ? ownership_metis(s.grains.size(), s.contacts, size)
                                                         : ownership_natural(s.grains.size(), size);
  const ContactSet local = distribute(PETSC_COMM_WORLD, s.grains.dim, s.contacts, own);
  const std::string out = o.str("output");
  const PetscInt report = o.integer("partition_report");
  ContactSolver solver(PETSC_COMM_WORLD);
  PetscCall(solver.build(s.grains, local, own));
  check_unused_options();  // after KSPSetFromOptions: -contact_ksp_* count as used
  print_summary(s, size);
  if (report > 1) print_partition_report(s, report);
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "offproc_nonzeros=%" PetscInt_FMT " (%s, %d ranks)\n",
                        offprocess_nonzeros(s.contacts, own), o.choice("partition").c_str(), size));
  Displacements r;
  PetscCall(solver.solve(s.grains, local, method, &r));
  if (!r.failure.empty()) throw InputError(r.failure);
  print_results(r);
  if (!out.empty()) write_csv(out, s, r);
  PetscFunctionReturn(0);
}

}  // namespace

int main(int argc, char** argv) {
  return tool_main(argc, argv, kProgram, option_table(),
                   "  LSQR: -contact_ksp_rtol, -contact_ksp_max_it, ... (PETSc KSP options, prefix contact_)\n",
                   run);
}
