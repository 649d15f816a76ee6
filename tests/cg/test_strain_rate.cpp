// SPDX-License-Identifier: GPL-3.0-or-later
// Velocity and strain-rate fields from analytic kernel gradients (docs/physics.md §6), and wedge
// independence of the toroidal average.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dem/cg/accumulator.hpp"
#include "ring_lattice.hpp"

namespace ws::dem::cg {
namespace {

using test::RingLattice;

const Grid kGrid{10e-3, 130e-3, -15e-3, 95e-3, 2e-3};
const double kW = 4e-3;  // kernel width

/// Rings every 2 mm = w/2 (with rings every w the analytic gradients of the Gaussian carry a
/// lattice ripple of +-1 %), radius 20 .. 120 mm, 40 layers every 2 mm.
RingLattice lattice() {
  RingLattice lat;
  lat.dr = 2e-3;
  lat.i0 = 10;
  lat.i1 = 60;
  return lat;
}

Fields run(const RingLattice& lat, Options::Kernel k = Options::Kernel::Gaussian,
           std::span<const ContactView> contacts = {}) {
  Accumulator acc(kGrid, {k, kW, lat.phi});
  acc.add(lat.view(), contacts, 0.0);
  return acc.finish();
}

/// Calls f(index, r, z) for the nodes a kernel cut-off plus a ring spacing inside the lattice.
template <class F>
int for_interior(const RingLattice& lat, const Fields& f, double r_from, F&& fn) {
  const double margin = 3 * kW + lat.dr;
  int n = 0;
  for (std::size_t a = 0; a < f.nr; ++a)
    for (std::size_t b = 0; b < f.nz; ++b) {
      const double r = f.r[a], z = f.z[b];
      if (r < std::max(r_from, lat.i0 * lat.dr + margin) || r > lat.i1 * lat.dr - margin) continue;
      if (z < lat.z0 + margin || z > lat.z0 + (lat.layers - 1) * lat.dz - margin) continue;
      fn(f.index(a, b), r, z);
      ++n;
    }
  return n;
}

class RigidRotation : public ::testing::TestWithParam<Options::Kernel> {};

// v = Omega z^ x x: omega = Omega everywhere, no shear at all (the -v_phi/r term cancels).
TEST_P(RigidRotation, NoShear) {
  const double Omega = 2 * std::numbers::pi * 0.01;
  RingLattice lat = lattice();
  lat.build([&](const Vec3& x) { return Omega * cross(Vec3{0, 0, 1}, x); });
  const Fields f = run(lat, GetParam());
  int n = 0;
  for (std::size_t i = 0; i < f.density.size(); ++i) {
    if (!(f.density[i] > 1e-6 * lat.bulk_density())) continue;
    ++n;
    EXPECT_LT(f.gammadot[i], 1e-6 * Omega);
    EXPECT_NEAR(f.omega[i], Omega, 1e-12 * Omega);
    EXPECT_NEAR(f.v_phi[i], Omega * f.r[i / f.nz], 1e-12 * Omega * f.r[i / f.nz]);
    EXPECT_NEAR(f.v_r[i], 0.0, 1e-12 * Omega * f.r[i / f.nz]);
    EXPECT_NEAR(f.kinetic_stress_phiphi[i], 0.0, 1e-9);
  }
  EXPECT_GT(n, 1000);
}

INSTANTIATE_TEST_SUITE_P(Kernels, RigidRotation, ::testing::Values(Options::Kernel::Gaussian, Options::Kernel::Lucy));

// v_phi = A z r: d v_phi/dz = A r, d v_phi/dr - v_phi/r = 0, so gammadot = A r / 2.
TEST(StrainRate, VerticalGradientOfVphi) {
  const double A = 2.0;  // 1/(m s)
  RingLattice lat = lattice();
  lat.build([&](const Vec3& x) { return A * x.z * cross(Vec3{0, 0, 1}, x); });
  const Fields f = run(lat);
  const int n = for_interior(lat, f, 0.0, [&](std::size_t i, double r, double z) {
    EXPECT_NEAR(f.omega[i], A * z, 1e-3 * A * z);
    EXPECT_NEAR(f.strain_rate_phiz[i], 0.5 * A * r, 0.01 * 0.5 * A * r);
    EXPECT_NEAR(f.gammadot[i], 0.5 * A * r, 0.01 * 0.5 * A * r) << "r=" << r << " z=" << z;
    EXPECT_NEAR(f.strain_rate_rphi[i], 0.0, 1e-3 * A * r);
  });
  EXPECT_GT(n, 300);
}

// v_phi = B r^2: d v_phi/dr - v_phi/r = B r, so D_rphi = B r / 2 = gammadot. The mass-weighted
// omega carries the toroidal-average bias omega = B (r + O(w^2 / r)): checked where w^2/r^2 < 0.5 %.
TEST(StrainRate, RadialGradientOfVphi) {
  const double B = 3.0;  // 1/(m s)
  RingLattice lat = lattice();
  lat.build([&](const Vec3& x) { return B * std::hypot(x.x, x.y) * cross(Vec3{0, 0, 1}, x); });
  const Fields f = run(lat);
  const int n = for_interior(lat, f, 60e-3, [&](std::size_t i, double r, double) {
    EXPECT_NEAR(f.strain_rate_rphi[i], 0.5 * B * r, 0.01 * 0.5 * B * r);
    EXPECT_NEAR(f.gammadot[i], 0.5 * B * r, 0.01 * 0.5 * B * r);
    EXPECT_NEAR(f.strain_rate_phiz[i], 0.0, 1e-6 * B * r);
  });
  EXPECT_GT(n, 100);
}

// v_r = e r: D_rr = D_phiphi = e (the hoop term v_r / r), D_zz = 0; deviator (e/3, e/3, -2e/3),
// gammadot = e / sqrt(3).
TEST(StrainRate, RadialExpansion) {
  const double e = 0.5;  // 1/s
  RingLattice lat = lattice();
  lat.build([&](const Vec3& x) { return Vec3{e * x.x, e * x.y, 0}; });
  const Fields f = run(lat, Options::Kernel::Lucy);
  const int n = for_interior(lat, f, 60e-3, [&](std::size_t i, double r, double) {
    EXPECT_NEAR(f.v_r[i], e * r, 0.01 * e * r);
    EXPECT_NEAR(f.strain_rate_rr[i], e, 0.01 * e);
    EXPECT_NEAR(f.strain_rate_phiphi[i], e, 0.01 * e);
    EXPECT_NEAR(f.strain_rate_zz[i], 0.0, 1e-6 * e);
    EXPECT_NEAR(f.gammadot[i], e / std::sqrt(3.0), 0.01 * e);
  });
  EXPECT_GT(n, 100);
}

// The same rotationally symmetric particles, velocities and contacts (including contacts
// across the periodic seam) seen in a 30 and a 90 degree wedge give the same fields.
TEST(Wedge, ThirtyAndNinetyDegreesAgree) {
  const auto velocity = [](const Vec3& x) {
    const double r = std::hypot(x.x, x.y);
    return 0.3 * cross(Vec3{0, 0, 1}, x) + (2.0 * x.z * r) * cross(Vec3{0, 0, 1}, x) + Vec3{0.1 * x.x, 0.1 * x.y, 0.02};
  };
  RingLattice w30 = lattice(), w90 = lattice();
  w30.layers = w90.layers = 12;
  w90.phi = 3 * w30.phi;
  w90.per_ring = 3 * w30.per_ring;
  w30.wall_below = w90.wall_below = true;
  w30.build(velocity);
  w90.build(velocity);
  auto c30 = w30.ring_contacts(2e-4, 5e-5), c90 = w90.ring_contacts(2e-4, 5e-5);
  const auto weight = [](int l) { return (12 - l) * 1e-4; };
  for (const auto& c : w30.vertical_contacts(weight)) c30.push_back(c);
  for (const auto& c : w90.vertical_contacts(weight)) c90.push_back(c);
  const Fields f30 = run(w30, Options::Kernel::Gaussian, c30), f90 = run(w90, Options::Kernel::Gaussian, c90);
  // Tolerance: 1e-6 of each field's largest value, plus 1e-9 (SI) for fields that are zero
  // up to round-off (strain_rate_zz here).
  for (const FieldInfo& fi : field_table()) {
    const auto& a = f30.*fi.member;
    const auto& b = f90.*fi.member;
    double scale = 0;
    for (double v : a) scale = std::max(scale, std::abs(v));
    for (std::size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a[i], b[i], 1e-6 * scale + 1e-9) << fi.name << " node " << i;
  }
  // The fields are not trivially zero.
  const std::size_t i = f30.index(30, 10);
  EXPECT_GT(f30.stress_phiphi[i], 0.0);
  EXPECT_GT(f30.stress_zz[i], 0.0);
  EXPECT_GT(f30.gammadot[i], 0.0);
  EXPECT_NEAR(f30.v_z[i], 0.02, 1e-9);
}

}  // namespace
}  // namespace ws::dem::cg
