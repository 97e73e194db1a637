// One table of options drives parsing, validation, applicability and -help. No option is read
// elsewhere.
#pragma once
#include <petscsys.h>

#include <functional>
#include <map>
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
  // When the option has an effect: "" = always, else clauses "key=v1|v2" joined by " or "
  // (a value "*" means: given); e.g. "model=mdi", "model=advmu|mdi or test_velocity=*".
  std::string when;
  std::string group;    // heading in -help and docs/options.md ("" = none)
};

// Sets `group` on every spec (the table is written group by group).
std::vector<OptionSpec> in_group(const std::string& group, std::vector<OptionSpec> specs);

// The run's choices that decide which options have an effect: key → value ("scene" →
// "chain", "model" → "mdi"; "test_velocity" → "" when not given). A clause whose key the
// context lacks is documentation only and never fails (the scheme: see check_applicable).
using RunContext = std::map<std::string, std::string>;

// "" when `when` holds in ctx; else why not, e.g. "with -model do (it applies with -model mdi)".
std::string inapplicable(const std::string& when, const RunContext& ctx);
// `when` for people: "-model advmu|mdi or -test_velocity" ("" for always).
std::string describe_when(const std::string& when);

// Options of a PETSc object by prefix (-contact_ksp_* for MDi's LSQR, ...): when they apply.
struct PrefixRule {
  std::string prefix;   // e.g. "contact_"
  std::string when;     // as OptionSpec::when
  std::string help;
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

// Fails with InputError naming the first option the user gave whose condition (the table's
// `when`, or the rule of its PETSc prefix) does not hold in ctx: "option -displacement has no
// effect with -model do (it applies with -model mdi)". Unless -allow_unused_options is set.
void check_applicable(const Options& o, const std::vector<PrefixRule>& prefixes,
                      const RunContext& ctx);

// Fails with InputError naming the first option the user gave that nobody queried
// (a misspelling, or an option of another tool), unless -allow_unused_options is set.
void check_unused_options();

// The -options_file arguments must name readable files; checked before PetscInitialize
// so that a missing file gives our one-line error instead of PETSc's trace.
void check_options_files(int argc, char** argv);

// Runs a PETSc call that parses options (TSSetFromOptions, KSPSetFromOptions, ...) with
// PETSc's error printing off; its error becomes one InputError: "option -ts_rk_type: unknown
// value 'x' (allowed: ...)" when PETSc's message names the option or quotes the value of one
// the user gave, "PETSc: <message>" otherwise. Never throws through PETSc's frames.
void parse_petsc_options(const std::function<PetscErrorCode()>& call);

// Numbers for people: integers without a decimal point ("5", "1048576"), others as %g.
std::string format_number(double v);
// Words of `text` in lines of at most `width` characters, each indented by `indent`.
std::string wrap_text(const std::string& text, size_t indent, size_t width = 96);
// "1 grain", "3 grains".
std::string count_of(long long n, const std::string& noun);

}  // namespace pfs
