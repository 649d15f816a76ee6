// SPDX-License-Identifier: GPL-3.0-or-later
// Several periodic images (docs/physics.md §4.1): wedges narrower than the interaction reach near the
// axis. The rotation table and the image count, the Verlet list against brute force with
// images |s| >= 2 and self images, history carried when a wrap changes a pair's image, and
// a 36-fold symmetric configuration simulated as a 10 deg wedge, a 30 deg wedge and the
// full ring.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <stdexcept>

#include "dem/engine.hpp"
#include "pair_keys.hpp"

using namespace ws::dem;
using ws::dem::test::pair_key;
using ws::dem::test::sorted_pair_keys;

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr double kRho = 2000.0;
const LiquidContact kLaw{{120.0, 0.5e-3}, {120.0, 0.5e-3, 0.3}, {0.05, 20 * kDeg, 14e-12}};

Vec3 polar(double r, double angle, double z) { return {r * std::cos(angle), r * std::sin(angle), z}; }

std::uint64_t key(const Particles& p, const Pair& q) { return pair_key(p.id[q.a], p.id[q.b], q.image); }
}  // namespace

TEST(PeriodicImages, RotationTableAndImagesNeeded) {
  const double phi = 10 * kDeg;
  const Periodicity per(phi);
  // The table: rotation(s) turns by s Phi; +-1 exactly as the one-image code computed them.
  EXPECT_EQ(per.rotation(1).c, RotZ::angle(phi).c);
  EXPECT_EQ(per.rotation(1).s, RotZ::angle(phi).s);
  EXPECT_EQ(per.rotation(-1).s, -RotZ::angle(phi).s);
  EXPECT_EQ(per.rotation(0).c, 1.0);
  EXPECT_EQ(per.rotation(0).s, 0.0);
  for (int s = -Periodicity::kMaxImage; s <= Periodicity::kMaxImage; ++s) {
    const Vec3 x = per.rotation(s)(Vec3{1, 0, 0.5});
    EXPECT_NEAR(std::remainder(std::atan2(x.y, x.x) - s * phi, 2 * kPi), 0.0, 1e-13) << s;
    EXPECT_EQ(x.z, 0.5);
  }
  // The validity limit m Phi < pi: 17 images for 10 deg, 5 for 30 deg (6 x 30 = 180 is out),
  // 1 for 120 deg, none for 180 deg and for the full ring.
  EXPECT_EQ(per.max_images(), 17);
  EXPECT_EQ(Periodicity(30 * kDeg).max_images(), 5);
  EXPECT_EQ(Periodicity(120 * kDeg).max_images(), 1);
  EXPECT_EQ(Periodicity(180 * kDeg).max_images(), 0);
  EXPECT_EQ(Periodicity(2 * kPi).max_images(), 0);
  EXPECT_FALSE(Periodicity(2 * kPi).periodic());
  // Image s is needed while 2 r_min sin((s-1) Phi/2) < cut: with r_min = 10 mm the gaps are
  // 0, 1.743, 3.473, 5.176 mm for s = 1..4.
  const double r = 0.01, gap3 = 2 * r * std::sin(phi), gap4 = 2 * r * std::sin(1.5 * phi);
  EXPECT_EQ(per.images_needed(r, 1e-6), 1);
  EXPECT_EQ(per.images_needed(r, 4e-3), 3);
  EXPECT_EQ(per.images_needed(r, gap3 * (1 - 1e-9)), 2);
  EXPECT_EQ(per.images_needed(r, gap3 * (1 + 1e-9)), 3);
  EXPECT_EQ(per.images_needed(r, gap4 * (1 + 1e-9)), 4);
  // On the axis, or with a cut wider than the ring's diameter there: beyond the limit.
  EXPECT_GT(per.images_needed(0.0, 1e-3), per.max_images());
  EXPECT_GT(per.images_needed(1e-3, 2.5e-3), per.max_images());
  EXPECT_EQ(Periodicity(2 * kPi).images_needed(0.0, 1.0), 0);
  EXPECT_GT(Periodicity(180 * kDeg).images_needed(1.0, 1e-3), 0) << "180 deg: images +1 and -1 coincide";
}

TEST(PeriodicImages, VerletListMatchesBruteForceInANarrowWedgeNearTheAxis) {
  // A 10 deg wedge from r = 4 mm: images up to +-4 are needed, particles touch their own
  // images. Random positions (overlaps allowed), polydisperse, a few wall particles.
  const double phi = 10 * kDeg, skin = 2e-4, range = 3e-4;
  const Periodicity per(phi);
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Particles p;
  while (p.size() < 500) {
    const double r = 4e-3 + 12e-3 * u(rng) * u(rng);  // denser near the axis
    p.add(polar(r, phi * u(rng), 0.01 * u(rng)), 0.5e-3 + 0.6e-3 * u(rng), kRho);
  }
  for (std::size_t i = 0; i < 40; ++i) p.kind[i] = Kind::Fixed;  // wall-wall pairs skipped
  NeighbourList nl({skin, range, true});
  nl.build(p, per);
  EXPECT_GE(nl.images(), 4);
  const auto expect = sorted_pair_keys(p, NeighbourList::brute_force(p, per, skin, range));
  EXPECT_EQ(sorted_pair_keys(p, nl.pairs), expect);
  // Every listed pair is within its cut with the image it names (catches a wrong sign).
  std::map<int, int> per_image;
  int self = 0;
  for (const auto& q : nl.pairs) {
    const double cut = p.radius[q.a] + p.radius[q.b] + skin + range;
    EXPECT_LT(norm(p.pos[q.a] - per.rotation(q.image)(p.pos[q.b])), cut);
    EXPECT_TRUE(q.a == q.b ? q.image > 0 : p.id[q.a] < p.id[q.b]) << "canonical orientation";
    ++per_image[q.image];
    self += q.a == q.b;
  }
  EXPECT_GT(per_image[2], 20);
  EXPECT_GT(per_image[-2], 20);
  EXPECT_GT(per_image[3] + per_image[-3], 5);
  EXPECT_GT(self, 20);
  EXPECT_EQ(per_image.count(6) + per_image.count(-6), 0u) << "nothing beyond the reach";
}

TEST(PeriodicImages, ParticlesTooNearTheAxisAreRefusedAtTheBuild) {
  Particles p;
  p.add(polar(5e-3, 0.05, 0), 0.5e-3, kRho);
  p.add(polar(0.2e-3, 0.05, 0), 0.5e-3, kRho);  // inside the reach of the axis
  NeighbourList nl({1e-4, 0.0, true});
  try {
    nl.build(p, Periodicity(10 * kDeg));
    FAIL() << "a 10 deg wedge with a particle at r = 0.2 mm";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("10 deg"), std::string::npos) << m;
    EXPECT_NE(m.find("+-17"), std::string::npos) << m;
  }
  EXPECT_NO_THROW(nl.build(p, Periodicity(2 * kPi)));  // the full ring has no images
}

TEST(PeriodicImages, HistoryFollowsAWrapThatChangesTheImage) {
  // Three particles 5 mm from the axis of a 10 deg wedge (images up to +-3). b sits just
  // inside the face Phi, c just inside the face 0; they cross between two builds, b forward
  // (wrapped by -Phi: its images go up by one), c backward (wrapped by +Phi: images down by
  // one, and its spring, kept in its frame where it is first, turns by Phi).
  const double phi = 10 * kDeg, r = 5e-3;
  const Periodicity per(phi);
  Particles p;
  p.add(polar(r, 5 * kDeg, 0), 0.8e-3, kRho);         // a
  p.add(polar(r, 9.95 * kDeg, 0), 0.8e-3, kRho);      // b
  p.add(polar(r, 0.05 * kDeg, 1e-4), 0.8e-3, kRho);   // c
  NeighbourList nl({2e-4, 2e-4, false});
  nl.build(p, per);
  ASSERT_EQ(nl.images(), 3);
  // A distinct spring and a bridge on every pair, in a's frame.
  struct Before {
    std::uint32_t ida, idb;
    int image;
    Vec3 xi;
  };
  std::vector<Before> before;
  for (std::size_t k = 0; k < nl.pairs.size(); ++k) {
    const Pair& q = nl.pairs[k];
    nl.history[k].xi = {1e-7 * static_cast<double>(k + 1), -2e-7 * static_cast<double>(k + 1), 3e-8};
    nl.history[k].bridge = 1;
    before.push_back({p.id[q.a], p.id[q.b], q.image, nl.history[k].xi});
  }
  // Move b and c across their faces by 0.1 deg (the pairs stay within reach).
  const double turn[3] = {0.0, 0.1 * kDeg, -0.1 * kDeg};
  for (std::size_t i = 0; i < 3; ++i) p.pos[i] = RotZ::angle(turn[p.id[i]])(p.pos[i]);
  nl.build(p, per);
  ASSERT_EQ(nl.pairs.size(), before.size());
  // Expected: image + t_a - t_b with t = -1 for b and +1 for c (0 for a self pair); the
  // spring turned by t_a Phi.
  const int wrap[3] = {0, -1, +1};
  std::map<std::uint64_t, const PairHistory*> after;
  for (std::size_t k = 0; k < nl.pairs.size(); ++k) after[key(p, nl.pairs[k])] = &nl.history[k];
  int to_two = 0, from_two = 0;
  for (const auto& q : before) {
    const int s = q.image + wrap[q.ida] - wrap[q.idb];
    const auto it = after.find(pair_key(q.ida, q.idb, s));
    ASSERT_NE(it, after.end()) << q.ida << "-" << q.idb << " image " << q.image;
    const Vec3 want = RotZ::angle(wrap[q.ida] * phi)(q.xi);
    EXPECT_LT(norm(it->second->xi - want), 1e-20) << q.ida << "-" << q.idb << " image " << q.image;
    EXPECT_EQ(it->second->bridge, 1);
    if (s != q.image) {
      to_two += std::abs(s) == 2;
      from_two += std::abs(q.image) == 2;
    }
  }
  EXPECT_GT(to_two, 0) << "a pair whose image became +-2";
  EXPECT_GT(from_two, 0) << "a pair whose image was +-2";
}

namespace {
/// One 10 deg sector's content: a column of free spheres 2.0 to 2.5 mm from the axis, one
/// per 1.1 mm of height, with velocities (+-0.2 m/s about the axis) and spins. So near the
/// axis each sphere overlaps its own copies in the ring (the 10 deg wedge is 0.35 to 0.44
/// mm wide there) up to two sectors away: images +-2 carry contacts, which a wedge can only
/// have where copies overlap by half a diameter (a contact with image 2 needs image 1 closer
/// by the wedge's width).
struct Sector {
  std::vector<Vec3> x, v, w;
  std::vector<double> radius;
};
Sector sector_content(std::size_t n) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Sector s;
  for (std::size_t k = 0; k < n; ++k) {
    const double angle = 10 * kDeg * u(rng);
    const Vec3 e_phi{-std::sin(angle), std::cos(angle), 0};
    s.x.push_back(polar(2.0e-3 + 0.5e-3 * u(rng), angle, 0.6e-3 + 1.1e-3 * static_cast<double>(k)));
    s.radius.push_back(0.46e-3 + 0.06e-3 * u(rng));
    s.v.push_back(0.4 * (u(rng) - 0.5) * e_phi + Vec3{0.02 * (u(rng) - 0.5), 0.02 * (u(rng) - 0.5), -0.02 * u(rng)});
    s.w.push_back({20 * (u(rng) - 0.5), 20 * (u(rng) - 0.5), 20 * (u(rng) - 0.5)});
  }
  return s;
}

/// The sector's content repeated `copies` times, copy j turned by j 10 deg; particle k of
/// copy j has id j n + k.
Particles repeat(const Sector& s, int copies) {
  Particles p;
  for (int j = 0; j < copies; ++j) {
    const RotZ R = RotZ::angle(j * 10 * kDeg);
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      const auto i = p.add(R(s.x[k]), s.radius[k], kRho);
      p.vel[i] = R(s.v[k]);
      p.omega[i] = R(s.w[k]);
    }
  }
  return p;
}

/// Every copy in q against the 10 deg wedge's particle (of n) turned by the copy's multiple of
/// 10 deg, after `steps` steps.
void expect_copies_match(const Particles& p10, std::uint64_t steps, std::size_t n, const Particles& q,
                         const char* name) {
  auto angle_of = [](const Vec3& x) { return std::atan2(x.y, x.x); };
  std::vector<std::size_t> at(n);
  double fscale = 0;
  for (std::size_t i = 0; i < n; ++i) {
    at[p10.id[i]] = i;
    fscale = std::max(fscale, norm(p10.force[i]));
  }
  ASSERT_GT(fscale, 0.0);
  double dx = 0, dv = 0, df = 0, dt = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const std::size_t i10 = at[q.id[i] % n];
    // The copy's sector relative to the 10 deg particle (both may have wrapped).
    const double a = angle_of(q.pos[i]) - angle_of(p10.pos[i10]);
    const RotZ R = RotZ::angle(10 * kDeg * std::round(a / (10 * kDeg)));
    dx = std::max(dx, norm(R(p10.pos[i10]) - q.pos[i]));
    dv = std::max(dv, norm(R(p10.vel[i10]) - q.vel[i]));
    df = std::max(df, norm(R(p10.force[i10]) - q.force[i]));
    dt = std::max(dt, norm(R(p10.torque[i10]) - q.torque[i]));
  }
  std::printf("%s against the 10 deg wedge after %llu steps: |dx| %.2g m, |dv| %.2g m/s, |df| %.2g N (forces up to "
              "%.2g N), |dtorque| %.2g N m\n",
              name, static_cast<unsigned long long>(steps), dx, dv, df, fscale, dt);
  EXPECT_LT(dx, 1e-13) << name << ": positions";
  EXPECT_LT(dv, 1e-9) << name << ": velocities";
  EXPECT_LT(df, 1e-10 * fscale) << name << ": forces";
  EXPECT_LT(dt, 1e-10 * fscale * 1e-3) << name << ": torques";
}

}  // namespace

TEST(PeriodicImages, SymmetricContentGivesTheSameMotionIn10And30DegreeWedgesAndTheFullRing) {
  // 36-fold symmetric content with liquid bridges and friction between smooth cylinders at
  // 1.5 mm and 3.0 mm on a floor, under gravity. The 10 deg wedge needs images up to +-4,
  // the 30 deg wedge +-2, the ring none: a missing or mis-signed image, a self pair counted
  // twice or a history lost at a wrap breaks the agreement at once.
  const std::size_t n = 8;
  const Sector content = sector_content(n);
  EngineSettings s;
  s.dt = 5e-6;
  s.skin = 1e-4;
  s.gravity = {0, 0, -9.81};
  const SmoothWalls walls{true, 1.5e-3, 3.0e-3, 0.0, {120.0, 0.5e-3}};
  Engine<LiquidContact> w10(kLaw, repeat(content, 1), Periodicity(10 * kDeg), walls, s);
  Engine<LiquidContact> w30(kLaw, repeat(content, 3), Periodicity(30 * kDeg), walls, s);
  Engine<LiquidContact> ring(kLaw, repeat(content, 36), Periodicity(2 * kPi), walls, s);
  EXPECT_EQ(w10.neighbours().images(), 4);
  EXPECT_EQ(w30.neighbours().images(), 2);
  EXPECT_EQ(ring.neighbours().images(), 0);
  std::size_t far_pairs = 0, self_pairs = 0, wraps = 0;
  std::vector<double> angle(n);
  auto angle_of = [](const Vec3& x) { return std::atan2(x.y, x.x); };
  for (std::size_t i = 0; i < n; ++i) angle[w10.particles().id[i]] = angle_of(w10.particles().pos[i]);
  auto run = [&](int steps, bool with_ring) {
    for (int step = 0; step < steps; ++step) {
      w10.step();
      w30.step();
      if (with_ring) ring.step();
      for (std::size_t i = 0; i < n; ++i) {  // a wrap turns a particle by 10 deg at once
        const double a = angle_of(w10.particles().pos[i]);
        wraps += std::abs(a - angle[w10.particles().id[i]]) > 5 * kDeg;
        angle[w10.particles().id[i]] = a;
      }
      const auto& nl = w10.neighbours();
      for (std::size_t k = 0; k < nl.pairs.size(); ++k) {
        if (!w10.results()[k].touching) continue;
        far_pairs += std::abs(nl.pairs[k].image) >= 2;
        self_pairs += nl.pairs[k].a == nl.pairs[k].b;
      }
    }
  };
  // The ring's own symmetry is unstable (its copies are free to drift apart from round-off,
  // about tenfold every 50 steps here): compare it early, the wedges later as well.
  run(200, true);
  expect_copies_match(w10.particles(), w10.steps(), n, ring.particles(), "full ring");
  expect_copies_match(w10.particles(), w10.steps(), n, w30.particles(), "30 deg wedge");
  run(300, false);
  expect_copies_match(w10.particles(), w10.steps(), n, w30.particles(), "30 deg wedge");
  EXPECT_GT(far_pairs, 1000u) << "touching pair-steps with |image| >= 2";
  EXPECT_GT(self_pairs, 1000u) << "touching pair-steps of a particle with its own image";
  EXPECT_GT(wraps, 4u) << "particles crossed the seam of the 10 deg wedge";
  EXPECT_GE(w10.stats().bridges, n);
}
