// Optimised paths against simple ones (issue 8): the Verlet-list pair loop against a
// brute-force reference over 1000 steps, and 1 thread against 2 (bitwise).
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <map>
#include <numbers>
#include <random>

#include "dem/engine.hpp"

using namespace ws::dem;

namespace {
constexpr double kPi = std::numbers::pi;

Particles column(std::size_t n, unsigned seed) {
  // A jittered lattice (no overlaps) falling onto a floor: collisions, friction, bridges.
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Particles p;
  const double cell = 2.6e-3;
  for (std::size_t k = 0; p.size() < n; ++k) {
    const double ix = static_cast<double>(k % 5), iy = static_cast<double>((k / 5) % 5), iz = static_cast<double>(k / 25);
    const Vec3 x{(ix + 0.5) * cell + 0.3e-3 * (2 * u(rng) - 1), (iy + 0.5) * cell + 0.3e-3 * (2 * u(rng) - 1),
                 (iz + 0.5) * cell + 0.3e-3 * (2 * u(rng) - 1)};
    const auto i = p.add(x, 0.5e-3 + 0.5e-3 * u(rng), 2000.0);
    p.vel[i] = {0.05 * (u(rng) - 0.5), 0.05 * (u(rng) - 0.5), -0.1};
  }
  return p;
}

/// The simplest correct implementation: all pairs every step, history in a map by ids.
struct Reference {
  LiquidContact law;
  Particles p;
  double dt;
  SmoothWalls walls;
  std::map<std::pair<std::uint32_t, std::uint32_t>, PairHistory> hist;

  void forces() {
    const std::size_t n = p.size();
    for (std::size_t i = 0; i < n; ++i) {
      p.force[i] = walls.force(p.pos[i], p.vel[i], p.radius[i]);
      p.torque[i] = {};
    }
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = a + 1; b < n; ++b) {
        const auto key = std::make_pair(p.id[a], p.id[b]);
        const double reach = p.radius[a] + p.radius[b] + law.range(0.5e-3 * 2);
        if (norm2(p.pos[a] - p.pos[b]) > reach * reach && !hist.count(key)) continue;
        PairHistory& h = hist[key];
        const auto r = law.evaluate({p.pos[a], p.vel[a], p.omega[a], p.radius[a], p.pos[b], p.vel[b], p.omega[b],
                                     p.radius[b]},
                                    h, dt);
        if (h.empty()) hist.erase(key);
        if (!r.interacting) continue;
        p.force[a] += r.force;
        p.force[b] -= r.force;
        p.torque[a] += r.torque_a;
        p.torque[b] += r.torque_b;
      }
  }
  void step() {
    const Vec3 g{0, 0, -9.81};
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.vel[i] += 0.5 * dt * (p.inv_mass[i] * p.force[i] + g);
      p.omega[i] += (0.5 * dt * p.inv_inertia[i]) * p.torque[i];
      p.pos[i] += dt * p.vel[i];
    }
    forces();
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.vel[i] += 0.5 * dt * (p.inv_mass[i] * p.force[i] + g);
      p.omega[i] += (0.5 * dt * p.inv_inertia[i]) * p.torque[i];
    }
  }
};

const LiquidContact kLaw{{120.0, 0.5e-3}, {120.0, 0.5e-3, 0.3}, {0.05, 20 * kPi / 180, 14e-12}};
}  // namespace

TEST(Reference, VerletListPairLoopMatchesBruteForceOver1000Steps) {
  const Particles start = column(250, 4);
  const double dt = 2e-5;
  const SmoothWalls walls{true, 0.0, 1.0, 0.0, {120.0, 0.5e-3}};  // floor only (r_out far away)
  EngineSettings s;
  s.dt = dt;
  s.skin = 2e-4;
  Engine<LiquidContact> fast(kLaw, start, Periodicity(), walls, s);
  Reference ref{kLaw, start, dt, walls, {}};
  ref.forces();
  // The engine's first force evaluation advanced the springs; start the reference alike.
  ref.hist.clear();
  for (std::size_t k = 0; k < fast.neighbours().pairs.size(); ++k) {
    const auto& q = fast.neighbours().pairs[k];
    if (!fast.neighbours().history[k].empty())
      ref.hist[{fast.particles().id[q.a], fast.particles().id[q.b]}] = fast.neighbours().history[k];
  }
  for (int k = 0; k < 1000; ++k) {
    fast.step();
    ref.step();
  }
  double worst = 0;
  std::size_t bridges_fast = fast.stats().bridges;
  const auto& pf = fast.particles();
  for (std::size_t i = 0; i < pf.size(); ++i) worst = std::max(worst, norm(pf.pos[i] - ref.p.pos[pf.id[i]]));
  std::size_t bridges_ref = 0;
  for (const auto& [key, h] : ref.hist) bridges_ref += h.bridge;
  EXPECT_LT(worst, 1e-12) << "positions agree to round-off (m)";
  EXPECT_EQ(bridges_fast, bridges_ref);
  EXPECT_GT(fast.neighbours().builds, 3u) << "the list was rebuilt during the run";
  EXPECT_GT(bridges_fast, 20u);
}

TEST(Reference, OneAndTwoThreadsGiveBitwiseIdenticalResults) {
  const Particles start = column(3000, 8);
  EngineSettings s;
  s.dt = 2e-5;
  s.skin = 2e-4;
  const SmoothWalls walls{true, 0.0, 1.0, 0.0, {120.0, 0.5e-3}};
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    Engine<LiquidContact> e(kLaw, start, Periodicity(), walls, s);
    e.run(300);
    return e.particles();
  };
  const Particles one = run(1), two = run(2);
  omp_set_num_threads(1);
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    ASSERT_EQ(one.id[i], two.id[i]);
    ASSERT_EQ(std::memcmp(&one.pos[i], &two.pos[i], sizeof(Vec3)), 0) << i;
    ASSERT_EQ(std::memcmp(&one.omega[i], &two.omega[i], sizeof(Vec3)), 0) << i;
  }
}
