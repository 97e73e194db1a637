#include "pfsinter/options.hpp"

#include <cctype>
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
  } else if (s.type == OptType::Flag) {
    o << "true|false";
  }
  return o.str();
}

std::string range_short(const OptionSpec& s) {
  if (s.type == OptType::Choice || s.type == OptType::Flag || s.type == OptType::String)
    return range_text(s);
  std::string lo = s.min <= -1e299 ? "-inf" : format_number(s.min);
  std::string hi = s.max >= 1e299 ? "inf" : format_number(s.max);
  return "[" + lo + ", " + hi + "]";
}

std::vector<std::string> split(const std::string& text, const std::string& sep) {
  std::vector<std::string> out;
  size_t at = 0;
  while (true) {
    const size_t next = text.find(sep, at);
    out.push_back(text.substr(at, next == std::string::npos ? std::string::npos : next - at));
    if (next == std::string::npos) return out;
    at = next + sep.size();
  }
}

struct Clause {
  std::string key;
  std::vector<std::string> values;  // {"*"}: the option is given
};

std::vector<Clause> parse_when(const std::string& when) {
  std::vector<Clause> out;
  if (when.empty()) return out;
  for (const std::string& c : split(when, " or ")) {
    const size_t eq = c.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == c.size())
      throw std::logic_error("option condition '" + when + "' is not key=v1|v2 [or ...]");
    out.push_back({c.substr(0, eq), split(c.substr(eq + 1), "|")});
  }
  return out;
}

bool clause_holds(const Clause& c, const RunContext& ctx) {
  const auto it = ctx.find(c.key);
  if (it == ctx.end()) return true;  // not enforced (documentation only)
  for (const auto& v : c.values)
    if (v == "*" ? !it->second.empty() : v == it->second) return true;
  return false;
}

// The names of the options the user gave (command line, options files), in order.
std::vector<std::string> given_option_names() {
  char* all = nullptr;
  if (PetscOptionsGetAll(nullptr, &all)) throw InputError("cannot list options");
  std::vector<std::string> names;
  std::istringstream in(all ? all : "");
  PetscFree(all);
  std::string tok;
  while (in >> tok)  // "-name [value] -name ...": a value never starts with "-<letter>"
    if (tok.size() > 1 && tok[0] == '-' && (std::isalpha(static_cast<unsigned char>(tok[1])) || tok[1] == '_'))
      names.push_back(tok.substr(1));
  return names;
}

bool allow_unused() {
  PetscBool allow = PETSC_FALSE;
  PetscOptionsGetBool(nullptr, nullptr, "-allow_unused_options", &allow, nullptr);
  return allow == PETSC_TRUE;
}

std::string trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  size_t i = 0;
  while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  return s.substr(i);
}

// PETSc's "Unknown option X for -name. Available options: a b c" as our one line, or "".
std::string unknown_choice(const std::string& msg) {
  const std::string head = "Unknown option ", mid = " for -", tail = ". Available options:";
  const size_t h = msg.find(head), m = msg.find(mid), t = msg.find(tail);
  if (h == std::string::npos || m == std::string::npos || m < h) return "";
  const std::string value = msg.substr(h + head.size(), m - h - head.size());
  const std::string name = msg.substr(m + mid.size(), (t == std::string::npos ? msg.size() : t) - m - mid.size());
  std::string allowed = t == std::string::npos ? "" : trim(msg.substr(t + tail.size()));
  for (auto& ch : allowed)
    if (ch == ' ') ch = '|';
  return "option -" + trim(name) + ": unknown value '" + value + "'" +
         (allowed.empty() ? "" : " (allowed: " + allowed + ")");
}

// The one option the user gave whose value the message quotes as a word, or "".
std::string option_quoted_in(const std::string& msg) {
  std::vector<std::string> words;
  std::string w;
  std::istringstream in(msg);
  while (in >> w) {
    while (!w.empty() && std::strchr("'\"`,.:;()", w.back())) w.pop_back();
    while (!w.empty() && std::strchr("'\"`(", w.front())) w.erase(0, 1);
    words.push_back(w);
  }
  std::string found;
  for (const std::string& name : given_option_names()) {
    char buf[4096] = {0};
    PetscBool set = PETSC_FALSE;
    PetscOptionsGetString(nullptr, nullptr, ("-" + name).c_str(), buf, sizeof buf, &set);
    if (!set || !buf[0]) continue;
    for (const auto& x : words)
      if (x == buf) {
        if (!found.empty() && found != name) return "";  // ambiguous
        found = name;
      }
  }
  return found;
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
  if (found && v.empty())
    throw InputError("option -" + name + " needs a value (" + s.help.substr(0, s.help.find(". ")) + ")");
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
  std::string group;
  for (const auto& s : table_) {
    if (s.group != group && !s.group.empty()) o << "\n" << s.group << "\n";
    group = s.group;
    o << "  -" << s.name << " <" << type_name(s.type) << "> default "
      << (s.def.empty() ? "(none)" : s.def);
    if (!range_short(s).empty()) o << "  " << range_short(s);
    if (!s.unit.empty()) o << "  [" << s.unit << "]";
    o << "\n" << wrap_text(s.help + (s.when.empty() ? "" : " (only with " + describe_when(s.when) + ")"), 6);
  }
  return o.str();
}

std::string Options::markdown() const {
  std::ostringstream o;
  const std::string head =
      "| option | type | default | range | unit | meaning | applies with |\n"
      "|---|---|---|---|---|---|---|\n";
  std::string group = "\1";  // no group yet
  for (const auto& s : table_) {
    if (s.group != group) {
      if (!s.group.empty()) o << (group == "\1" ? "" : "\n") << "## " << s.group << "\n\n";
      o << head;
      group = s.group;
    }
    std::string r = range_short(s), when = describe_when(s.when);
    for (auto* t : {&r, &when})
      for (auto& ch : *t)
        if (ch == '|') ch = '/';
    o << "| `-" << s.name << "` | " << type_name(s.type) << " | "
      << (s.def.empty() ? "" : "`" + s.def + "`") << " | " << r << " | " << s.unit << " | "
      << s.help << " | " << when << " |\n";
  }
  return o.str();
}

std::vector<OptionSpec> in_group(const std::string& group, std::vector<OptionSpec> specs) {
  for (auto& s : specs) s.group = group;
  return specs;
}

std::string describe_when(const std::string& when) {
  std::string out;
  for (const Clause& c : parse_when(when)) {
    out += (out.empty() ? "-" : " or -") + c.key;
    if (c.values.size() == 1 && c.values[0] == "*") continue;
    for (size_t i = 0; i < c.values.size(); ++i) out += (i ? "|" : " ") + c.values[i];
  }
  return out;
}

std::string inapplicable(const std::string& when, const RunContext& ctx) {
  const std::vector<Clause> clauses = parse_when(when);
  if (clauses.empty()) return "";
  for (const Clause& c : clauses)
    if (clause_holds(c, ctx)) return "";
  const std::string& key = clauses[0].key;
  const std::string& now = ctx.at(key);
  return (now.empty() ? "without -" + key : "with -" + key + " " + now) + " (it applies with " +
         describe_when(when) + ")";
}

void check_applicable(const Options& o, const std::vector<PrefixRule>& prefixes,
                      const RunContext& ctx) {
  if (allow_unused()) return;
  for (const auto& s : o.table()) {
    if (s.when.empty() || !o.is_set(s.name)) continue;
    const std::string why = inapplicable(s.when, ctx);
    if (!why.empty()) throw InputError("option -" + s.name + " has no effect " + why);
  }
  for (const std::string& name : given_option_names()) {
    const PrefixRule* rule = nullptr;
    for (const auto& p : prefixes)
      if (name.rfind(p.prefix, 0) == 0 && (!rule || p.prefix.size() > rule->prefix.size())) rule = &p;
    if (!rule) continue;
    const std::string why = inapplicable(rule->when, ctx);
    if (!why.empty()) throw InputError("option -" + name + " has no effect " + why);
  }
}

void check_unused_options() {
  if (allow_unused()) return;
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

void parse_petsc_options(const std::function<PetscErrorCode()>& call) {
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  const PetscErrorCode ierr = call();
  PetscPopErrorHandler();
  if (!ierr) return;
  const char* text = nullptr;
  char* specific = nullptr;
  PetscErrorMessage(ierr, &text, &specific);
  const std::string msg = trim(specific && *specific ? specific : (text ? text : "error"));
  std::string line = unknown_choice(msg);
  if (line.empty()) {
    const std::string name = option_quoted_in(msg);
    line = name.empty() ? "PETSc: " + msg : "option -" + name + ": " + msg;
  }
  throw InputError(line);
}

std::string format_number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  // An integer as an integer ("5", not PetscPrintf's "5."; 1048576, not 1.04858e+06), unless
  // %g gives it exactly with an exponent (1e+09).
  const bool exact = std::strtod(buf, nullptr) == v && std::strchr(buf, 'e');
  if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e15 && !exact)
    std::snprintf(buf, sizeof buf, "%.0f", v);
  return buf;
}

std::string wrap_text(const std::string& text, size_t indent, size_t width) {
  std::istringstream in(text);
  std::string word, out, line(indent, ' ');
  bool empty = true;
  while (in >> word) {
    if (!empty && line.size() + 1 + word.size() > width) {
      out += line + "\n";
      line.assign(indent, ' ');
      empty = true;
    }
    line += (empty ? "" : " ") + word;
    empty = false;
  }
  return out + line + "\n";
}

std::string count_of(long long n, const std::string& noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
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
