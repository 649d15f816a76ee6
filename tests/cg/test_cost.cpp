// SPDX-License-Identifier: GPL-3.0-or-later
// Cost of one Accumulator::add() at the size of the reference wedge (docs/physics.md §11): 10^4 free
// and 1.5e3 wall particles, 3e4 contacts, a 50 x 20 grid, w = d_p.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>

#include "dem/cg/accumulator.hpp"

namespace ws::dem::cg {
namespace {

TEST(Cost, AddReferenceWedge) {
  const double phi = std::numbers::pi / 6, d_p = 2.2e-3;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ur(15e-3, 110e-3), uz(0.0, 40e-3), uphi(0.0, phi), u1(-1.0, 1.0);
  const std::size_t n_free = 10000, n = n_free + 1500;
  std::vector<Vec3> pos(n), vel(n);
  std::vector<double> mass(n, 1.1e-5), radius(n, d_p / 2);
  std::vector<std::uint8_t> is_free(n, 1);
  std::vector<std::uint16_t> bridges(n, 3);
  for (std::size_t k = 0; k < n; ++k) {
    const double r = ur(rng), a = uphi(rng);
    pos[k] = {r * std::cos(a), r * std::sin(a), uz(rng)};
    vel[k] = {1e-3 * u1(rng), 1e-3 * u1(rng), 1e-3 * u1(rng)};
    if (k >= n_free) is_free[k] = 0;
  }
  std::vector<ContactView> contacts(30000);
  std::uniform_int_distribution<std::uint32_t> pick_free(0, n_free - 1), pick_any(0, n - 1);
  for (ContactView& c : contacts) {
    c.i = pick_free(rng);
    c.j = pick_any(rng);
    c.xi = pos[c.i];
    Vec3 dir{u1(rng), u1(rng), u1(rng)};
    dir *= 1.0 / norm(dir);
    c.xj = c.xi - d_p * dir;
    c.contact_point = c.xi - 0.5 * d_p * dir;
    c.force = 1e-4 * dir;
    c.touching = true;
  }
  const ParticleView view{pos, vel, mass, radius, is_free, bridges};
  for (const auto kernel : {Options::Kernel::Gaussian, Options::Kernel::Lucy}) {
    Accumulator acc({15e-3, 113e-3, 0.0, 38e-3, 2e-3}, {kernel, d_p, phi});
    ASSERT_EQ(acc.grid().nr(), 50u);
    ASSERT_EQ(acc.grid().nz(), 20u);
    acc.add(view, contacts, 0.0);  // warm-up
    const int reps = 5;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < reps; ++k) acc.add(view, contacts, 0.0);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / reps;
    std::cout << "[ cost     ] add(): " << kernel_name(kernel) << ", 1e4 free + 1.5e3 wall particles, 3e4 contacts, "
              << "50 x 20 grid, w = d_p: " << ms << " ms\n";
    RecordProperty(std::string("add_ms_") + kernel_name(kernel), std::to_string(ms));
    EXPECT_LT(ms, 2000.0);  // a generous bound: guards against an accidental O(n * nodes) loop
    EXPECT_EQ(acc.n_snapshots(), reps + 1);
  }
}

}  // namespace
}  // namespace ws::dem::cg
