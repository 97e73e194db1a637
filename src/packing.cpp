#include "pfsinter/packing.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "pfsinter/options.hpp"

namespace pfs {

namespace {

// One "x,y,z,r" line: four finite numbers separated by commas, nothing else.
bool parse_cloud_line(const std::string& line, double v[4]) {
  const char* s = line.c_str();
  for (int i = 0; i < 4; ++i) {
    char* end = nullptr;
    v[i] = std::strtod(s, &end);
    if (end == s || !std::isfinite(v[i])) return false;
    while (*end == ' ' || *end == '\t' || *end == '\r') ++end;
    if (i < 3 && *end != ',') return false;
    s = end + (i < 3 ? 1 : 0);
  }
  return *s == '\0';
}

bool blank(const std::string& line) {
  return line.find_first_not_of(" \t\r") == std::string::npos;
}

}  // namespace

Packing read_cloud(const std::string& path) {
  struct stat st;
  if (stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw InputError("packing file '" + path + "' is a directory, not a .cloud file");
  std::ifstream f(path);
  if (!f) throw InputError("cannot read packing file '" + path + "'");
  Packing p;
  std::string line;
  for (long n = 1; std::getline(f, line); ++n) {
    if (blank(line) || line[line.find_first_not_of(" \t")] == '#') continue;
    double v[4];
    const std::string where = path + ":" + std::to_string(n);
    if (!parse_cloud_line(line, v))
      throw InputError(where + ": malformed line '" + line + "' (want x,y,z,r)");
    if (v[3] <= 0.0) throw InputError(where + ": radius " + std::to_string(v[3]) + " is not positive");
    p.x.push_back({v[0], v[1], v[2]});
    p.r.push_back(v[3]);
    p.line.push_back(n);
  }
  if (f.bad()) throw InputError("cannot read packing file '" + path + "'");
  if (p.r.empty()) throw InputError("packing file '" + path + "' holds no particles");
  p.dim = 3;
  check_packing(p, path);
  return p;
}

void check_packing(const Packing& p, const std::string& source) {
  auto where = [&](PetscInt i) {
    return p.line.empty() ? source + ": sphere " + std::to_string(i)
                          : source + ":" + std::to_string(p.line[i]);
  };
  auto name = [&](PetscInt i) {
    return p.line.empty() ? "sphere " + std::to_string(i) : "line " + std::to_string(p.line[i]);
  };
  for (PetscInt i = 0; i < p.size(); ++i)
    for (double v : {p.x[i][0], p.x[i][1], p.x[i][2], p.r[i]})
      if (!(std::fabs(v) <= kCloudMaxMagnitude))
        throw InputError(where(i) + ": value " + format_number(v) + " is beyond " +
                         format_number(kCloudMaxMagnitude) + " (not a sphere packing in any unit)");
  // A duplicated or contained sphere touches its host: the touching pairs are the candidates.
  std::string first;
  size_t more = 0;
  for (const Contact& c : geometric_contacts(p)) {
    double d2 = 0;
    for (int d = 0; d < 3; ++d) d2 += (p.x[c.a][d] - p.x[c.b][d]) * (p.x[c.a][d] - p.x[c.b][d]);
    const double dist = std::sqrt(d2);
    const PetscInt small = p.r[c.a] <= p.r[c.b] ? c.a : c.b, large = small == c.a ? c.b : c.a;
    std::string what;
    if (dist <= 1e-12 * (p.r[c.a] + p.r[c.b]))
      what = (p.line.empty() ? source + ": spheres " + std::to_string(c.a) + " and " + std::to_string(c.b)
                             : source + ": lines " + std::to_string(p.line[c.a]) + " and " +
                                   std::to_string(p.line[c.b])) +
             ": two spheres with the same centre (a duplicated line?)";
    else if (dist + p.r[small] <= p.r[large])
      what = where(small) + ": the sphere lies inside the one of " + name(large);
    if (what.empty()) continue;
    if (first.empty()) first = what;
    else ++more;
  }
  if (!first.empty())
    throw InputError(first + (more ? " (and " + std::to_string(more) + " more such pairs)" : ""));
}

Packing make_lattice(const std::string& kind, PetscInt n) {
  Packing p;
  p.dim = kind == "cubic" ? 3 : 2;
  // Radius a hair above ½ so that rounding in the hex lattice's √3 cannot drop a contact.
  const double r = 0.5 * (1.0 + 1e-9);
  const PetscInt nz = kind == "cubic" ? n : 1;
  for (PetscInt k = 0; k < nz; ++k)
    for (PetscInt j = 0; j < n; ++j)
      for (PetscInt i = 0; i < n; ++i) {
        Vec3 x = {double(i), double(j), double(k)};
        if (kind == "hex") x = {i + 0.5 * double(j % 2), j * std::sqrt(3.0) / 2.0, 0.0};
        else if (kind != "square" && kind != "cubic")
          throw InputError("unknown lattice '" + kind + "' (square, hex or cubic)");
        p.x.push_back(x);
        p.r.push_back(r);
      }
  return p;
}

namespace {

// Cell of edge h containing x, packed into one key (21 bits per direction).
long long cell_key(const long long c[3]) {
  const long long off = 1 << 20;
  return ((c[0] + off) << 42) | ((c[1] + off) << 21) | (c[2] + off);
}

void cell_of(const Vec3& x, const Vec3& lo, double h, long long c[3]) {
  for (int d = 0; d < 3; ++d) c[d] = static_cast<long long>(std::floor((x[d] - lo[d]) / h));
}

}  // namespace

std::vector<Contact> geometric_contacts(const Packing& p) {
  // Cells of edge 2·r_max: any touching pair sits in the same or a neighbouring cell.
  const double h = 2.0 * *std::max_element(p.r.begin(), p.r.end());
  Vec3 lo = p.x[0];
  for (const auto& x : p.x)
    for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], x[d]);
  std::unordered_map<long long, std::vector<PetscInt>> cells;
  long long c[3];
  for (PetscInt i = 0; i < p.size(); ++i) cell_of(p.x[i], lo, h, c), cells[cell_key(c)].push_back(i);
  std::vector<Contact> out;
  for (PetscInt i = 0; i < p.size(); ++i) {
    cell_of(p.x[i], lo, h, c);
    for (long long dz = -1; dz <= 1; ++dz)
      for (long long dy = -1; dy <= 1; ++dy)
        for (long long dx = -1; dx <= 1; ++dx) {
          const long long nc[3] = {c[0] + dx, c[1] + dy, c[2] + dz};
          auto it = cells.find(cell_key(nc));
          if (it == cells.end()) continue;
          for (PetscInt j : it->second) {
            if (j <= i) continue;
            double d2 = 0.0;
            for (int d = 0; d < 3; ++d) d2 += (p.x[i][d] - p.x[j][d]) * (p.x[i][d] - p.x[j][d]);
            const double rr = p.r[i] + p.r[j];
            if (d2 <= rr * rr) out.push_back(Contact{i, j});
          }
        }
  }
  sort_contacts(&out);
  return out;
}

GrainTable packing_grains(const Packing& p) {
  GrainTable t;
  t.dim = p.dim;
  t.grains.resize(p.r.size());
  for (PetscInt i = 0; i < p.size(); ++i) {
    Grain& g = t.grains[i];
    g.id = i;
    g.x = p.x[i];
    g.mass = p.dim == 3 ? 4.0 / 3.0 * M_PI * std::pow(p.r[i], 3) : M_PI * p.r[i] * p.r[i];
  }
  return t;
}

double NormalSampler::uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

double NormalSampler::next() {
  // Box–Muller: two uniforms give two independent normals; keep the second for the next call.
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = 1.0 - uniform();  // (0, 1]: log stays finite
  const double u2 = uniform();
  const double rad = std::sqrt(-2.0 * std::log(u1));
  spare_ = rad * std::sin(2.0 * M_PI * u2);
  has_spare_ = true;
  return rad * std::cos(2.0 * M_PI * u2);
}

void study_rhs(const Packing& p, double mean, double sigma, unsigned long long seed, double trend,
               std::vector<Contact>* c) {
  const GrainTable t = packing_grains(p);
  double mx = 0.0, m = 0.0, lo = p.x[0][0] - p.r[0], hi = p.x[0][0] + p.r[0];
  for (PetscInt i = 0; i < p.size(); ++i) {
    mx += t.grains[i].mass * p.x[i][0], m += t.grains[i].mass;
    lo = std::min(lo, p.x[i][0] - p.r[i]), hi = std::max(hi, p.x[i][0] + p.r[i]);
  }
  const double xm = mx / m, L = hi - lo;
  NormalSampler normal(seed);
  for (auto& k : *c) {  // row order (a, b): the same draws on every rank
    const double xc = 0.5 * (p.x[k.a][0] + p.x[k.b][0]);
    const double xi = mean + sigma * normal.next() + trend * (xc - xm) / L;
    double len = 0.0;
    for (int d = 0; d < 3; ++d) len += (p.x[k.b][d] - p.x[k.a][d]) * (p.x[k.b][d] - p.x[k.a][d]);
    len = std::sqrt(len);
    if (len == 0.0)
      throw InputError("particles " + std::to_string(k.a) + " and " + std::to_string(k.b) +
                       " sit at the same point: no contact normal");
    for (int d = 0; d < 3; ++d) k.du[d] = xi * (p.x[k.b][d] - p.x[k.a][d]) / len;
  }
}

}  // namespace pfs
