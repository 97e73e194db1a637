#include "pfsinter/tool_main.hpp"

#include <cstdio>
#include <exception>

namespace pfs {

namespace {

int fail(const char* program, const std::string& msg) {
  std::fprintf(stderr, "%s: error: %s\n", program, msg.c_str());
  return 1;
}

}  // namespace

int tool_main(int argc, char** argv, const char* program, const std::vector<OptionSpec>& table,
              const std::string& help_tail, const std::function<PetscErrorCode(const Options&)>& run) {
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "-help" || std::string(argv[i]) == "--help") {
      std::printf("%s%s", Options(table).help_text(program).c_str(), help_tail.c_str());
      return 0;
    }
  try {
    check_options_files(argc, argv);
  } catch (const InputError& e) {
    return fail(program, e.what());
  }
  if (PetscInitialize(&argc, &argv, nullptr, nullptr)) return fail(program, "PetscInitialize failed");
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);  // our one line, not a trace
  int rc = 0;
  try {
    Options o(table);
    if (PetscErrorCode ierr = run(o)) {
      const char* text = nullptr;
      char* specific = nullptr;
      PetscErrorMessage(ierr, &text, &specific);
      rc = fail(program, std::string("PETSc: ") + (specific && *specific ? specific : (text ? text : "error")));
    }
  } catch (const std::exception& e) {
    rc = fail(program, e.what());
  }
  PetscPopErrorHandler();
  PetscFinalize();
  return rc;
}

}  // namespace pfs
