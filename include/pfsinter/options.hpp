// One table of options drives parsing, validation and -help. No option is read elsewhere.
#pragma once
#include <petscsys.h>

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace pfs {

// Bad input from the user: reported as one line, non-zero exit, nothing written.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class OptType { Real, Int, String, Choice, Flag };

struct OptionSpec {
  std::string name;     // without the leading '-'
  OptType type;
  std::string def;      // default, as text ("" = none)
  double min = -1e300;  // inclusive range for Real / Int
  double max = 1e300;
  std::string unit;     // "" when dimensionless
  std::string help;
  std::vector<std::string> choices;  // for Choice
};

// Reads the options of one table from the PETSc options database, validated.
class Options {
 public:
  explicit Options(std::vector<OptionSpec> table);

  double real(const std::string& name) const;
  PetscInt integer(const std::string& name) const;
  std::string str(const std::string& name) const;
  std::string choice(const std::string& name) const;
  bool flag(const std::string& name) const;
  bool is_set(const std::string& name) const;  // given by the user (not the default)
  // Every option of the table with its value as given, or its default: what made the run.
  std::vector<std::pair<std::string, std::string>> values() const;

  const std::vector<OptionSpec>& table() const { return table_; }
  std::string help_text(const std::string& program) const;   // plain text for -help
  std::string markdown() const;                               // docs/options.md body

 private:
  const OptionSpec& spec(const std::string& name, OptType type) const;
  std::vector<OptionSpec> table_;
};

// Fails with InputError naming the first option the user gave that nobody queried
// (a misspelling, or an option of another tool), unless -allow_unused_options is set.
void check_unused_options();

// The -options_file arguments must name readable files; checked before PetscInitialize
// so that a missing file gives our one-line error instead of PETSc's trace.
void check_options_files(int argc, char** argv);

}  // namespace pfs
