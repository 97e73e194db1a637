// pfsinter-pack: a random dense sphere packing (a green body) for `pfsinter -scene packing`.
//
// N spheres, equal or lognormal, at a target packing fraction, every sphere touching another
// (one component), overlaps at most 1 % of a pair's mean radius; the same options give the
// same file byte for byte. The method: include/pfsinter/pack_generator.hpp. Reads top to
// bottom: options → generate → report → write.
#include <petscsys.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "pfsinter/options.hpp"
#include "pfsinter/tool_main.hpp"
#include "pfsinter/output.hpp"
#include "pfsinter/pack_generator.hpp"

namespace {

using namespace pfs;

const char* kProgram = "pfsinter-pack";

std::vector<OptionSpec> option_table() {
  return {
      {"n", OptType::Int, "", 2, 1e8, "", "number of spheres (required)"},
      {"fraction", OptType::Real, "0.62", 0, 0.74, "", "target packing fraction, > 0 (random packings of equal spheres: up to about 0.64)"},
      {"cv", OptType::Real, "0", 0, 1, "", "coefficient of variation of the radii (lognormal); 0: all equal"},
      {"radius", OptType::Real, "1", 0, 1e300, "length", "mean radius, > 0 (pfsinter -scene packing rescales to its -radius voxels)"},
      {"seed", OptType::Int, "1", 0, 9.2e18, "", "seed of the radii and the centres (mt19937_64)"},
      {"output", OptType::String, "", -1e300, 1e300, "", ".cloud file to write (x,y,z,r a line, '#' header; written atomically; required)"},
  };
}

// Fails before the work when FILE cannot be created (missing folder, no permission).
void check_writable(const std::string& path) {
  const std::string probe = path + ".tmp";
  FILE* f = std::fopen(probe.c_str(), "w");
  if (!f) throw InputError("option -output: cannot write '" + path + "'");
  std::fclose(f);
  std::remove(probe.c_str());
}

PackSpec read_spec(const Options& o) {
  if (!o.is_set("n")) throw InputError("option -n is required: the number of spheres");
  PackSpec s;
  s.n = o.integer("n");
  s.fraction = o.real("fraction");
  if (s.fraction <= 0.0) throw InputError("option -fraction = 0 is out of range (0, 0.74]");
  s.cv = o.real("cv");
  s.radius = o.real("radius");
  if (s.radius <= 0.0) throw InputError("option -radius = 0 is not positive");
  s.seed = static_cast<unsigned long long>(o.integer("seed"));
  return s;
}

// The options that made the file, for its header: rerunning them gives the same bytes.
std::string provenance(const PackSpec& s) {
  char b[256];
  std::snprintf(b, sizeof b, "%s -n %" PetscInt_FMT " -fraction %.15g -cv %.15g -radius %.15g -seed %llu",
                kProgram, s.n, s.fraction, s.cv, s.radius, s.seed);
  return b;
}

void report(const PackReport& r, const PackSpec& s, double seconds, const std::string& out) {
  std::printf("%s: %" PetscInt_FMT " spheres, mean radius %g, cv %g, seed %llu\n"
                  "relaxed: %" PetscInt_FMT " FIRE iterations (%d random starts); joined: %" PetscInt_FMT
              " components moved (longest move %.3g mean radii)\n"
              "fraction %.4f in the central sphere of radius %.4g (%" PetscInt_FMT
              " centres); bulk %.4f in the %.4g cube; bounding box %.4f\n"
              "coordination %.3f in the central sphere, %.3f over all spheres (%" PetscInt_FMT
              " contacts); largest overlap %.3f %% of the pair's mean radius; 1 component\n"
              "wrote %s (%.2f s)\n",
              kProgram, s.n, s.radius, s.cv, s.seed, r.iterations, r.attempts, r.moves, r.largest_move,
              r.fraction_core, r.core_radius, r.core_spheres, r.fraction_bulk, r.box,
              r.fraction_bbox, r.coordination_core, r.coordination_all, r.contacts,
              100.0 * r.max_overlap, out.c_str(), seconds);
}

void run(const Options& o) {
  const PackSpec spec = read_spec(o);
  const std::string out = o.str("output");
  if (out.empty()) throw InputError("option -output is required: the .cloud file to write");
  check_unused_options();
  int rank = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  if (rank == 0) check_writable(out);
  const auto start = std::chrono::steady_clock::now();
  PackReport r;
  const Packing p = generate_packing(spec, &r);
  const std::string text = cloud_text(p, provenance(spec));
  if (rank == 0) write_file_atomic(out, text);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (rank == 0) report(r, spec, seconds, out);
}

}  // namespace

int main(int argc, char** argv) {
  return tool_main(argc, argv, kProgram, option_table(),
                   "\nWrites N spheres at random, relaxed to the fraction, every one touching "
                   "another; the same options give the same file.\n",
                   [](const Options& o) {
                     run(o);
                     return PetscErrorCode(0);
                   });
}
