// SPDX-License-Identifier: GPL-3.0-or-later
// Extremes: c* from 0 to 100, mu from 0.01 to 1, H from 2 d_p up to where no band
// reaches the free surface. The solver converges, or says why not; torque is finite
// and increases with c and with mu.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "common/physics/scaling.hpp"
#include "continuum/band_solver.hpp"

namespace wc = ws::continuum;

namespace {
const ws::Scales kScales;            // docs/physics.md §3 particles: d_p = 2.2 mm, rho = 2000
constexpr double kRhoBulk = 1160.0;  // 0.58 rho
const double kD = kScales.d_p;
}  // namespace

TEST(Extremes, ConvergesOrReportsAndTorqueIsMonotone) {
  int solved = 0, reported = 0;
  for (double H : {2 * kD, 5 * kD, 10 * kD, 0.03, 0.04, 0.06, 0.085}) {
    const wc::CellGeometry g{0.110, 0.0147, 0.085, H};
    for (double mu : {0.01, 0.1, 0.5, 1.0}) {
      double previous_torque = 0.0;
      for (double c_star : {0.0, 0.1, 1.0, 10.0, 100.0}) {
        const double c = c_star * kScales.stress();
        try {
          const auto band = wc::solve_band(wc::YieldProfile::hydrostatic(kRhoBulk, kScales.g, H, mu, c), g);
          ++solved;
          EXPECT_TRUE(std::isfinite(band.torque));
          EXPECT_GT(band.torque, previous_torque) << "H " << H << " mu " << mu << " c* " << c_star;
          EXPECT_GT(band.r_surface, g.R_i);
          EXPECT_LE(band.r_surface, g.R_s);
          previous_torque = band.torque;
        } catch (const wc::NoBandSurface& e) {
          ++reported;
          EXPECT_NE(std::string(e.what()).find("reaches the free surface"), std::string::npos);
          previous_torque = 0.0;  // monotonicity is checked between solved neighbours only
        }
      }
    }
  }
  std::printf("solved %d, reported no band %d\n", solved, reported);
  EXPECT_GT(solved, 60);
  EXPECT_GT(reported, 0);  // H = R_s is beyond any band reaching the surface
}

TEST(Extremes, TorqueIncreasesWithMu) {
  const wc::CellGeometry g{0.110, 0.0147, 0.085, 0.03};
  const double c = 1.0 * kScales.stress();
  double previous = 0.0;
  for (double mu : {0.01, 0.03, 0.1, 0.3, 1.0}) {
    const auto band = wc::solve_band(wc::YieldProfile::hydrostatic(kRhoBulk, kScales.g, g.H, mu, c), g);
    EXPECT_GT(band.torque, previous) << "mu " << mu;
    previous = band.torque;
  }
}

TEST(Extremes, TorqueOfDryBandScalesLinearlyWithMu) {
  // c = 0: the band shape is independent of mu and T is proportional to mu (catches a factor error).
  const wc::CellGeometry g{0.110, 0.0147, 0.085, 0.04};
  const auto a = wc::solve_band(wc::YieldProfile::hydrostatic(kRhoBulk, kScales.g, g.H, 0.1, 0.0), g);
  const auto b = wc::solve_band(wc::YieldProfile::hydrostatic(kRhoBulk, kScales.g, g.H, 0.2, 0.0), g);
  EXPECT_NEAR(b.torque, 2.0 * a.torque, 1e-8 * b.torque);
  EXPECT_NEAR(a.r_surface, b.r_surface, 1e-9);
}

TEST(Extremes, BandHittingTheInnerCylinderIsReported) {
  // A wide inner cylinder (R_i = 0.065 m): the dry band reaches the surface at 0.0726 m for
  // H/R_s = 0.5 but would need r_c = 0.060 m < R_i at H/R_s = 0.65.
  const wc::CellGeometry ok{0.110, 0.065, 0.085, 0.5 * 0.085}, hit{0.110, 0.065, 0.085, 0.65 * 0.085};
  const auto yield = [](double H) { return wc::YieldProfile::hydrostatic(kRhoBulk, kScales.g, H, 0.16, 0.0); };
  EXPECT_NEAR(wc::solve_band(yield(ok.H), ok).r_surface, 0.0726, 0.0005);
  try {
    wc::solve_band(yield(hit.H), hit);
    FAIL() << "expected BandHitsInnerCylinder";
  } catch (const wc::BandHitsInnerCylinder& e) {
    EXPECT_NE(std::string(e.what()).find("inner cylinder"), std::string::npos) << e.what();
  }
}
