// SPDX-License-Identifier: GPL-3.0-or-later
// Density, solid fraction, kernel normalisation and the toroidal volume element (docs/physics.md §6).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "common/error.hpp"
#include "dem/cg/accumulator.hpp"
#include "dem/cg/kernel.hpp"
#include "ring_lattice.hpp"

namespace ws::dem::cg {
namespace {

using test::RingLattice;

// ∫∫ W dr dz over the plane by a fine midpoint rule: both kernels integrate to 1.
template <class K>
double plane_integral(const K& k, double h) {
  double sum = 0;
  const int n = static_cast<int>(std::ceil(k.cutoff / h)) + 1;
  for (int a = -n; a <= n; ++a)
    for (int b = -n; b <= n; ++b) sum += k.eval((a + 0.5) * h, (b + 0.5) * h).w * h * h;
  return sum;
}

TEST(Kernel, UnitIntegralAndShape) {
  const double w = 2e-3;
  EXPECT_NEAR(plane_integral(GaussianKernel(w), w / 200), 1.0, 1e-6);
  EXPECT_NEAR(plane_integral(LucyKernel(w), w / 200), 1.0, 1e-6);
  // Peak values: Gaussian (1 - 5.5 e^-4.5) / (2 pi w^2 (1 - 15.625 e^-4.5)), Lucy 5 / (pi (3w)^2).
  const double e45 = std::exp(-4.5);
  EXPECT_NEAR(GaussianKernel(w).eval(0, 0).w * 2 * std::numbers::pi * w * w, (1 - 5.5 * e45) / (1 - 15.625 * e45), 1e-12);
  // C1 at the cut: value and slope vanish.
  const double peak = GaussianKernel(w).eval(0, 0).w;
  EXPECT_NEAR(GaussianKernel(w).eval(2.999 * w, 0).w, 0.0, 1e-7 * peak);
  EXPECT_NEAR(GaussianKernel(w).eval(2.999 * w, 0).grad_factor * w * w, 0.0, 1e-4 * peak);
  // Beyond s = w it is the Gaussian up to the small polynomial correction.
  EXPECT_NEAR(GaussianKernel(w).eval(w, w).w / peak, (std::exp(-1.0) - 4.5 * e45) / (1 - 5.5 * e45), 1e-12);
  EXPECT_NEAR(LucyKernel(w).eval(0, 0).w * std::numbers::pi * 9 * w * w, 5.0, 1e-12);
  EXPECT_EQ(GaussianKernel(w).eval(3.01 * w, 0).w, 0.0);
  EXPECT_EQ(LucyKernel(w).eval(0, 3.0 * w).w, 0.0);
  // Analytic gradient against a central difference, sign included.
  for (const double dr : {0.3 * w, -1.1 * w, 2.0 * w}) {
    const double dz = 0.7 * w, e = 1e-7 * w;
    const GaussianKernel g(w);
    const LucyKernel l(w);
    const double fd_g = (g.eval(dr + e, dz).w - g.eval(dr - e, dz).w) / (2 * e);
    const double fd_l = (l.eval(dr, dz + e).w - l.eval(dr, dz - e).w) / (2 * e);
    EXPECT_NEAR(g.eval(dr, dz).grad_factor * dr, fd_g, 1e-6 * std::abs(fd_g));
    EXPECT_NEAR(l.eval(dr, dz).grad_factor * dz, fd_l, 1e-6 * std::abs(fd_l));
  }
}

Fields lattice_fields(const RingLattice& lat, Options::Kernel kernel, double width, const Grid& grid) {
  Accumulator acc(grid, {kernel, width, lat.phi});
  acc.add(lat.view(), {}, 0.0);
  return acc.finish();
}

class LatticeDensity : public ::testing::TestWithParam<Options::Kernel> {};

TEST_P(LatticeDensity, InteriorDensityAndSolidFraction) {
  RingLattice lat;
  lat.build();
  const double w = lat.dr;
  const Grid grid{10e-3, 130e-3, -15e-3, 95e-3, 2e-3};
  const Fields f = lattice_fields(lat, GetParam(), w, grid);
  const double rho = lat.bulk_density();  // 8.38e-6 kg / (0.5236 * 16e-6 m^2 * 2e-3 m) = 500 kg/m^3
  EXPECT_NEAR(rho, 500.0, 1.0);
  const double margin = 3 * w + lat.dr;
  int checked = 0;
  for (std::size_t a = 0; a < f.nr; ++a)
    for (std::size_t b = 0; b < f.nz; ++b) {
      const double r = f.r[a], z = f.z[b];
      if (r < lat.i0 * lat.dr + margin || r > lat.i1 * lat.dr - margin) continue;
      if (z < lat.z0 + margin || z > lat.z0 + (lat.layers - 1) * lat.dz - margin) continue;
      EXPECT_NEAR(f.density[f.index(a, b)], rho, 0.01 * rho) << "r=" << r << " z=" << z;
      EXPECT_NEAR(f.solid_fraction[f.index(a, b)], rho / lat.rho_s, 0.01 * rho / lat.rho_s);
      ++checked;
    }
  EXPECT_GT(checked, 300);
  // Static particles: no velocity, no stress.
  EXPECT_EQ(f.v_phi[f.index(30, 20)], 0.0);
  EXPECT_EQ(f.P[f.index(30, 20)], 0.0);
  // Every free particle carries 2 bridges in the fixture.
  EXPECT_NEAR(f.bridges_per_particle[f.index(30, 20)], 2.0, 1e-12);
}

TEST_P(LatticeDensity, VolumeIntegralIsTotalMass) {
  // Particles at random (r, z), so that their offsets from the grid nodes are uniform: the
  // grid sum of one kernel is exact only on average over the offset (the Gaussian has a kink
  // at its cut-off: 1e-5 per particle at h = w/8), which a lattice aligned with the grid
  // would not give. Wall particles are not part of the density.
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> ur(20e-3, 120e-3), uz(0.0, 20e-3), uphi(0.0, std::numbers::pi / 6);
  std::vector<Vec3> pos, vel;
  std::vector<double> mass, radius;
  std::vector<std::uint8_t> is_free;
  double total = 0;
  for (int k = 0; k < 20000; ++k) {
    const double r = ur(rng), z = uz(rng), ph = uphi(rng);
    pos.push_back({r * std::cos(ph), r * std::sin(ph), z});
    vel.push_back({});
    mass.push_back(1e-5 * (1 + k % 3));
    radius.push_back(1e-3);
    is_free.push_back(k % 10 != 0);
    if (is_free.back()) total += mass.back();
  }
  const double w = 4e-3, h = w / 8;
  // The grid reaches beyond every particle's cut-off (3w = 12 mm): the whole kernel lies inside.
  const Grid grid{6e-3, 134e-3, -13e-3, 33e-3, h};
  Accumulator acc(grid, {GetParam(), w, std::numbers::pi / 6});
  acc.add({pos, vel, mass, radius, is_free, {}}, {}, 0.0);
  const Fields f = acc.finish();
  EXPECT_NEAR(test::volume_integral(f, f.density, std::numbers::pi / 6) / total, 1.0, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Kernels, LatticeDensity, ::testing::Values(Options::Kernel::Gaussian, Options::Kernel::Lucy));

TEST(Accumulator, RefusesBadInput) {
  const Grid grid{10e-3, 20e-3, 0, 10e-3, 1e-3};
  EXPECT_THROW(Accumulator(grid, {Options::Kernel::Gaussian, 0.0, 1.0}), InputError);
  EXPECT_THROW(Accumulator(grid, {Options::Kernel::Gaussian, 1e-3, 7.0}), InputError);
  EXPECT_THROW(Accumulator({0.0, 20e-3, 0, 10e-3, 1e-3}, {Options::Kernel::Gaussian, 1e-3, 1.0}), InputError);
  Accumulator acc(grid, {Options::Kernel::Gaussian, 1e-3, 1.0});
  EXPECT_THROW(acc.finish(), InputError);  // no snapshot
  RingLattice lat;
  lat.build();
  ParticleView v = lat.view();
  v.mass = v.mass.first(3);
  EXPECT_THROW(acc.add(v, {}, 0.0), InputError);
  ContactView bad;
  bad.i = static_cast<std::uint32_t>(lat.pos.size());
  EXPECT_THROW(acc.add(lat.view(), std::span<const ContactView>(&bad, 1), 0.0), InputError);
}

}  // namespace
}  // namespace ws::dem::cg
