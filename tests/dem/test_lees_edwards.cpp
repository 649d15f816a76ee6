// SPDX-License-Identifier: GPL-3.0-or-later
// The Lees–Edwards boundary of the shear box (docs/physics.md E54): image codes, wrapping with
// the velocity jump, a pair across the sliding boundary at many phases of the shift (force,
// branch vector, the jump in the relative velocity), the neighbour list against brute force
// at many phases (no pair missed or doubled), history carried when a particle crosses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <stdexcept>

#include "dem/engine.hpp"
#include "dem/lees_edwards.hpp"
#include "pair_keys.hpp"

using namespace ws::dem;
using ws::dem::test::sorted_pair_keys;

namespace {
constexpr double kRho = 2000.0;
const DryContact kDry{{120.0, 0.5e-3}, {120.0, 0.5e-3, 0.3}, {}};

EngineSettings settings(double dt, double skin) {
  EngineSettings s;
  s.dt = dt;
  s.gravity = {};
  s.skin = skin;
  return s;
}

LeesEdwards box_at(double lx, double ly, double lz, double rate, double offset) {
  return LeesEdwards(LeesEdwards::State{lx, ly, lz, rate, offset, offset, lz});
}

}  // namespace

TEST(LeesEdwards, ImageCodesAndShifts) {
  const LeesEdwards box = box_at(0.01, 0.02, 0.03, 2.0, 0.004);
  std::set<int> seen;
  for (int iz = -1; iz <= 1; ++iz)
    for (int iy = -1; iy <= 1; ++iy)
      for (int ix = -1; ix <= 1; ++ix) {
        const int c = LeesEdwards::code(ix, iy, iz);
        int a = 9, b = 9, d = 9;
        LeesEdwards::digits(c, a, b, d);
        EXPECT_EQ(a, ix);
        EXPECT_EQ(b, iy);
        EXPECT_EQ(d, iz);
        seen.insert(c);
        const Vec3 s = box.shift(c), m = box.shift(-c);
        EXPECT_DOUBLE_EQ(s.x, ix * 0.01 + iz * 0.004);
        EXPECT_DOUBLE_EQ(s.y, iy * 0.02);
        EXPECT_DOUBLE_EQ(s.z, iz * 0.03);
        EXPECT_DOUBLE_EQ(m.x, -s.x);  // the reverse orientation is minus the code
        EXPECT_DOUBLE_EQ(box.velocity_jump(c).x, iz * 2.0 * 0.03);
      }
  EXPECT_EQ(seen.size(), 27u);
  EXPECT_EQ(*seen.begin(), -LeesEdwards::kMaxCode);
}

TEST(LeesEdwards, WrapThroughTheTopShiftsAndTakesTheVelocityJump) {
  const double lx = 0.01, lz = 0.02, rate = 3.0, delta = 0.0037;
  const LeesEdwards box = box_at(lx, lx, lz, rate, delta);
  Vec3 x{0.002, -0.001, 0.5 * lz + 0.001}, v{0.1, 0.2, 0.3};
  ASSERT_TRUE(box.wrap(x, v));
  EXPECT_NEAR(x.z, -0.5 * lz + 0.001, 1e-15);
  EXPECT_NEAR(x.x, 0.002 - delta, 1e-15);          // shifted by -delta, still inside
  EXPECT_NEAR(v.x, 0.1 - rate * lz, 1e-15);         // the profile's jump across the box
  EXPECT_EQ(v.z, 0.3);
  // Through the bottom: +delta, +jump; then x wraps periodically.
  Vec3 y{0.0045, 0.0, -0.5 * lz - 0.0005}, w{0, 0, 0};
  ASSERT_TRUE(box.wrap(y, w));
  EXPECT_NEAR(y.z, 0.5 * lz - 0.0005, 1e-15);
  EXPECT_NEAR(y.x, 0.0045 + delta - lx, 1e-15);
  EXPECT_NEAR(w.x, rate * lz, 1e-15);
  // Relative to the profile u_x = rate z, the peculiar velocity is unchanged by the wrap.
  Vec3 z{0.0, 0.0, 0.5 * lz + 0.002}, u = box.profile(z);
  const double peculiar = 0.05;
  u.x += peculiar;
  box.wrap(z, u);
  EXPECT_NEAR(u.x - box.profile(z).x, peculiar, 1e-14);
}

TEST(LeesEdwards, PairAcrossTheSlidingBoundaryAtEveryPhase) {
  // a just below the top, b just above the bottom: b's image above (iz = +1) overlaps a at
  // the branch vector (0.3 r, -0.2 r, 1.8 r)... for every phase of delta over two periods.
  const double r = 1e-3, lx = 8e-3, ly = 7e-3, lz = 9e-3, rate = 5.0;
  const Vec3 rel{0.3 * r, -0.2 * r, 1.8 * r};  // b's image minus a
  const double dist = norm(rel), delta_ov = 2 * r - dist;
  ASSERT_GT(delta_ov, 0.0);
  std::size_t checked = 0;
  for (int k = 0; k < 64; ++k) {
    const double phase = (k / 32.0 - 1.0) * lx;  // delta in [-Lx, Lx): wrapped at the build
    LeesEdwards box = box_at(lx, ly, lz, rate, phase);
    Particles p;
    const Vec3 xa{-0.45 * lx + 0.11 * k * r, 0.3 * ly, 0.5 * lz - 0.9 * r};
    Vec3 xb = xa + rel - Vec3{phase, 0, lz};  // b + (delta, 0, Lz) = a + rel
    Vec3 vb{};
    box.wrap(xb, vb);  // into the box (x periodic, no z crossing: vb stays zero)
    p.add(xa, r, kRho);
    p.add(xb, r, kRho);
    Engine<DryContact, LeesEdwards> e(kDry, p, box, {}, settings(1e-6, 0.1 * r));
    ASSERT_EQ(e.neighbours().pairs.size(), 1u) << "phase " << phase;
    const Pair q = e.neighbours().pairs[0];
    const auto& P = e.particles();
    const std::uint32_t ia = P.id[q.a] == 0 ? q.a : q.b;  // particle a (id 0)
    // Branch vector across the image: b's image minus a is rel, whatever the orientation.
    const Vec3 xb_img = e.periodicity().image_point(q.image, P.pos[q.b]);
    const Vec3 branch = q.a == ia ? xb_img - P.pos[q.a] : P.pos[q.a] - xb_img;
    EXPECT_NEAR(branch.x, rel.x, 1e-15);
    EXPECT_NEAR(branch.y, rel.y, 1e-15);
    EXPECT_NEAR(branch.z, rel.z, 1e-15);
    // The force on a against an independent evaluation with b placed at its image, moving
    // at the image's velocity +rate Lz in x (the image above slides forward).
    PairState st{xa, {}, {}, r, xa + rel, {rate * lz, 0, 0}, {}, r};
    PairHistory h;
    PairResult ref;
    kDry.evaluate(st, h, 1e-6, ref);
    const Vec3 fa = P.force[ia], fb = P.force[ia == q.a ? q.b : q.a];
    EXPECT_NEAR(fa.x, ref.force.x, 1e-12 * norm(ref.force));
    EXPECT_NEAR(fa.y, ref.force.y, 1e-12 * norm(ref.force));
    EXPECT_NEAR(fa.z, ref.force.z, 1e-12 * norm(ref.force));
    EXPECT_NEAR(fb.x, -fa.x, 1e-18);
    EXPECT_NEAR(fb.z, -fa.z, 1e-18);
    // Repulsion pushes a down (b's image is above) by about k delta; the faster image
    // drags a forward in x (tangential damping of the jump rate Lz): the force's part in
    // the tangent plane points along +x.
    const Vec3 nrm = (1.0 / dist) * rel;
    const Vec3 ft = fa - dot(fa, nrm) * nrm;
    EXPECT_LT(fa.z, -0.9 * 120.0 * delta_ov * rel.z / dist);
    EXPECT_GT(ft.x, 0.0);
    // Without the jump there would be no tangential force at all (both at rest): the
    // agreement above is the jump's.
    PairHistory h0;
    PairResult still;
    kDry.evaluate(PairState{xa, {}, {}, r, xa + rel, {}, {}, r}, h0, 1e-6, still);
    EXPECT_NEAR(norm(still.force - dot(still.force, nrm) * nrm), 0.0, 1e-12 * norm(still.force));
    EXPECT_GT(ft.x, 1e-6);
    ++checked;
  }
  EXPECT_EQ(checked, 64u);
}

TEST(LeesEdwards, VerletListMatchesBruteForceAtManyPhases) {
  // Random polydisperse particles (overlaps allowed) in boxes with 3+ cells per side and
  // with fewer (the periodic cell ranges then repeat cells, which must not double pairs).
  const double rmin = 0.5e-3, rmax = 1.0e-3, skin = 2e-4, range = 1e-4;
  for (const double side : {12e-3, 5.5e-3}) {
    std::mt19937_64 rng(side > 6e-3 ? 3 : 4);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Particles p0;
    const std::size_t n = side > 6e-3 ? 400 : 40;
    for (std::size_t i = 0; i < n; ++i)
      p0.add({side * (u(rng) - 0.5), 1.1 * side * (u(rng) - 0.5), 0.9 * side * (u(rng) - 0.5)},
             rmin + (rmax - rmin) * u(rng), kRho);
    for (int k = 0; k < 41; ++k) {
      Particles p = p0;
      LeesEdwards box = box_at(side, 1.1 * side, 0.9 * side, 1.0, (k / 20.0 - 1.0) * side + 1e-7 * k);
      NeighbourList nl({skin, range, false});
      nl.build(p, box);
      const auto got = sorted_pair_keys(p, nl.pairs);
      const auto want = sorted_pair_keys(p, NeighbourList::brute_force(p, box, skin, range));
      EXPECT_EQ(std::adjacent_find(got.begin(), got.end()), got.end()) << "a pair listed twice";
      EXPECT_EQ(got, want) << "side " << side << " phase " << k;
      EXPECT_GT(want.size(), n / 4);
      // Pairs across the sliding boundary are among them.
      std::size_t across = 0;
      for (const auto& q : nl.pairs) {
        int ix, iy, iz;
        LeesEdwards::digits(q.image, ix, iy, iz);
        across += iz != 0;
      }
      EXPECT_GT(across, 0u);
    }
  }
}

TEST(LeesEdwards, RebuildsWhenTheImagesDriftAndKeepsTheSpringAcrossAWrap) {
  // A touching pair sheared by the boundary: a near the top, b's image above it. The images
  // drift by rate Lz t; the list must be rebuilt once the drift exceeds its allowance.
  const double r = 1e-3, l = 8e-3, rate = 200.0, skin = 0.1 * r, dt = 1e-6;
  LeesEdwards box = box_at(l, l, l, rate, 0.0);
  Particles p;
  p.add({0.0, 0.0, 0.5 * l - 0.95 * r}, r, kRho);
  p.add({0.0, 0.0, -0.5 * l + 0.9 * r}, r, kRho);  // its image at z = l/2 + 0.9 r
  Engine<DryContact, LeesEdwards> e(kDry, p, box, {}, settings(dt, skin));
  const std::size_t builds0 = e.neighbours().builds;
  // Drift per step rate l dt = 1.6e-6 m; allowance skin / 2 = 5e-5 m: a rebuild within ~32 steps
  // (the pair is still touching then).
  const auto steps = static_cast<std::uint64_t>(LeesEdwards::drift_allowance(skin) / (rate * l * dt)) + 2;
  e.run(steps);
  EXPECT_GT(e.neighbours().builds, builds0);
  EXPECT_NEAR(e.periodicity().offset(), rate * l * dt * static_cast<double>(steps), 1e-12);
  ASSERT_EQ(e.neighbours().pairs.size(), 1u);
  const Vec3 xi = e.neighbours().history[0].xi;
  EXPECT_GT(norm(xi), 0.0) << "the sliding image loads the tangential spring";
  // Push a through the top: the rebuild wraps it to the bottom, the pair's image changes,
  // its spring stays.
  const std::uint32_t ia = e.particles().id[0] == 0 ? 0 : 1;
  const int image_before = e.neighbours().pairs[0].image;
  e.particles().pos[ia].z += 1.0 * r;
  e.rebuild();
  ASSERT_EQ(e.neighbours().pairs.size(), 1u);
  EXPECT_LT(e.particles().pos[ia].z, 0.0) << "wrapped to the bottom";
  EXPECT_NE(e.neighbours().pairs[0].image, image_before);
  EXPECT_EQ(e.neighbours().history[0].xi.x, xi.x);
  EXPECT_EQ(e.neighbours().history[0].xi.y, xi.y);
  EXPECT_EQ(e.neighbours().history[0].xi.z, xi.z);
}

TEST(LeesEdwards, RefusesABoxNarrowerThanTwiceTheCut) {
  const double r = 1e-3;
  LeesEdwards box = box_at(3.5 * r, 10 * r, 10 * r, 1.0, 0.0);
  Particles p;
  p.add({0, 0, 0}, r, kRho);
  p.add({0, 0, 3 * r}, r, kRho);
  NeighbourList nl({0.1 * r, 0.0, false});
  EXPECT_THROW(nl.build(p, box), std::runtime_error);
}
