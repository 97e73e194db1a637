#include "pfsinter/options.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace pfs {

namespace {

const char* type_name(OptType t) {
  switch (t) {
    case OptType::Real: return "real";
    case OptType::Int: return "int";
    case OptType::String: return "string";
    case OptType::Choice: return "choice";
    case OptType::Flag: return "flag";
  }
  return "?";
}

std::string range_text(const OptionSpec& s) {
  std::ostringstream o;
  if (s.type == OptType::Choice) {
    for (size_t i = 0; i < s.choices.size(); ++i) o << (i ? "|" : "") << s.choices[i];
  } else if (s.type == OptType::Real || s.type == OptType::Int) {
    o << "[" << (s.min <= -1e299 ? std::string("-inf") : std::to_string(s.min).substr(0, 12))
      << ", " << (s.max >= 1e299 ? std::string("inf") : std::to_string(s.max).substr(0, 12))
      << "]";
    std::string r = o.str();
    return r;
  } else if (s.type == OptType::Flag) {
    o << "true|false";
  }
  return o.str();
}

std::string compact_number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string range_short(const OptionSpec& s) {
  if (s.type == OptType::Choice || s.type == OptType::Flag || s.type == OptType::String)
    return range_text(s);
  std::string lo = s.min <= -1e299 ? "-inf" : compact_number(s.min);
  std::string hi = s.max >= 1e299 ? "inf" : compact_number(s.max);
  return "[" + lo + ", " + hi + "]";
}

// Raw value of -name from the database, or nullopt-like empty with found=false.
std::string raw_value(const std::string& name, bool* found) {
  char buf[4096] = {0};
  PetscBool set = PETSC_FALSE;
  std::string key = "-" + name;
  PetscErrorCode ierr = PetscOptionsGetString(nullptr, nullptr, key.c_str(), buf, sizeof buf, &set);
  if (ierr) throw InputError("cannot read option -" + name);
  *found = set == PETSC_TRUE;
  return buf;
}

}  // namespace

Options::Options(std::vector<OptionSpec> table) : table_(std::move(table)) {}

const OptionSpec& Options::spec(const std::string& name, OptType type) const {
  for (const auto& s : table_)
    if (s.name == name) {
      if (s.type != type) throw std::logic_error("option -" + name + " read with the wrong type");
      return s;
    }
  throw std::logic_error("option -" + name + " is not in the options table");
}

bool Options::is_set(const std::string& name) const {
  bool found = false;
  raw_value(name, &found);
  return found;
}

double Options::real(const std::string& name) const {
  const OptionSpec& s = spec(name, OptType::Real);
  bool found = false;
  std::string v = raw_value(name, &found);
  if (!found) v = s.def;
  if (found && v.empty()) throw InputError("option -" + name + " needs a value (" + s.help + ")");
  char* end = nullptr;
  double x = std::strtod(v.c_str(), &end);
  if (end == v.c_str() || *end != '\0' || !std::isfinite(x))
    throw InputError("option -" + name + ": '" + v + "' is not a finite number");
  if (x < s.min || x > s.max)
    throw InputError("option -" + name + " = " + v + " is out of range " + range_short(s));
  return x;
}

PetscInt Options::integer(const std::string& name) const {
  const OptionSpec& s = spec(name, OptType::Int);
  bool found = false;
  std::string v = raw_value(name, &found);
  if (!found) v = s.def;
  if (found && v.empty()) throw InputError("option -" + name + " needs a value (" + s.help + ")");
  char* end = nullptr;
  long long x = std::strtoll(v.c_str(), &end, 10);
  if (end == v.c_str() || *end != '\0')
    throw InputError("option -" + name + ": '" + v + "' is not an integer");
  if (x < s.min || x > s.max)
    throw InputError("option -" + name + " = " + v + " is out of range " + range_short(s));
  return static_cast<PetscInt>(x);
}

std::string Options::str(const std::string& name) const {
  const OptionSpec& s = spec(name, OptType::String);
  bool found = false;
  std::string v = raw_value(name, &found);
  if (found && v.empty()) throw InputError("option -" + name + " needs a value (" + s.help + ")");
  return found ? v : s.def;
}

std::string Options::choice(const std::string& name) const {
  const OptionSpec& s = spec(name, OptType::Choice);
  bool found = false;
  std::string v = raw_value(name, &found);
  if (!found) v = s.def;
  for (const auto& c : s.choices)
    if (c == v) return v;
  throw InputError("option -" + name + ": unknown value '" + v + "' (allowed: " + range_text(s) +
                   ")");
}

bool Options::flag(const std::string& name) const {
  const OptionSpec& s = spec(name, OptType::Flag);
  bool found = false;
  std::string v = raw_value(name, &found);
  if (!found) v = s.def.empty() ? "false" : s.def;
  if (found && v.empty()) return true;  // bare -name means true
  if (v == "1" || v == "true" || v == "yes" || v == "on") return true;
  if (v == "0" || v == "false" || v == "no" || v == "off") return false;
  throw InputError("option -" + name + ": '" + v + "' is not true or false");
}

std::vector<std::pair<std::string, std::string>> Options::values() const {
  std::vector<std::pair<std::string, std::string>> v;
  // Typed and normalised, so that "1e-8" and "0.00000001", "-flag" and "-flag true" agree.
  for (const auto& s : table_) {
    std::string text;
    switch (s.type) {
      case OptType::Real: {
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.17g", real(s.name));
        text = buf;
        break;
      }
      case OptType::Int: text = std::to_string(integer(s.name)); break;
      case OptType::String: text = str(s.name); break;
      case OptType::Choice: text = choice(s.name); break;
      case OptType::Flag: text = flag(s.name) ? "true" : "false"; break;
    }
    v.emplace_back(s.name, text);
  }
  return v;
}

std::string Options::help_text(const std::string& program) const {
  std::ostringstream o;
  o << program << " options (name, type, default, allowed range, unit: meaning):\n";
  for (const auto& s : table_) {
    o << "  -" << s.name << " <" << type_name(s.type) << "> default "
      << (s.def.empty() ? "(none)" : s.def) << "  " << range_short(s);
    if (!s.unit.empty()) o << "  [" << s.unit << "]";
    o << "\n      " << s.help << "\n";
  }
  return o.str();
}

std::string Options::markdown() const {
  std::ostringstream o;
  o << "| option | type | default | range | unit | meaning |\n|---|---|---|---|---|---|\n";
  for (const auto& s : table_) {
    std::string r = range_short(s);
    for (auto& ch : r)
      if (ch == '|') ch = '/';
    o << "| `-" << s.name << "` | " << type_name(s.type) << " | "
      << (s.def.empty() ? "" : "`" + s.def + "`") << " | " << r << " | " << s.unit << " | "
      << s.help << " |\n";
  }
  return o.str();
}

void check_unused_options() {
  PetscBool allow = PETSC_FALSE;
  PetscOptionsGetBool(nullptr, nullptr, "-allow_unused_options", &allow, nullptr);
  if (allow) return;
  PetscInt n = 0;
  char **names = nullptr, **values = nullptr;
  if (PetscOptionsLeftGet(nullptr, &n, &names, &values)) throw InputError("cannot list options");
  std::string first;
  for (PetscInt i = 0; i < n && first.empty(); ++i) {
    std::string nm = names[i];
    // Options PETSc itself reads only at finalize or after a solve (viewers, converged
    // reasons), or that are harmless to leave.
    auto ends_with = [&](const std::string& suf) {
      return nm.size() >= suf.size() && nm.compare(nm.size() - suf.size(), suf.size(), suf) == 0;
    };
    if (ends_with("_view") || ends_with("converged_reason") || ends_with("_view_pre") ||
        nm == "options_left" || nm == "log_view" || nm == "malloc_debug" || nm == "malloc_dump" ||
        nm.rfind("log_", 0) == 0 || nm == "memory_view" || nm == "help" ||
        nm == "allow_unused_options" || nm.rfind("objects_", 0) == 0)
      continue;
    first = nm;
  }
  PetscOptionsLeftRestore(nullptr, &n, &names, &values);
  if (!first.empty())
    throw InputError("unknown or unused option -" + first +
                     " (see -help; -allow_unused_options true to ignore)");
}

void check_options_files(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "-options_file") != 0) continue;
    if (i + 1 >= argc) throw InputError("option -options_file needs a file name");
    std::ifstream f(argv[i + 1]);
    if (!f) throw InputError(std::string("option -options_file: cannot read '") + argv[i + 1] + "'");
  }
}

}  // namespace pfs
