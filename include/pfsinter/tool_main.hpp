// The entry point of the command-line tools (pfsinter-pack, pfsinter-contacts): -help prints
// the tool's own option table (not PETSc's pages), options files are checked before PETSc
// reads them, and every failure — an InputError, another exception or a PETSc error code — is
// one line "PROGRAM: error: …" on stderr with exit 1, never a PETSc trace.
#pragma once
#include <petscsys.h>

#include <functional>
#include <string>
#include <vector>

#include "pfsinter/options.hpp"

namespace pfs {

// help_tail follows the option table in -help. run reads its options from the Options it is
// given (built from `table` after PetscInitialize).
int tool_main(int argc, char** argv, const char* program, const std::vector<OptionSpec>& table,
              const std::string& help_tail, const std::function<PetscErrorCode(const Options&)>& run);

}  // namespace pfs
