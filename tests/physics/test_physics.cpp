// SPDX-License-Identifier: GPL-3.0-or-later
// The physics core (common/physics/) against independent expressions and hand values:
// E1, E3-E7, E19, E23-E26, E14-E16 (docs/physics.md). Each value would catch a wrong sign,
// a factor 2 or a wrong exponent.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "common/physics/cell.hpp"
#include "common/physics/contact.hpp"
#include "common/physics/liquid.hpp"
#include "common/physics/scaling.hpp"
#include "common/physics/timestep.hpp"
#include "common/physics/torque.hpp"

namespace ph = ws::physics;
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTheta = 20.0 * kPi / 180.0;  // reference contact angle [rad]
constexpr double kDp = 2.2e-3;                 // reference mean diameter [m]

// Composite Simpson rule on [a, b] with n (even) intervals.
template <class F>
double simpson(F f, double a, double b, int n) {
  const double h = (b - a) / n;
  double s = f(a) + f(b);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4.0 : 2.0) * f(a + i * h);
  return s * h / 3.0;
}

TEST(Physics, EffectiveRadiusE1) {
  EXPECT_DOUBLE_EQ(ph::effective_radius(1e-3, 1e-3), 1e-3);                  // equal spheres: their radius
  EXPECT_NEAR(ph::effective_radius(1e-3, 2e-3), 4.0e-3 / 3.0, 1e-18);        // 2 r_i r_j / (r_i + r_j)
  EXPECT_NEAR(ph::effective_radius(1e-3, 1e3), 2e-3, 1e-8);                  // against a wall-like sphere: 2 r_i
  EXPECT_DOUBLE_EQ(ph::effective_radius(1e-3, 2e-3), ph::effective_radius(2e-3, 1e-3));
}

TEST(Physics, BridgeMaxForceAndRuptureE3E4) {
  // E3 for the reference values: pi * 2.2e-3 * 0.02 * cos(20 deg) = 1.2989378e-4 N (physics.md §11).
  EXPECT_NEAR(ph::bridge_max_force(kDp, 0.02, kTheta), 1.2989378310011618e-4, 1e-15);
  EXPECT_DOUBLE_EQ(ph::bridge_max_force(kDp, 0.0, kTheta), 0.0);
  // E4: (1 + theta/2) V_b^(1/3); 14 nl -> 0.28308 mm.
  EXPECT_NEAR(ph::rupture_distance(14e-12, kTheta), 2.830791443688519e-4, 1e-15);
  EXPECT_NEAR(ph::rupture_distance(8e-12, 0.0), 2e-4, 1e-16);  // cube root, not square root
  EXPECT_DOUBLE_EQ(ph::rupture_distance(0.0, kTheta), 0.0);
}

TEST(Physics, WillettForceE5) {
  const double r = 1.1e-3, vb = 14e-12, f0 = 2.0 * kPi * r * 0.02 * std::cos(kTheta);
  EXPECT_DOUBLE_EQ(ph::capillary_force(0.0, r, vb, f0), f0);    // contact value
  EXPECT_DOUBLE_EQ(ph::capillary_force(-1e-5, r, vb, f0), f0);  // touching: still the contact value
  const double s1 = std::sqrt(vb / r);                          // Sbar = 1
  EXPECT_NEAR(ph::scaled_separation(s1, r, vb), 1.0, 1e-15);
  EXPECT_NEAR(ph::capillary_force(s1, r, vb, f0), f0 / 4.55, 1e-12 * f0);  // 1 + 1.05 + 2.5
  EXPECT_NEAR(ph::capillary_force(2.0 * s1, r, vb, f0), f0 / 13.1, 1e-12 * f0);  // 1 + 2.1 + 10
  EXPECT_DOUBLE_EQ(ph::capillary_force(1e-6, r, 0.0, f0), 0.0);  // no liquid: nothing beyond contact
}

TEST(Physics, AdhesiveEnergyE7) {
  for (double vb : {1e-12, 14e-12, 200e-12}) {
    const double r = 1.1e-3, f0 = 2.0 * kPi * r * 0.02 * std::cos(kTheta), sc = ph::rupture_distance(vb, kTheta);
    const double quad = simpson([&](double s) { return ph::capillary_force(s, r, vb, f0); }, 0.0, sc, 2000);
    EXPECT_NEAR(ph::capillary_energy(r, vb, kTheta, f0), quad, 1e-10 * quad) << vb;
  }
  EXPECT_DOUBLE_EQ(ph::capillary_energy(1.1e-3, 0.0, kTheta, 1e-4), 0.0);
}

TEST(Physics, LinearModelE6E7) {
  const double fmax = 1.3e-4, kc = 0.5;  // S_c^lin = 2.6e-4 m
  EXPECT_NEAR(ph::linear_range(fmax, kc), 2.6e-4, 1e-18);
  EXPECT_DOUBLE_EQ(ph::linear_adhesion(1e-5, fmax, kc), fmax);  // touching: f_max
  EXPECT_DOUBLE_EQ(ph::linear_adhesion(0.0, fmax, kc), fmax);
  EXPECT_NEAR(ph::linear_adhesion(-1.3e-4, fmax, kc), 0.5 * fmax, 1e-18);  // half way: half the force
  EXPECT_NEAR(ph::linear_adhesion(-2.6e-4, fmax, kc), 0.0, 1e-18);         // zero at the range
  // E7: the triangle's area f_max S_c / 2.
  EXPECT_NEAR(ph::linear_energy(fmax, kc), 0.5 * fmax * 2.6e-4, 1e-20);
  const double inf = HUGE_VAL;
  EXPECT_DOUBLE_EQ(ph::linear_range(fmax, inf), 0.0);
  EXPECT_DOUBLE_EQ(ph::linear_energy(fmax, inf), 0.0);
}

TEST(Physics, EquivalencesE23E24) {
  const double vb = 14e-12, fmax = ph::bridge_max_force(kDp, 0.02, kTheta), sc = ph::rupture_distance(vb, kTheta);
  const double e = ph::capillary_energy(0.5 * kDp, vb, kTheta, fmax);
  const double kd = ph::kc_equal_distance(fmax, sc), ke = ph::kc_equal_energy(fmax, e);
  EXPECT_NEAR(ph::linear_range(fmax, kd), sc, 1e-15 * sc);     // equal interaction distance
  EXPECT_NEAR(ph::linear_energy(fmax, ke), e, 1e-12 * e);      // equal adhesive energy
  EXPECT_GT(ke, kd);  // the bridge's force decays faster than linearly: less energy than the triangle
  EXPECT_TRUE(std::isinf(ph::kc_equal_distance(fmax, 0.0)));
  EXPECT_TRUE(std::isinf(ph::kc_equal_energy(fmax, 0.0)));
}

TEST(Physics, CollisionTimeAndStabilityE25E26) {
  const double m = 2000.0 * kPi / 6.0 * kDp * kDp * kDp;  // mean particle
  // Reference t_col of two mean particles = 6.7719e-4 s (0.02 t_col = 1.354e-5 s, physics.md §5.5).
  EXPECT_NEAR(ph::collision_time(120.0, 0.5e-3, 0.5 * m), 6.771936366430778e-4, 1e-15);
  EXPECT_NEAR(ph::collision_time(120.0, 0.0, 0.5 * m), kPi * std::sqrt(0.5 * m / 120.0), 1e-16);  // undamped half period
  EXPECT_TRUE(std::isinf(ph::collision_time(120.0, 1.0, 0.5 * m)));                              // overdamped
  // Stability: two of the smallest particles (d_min = 2 d_p / 3 for size ratio 2), tangential
  // mode 3.5 k_t / m_r; 1.2425e-4 s for the defaults.
  const double dmin = 2.0 * kDp / 3.0, mmin = 2000.0 * kPi / 6.0 * dmin * dmin * dmin;
  EXPECT_NEAR(ph::stability_limit(120.0, 120.0, 0.5e-3, mmin), 1.242452806159919e-4, 1e-15);
  EXPECT_NEAR(ph::stability_limit(120.0, 0.0, 0.0, mmin), 2.0 / std::sqrt(120.0 / (0.5 * mmin)), 1e-16);  // normal mode only
}

TEST(Physics, ScalesE19) {
  const ws::Scales sc;  // d_p = 2.2 mm, rho = 2000 kg/m^3, g = 9.81 m/s^2
  EXPECT_NEAR(sc.force(), 1.0938698894163689e-4, 1e-16);  // f_g = rho g (pi/6) d_p^3
  EXPECT_NEAR(sc.stress(), 22.600617549924976, 1e-11);    // f_g / d_p^2
  EXPECT_NEAR(sc.surface_tension(), 4.972135860983495e-2, 1e-14);
  EXPECT_NEAR(sc.torque(), 2.406513756716012e-7, 1e-19);
  EXPECT_DOUBLE_EQ(sc.energy(), sc.torque());
  EXPECT_NEAR(sc.volume(), 1.0648e-8, 1e-20);
  EXPECT_NEAR(0.02 / sc.surface_tension(), 0.40224162330198227, 1e-13);  // gamma* of physics.md §11
}

TEST(Physics, LiquidFromTheKeysUnits) {
  // The scene keys' units to SI, by hand: 14 nl = 14e-12 m^3 = 1.4e-11 m^3; 20 deg = pi/9 rad.
  const ph::Liquid l = ph::Liquid::from_keys(14.0, 0.020, 20.0);
  EXPECT_NEAR(l.vb, 1.4e-11, 1e-26);
  EXPECT_EQ(l.gamma, 0.020);
  EXPECT_NEAR(l.theta, 0.3490658503988659153847381536977, 1e-16);
  EXPECT_EQ(l.theta, kTheta);  // bitwise the reference angle the DEM has always used
  const ph::Liquid right = ph::Liquid::from_keys(1000.0, 0.072, 90.0);
  EXPECT_NEAR(right.vb, 1e-9, 1e-24);  // 1000 nl = 1 microlitre = 1e-9 m^3
  EXPECT_NEAR(right.theta, kPi / 2.0, 1e-16);
  EXPECT_EQ(ph::Liquid::from_keys(0.0, 0.0, 0.0).vb, 0.0);
}

TEST(Physics, GeometryFactorByHandE15) {
  // R_o = 1, R_i = 0, R_s = 1/2, H = 1 (m), by hand: outer wall 2 pi, inner wall 0, rotating
  // bottom (2/3) pi (1 - 1/8) = (7/12) pi, static bottom -(2/3) pi (1/8) = -(1/12) pi;
  // M = 2 pi + (2/3) pi (1 + 0 - 2/8) = (5/2) pi = 7.853981633974483 m^3.
  const ph::GeometryFactor m = ph::geometry_factor({1.0, 0.0, 0.5, 1.0});
  EXPECT_NEAR(m.M, 7.853981633974483096, 1e-15);
  EXPECT_NEAR(m.outer_wall + m.inner_wall + m.rotating_bottom + m.static_bottom, m.M, 1e-15);
  EXPECT_NEAR(m.outer_wall, 2.0 * kPi, 1e-15);
  EXPECT_EQ(m.inner_wall, 0.0);
  EXPECT_NEAR(m.rotating_bottom, 7.0 / 12.0 * kPi, 1e-15);
  EXPECT_NEAR(m.static_bottom, -1.0 / 12.0 * kPi, 1e-15);
  // The cell at another filling height: only H changes (E15 is linear in H, slope 2 pi (R_o^2 - R_i^2)).
  const ph::CellGeometry cell{1.0, 0.0, 0.5, 1.0};
  EXPECT_NEAR(ph::geometry_factor(cell.at_height(2.0)).M - m.M, 2.0 * kPi, 1e-14);
  EXPECT_EQ(cell.at_height(2.0).R_s, 0.5);
}

TEST(Physics, GeometryFactorAndTorqueE14E15E16) {
  // Reference cell, H = 40 mm: M = 3.2086043391e-3 m^3 (docs/continuum.md); H_bed = 39 mm: 3.13394e-3.
  EXPECT_NEAR(ph::geometry_factor({0.110, 0.0147, 0.085, 0.040}).M, 3.208604339138522e-3, 1e-15);
  EXPECT_NEAR(ph::geometry_factor({0.110, 0.0147, 0.085, 0.039}).M, 3.133935530434677e-3, 1e-15);
  const ph::GeometryFactor p = ph::geometry_factor({0.110, 0.0147, 0.085, 0.040});
  EXPECT_NEAR(p.outer_wall + p.inner_wall + p.rotating_bottom + p.static_bottom, p.M, 1e-17);  // the parts sum to M
  EXPECT_NEAR(p.outer_wall, 2.0 * kPi * 0.040 * 0.110 * 0.110, 1e-17);
  EXPECT_LT(p.inner_wall, 0.0);     // static parts count negative
  EXPECT_LT(p.static_bottom, 0.0);
  EXPECT_GT(p.rotating_bottom, 0.0);
  // dM/dH = 2 pi (R_o^2 - R_i^2): the filling height enters linearly.
  const double dM = ph::geometry_factor({0.110, 0.0147, 0.085, 0.040}).M - ph::geometry_factor({0.110, 0.0147, 0.085, 0.039}).M;
  EXPECT_NEAR(dM, 2.0 * kPi * 0.001 * (0.110 * 0.110 - 0.0147 * 0.0147), 1e-17);
  // E14 and E16 are inverse to each other.
  const double M = 3.2e-3, mu = 0.16, P = 250.0, c = 14.0;
  EXPECT_NEAR(ph::macro_torque(M, mu, P, c), 3.2e-3 * (0.16 * 250.0 + 14.0), 1e-15);
  EXPECT_NEAR(ph::equivalent_cohesion(ph::macro_torque(M, mu, P, c), M, mu, P), c, 1e-12);
}

}  // namespace
