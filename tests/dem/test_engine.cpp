// SPDX-License-Identifier: GPL-3.0-or-later
// Engine tests: restitution, energy conservation, friction, spring rotation,
// neighbour list against brute force, Newton's third law, history, input errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "common/error.hpp"
#include "dem/engine.hpp"
#include "common/physics/timestep.hpp"
#include "dem/validate.hpp"
#include "pair_keys.hpp"

using namespace ws::dem;
using ws::dem::test::pair_key;
using ws::dem::test::sorted_pair_keys;
using ws::physics::collision_time;
using ws::physics::stability_limit;

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kRho = 2000.0;
const law::NormalLinear kNormal{120.0, 0.5e-3};

EngineSettings settings(double dt, Vec3 g = {}, double skin = 1e-4) {
  EngineSettings s;
  s.dt = dt;
  s.gravity = g;
  s.skin = skin;
  return s;
}

/// Random dense cluster of free particles (polydisperse), with random velocities and spins.
Particles random_packing(std::size_t n, double box, double rmin, double rmax, unsigned seed, bool wedge = false,
                         double phi = kPi / 6) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Particles p;
  while (p.size() < n) {
    Vec3 x{box * u(rng), box * u(rng), box * u(rng)};
    if (wedge) {
      const double r = 0.02 + 0.03 * u(rng), a = phi * u(rng);
      x = {r * std::cos(a), r * std::sin(a), box * u(rng)};
    }
    const auto i = p.add(x, rmin + (rmax - rmin) * u(rng), kRho);
    p.vel[i] = {0.01 * (u(rng) - 0.5), 0.01 * (u(rng) - 0.5), 0.01 * (u(rng) - 0.5)};
    p.omega[i] = {10 * (u(rng) - 0.5), 10 * (u(rng) - 0.5), 10 * (u(rng) - 0.5)};
  }
  return p;
}

}  // namespace

TEST(Collision, RestitutionOfTheDampedOscillator) {
  const double r = 1.1e-3, v0 = 0.05;
  Particles p;
  p.add({-r - 1e-5, 0, 0}, r, kRho);
  p.add({r + 1e-5, 0, 0}, r, kRho);
  p.vel[0] = {v0, 0, 0};
  p.vel[1] = {-v0, 0, 0};
  const double m_r = 0.5 * p.mass[0];
  const double tcol = collision_time(kNormal.k, kNormal.gamma0, m_r);
  const double dt = tcol / 2000;
  Engine<DryContact> e({kNormal, {120.0, 0.5e-3, 0.0}, {}}, p, Periodicity(), {}, settings(dt));
  while (e.time() < 2 * tcol + 2e-5 / v0) e.step();
  const double beta = kNormal.gamma0 / (2 * m_r);
  const double w = std::sqrt(kNormal.k / m_r - beta * beta);
  const double e_analytic = std::exp(-beta * kPi / w);
  const double e_sim = (e.particles().vel[1].x - e.particles().vel[0].x) / (2 * v0);
  EXPECT_NEAR(e_sim, e_analytic, 2e-3 * e_analytic) << "analytic " << e_analytic;
  EXPECT_LT(e_analytic, 0.999);  // damping matters at this level
  EXPECT_NEAR(tcol, kPi / w, 1e-15);
}

TEST(Collision, EnergyConservedWithoutDamping) {
  // A free sphere bouncing on a fixed one under gravity, no damping: 1e5 steps.
  const double r = 1.1e-3;
  Particles p;
  p.add({0, 0, 0}, r, kRho, Kind::Fixed);
  p.add({0, 0, 2 * r + 2e-4}, r, kRho);
  const law::NormalLinear elastic{120.0, 0.0};
  const double tcol = collision_time(elastic.k, 0.0, p.mass[1]);
  Engine<DryContact> e({elastic, {120.0, 0.0, 0.0}, {}}, p, Periodicity(), {}, settings(tcol / 50, {0, 0, -9.81}));
  auto energy = [&]() {
    const auto& q = e.particles();
    const std::size_t i = q.kind[0] == Kind::Free ? 0 : 1;
    const double delta = std::max(0.0, 2 * r - norm(q.pos[i] - q.pos[1 - i]));
    return 0.5 * q.mass[i] * norm2(q.vel[i]) + q.mass[i] * 9.81 * q.pos[i].z + 0.5 * elastic.k * delta * delta;
  };
  const double e0 = energy();
  double worst = 0;
  int bounces = 0;
  bool was_touching = false;
  for (int k = 0; k < 100000; ++k) {
    e.step();
    worst = std::max(worst, std::abs(energy() - e0));
    const bool touching = e.stats().contacts > 0;
    if (touching && !was_touching) ++bounces;
    was_touching = touching;
  }
  const double scale = p.mass[1] * 9.81 * 2e-4;  // the drop's potential energy
  EXPECT_LT(worst, 1e-2 * scale) << "energy drift over 1e5 steps";
  EXPECT_GT(bounces, 10);
}

TEST(Tangential, SlidingReachesCoulombLimitOfRepulsivePart) {
  // Pair level: constant overlap, constant sliding velocity; liquid adhesion present to
  // check that the Coulomb limit uses the repulsive part alone (E2 without adhesion).
  const double r = 1.1e-3, delta = 1e-5, mu = 0.3;
  LiquidContact law{kNormal, {120.0, 0.5e-3, mu}, {0.5, 20 * kPi / 180, 14e-12}};
  PairHistory h;
  const double vt = 1e-3, dt = 1e-6;
  PairResult res;
  for (int k = 0; k < 10000; ++k) {  // 1e-5 m of sliding; the spring saturates after mu delta = 3e-6 m
    const PairState s{{2 * r - delta, 0, 0}, {0, vt, 0}, {}, r, {0, 0, 0}, {}, {}, r};
    res = law.evaluate(s, h, dt);
  }
  const double ft = std::hypot(res.force.y, res.force.z);
  EXPECT_NEAR(ft, mu * 120.0 * delta, 1e-12 * ft);
  EXPECT_LT(res.force.y, 0.0) << "friction opposes sliding";
  EXPECT_LT(res.f_normal, 120.0 * delta - 1e-4) << "adhesion acts on the normal force";
  // Both particles get the friction torque: a (on the +x side, sliding +y) feels -y at
  // its contact point -a_a x, torque (-a x) x (-F y) = +a F z.
  EXPECT_NEAR(res.torque_a.z, (r - 0.5 * delta) * ft, 1e-12 * ft * r);
  EXPECT_NEAR(res.torque_a.z, res.torque_b.z, 1e-18);
}

TEST(Tangential, SpringRotatedWithRigidlyRotatingPairKeepsLength) {
  const double r = 1.1e-3, delta = 1e-5;
  DryContact law{kNormal, {120.0, 0.5e-3, 10.0}, {}};
  PairHistory h;
  h.xi = {0, 3e-6, 0};  // pre-loaded spring, tangent to n = x
  const double W = 50.0, dt = 1e-6;  // rigid rotation about z at W rad/s
  double phi = 0;
  for (int k = 0; k < 31416; ++k) {  // ~ 90 degrees
    phi = W * dt * (k + 1);
    const Vec3 n{std::cos(phi), std::sin(phi), 0};
    const Vec3 xa = (r - 0.5 * delta) * n, xb = -(r - 0.5 * delta) * n;
    const Vec3 w{0, 0, W};
    law.evaluate({xa, cross(w, xa), w, r, xb, cross(w, xb), w, r}, h, dt);
  }
  EXPECT_NEAR(norm(h.xi), 3e-6, 1e-15);
  const Vec3 n{std::cos(phi), std::sin(phi), 0};
  EXPECT_NEAR(dot(h.xi, n), 0.0, 1e-15);
  // The spring turned with the pair: now along the rotated y axis.
  EXPECT_NEAR(dot(h.xi, Vec3{-std::sin(phi), std::cos(phi), 0}), 3e-6, 1e-9);
}

TEST(Neighbours, MatchBruteForceOnRandomPolydispersePackings) {
  for (unsigned seed : {1u, 2u, 3u}) {
    for (double rmin : {1.1e-3, 0.5e-3}) {  // monodisperse and polydisperse
      Particles p = random_packing(600, 0.03, rmin, 1.1e-3, seed);
      p.kind[0] = Kind::Fixed;  // wall-wall pairs are skipped, free-wall kept
      p.kind[1] = Kind::Fixed;
      const double skin = 2e-4, range = 3e-4;
      NeighbourList nl({skin, range, true});
      nl.build(p, Periodicity());
      const auto expect = sorted_pair_keys(p, NeighbourList::brute_force(p, Periodicity(), skin, range));
      EXPECT_EQ(sorted_pair_keys(p, nl.pairs), expect) << "seed " << seed;
      EXPECT_GT(expect.size(), 200u);
    }
  }
}

TEST(Neighbours, MatchBruteForceInPeriodicWedgeIncludingSeamImages) {
  const double phi = kPi / 6;
  Particles p = random_packing(800, 0.02, 0.6e-3, 1.2e-3, 7, true, phi);
  const Periodicity per(phi);
  NeighbourList nl({2e-4, 3e-4, true});
  nl.build(p, per);
  const auto expect = sorted_pair_keys(p, NeighbourList::brute_force(p, per, 2e-4, 3e-4));
  EXPECT_EQ(sorted_pair_keys(p, nl.pairs), expect);
  const auto seam = std::count_if(nl.pairs.begin(), nl.pairs.end(), [](const Pair& q) { return q.image != 0; });
  EXPECT_GT(seam, 20);
}

TEST(Newton, TotalForceAndTorqueVanishInAFreeCluster) {
  Particles p = random_packing(500, 0.015, 0.7e-3, 1.1e-3, 11);
  Engine<LiquidContact> e({kNormal, {120.0, 0.5e-3, 0.3}, {0.02, 20 * kPi / 180, 14e-12}}, p, Periodicity(), {},
                          settings(1e-6));
  for (int k = 0; k < 20; ++k) e.step();
  Vec3 F, L;
  double fscale = 0;
  const auto& q = e.particles();
  for (std::size_t i = 0; i < q.size(); ++i) {
    F += q.force[i];
    L += cross(q.pos[i], q.force[i]) + q.torque[i];
    fscale += norm(q.force[i]);
  }
  ASSERT_GT(e.stats().contacts, 500u);
  ASSERT_GT(e.stats().bridges, e.stats().contacts);
  EXPECT_LT(norm(F), 1e-13 * fscale);
  EXPECT_LT(norm(L), 1e-13 * fscale * 0.015);
}

TEST(Newton, AngularMomentumAboutAxisConservedAcrossTheSeam) {
  const double phi = kPi / 6;
  Particles p = random_packing(700, 0.02, 0.8e-3, 1.2e-3, 5, true, phi);
  Engine<LiquidContact> e({kNormal, {120.0, 0.5e-3, 0.3}, {0.02, 20 * kPi / 180, 14e-12}}, p, Periodicity(phi), {},
                          settings(1e-6));
  e.step();
  double Lz = 0, scale = 0;
  const auto& q = e.particles();
  for (std::size_t i = 0; i < q.size(); ++i) {
    Lz += cross(q.pos[i], q.force[i]).z + q.torque[i].z;
    scale += norm(q.force[i]) * 0.05;
  }
  EXPECT_LT(std::abs(Lz), 1e-13 * scale);
}

TEST(Neighbours, HistorySurvivesRebuildAndResort) {
  Particles p = random_packing(400, 0.012, 0.8e-3, 1.1e-3, 3);
  Engine<LiquidContact> e({kNormal, {120.0, 0.5e-3, 0.3}, {0.02, 20 * kPi / 180, 14e-12}}, p, Periodicity(), {},
                          settings(1e-6, {}, 1e-4));
  for (int k = 0; k < 5; ++k) e.step();
  // Record histories by persistent ids, force a rebuild with re-sorting, compare.
  auto snapshot = [&]() {
    std::vector<std::pair<std::uint64_t, PairHistory>> v;
    const auto& nl = e.neighbours();
    for (std::size_t k = 0; k < nl.pairs.size(); ++k)
      if (!nl.history[k].empty())
        v.push_back({pair_key(e.particles().id[nl.pairs[k].a], e.particles().id[nl.pairs[k].b], nl.pairs[k].image),
                     nl.history[k]});
    std::sort(v.begin(), v.end(), [](auto& x, auto& y) { return x.first < y.first; });
    return v;
  };
  const auto before = snapshot();
  ASSERT_GT(before.size(), 100u);
  std::reverse(e.particles().pos.begin(), e.particles().pos.end());  // scramble storage order...
  std::reverse(e.particles().pos.begin(), e.particles().pos.end());  // ...and restore: ids unchanged
  e.rebuild();
  const auto after = snapshot();
  ASSERT_EQ(before.size(), after.size());
  for (std::size_t k = 0; k < before.size(); ++k) {
    EXPECT_EQ(before[k].first, after[k].first);
    EXPECT_EQ(before[k].second.bridge, after[k].second.bridge);
    EXPECT_EQ(before[k].second.xi.x, after[k].second.xi.x);
  }
}

TEST(Inputs, BadParticlesAndTimeStepAreRefused) {
  Particles p;
  p.add({0, 0, 0}, 1e-3, kRho);
  p.add({0.01, 0, 0}, 1e-3, kRho);
  EXPECT_NO_THROW(validate_particles(p));
  Particles bad = p;
  bad.radius[0] = 0.0;
  EXPECT_THROW(validate_particles(bad), ws::InputError);
  bad = p;
  bad.radius[1] = -1e-3;
  EXPECT_THROW(validate_particles(bad), ws::InputError);
  bad = p;
  bad.pos[1].y = NAN;
  EXPECT_THROW(validate_particles(bad), ws::InputError);
  bad = p;
  bad.pos[1] = {1.5e-3, 0, 0};  // 25 % overlap
  try {
    validate_particles(bad);
    FAIL();
  } catch (const ws::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("overlap"), std::string::npos);
  }
  bad.pos[1] = {2e-3 - 1e-6, 0, 0};  // tiny overlap is fine
  EXPECT_NO_THROW(validate_particles(bad));
  // Time step: limit for the lightest particle; refuse above, accept at 0.9.
  const double m = p.mass[0];
  const double lim = stability_limit(120.0, 120.0, 0.5e-3, m);
  EXPECT_NO_THROW(check_time_step(0.9 * lim, lim));
  EXPECT_THROW(check_time_step(1.01 * lim, lim), ws::InputError);
  EXPECT_THROW(check_time_step(-1.0, lim), ws::InputError);
  // The tangential mode (factor 3.5) sets the limit for k_t = k.
  EXPECT_NEAR(lim, 2.0 / std::sqrt(3.5 * 120.0 / (0.5 * m)) *
                       (std::sqrt(1 + std::pow(0.5e-3 / (m * std::sqrt(3.5 * 120.0 / (0.5 * m))), 2)) -
                        0.5e-3 / (m * std::sqrt(3.5 * 120.0 / (0.5 * m)))),
              1e-15);
}

TEST(Inputs, TimeStepNearTheLimitStaysStable) {
  // 0.9 of the stability limit: a dense cluster must not blow up.
  Particles p = random_packing(300, 0.012, 0.7e-3, 1.1e-3, 9);
  double mmin = 1e300;
  for (double m : p.mass) mmin = std::min(mmin, m);
  const double lim = stability_limit(120.0, 120.0, 0.5e-3, mmin);
  Engine<DryContact> e({kNormal, {120.0, 0.5e-3, 0.5}, {}}, p, Periodicity(), {}, settings(0.9 * lim));
  // Energy bound: kinetic plus the elastic energy stored in the initial overlaps.
  double e0 = e.kinetic_energy();
  for (const auto& r : e.results())
    if (r.touching) e0 += 0.5 * kNormal.k * r.delta * r.delta;
  double worst = 0;
  for (int k = 0; k < 3000; ++k) {
    e.step();
    worst = std::max(worst, e.kinetic_energy());
  }
  EXPECT_TRUE(std::isfinite(worst));
  EXPECT_LT(worst, e0) << "kinetic energy bounded by the initial energy";
  EXPECT_GT(worst, 0.1 * e0) << "the overlaps did push the particles apart";
}
