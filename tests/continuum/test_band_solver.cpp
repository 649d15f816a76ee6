// SPDX-License-Identifier: GPL-3.0-or-later
// The shooting band solver (CVODE + KINSOL) against an independent method on the same
// functional: Newton minimisation of the discretised torque (discrete_band.hpp).
#include <gsl/gsl_sf_ellint.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "continuum/band_solver.hpp"
#include "continuum/density_profile.hpp"
#include "discrete_band.hpp"

namespace wc = ws::continuum;

namespace {

const wc::CellGeometry kReference{0.110, 0.0147, 0.085, 0.040};
constexpr double kRhoBulk = 1200.0;  // 0.6 * 2000 kg/m^3
constexpr double kG = 9.81;

struct Comparison {
  double dr_surface = 0.0;  ///< |r_c(H) shooting - discrete| / R_s
  double dr_max = 0.0;      ///< max over the profile
  double dtorque = 0.0;     ///< relative torque difference
  wc::BandSolution band;
};

/// Discrete minimiser on N and 2N segments, Richardson-extrapolated (midpoint rule: O(h^2)).
Comparison compare(const wc::YieldProfile& yield, const wc::CellGeometry& g) {
  Comparison c;
  c.band = wc::solve_band(yield, g);
  const auto tau = [&](double z) { return yield.tau(z); };
  const int N = 2000;  // multiple of n_out - 1 = 400: every 5th (10th) node is an output point
  const auto coarse = wc::test::minimise_discrete_band(tau, g.R_s, g.H, N, 0.9 * g.R_s);
  const auto fine = wc::test::minimise_discrete_band(tau, g.R_s, g.H, 2 * N, 0.9 * g.R_s);
  const auto extrapolate = [](double a, double b) { return (4.0 * b - a) / 3.0; };
  c.dr_surface = std::abs(c.band.r_surface - extrapolate(coarse.r.back(), fine.r.back())) / g.R_s;
  for (std::size_t k = 0; k < c.band.profile.size(); ++k) {
    const double r = extrapolate(coarse.r[5 * k], fine.r[10 * k]);
    c.dr_max = std::max(c.dr_max, std::abs(c.band.profile[k].r - r) / g.R_s);
  }
  const double T = extrapolate(coarse.torque, fine.torque);
  c.dtorque = std::abs(c.band.torque - T) / T;
  std::printf("r_c(H)/R_s = %.9f  discrete %.9f  |dr|/R_s surface %.2e max %.2e  torque %.9g N m  dT/T %.2e\n",
              c.band.r_surface / g.R_s, extrapolate(coarse.r.back(), fine.r.back()) / g.R_s, c.dr_surface, c.dr_max,
              c.band.torque, c.dtorque);
  return c;
}

}  // namespace

// Stated tolerance: band position within 1e-6 R_s everywhere, torque within 1e-7 relative.
TEST(BandSolver, DryReferenceCellMatchesDirectMinimisation) {
  const auto yield = wc::YieldProfile::hydrostatic(kRhoBulk, kG, kReference.H, 0.5, 0.0);
  const auto c = compare(yield, kReference);
  EXPECT_LT(c.dr_surface, 1e-6);
  EXPECT_LT(c.dr_max, 1e-6);
  EXPECT_LT(c.dtorque, 1e-7);
  // The shift is inward and of the expected size (between the dry small-H asymptote
  // (H/R_s)^2/2 = 0.111 and twice it): a wrong sign or factor 2 fails.
  const double shift = 1.0 - c.band.r_surface / kReference.R_s;
  EXPECT_GT(shift, 0.5 * std::pow(kReference.H / kReference.R_s, 2));
  EXPECT_LT(shift, std::pow(kReference.H / kReference.R_s, 2));
  EXPECT_EQ(c.band.n_stationary, 1);
}

TEST(BandSolver, CohesiveBandMatchesDirectMinimisation) {
  // c such that the cohesive length l = c / (mu rho_b g) is H / 2.
  const double mu = 0.5, c = mu * kRhoBulk * kG * kReference.H / 2.0;
  const wc::CellGeometry g{0.110, 0.0147, 0.085, 0.030};
  const auto yield = wc::YieldProfile::hydrostatic(kRhoBulk, kG, g.H, mu, c);
  const auto cmp = compare(yield, g);
  EXPECT_LT(cmp.dr_surface, 1e-6);
  EXPECT_LT(cmp.dr_max, 1e-6);
  EXPECT_LT(cmp.dtorque, 1e-7);
  // Natural boundary condition r'(H) = 0 holds at the surface.
  EXPECT_NEAR(cmp.band.profile.back().drdz, 0.0, 1e-12);
}

TEST(BandSolver, RefiningTolerancesChangesTorqueByLessThan1e8) {
  // Default options (rtol 1e-10) against 10x tighter CVODE, 100x tighter KINSOL, twice the scan.
  const auto yield = wc::YieldProfile::hydrostatic(kRhoBulk, kG, kReference.H, 0.5, 20.0);
  wc::BandOptions loose, tight;
  tight.rtol = 1e-11;
  tight.newton_tol = 1e-12;
  tight.n_scan = 96;
  const auto a = wc::solve_band(yield, kReference, loose);
  const auto b = wc::solve_band(yield, kReference, tight);
  std::printf("torque rtol 1e-10: %.12g  rtol 1e-11: %.12g  r_c: %.12g / %.12g\n", a.torque, b.torque, a.r_surface,
              b.r_surface);
  EXPECT_LT(std::abs(a.torque - b.torque) / b.torque, 1e-8);
  EXPECT_LT(std::abs(a.r_surface - b.r_surface) / kReference.R_s, 1e-8);
}

TEST(BandSolver, UniformYieldStressMatchesExactSolution) {
  // mu = 0: tau = c uniform, Beltrami's first integral gives the band in closed form:
  // H = r_c F(arccos(r_c / R_s), 1/sqrt 2) / sqrt 2 (F: incomplete elliptic integral of the first kind).
  const wc::CellGeometry g{0.110, 0.0147, 0.085, 0.025};
  const double c = 50.0;
  const auto yield = wc::YieldProfile::hydrostatic(kRhoBulk, kG, g.H, 0.0, c);
  const auto band = wc::solve_band(yield, g);
  const double rc = wc::uniform_band_surface_radius(g.R_s, g.H);
  const double F = gsl_sf_ellint_F(std::acos(rc / g.R_s), 1.0 / std::sqrt(2.0), GSL_PREC_DOUBLE);
  EXPECT_NEAR(rc * F / std::sqrt(2.0), g.H, 1e-12 * g.H);  // quadrature vs elliptic integral
  EXPECT_NEAR(band.r_surface, rc, 1e-8 * g.R_s);
  EXPECT_NEAR(band.torque, wc::uniform_band_torque(g.R_s, rc, c), 1e-8 * band.torque);
  EXPECT_GE(band.exact_residual, 0.0);  // the solver ran its exact-solution check
  EXPECT_LT(band.exact_residual, 1e-7);
  // Small-H limit of the uniform band: R_s - r_c -> H^2 / R_s (twice the dry shift).
  const double h = 0.02 * g.R_s;
  EXPECT_NEAR((g.R_s - wc::uniform_band_surface_radius(g.R_s, h)) / g.R_s, 4e-4, 0.01 * 4e-4);
  // Beyond H/R_s = 0.4224 no uniform-stress band reaches the surface.
  EXPECT_NO_THROW(wc::uniform_band_surface_radius(g.R_s, 0.42 * g.R_s));
  EXPECT_THROW(wc::uniform_band_surface_radius(g.R_s, 0.43 * g.R_s), wc::NoBandSurface);
}

TEST(BandSolver, TabulatedHydrostaticProfileGivesTheSameBand) {
  // The same linear P(z) given as a 9-node table: identical band (piecewise-linear path).
  std::vector<double> zeta, P;
  for (int k = 0; k <= 8; ++k) {
    zeta.push_back(kReference.H * k / 8.0);
    P.push_back(kRhoBulk * kG * zeta.back());
  }
  const auto a = wc::solve_band(wc::YieldProfile::hydrostatic(kRhoBulk, kG, kReference.H, 0.4, 5.0), kReference);
  const auto b = wc::solve_band(wc::YieldProfile::tabulated(zeta, P, 0.4, 5.0), kReference);
  EXPECT_NEAR(a.r_surface, b.r_surface, 1e-9 * kReference.R_s);
  EXPECT_NEAR(a.torque, b.torque, 1e-8 * a.torque);
}

TEST(BandSolver, WhereNewtonStallsOnAMeasuredProfileTheBracketIsBisected) {
  // A measured density column (the default sweep's 75 nl ring run, radially averaged as
  // read_density_column does; 15 bins of 2.2 mm, the top two in the loose surface layer) at the
  // quick cell's nominal H: its kinks make the shooting residual rough at the integration's
  // tolerance, KINSOL's line search finds no better iterate (flag -5), and the sign change the
  // scan bracketed is bisected to newton_tol R_s instead. The band agrees with the one found
  // at ten times tighter CVODE tolerances (whichever way that one converges).
  wc::DensityColumn col;
  for (int j = 0; j < 15; ++j) col.z.push_back(0.0022 * j);
  col.rho = {447.8049307472167,  976.54201639639143, 1241.214236681772,  1276.8296743570938, 1278.0863549736143,
             1277.0117924698513, 1275.0420834305874, 1274.1340269437262, 1272.662990519492,  1268.6115924903575,
             1267.6971109927231, 1263.9152923652434, 1142.3406204584176, 724.54484498896306, 233.82473276719691};
  const wc::CellGeometry g{0.0825, 0.011025, 0.06375, 0.030};
  const auto yield = wc::measured_yield_profile(col, g.H, 9.81, 0.17979748730617764, 6.735840659892074);
  const auto a = wc::solve_band(yield, g);
  wc::BandOptions tight;
  tight.rtol = 1e-11;
  const auto b = wc::solve_band(yield, g, tight);
  std::printf("measured profile: r_c %.12g (bisected %d), rtol 1e-11: r_c %.12g (bisected %d)\n", a.r_surface, a.bisected,
              b.r_surface, b.bisected);
  EXPECT_TRUE(a.bisected) << "Newton stalled: the bisection fallback ran";
  EXPECT_EQ(a.newton_iterations, 0);
  EXPECT_NEAR(a.r_surface, b.r_surface, 1e-6 * g.R_s);
  EXPECT_NEAR(a.torque, b.torque, 1e-6 * b.torque);
  EXPECT_LT(a.bc_residual, 1e-6) << "the bisected surface meets the split";
}
