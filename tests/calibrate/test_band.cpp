// SPDX-License-Identifier: GPL-3.0-or-later
// Band detector (docs/physics.md §7.1) and erf band profile on an analytic velocity field.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "calibrate/band.hpp"
#include "calibrate/band_profile.hpp"
#include "common/error.hpp"

using namespace ws::calib;

namespace {

struct Analytic {
  double Ri = 0.0147, Ro = 0.110, H = 0.04, w_rot = 2 * std::numbers::pi * 0.01;
  std::size_t nr = 200, nz = 12;
  double centre(double z) const { return 0.085 - 0.04 * (z / H) * (z / H); }
  double width(double z) const { return 0.004 + 0.01 * z / H; }
  GridField grid() const {
    GridField g;
    for (std::size_t i = 0; i < nr; ++i) g.r.push_back(Ri + (Ro - Ri) * static_cast<double>(i) / static_cast<double>(nr - 1));
    for (std::size_t k = 0; k < nz; ++k) g.z.push_back(H * (static_cast<double>(k) + 0.5) / static_cast<double>(nz));
    g.v.resize(nr * nz);
    return g;
  }
  GridField omega() const {
    GridField g = grid();
    for (std::size_t i = 0; i < nr; ++i)
      for (std::size_t k = 0; k < nz; ++k)
        g.v[i * nz + k] = 0.5 * w_rot * (1.0 + std::erf((g.r[i] - centre(g.z[k])) / width(g.z[k])));
    return g;
  }
  /// |d omega / dr| (a Gaussian centred on the band; the r factor is left out so the
  /// maximum is exactly at the centre).
  GridField gammadot() const {
    GridField g = grid();
    for (std::size_t i = 0; i < nr; ++i)
      for (std::size_t k = 0; k < nz; ++k) {
        const double x = (g.r[i] - centre(g.z[k])) / width(g.z[k]);
        g.v[i * nz + k] = w_rot / (width(g.z[k]) * std::sqrt(std::numbers::pi)) * std::exp(-x * x);
      }
    return g;
  }
};

}  // namespace

TEST(Band, DetectorSelectsPointsAboveFractionOfHeightMaximum) {
  const Analytic a;
  const GridField gd = a.gammadot();
  for (double fraction : {0.8, 0.5}) {
    const Band b = detect_band(gd, fraction);
    ASSERT_EQ(b.heights.size(), a.nz);
    // exp(-x^2) >= fraction  <=>  |r - R_c| <= W sqrt(ln(1/fraction))
    const double half = std::sqrt(std::log(1.0 / fraction));
    std::size_t expected_total = 0;
    for (const auto& h : b.heights) {
      const double W = a.width(h.z), rc = a.centre(h.z);
      std::size_t expected = 0;
      for (double r : gd.r) expected += std::abs(r - rc) <= W * half * (1 + 1e-12) ? 1 : 0;
      // the grid maximum is within one cell of the centre; allow one point each side
      EXPECT_NEAR(static_cast<double>(h.n_points), static_cast<double>(expected), 2.0) << "z " << h.z;
      EXPECT_NEAR(0.5 * (h.r_min + h.r_max), rc, 0.5 * (gd.r[1] - gd.r[0]) + 1e-12);
      EXPECT_NEAR(h.r_max - h.r_min, 2 * W * half, 2.0 * (gd.r[1] - gd.r[0]));
      expected_total += expected;
    }
    EXPECT_NEAR(static_cast<double>(b.ir.size()), static_cast<double>(expected_total), 2.0 * a.nz);
    // each band point really is above the fraction of its height's maximum
    for (std::size_t q = 0; q < b.ir.size(); ++q)
      EXPECT_GE(gd.at(b.ir[q], b.iz[q]), fraction * b.heights[b.iz[q]].gammadot_max);
  }
}

TEST(Band, ErfFitReturnsPrescribedCentreAndWidthPerHeight) {
  const Analytic a;
  const Band b = detect_band(a.gammadot());
  const auto prof = fit_band_profiles(a.omega(), b);
  ASSERT_EQ(prof.size(), a.nz);
  for (const auto& p : prof) {
    ASSERT_TRUE(p.fitted) << p.reason;
    EXPECT_NEAR(p.centre, a.centre(p.z), 1e-8 * a.centre(p.z)) << "z " << p.z;
    EXPECT_NEAR(p.width, a.width(p.z), 1e-7 * a.width(p.z)) << "z " << p.z;
    EXPECT_NEAR(p.amplitude, a.w_rot, 1e-8 * a.w_rot);
  }
  // the band moves inward with height: top centre ~4 cm inside the bottom one
  const double shift = prof.front().centre - prof.back().centre;
  EXPECT_NEAR(shift, 0.04 * (23.0 * 23.0 - 1.0) / 576.0, 1e-9);
}

TEST(Band, DegenerateFieldsAreErrors) {
  Analytic a;
  GridField gd = a.gammadot();
  EXPECT_THROW(detect_band(gd, 0.0), ws::InputError);
  EXPECT_THROW(detect_band(gd, 1.5), ws::InputError);
  GridField zero = gd;
  for (auto& v : zero.v) v = 0.0;
  EXPECT_THROW(detect_band(zero), ws::InputError);
  gd.v[17] = std::nan("");
  try {
    detect_band(gd);
    FAIL();
  } catch (const ws::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gammadot"), std::string::npos);
  }
}

TEST(Band, InertialNumberIsShearRateTimesDiameterOverPressureTime) {
  // gammadot = 2 1/s, d = 2 mm, P = 250 Pa, rho = 2500 kg/m^3: sqrt(P/rho) = 0.316 m/s,
  // I = 2 * 2e-3 / 0.31623 = 0.012649; P <= 0 points are skipped, not NaN.
  const auto I = inertial_numbers({2.0, 1.0, 3.0}, {250.0, 0.0, 1000.0}, 2e-3, 2500.0);
  ASSERT_EQ(I.size(), 2u);
  EXPECT_NEAR(I[0], 0.0126491106, 1e-9);
  EXPECT_NEAR(I[1], 3.0 * 2e-3 / std::sqrt(0.4), 1e-12);
}
