// Several periodic images (SPEC §4.1): wedges narrower than the interaction reach near the
// axis. The rotation table and the image count, the Verlet list against brute force with
// images |s| >= 2 and self images, history carried when a wrap changes a pair's image.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <stdexcept>

#include "dem/neighbours.hpp"

using namespace ws::dem;

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr double kRho = 2000.0;

Vec3 polar(double r, double angle, double z) { return {r * std::cos(angle), r * std::sin(angle), z}; }

std::uint64_t key(const Particles& p, const Pair& q) { return pair_key(p.id[q.a], p.id[q.b], q.image); }

std::vector<std::uint64_t> keys(const Particles& p, const std::vector<Pair>& pairs) {
  std::vector<std::uint64_t> k;
  for (const auto& q : pairs) k.push_back(key(p, q));
  std::sort(k.begin(), k.end());
  return k;
}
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
  const auto expect = keys(p, NeighbourList::brute_force(p, per, skin, range));
  EXPECT_EQ(keys(p, nl.pairs), expect);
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
