// Pointwise model terms against hand-derived values and finite differences of their energies.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "pfsinter/compensated_sum.hpp"
#include "pfsinter/model.hpp"
#include "pfsinter/third_phase.hpp"

using namespace pfs;
using namespace pfs::model;

namespace {

ModelParams defaults() { return ModelParams{}; }

// A random point of the simplex with n phases.
std::vector<double> simplex_point(std::mt19937& rng, int n) {
  std::exponential_distribution<double> e(1.0);
  std::vector<double> p(n);
  double s = 0;
  for (auto& v : p) s += (v = e(rng));
  for (auto& v : p) v /= s;
  return p;
}

template <class F>
double central_diff(std::vector<double> p, int a, F f, double h = 1e-6) {
  p[a] += h;
  const double fp = f(p);
  p[a] -= 2 * h;
  const double fm = f(p);
  return (fp - fm) / (2 * h);
}

}  // namespace

TEST(Interpolation, HandValuesTwoPhases) {
  const double p[2] = {0.3, 0.7};
  EXPECT_NEAR(h(p, 2, 0), 3 * 0.09 - 2 * 0.027, 1e-15);
  EXPECT_NEAR(h(p, 2, 1), 3 * 0.49 - 2 * 0.343, 1e-15);
}

TEST(Interpolation, SumsToOneOnSimplex) {
  std::mt19937 rng(1);
  for (int n = 2; n <= 6; ++n)
    for (int t = 0; t < 20; ++t) {
      auto p = simplex_point(rng, n);
      double s = 0;
      for (int a = 0; a < n; ++a) s += h(p.data(), n, a);
      EXPECT_NEAR(s, 1.0, 1e-14) << "n=" << n;
    }
}

TEST(Interpolation, DerivativeMatchesFiniteDifference) {
  std::mt19937 rng(2);
  const int n = 4;
  auto p = simplex_point(rng, n);
  for (int a = 0; a < n; ++a)
    for (int g = 0; g < n; ++g) {
      const double fd = central_diff(p, g, [&](const std::vector<double>& q) { return h(q.data(), n, a); });
      EXPECT_NEAR(dh(p.data(), n, a, g), fd, 1e-8) << a << "," << g;
    }
  for (int g = 0; g < n; ++g) {
    const double fd = central_diff(p, g, [&](const std::vector<double>& q) { return h_solid(q.data(), n); });
    EXPECT_NEAR(dh_solid(p.data(), n, g), fd, 1e-8);
  }
}

// dh_solid_all's O(n) sums are dh_solid's O(n²) loop, on and off the simplex (the vapour
// zero, or a trace), for 1 to 8 grains.
TEST(Interpolation, AllSolidDerivativesAtOnceEqualTheLoop) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> off(-0.02, 0.02);
  for (int n = 2; n <= 9; ++n)
    for (int t = 0; t < 20; ++t) {
      auto p = simplex_point(rng, n);
      if (t % 3 == 0) p[0] = 0.0;
      if (t % 3 == 1)
        for (double& x : p) x += off(rng);
      std::vector<double> D(n);
      dh_solid_all(p.data(), n, D.data());
      for (int g = 0; g < n; ++g) EXPECT_NEAR(D[g], dh_solid(p.data(), n, g), 1e-14) << n << " " << g;
    }
}

TEST(Obstacle, HandValueAndDerivative) {
  const ModelParams m = defaults();
  const double two[2] = {0.5, 0.5};  // vapour / grain: (16/π²) γ_s / 4
  EXPECT_NEAR(w(two, 2, m), 16.0 / (M_PI * M_PI) * m.gamma_s * 0.25, 1e-14);
  const double three[3] = {0.2, 0.3, 0.5};  // V, g1, g2
  const double pair = m.gamma_s * (0.2 * 0.3 + 0.2 * 0.5) + m.gamma_gb * 0.3 * 0.5;
  EXPECT_NEAR(w(three, 3, m), 16.0 / (M_PI * M_PI) * pair + m.gamma_triple * 0.03, 1e-14);
  std::mt19937 rng(3);
  const int n = 5;
  auto p = simplex_point(rng, n);
  for (int a = 0; a < n; ++a) {
    const double fd = central_diff(p, a, [&](const std::vector<double>& q) { return w(q.data(), n, m); });
    EXPECT_NEAR(dw(p.data(), n, m, a), fd, 1e-8);
  }
}

TEST(GrandPotential, ConcentrationIsMinusDerivative) {
  const ModelParams m = defaults();
  EXPECT_NEAR(psi(m, 1, 1.0), -0.5 * m.chi - 1.0, 1e-15);
  EXPECT_NEAR(psi(m, kVapour, 2.0), -2.0 * m.chi, 1e-15);
  for (int a = 0; a < 2; ++a)
    for (double mu : {-0.7, 0.0, 1.3}) {
      const double fd = -(psi(m, a, mu + 1e-6) - psi(m, a, mu - 1e-6)) / 2e-6;
      EXPECT_NEAR(conc(m, a, mu), fd, 1e-8);
    }
  // c ↔ μ are inverse.
  EXPECT_NEAR(mu_from_c(m, c_from_mu(m, 0.37, 0.6), 0.6), 0.37, 1e-14);
}

TEST(GrandPotential, ChemicalForceIsDerivativeOfInterpolatedPsi) {
  const ModelParams m = defaults();
  std::mt19937 rng(4);
  const int n = 4;
  auto p = simplex_point(rng, n);
  const double mu = 0.8;
  auto energy = [&](const std::vector<double>& q) {
    double e = 0;
    for (int b = 0; b < n; ++b) e += h(q.data(), n, b) * psi(m, b, mu);
    return e;
  };
  for (int a = 0; a < n; ++a) EXPECT_NEAR(chem_force(p.data(), n, m, mu, a), central_diff(p, a, energy), 1e-8);
}

TEST(Mobility, HandValues) {
  const ModelParams m = defaults();
  const double bulk[2] = {0.0, 1.0};
  EXPECT_NEAR(mobility(bulk, 2, m), m.chi * m.D_vol, 1e-15);
  const double surf[2] = {0.5, 0.5};  // h_S = 1/2, 4φφ = 1
  EXPECT_NEAR(mobility(surf, 2, m), m.chi * (0.5 * m.D_vol + m.D_s), 1e-12);
  const double gb[3] = {0.0, 0.5, 0.5};
  EXPECT_NEAR(mobility(gb, 3, m), m.chi * (m.D_vol + m.D_gb), 1e-12);
  const double vap[2] = {1.0, 0.0};
  EXPECT_EQ(mobility(vap, 2, m), 0.0);
}

TEST(Kinetics, TauWeightsPairs) {
  const ModelParams m = defaults();
  const int all3[3] = {0, 1, 2};
  const double surf[3] = {0.5, 0.5, 0.0};
  EXPECT_NEAR(tau(surf, all3, 3, m), m.tau_s, 1e-15);
  const double gb[3] = {0.0, 0.5, 0.5};
  EXPECT_NEAR(tau(gb, all3, 3, m), m.tau_gb, 1e-15);
  const double tj[3] = {0.2, 0.4, 0.4};  // weights 0.08, 0.08 (surface), 0.16 (GB)
  EXPECT_NEAR(tau(tj, all3, 3, m), (0.16 * m.tau_s + 0.16 * m.tau_gb) / 0.32, 1e-13);
  const double bulk[3] = {0.0, 1.0, 0.0};  // no overlap: plain mean of the listed pairs
  const int two[2] = {0, 1};
  EXPECT_NEAR(tau(bulk, two, 2, m), m.tau_s, 1e-15);
}

TEST(GradientEnergy, TwoPhaseFaceIsGammaTimesSlopeSquared) {
  const ModelParams m = defaults();
  const double dx = 0.1;
  const double pc[2] = {0.7, 0.3}, pn[2] = {0.4, 0.6};  // vapour, grain; q = −g
  const double g = (0.6 - 0.3) / dx;
  EXPECT_NEAR(face_energy(pc, pn, 2, dx, m), m.gamma_s * g * g, 1e-12);
}

TEST(GradientEnergy, FaceGradientMatchesFiniteDifference) {
  const ModelParams m = defaults();
  std::mt19937 rng(5);
  const int n = 4;
  auto pc = simplex_point(rng, n), pn = simplex_point(rng, n);
  const int list[4] = {0, 1, 2, 3};
  std::vector<double> grad(n, 0.0);
  face_energy_grad_add(pc.data(), pn.data(), list, n, 0.1, m, grad.data());
  for (int a = 0; a < n; ++a) {
    const double fd = central_diff(pc, a, [&](const std::vector<double>& q) {
      return face_energy(q.data(), pn.data(), n, 0.1, m);
    });
    EXPECT_NEAR(grad[a], fd, 1e-6 * (1 + std::fabs(fd)));
  }
}

TEST(GradientEnergy, ListedGradientIsTheDerivativeForBothSurfaceForms) {
  // face_grad_add_listed (the sweep's O(n) form) against finite differences of face_energy,
  // with the vapour listed and not, for -surface_gradient pairwise and solid.
  std::mt19937 rng(11);
  for (const bool solid : {false, true})
    for (const bool vapour : {true, false}) {
      ModelParams m = defaults();
      m.solid_surface = solid;
      const int n = 5;
      auto pc = simplex_point(rng, n), pn = simplex_point(rng, n);
      if (!vapour) {  // a grain-only face: the vapour is zero on both sides
        pc[0] = pn[0] = 0;
        double sc = 0, sn = 0;
        for (int a = 1; a < n; ++a) sc += pc[a], sn += pn[a];
        for (int a = 1; a < n; ++a) pc[a] /= sc, pn[a] /= sn;
      }
      const int all[5] = {0, 1, 2, 3, 4};
      const int* list = vapour ? all : all + 1;
      const int nl = vapour ? n : n - 1;
      std::vector<double> vc(nl), vn(nl), grad(nl, 0.0), dense(n, 0.0);
      for (int i = 0; i < nl; ++i) vc[i] = pc[list[i]], vn[i] = pn[list[i]];
      face_grad_add_listed(vc.data(), vn.data(), list, nl, 10.0, m, grad.data());
      face_energy_grad_add(pc.data(), pn.data(), list, nl, 0.1, m, dense.data());
      for (int i = 0; i < nl; ++i) {
        const int a = list[i];
        const double fd = central_diff(pc, a, [&](const std::vector<double>& q) {
          return face_energy(q.data(), pn.data(), n, 0.1, m);
        });
        EXPECT_NEAR(grad[i], fd, 1e-6 * (1 + std::fabs(fd))) << "solid " << solid << " a " << a;
        EXPECT_NEAR(dense[a], fd, 1e-6 * (1 + std::fabs(fd))) << "solid " << solid << " a " << a;
      }
    }
}

TEST(GradientEnergy, SolidSurfaceGainsNothingFromSplittingAGrain) {
  // A grain–vapour face, and the same solid split between two grains in the ratio 0.9 : 0.1:
  // the pairwise form's energy falls by the split (2r(1 − r) of it), the reason a second grain
  // creeps onto a free surface (docs/validation.md); the solid form's stays the same.
  const double pc[2] = {0.7, 0.3}, pn[2] = {0.4, 0.6};  // vapour, grain
  const double r = 0.1;
  const double sc[3] = {0.7, 0.3 * (1 - r), 0.3 * r}, sn[3] = {0.4, 0.6 * (1 - r), 0.6 * r};
  ModelParams m = defaults();
  const double one = face_energy(pc, pn, 2, 0.1, m);
  EXPECT_NEAR(face_energy(sc, sn, 3, 0.1, m), one * (1 - 2 * r * (1 - r)), 1e-9 * one);
  m.solid_surface = true;
  EXPECT_NEAR(face_energy(pc, pn, 2, 0.1, m), one, 1e-12 * one);
  EXPECT_NEAR(face_energy(sc, sn, 3, 0.1, m), one, 1e-12 * one);
}

TEST(Profile, AnalyticWidthAndEnergy) {
  // ∫ 4φ(1−φ) dx = π²ε/8 and ε γ φ'² + (16γ/π²ε) φ(1−φ) integrates to γ.
  const double eps = 0.4, gam = 2.0, L = M_PI * M_PI * eps / 8;
  const int n = 200000;
  double width = 0, energy = 0;
  for (int i = 0; i < n; ++i) {
    const double x = -L + (i + 0.5) * 2 * L / n, hx = 2 * L / n;
    const double p = profile(x, eps);
    const double dp = (profile(x + 1e-7, eps) - profile(x - 1e-7, eps)) / 2e-7;
    width += 4 * p * (1 - p) * hx;
    energy += (eps * gam * dp * dp + 16 * gam / (M_PI * M_PI * eps) * p * (1 - p)) * hx;
  }
  EXPECT_NEAR(width, M_PI * M_PI * eps / 8, 1e-6);
  EXPECT_NEAR(energy, gam, 1e-5);
  EXPECT_EQ(profile(-L - 1e-9, eps), 0.0);
  EXPECT_EQ(profile(L + 1e-9, eps), 1.0);
}

TEST(CellSums, FastTermsEqualTheReferenceFunctions) {
  const ModelParams m = defaults();
  std::mt19937 rng(7);
  for (int n = 2; n <= 7; ++n)
    for (int t = 0; t < 10; ++t) {
      auto p = simplex_point(rng, n);
      if (t % 3 == 0) p[n - 1] = 0.0;  // an absent phase
      const double mu = 0.37 * t - 1.0;
      // The RHS lists only the phases present: the absent one must add nothing.
      std::vector<int> present;
      for (int a = 0; a < n; ++a)
        if (p[a] > 0) present.push_back(a);
      const CellSums c = cell_sums_listed(p.data(), present.data(), static_cast<int>(present.size()), m, mu);
      for (int a = 0; a < n; ++a) {
        EXPECT_NEAR(dw_fast(p.data(), c, m, a), dw(p.data(), n, m, a), 1e-13);
        EXPECT_NEAR(chem_force_fast(p.data(), c, a), chem_force(p.data(), n, m, mu, a), 1e-13);
      }
      EXPECT_NEAR(mobility(p.data(), n, m, h_solid(p.data(), n)), mobility(p.data(), n, m), 0);
    }
}

// Third-phase stability (third_phase.hpp): a grain absent from a flat grain–vapour interface.
TEST(ThirdPhase, TwentyHoldsAThirdGrainOffAFreeSurface) {
  ModelParams m = defaults();
  m.gamma_triple = 20;
  for (const double mu : {-20.0, -5.0, 0.0, 2.0, 5.0, 10.0, 20.0})
    for (const double offset : {0.0, 0.2, 0.5, 0.8})
      EXPECT_LE(third_phase_drive(m, mu, offset), 0.0) << "mu " << mu << " offset " << offset;
}

TEST(ThirdPhase, TheDefaultLetsItOntoASupersaturatedSurface) {
  // γ_t = 10 (the default, docs/validation.md): a surface at μ = 5 (a sphere of R = 8 voxels)
  // takes in any grain next to it; a concave one (a neck, μ < 0) does not.
  const ModelParams m = defaults();
  ASSERT_EQ(m.gamma_triple, 10.0);
  double most = -1e300;
  for (const double offset : {0.0, 0.25, 0.5, 0.75}) {
    most = std::max(most, third_phase_drive(m, 5.0, offset));
    EXPECT_LT(third_phase_drive(m, -5.0, offset), 0.0);
  }
  EXPECT_GT(most, 0.0);
}

TEST(ThirdPhase, TheBoundRisesByEpsTimesCeqPerUnitMu) {
  // On every cell the triple term removes 2γ_tφ_aφ_V/ε from the third grain's 2F_c − F_a − F_V
  // and the chemical term adds 2c_eqμφ_aφ_V, so the bound is linear in μ with slope ε·c_eq.
  const ModelParams m = defaults();
  const double g0 = third_phase_gamma_min(m, 0.0), g5 = third_phase_gamma_min(m, 5.0),
               g10 = third_phase_gamma_min(m, 10.0);
  EXPECT_GT(g0, 5.0);
  EXPECT_NEAR((g10 - g5) / 5.0, m.eps * m.c_solid_eq, 1e-3 * m.eps * m.c_solid_eq);
  EXPECT_NEAR((g5 - g0) / 5.0, m.eps * m.c_solid_eq, 1e-3 * m.eps * m.c_solid_eq);
  EXPECT_LT(third_phase_gamma_min(m, 20.0), 20.0);
  EXPECT_GT(third_phase_gamma_min(m, 2.0), m.gamma_triple);  // two particles at R = 10: μ ≈ 2
}

// -chem_share presence (listed_rates, docs/model.md §3.2): the chemistry decides how much solid
// forms at a cell, the grains' φ decide which grain it joins.
namespace {
struct NeckCell {  // vapour, two grains and a zero third, with made-up forces
  int list[4] = {kVapour, 1, 2, 3};
  double pc[4] = {0.3, 0.5, 0.2, 0.0};
  double force[4] = {1.5, -0.7, 0.4, 2.0};
  double chem[4] = {0.9, -0.3, -0.2, 0.6};
};
}  // namespace

TEST(ChemShare, EqualIsTheMeanOverTheList) {
  const ModelParams m = defaults();
  ASSERT_FALSE(m.chem_by_presence);
  NeckCell c;
  double rate[4];
  listed_rates(c.pc, c.list, 4, c.force, c.chem, m, rate);
  const double mean = (1.5 - 0.7 + 0.4 + 2.0) / 4;
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(rate[i], c.force[i] - mean);
}

TEST(ChemShare, PresenceKeepsTheSolidTotalAndSplitsItByPhi) {
  ModelParams m = defaults();
  NeckCell c;
  double equal[4], presence[4];
  listed_rates(c.pc, c.list, 4, c.force, c.chem, m, equal);
  m.chem_by_presence = true;
  listed_rates(c.pc, c.list, 4, c.force, c.chem, m, presence);
  // The vapour's rate, hence the solid's total, is the same; the rates sum to zero.
  EXPECT_NEAR(presence[0], equal[0], 1e-15);
  EXPECT_NEAR(presence[0] + presence[1] + presence[2] + presence[3], 0.0, 1e-15);
  // The absent grain gets its interface part only: f − χ − mean(f − χ).
  const double mean_int = (0.6 - 0.4 + 0.6 + 1.4) / 4;
  EXPECT_NEAR(presence[3], (2.0 - 0.6) - mean_int, 1e-15);
  // The present grains' chemical shares are in the ratio of their φ (0.5 : 0.2).
  const double share1 = presence[1] - ((-0.7 + 0.3) - mean_int),
               share2 = presence[2] - ((0.4 + 0.2) - mean_int);
  EXPECT_NEAR(share1 / share2, 0.5 / 0.2, 1e-12);
  const double lc = (0.9 - 0.3 - 0.2 + 0.6) / 4;
  EXPECT_NEAR(share1 + share2, (-0.3 - lc) + (-0.2 - lc) + (0.6 - lc), 1e-15);
}

TEST(ChemShare, PresenceMakesTheThirdPhaseBoundIndependentOfMu) {
  // A grain at φ = 0 gets no chemical drive, so what holds it off a free surface is the same
  // at every μ: γ_0 of the flat interface, below the default γ_t = 10.
  ModelParams m = defaults();
  const double g0 = third_phase_gamma_min(m, 0.0);
  m.chem_by_presence = true;
  EXPECT_NEAR(third_phase_gamma_min(m, 0.0), g0, 1e-6 * g0);
  EXPECT_NEAR(third_phase_gamma_min(m, 20.0), g0, 1e-6 * g0);
  EXPECT_LT(g0, m.gamma_triple);
  for (const double mu : {-20.0, 5.0, 20.0}) EXPECT_LT(third_phase_drive(m, mu, 0.5), 0.0);
}

// -ghost_support (listed_rates_supported, docs/model.md §3.2): a grain may not start where its
// stencil holds less than Θ of it.
namespace {
struct SupportCell {  // vapour, a grain, a faint third grain; two face neighbours
  int list[3] = {kVapour, 1, 2};
  double pc[3] = {0.6, 0.4, 2e-4};
  double lo[3] = {0.8, 0.2, 1e-4}, hi[3] = {0.4, 0.6, 5e-4};
  double force[3] = {-1.0, 0.5, 3.0};  // the third grain would grow: 3 − mean > 0
  double chem[3] = {0.0, 0.0, 0.0};
  double sup[3] = {0, 0, 0};
  // The rule's rates (support from the neighbours) and listed_rates' without it.
  void rates(const ModelParams& m, double* rate) {
    const double* pn[2] = {lo, hi};
    double scratch[12];
    int iscratch[6];
    listed_support(pc, pn, 2, 3, sup);
    listed_rates_supported(pc, sup, list, 3, force, chem, m, rate, scratch, iscratch);
  }
  // Where the rule holds nothing its rates are listed_rates' to the bit; the third grain's.
  double unchanged(const ModelParams& m) {
    double rate[3], plain[3];
    rates(m, rate);
    listed_rates(pc, list, 3, force, chem, m, plain);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(rate[i], plain[i]) << i;
    return rate[2];
  }
};
}  // namespace

TEST(GhostSupport, AFaintGrainIsHeldAndLambdaTakesTheOthers) {
  ModelParams m = defaults();
  m.ghost_support = 1e-3;
  SupportCell c;
  double rate[3];
  c.rates(m, rate);
  EXPECT_EQ(c.sup[2], 5e-4);
  EXPECT_EQ(rate[2], 0.0);
  EXPECT_DOUBLE_EQ(rate[0], -1.0 - (-1.0 + 0.5) / 2);  // λ over the vapour and the grain
  EXPECT_DOUBLE_EQ(rate[1], 0.5 - (-1.0 + 0.5) / 2);
  // Support at Θ (a neighbour holds 1e-3): the rates of listed_rates, unchanged.
  c.hi[2] = 1e-3;
  EXPECT_GT(c.unchanged(m), 0.0);
}

TEST(GhostSupport, AFaintGrainMayStillShrinkAndZeroTurnsItOff) {
  ModelParams m = defaults();
  m.ghost_support = 1e-3;
  SupportCell c;
  c.force[2] = -3.0;  // now it decays: nothing is held
  EXPECT_LT(c.unchanged(m), 0.0);
  c.force[2] = 3.0;  // it would grow, but the rule is off
  m.ghost_support = 0;
  EXPECT_GT(c.unchanged(m), 0.0);
}

TEST(GhostSupport, AdvectionBringsNoInflowToAFaintGrain) {
  // A GB cell without vapour: grains 1 and 2 present, grain 3 a trace (support 1e-5) that an
  // upwind flux would feed (A_3 < Ā). Held, and Ā over the other two keeps Σ rates = 0.
  ModelParams m = defaults();
  m.ghost_support = 1e-3;
  const int list[3] = {1, 2, 3};
  const double sup[3] = {0.9, 0.6, 1e-5}, a_s[3] = {0.3, -0.1, -0.5};
  double out[3];
  int held[3];
  advective_rates_supported(sup, list, 3, a_s, m, out, held);
  EXPECT_EQ(out[2], 0.0);
  EXPECT_DOUBLE_EQ(out[0], -(0.3 - 0.1));
  EXPECT_DOUBLE_EQ(out[1], -(-0.1 - 0.1));
  EXPECT_NEAR(out[0] + out[1] + out[2], 0.0, 1e-15);
  // Off: the mean over all three, the trace fed.
  m.ghost_support = 0;
  advective_rates_supported(sup, list, 3, a_s, m, out, held);
  const double mean = (0.3 - 0.1 - 0.5) / 3;
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(out[i], -(a_s[i] - mean));
  EXPECT_GT(out[2], 0.0);
  // With the vapour listed it takes the opposite: no mean, and an outflow is never held.
  const int lv[3] = {kVapour, 1, 2};
  const double sv[3] = {0.5, 0.5, 1e-5}, av[3] = {0.0, 0.2, 0.4};
  m.ghost_support = 1e-3;
  advective_rates_supported(sv, lv, 3, av, m, out, held);
  EXPECT_DOUBLE_EQ(out[1], -0.2);
  EXPECT_DOUBLE_EQ(out[2], -0.4);
}

// The diagnostics' compensated sum (compensated_sum.hpp): a million alike terms summed in two
// orders, and split in two partial sums as two ranks would, give the total (summed in 113-bit
// floating point) to an ulp or two; the plain running sum is off by far more (the order, and so
// rank, dependence it fixes).
TEST(CompensatedSum, OrderAndSplitDoNotMatter) {
  const int n = 1000000;
  std::vector<double> x(n);
  __float128 wide = 0;
  for (int k = 0; k < n; ++k) {
    x[k] = 0.1 + 1e-7 * (k % 977);  // like c over a grain: alike, not exactly representable
    wide += static_cast<__float128>(x[k]);
  }
  const double exact = static_cast<double>(wide);
  CompensatedSum fwd, bwd, lo, hi;
  double plain = 0;
  for (int k = 0; k < n; ++k) fwd.add(x[k]), plain += x[k];
  for (int k = n - 1; k >= 0; --k) bwd.add(x[k]);
  for (int k = 0; k < n; ++k) (k < n / 3 ? lo : hi).add(x[k]);
  const double split = (lo.sum + hi.sum) + (lo.carry + hi.carry);
  const double ulp = std::nextafter(exact, 1e300) - exact;
  EXPECT_LE(std::fabs(fwd.value() - exact), ulp);
  EXPECT_LE(std::fabs(bwd.value() - exact), ulp);
  EXPECT_LE(std::fabs(split - exact), 2 * ulp);
  EXPECT_GT(std::fabs(plain - exact), 100 * ulp);  // what the plain sum did
}
