// SPDX-License-Identifier: GPL-3.0-or-later
// Dry limit (c = 0): the band centre at the surface against the empirical law of
// Fenistein & van Hecke, R_c = R_s [1 - (H/R_s)^(5/2)] (docs/physics.md §8). Printed, not forced:
// the test asserts only what the model must satisfy.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "continuum/band_solver.hpp"

namespace wc = ws::continuum;

namespace {
wc::BandSolution dry_band(double aspect) {
  const wc::CellGeometry g{0.110, 0.0147, 0.085, aspect * 0.085};
  // The dry band does not depend on mu or rho_bulk (tau = mu rho_b g (H - z) scales out).
  return wc::solve_band(wc::YieldProfile::hydrostatic(1160.0, 9.81, g.H, 0.16, 0.0), g);
}
}  // namespace

TEST(DryLimit, TableAgainstFensteinVanHecke) {
  std::printf("| H/R_s | r_c(H)/R_s model | 1 - (H/R_s)^(5/2) | model - law | (R_s - r_c)/R_s / ((H/R_s)^2/2) |\n");
  std::printf("| --- | --- | --- | --- | --- |\n");
  double previous = 1.0;
  for (int k = 2; k <= 14; ++k) {
    const double a = 0.05 * k;
    const auto band = dry_band(a);
    const double model = band.r_surface / 0.085, law = 1.0 - std::pow(a, 2.5);
    std::printf("| %.2f | %.5f | %.5f | %+.5f | %.4f |\n", a, model, law, model - law, (1.0 - model) / (0.5 * a * a));
    EXPECT_LT(model, previous) << "the band centre must move inward as H grows (H/R_s = " << a << ")";
    EXPECT_GT(model, 0.0147 / 0.085);
    previous = model;
  }
}

TEST(DryLimit, SmallHeightLimit) {
  // r_c(H) -> R_s, with R_s - r_c = H^2 / (2 R_s) + O(H^4): from w = zeta / r_c near the
  // regular singular point (docs/continuum.md). A wrong factor 2 or sign fails.
  for (double a : {0.005, 0.01, 0.02}) {
    const auto band = dry_band(a);
    const double shift = 1.0 - band.r_surface / 0.085;
    EXPECT_NEAR(shift, 0.5 * a * a, 0.01 * 0.5 * a * a) << "H/R_s = " << a;
  }
}

TEST(DryLimit, SmallHeightLimitWithCohesion) {
  // Small H with cohesive length l = c / (mu rho_b g): to leading order
  // R_s - r_c = [H^2/2 + l H - l^2 ln(1 + H/l)] / R_s (integrating w = (zeta^2 + 2 l zeta) / ((zeta + l) r_c)).
  const double mu = 0.16, rho_b = 1160.0, g = 9.81, H = 0.002;
  for (double l : {0.0005, 0.002, 0.01}) {
    const wc::CellGeometry geo{0.110, 0.0147, 0.085, H};
    const auto band = wc::solve_band(wc::YieldProfile::hydrostatic(rho_b, g, H, mu, l * mu * rho_b * g), geo);
    const double expected = (0.5 * H * H + l * H - l * l * std::log1p(H / l)) / geo.R_s;
    EXPECT_NEAR(geo.R_s - band.r_surface, expected, 0.01 * expected) << "l = " << l;
  }
}
