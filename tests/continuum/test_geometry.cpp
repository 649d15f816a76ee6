// SPDX-License-Identifier: GPL-3.0-or-later
// E15 (docs/physics.md): the geometric torque factor M and its boundary parts.
#include <gtest/gtest.h>

#include "common/error.hpp"
#include "continuum/geometry.hpp"

namespace wc = ws::continuum;

TEST(GeometryFactor, ReferenceCellMatchesHandCalculation) {
  const wc::CellGeometry g{0.110, 0.0147, 0.085, 0.040};
  // Hand calculation (40 digits, mpmath): M = pi [2 H (R_o^2 - R_i^2) + (2/3)(R_o^3 + R_i^3 - 2 R_s^3)]
  //   2 H (R_o^2 - R_i^2)            = 0.08 * 0.01188391        = 9.507128e-4
  //   (2/3)(R_o^3 + R_i^3 - 2 R_s^3) = (2/3) * 1.05926523e-4   = 7.0617682e-5
  //   M = pi * 1.021330482e-3        = 3.2086043391385226e-3 m^3
  const double hand = 3.208604339138522558519e-3;
  const wc::GeometryFactor m = wc::geometry_factor(g);
  EXPECT_NEAR(m.M, hand, 1e-12 * hand);
  // Parts (same hand calculation), with the signs of E9: rotating +, static -.
  EXPECT_NEAR(m.outer_wall, 3.041061688674919855e-3, 1e-12 * hand);
  EXPECT_NEAR(m.inner_wall, -5.430934052113747367e-5, 1e-12 * hand);
  EXPECT_NEAR(m.rotating_bottom, 1.501419489028122019e-3, 1e-12 * hand);
  EXPECT_NEAR(m.static_bottom, -1.279567498043381841e-3, 1e-12 * hand);
  EXPECT_NEAR(m.outer_wall + m.inner_wall + m.rotating_bottom + m.static_bottom, hand, 1e-12 * hand);
}

TEST(GeometryFactor, ScalesAsLengthCubed) {
  const wc::CellGeometry g{0.110, 0.0147, 0.085, 0.040};
  const wc::CellGeometry half{0.055, 0.00735, 0.0425, 0.020};
  EXPECT_NEAR(wc::geometry_factor(half).M, wc::geometry_factor(g).M / 8.0, 1e-15);
}

TEST(GeometryFactor, RejectsInconsistentRadii) {
  EXPECT_THROW(wc::validate({0.05, 0.0147, 0.085, 0.04}), ws::InputError);  // R_o < R_s
  EXPECT_THROW(wc::validate({0.11, 0.09, 0.085, 0.04}), ws::InputError);    // R_i > R_s
  EXPECT_THROW(wc::validate({0.11, 0.0147, 0.085, 0.0}), ws::InputError);   // H = 0
}
