// SPDX-License-Identifier: GPL-3.0-or-later
// Contact and kinetic stress (docs/physics.md §6; Weinhart et al. 2012 for the line integral).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dem/cg/accumulator.hpp"
#include "ring_lattice.hpp"

namespace ws::dem::cg {
namespace {

using test::RingLattice;
using test::volume_integral;

struct PairCase {
  Options::Kernel kernel;
  bool wall_partner;
  double tol;  // relative to |f| |b|: the Gaussian's kink at 3w limits a grid sum to ~1e-5
};

class SingleContact : public ::testing::TestWithParam<PairCase> {};

// ∫ sigma dV of one contact equals f ⊗ b in the cylindrical basis at the branch midpoint
// (exactly for the rotation invariants tr and zz; up to (b_phi / r)^2 ~ 1e-4 otherwise).
TEST_P(SingleContact, SpaceIntegralIsForceTimesBranch) {
  const PairCase pc = GetParam();
  const double phi0 = 0.3, r0 = 60e-3, z0 = 20e-3;
  const Vec3 xi{r0 * std::cos(phi0), r0 * std::sin(phi0), z0};
  const Vec3 xj = xi - Vec3{1.2e-3, 0.8e-3, 1.1e-3};
  const Vec3 cp = 0.5 * (xi + xj);
  std::vector<Vec3> pos{xi, xj}, vel(2);
  std::vector<double> mass{1e-5, 1e-5}, radius{1e-3, 1e-3};
  std::vector<std::uint8_t> is_free{1, static_cast<std::uint8_t>(pc.wall_partner ? 0 : 1)};
  ContactView c;
  c.i = 0;
  c.j = 1;
  c.xi = xi;
  c.xj = xj;
  c.contact_point = cp;
  c.force = {0.3e-3, -0.5e-3, 0.7e-3};
  c.touching = true;
  const double w = 2e-3, h = w / 8, phi = std::numbers::pi / 6;
  Accumulator acc({r0 - 12e-3, r0 + 12e-3, z0 - 12e-3, z0 + 12e-3, h}, {pc.kernel, w, phi});
  acc.add({pos, vel, mass, radius, is_free, {}}, std::span<const ContactView>(&c, 1), 0.0);
  const Fields f = acc.finish();

  const Vec3 b = xi - (pc.wall_partner ? cp : xj);  // up to the contact point for a wall partner
  const Vec3 m = xi - 0.5 * b;
  const double cm = m.x / std::hypot(m.x, m.y), sm = m.y / std::hypot(m.x, m.y);
  const auto cyl = [&](const Vec3& v) { return Vec3{cm * v.x + sm * v.y, -sm * v.x + cm * v.y, v.z}; };
  const Vec3 F = cyl(c.force), B = cyl(b);
  const double scale = norm(c.force) * norm(b), tol = pc.tol * scale;
  EXPECT_NEAR(volume_integral(f, f.stress_zz, phi), F.z * B.z, tol);
  EXPECT_NEAR(volume_integral(f, f.stress_rr, phi) + volume_integral(f, f.stress_phiphi, phi) +
                  volume_integral(f, f.stress_zz, phi),
              dot(c.force, b), tol);
  EXPECT_NEAR(volume_integral(f, f.stress_rr, phi), F.x * B.x, 1e-4 * scale);
  EXPECT_NEAR(volume_integral(f, f.stress_phiphi, phi), F.y * B.y, 1e-4 * scale);
  EXPECT_NEAR(volume_integral(f, f.stress_rphi, phi), 0.5 * (F.x * B.y + F.y * B.x), 1e-4 * scale);
  EXPECT_NEAR(volume_integral(f, f.stress_rz, phi), 0.5 * (F.x * B.z + F.z * B.x), 1e-4 * scale);
  EXPECT_NEAR(volume_integral(f, f.stress_phiz, phi), 0.5 * (F.y * B.z + F.z * B.y), 1e-4 * scale);
  // 3 V P = tr: the pressure integral is f.b / 3 (positive here: f.b > 0 is repulsive).
  EXPECT_GT(dot(c.force, b), 0.0);
  EXPECT_NEAR(volume_integral(f, f.P, phi), dot(c.force, b) / 3, tol);
}

INSTANTIATE_TEST_SUITE_P(Cases, SingleContact,
                         ::testing::Values(PairCase{Options::Kernel::Lucy, false, 1e-6},
                                           PairCase{Options::Kernel::Lucy, true, 1e-6},
                                           PairCase{Options::Kernel::Gaussian, false, 1e-4},
                                           PairCase{Options::Kernel::Gaussian, true, 1e-4}));

// A column of simple-cubic stacks on a wall layer: each vertical contact carries the weight
// of the particles above it, (L - l) m g; sigma_zz(z) = rho g (z_top - z).
class GravityStack : public ::testing::TestWithParam<Options::Kernel> {};

TEST_P(GravityStack, VerticalStressIsWeightAbove) {
  RingLattice lat;
  lat.wall_below = true;
  lat.build();
  const double g = 9.81, mg = lat.particle_mass() * g;
  const auto contacts = lat.vertical_contacts([&](int l) { return (lat.layers - l) * mg; });
  const double w = lat.dr, h = 2e-3;
  Accumulator acc({10e-3, 130e-3, -15e-3, 95e-3, h}, {GetParam(), w, lat.phi});
  acc.add(lat.view(), contacts, 0.0);
  const Fields f = acc.finish();
  const double rho = lat.bulk_density(), z_top = lat.z0 + (lat.layers - 0.5) * lat.dz;
  const double margin = 3 * w + lat.dr;
  int checked = 0;
  for (std::size_t a = 0; a < f.nr; ++a)
    for (std::size_t b = 1; b + 1 < f.nz; ++b) {
      const double r = f.r[a], z = f.z[b];
      if (r < lat.i0 * lat.dr + margin || r > lat.i1 * lat.dr - margin) continue;
      if (z < lat.z0 + margin || z > z_top - margin) continue;
      const std::size_t i = f.index(a, b);
      const double expected = rho * g * (z_top - z);  // 2.7 kPa at the bottom of the checked range
      EXPECT_NEAR(f.stress_zz[i], expected, 0.01 * expected) << "r=" << r << " z=" << z;
      EXPECT_NEAR(f.stress_rr[i], 0.0, 1e-12 * expected);
      EXPECT_NEAR(f.P[i], expected / 3, 0.01 * expected / 3);
      // Deviator of diag(0, 0, s): J2 = s^2 / 3.
      EXPECT_NEAR(f.tau[i], expected / std::sqrt(3.0), 0.01 * expected);
      // Momentum balance of a static packing, compression positive: d sigma_zz / dz = -rho g.
      const double dsdz = (f.stress_zz[f.index(a, b + 1)] - f.stress_zz[f.index(a, b - 1)]) / (2 * h);
      EXPECT_NEAR(dsdz, -f.density[i] * g, 0.01 * rho * g);
      // Each interior particle touches the one above and the one below.
      EXPECT_NEAR(f.coordination[i], 2.0, 1e-9);
      ++checked;
    }
  EXPECT_GT(checked, 200);
}

INSTANTIATE_TEST_SUITE_P(Kernels, GravityStack, ::testing::Values(Options::Kernel::Gaussian, Options::Kernel::Lucy));

// Layers moving up and down alternately at speed u: mean velocity 0, sigma_kin,zz = rho u^2.
TEST(KineticStress, VelocityFluctuations) {
  RingLattice lat;
  const double u = 0.05;
  lat.build([&](const Vec3& x) {
    const int l = static_cast<int>(std::lround((x.z - lat.z0) / lat.dz));
    return Vec3{0, 0, (l % 2 ? -u : u)};
  });
  Accumulator acc({10e-3, 130e-3, -15e-3, 95e-3, 2e-3}, {Options::Kernel::Gaussian, lat.dr, lat.phi});
  acc.add(lat.view(), {}, 0.0);
  const Fields f = acc.finish();
  const std::size_t i = f.index(30, 20);  // r = 70 mm, z = 25 mm
  const double rho = lat.bulk_density();
  // The compact kernel's transform at the layer period 2 dz = w leaves a ripple below 1e-3 u.
  EXPECT_NEAR(f.v_z[i], 0.0, 2e-3 * u);
  EXPECT_NEAR(f.kinetic_stress_zz[i], rho * u * u, 0.01 * rho * u * u);
  EXPECT_NEAR(f.stress_zz[i], rho * u * u, 0.01 * rho * u * u);
  EXPECT_NEAR(f.kinetic_stress_rr[i], 0.0, 1e-12);
  EXPECT_NEAR(f.P[i], rho * u * u / 3, 0.01 * rho * u * u / 3);
}

}  // namespace
}  // namespace ws::dem::cg
