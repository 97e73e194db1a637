#include "pfsinter/mdi_absorption.hpp"

#include <algorithm>
#include <cmath>

namespace pfs {

double absorbed_fraction(double dt, double t_r, double f_omega) {
  return std::min(1.0, -f_omega * std::expm1(-dt / t_r));
}

}  // namespace pfs
