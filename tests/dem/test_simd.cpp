// SPDX-License-Identifier: GPL-3.0-or-later
// The pair loop's levels (dem/contact/dispatch.*, issue 29): the law written once serves a
// double and the lanes alike (the adhesive range per pair, not at r = 0), and the level
// names, the WETSHEAR_SIMD override and the refusals. The bitwise equality of every level
// with the scalar path over 1000 steps is in test_reference.cpp.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "common/error.hpp"
#include "dem/contact/dispatch.hpp"
#include "dem/contact/pair.hpp"

using namespace ws::dem;

namespace {
/// A made-up adhesion law whose range grows with the pair (0.2 r): a constant 1e-4 N while
/// the bridge holds. The laws of the scenes have pair-independent ranges, so only such a
/// law tells range(r) from range(0).
struct GrowingRange {
  static constexpr bool kActive = true;
  template <class T>
  T range(const T& r) const {
    return 0.2 * r;
  }
  double contact_force(double) const { return 1e-4; }
  template <class T, class M>
  T force(const T& delta, const T& r, M& bridge) const {
    const M on = law::update_bridge(delta, range(r), bridge);
    return select(on, T(1e-4), T(0.0));
  }
};
using GrowingContact = Contact<GrowingRange>;
const GrowingContact kGrowing{{120.0, 0.5e-3}, {120.0, 0.5e-3, 0.3}, {}};

/// Two spheres of radius 1 mm (r = 1 mm, range 0.2 mm) a gap `gap` apart along x, at rest.
PairState apart_by(double gap) { return {{0, 0, 0}, {}, {}, 1e-3, {-(2e-3 + gap), 0, 0}, {}, {}, 1e-3}; }
}  // namespace

TEST(Simd, TheAdhesiveRangeIsThePairsOnDoublesAndOnLanes) {
  // A bridge 0.1 mm long holds (range 0.2 r = 0.2 mm); one 0.3 mm long ruptures. With the
  // range taken at r = 0 (the old lane body's range(0.0)) the first would rupture too.
  PairHistory near{{}, 1}, far{{}, 1};
  const PairResult a = kGrowing.evaluate(apart_by(0.1e-3), near, 1e-5);
  const PairResult b = kGrowing.evaluate(apart_by(0.3e-3), far, 1e-5);
  EXPECT_TRUE(a.interacting);
  EXPECT_EQ(a.f_adhesive, 1e-4);
  EXPECT_EQ(a.f_normal, -1e-4);
  EXPECT_DOUBLE_EQ(a.force.x, -1e-4) << "a pulled towards b (at -x)";
  EXPECT_EQ(near.bridge, 1);
  EXPECT_FALSE(b.interacting);
  EXPECT_EQ(far.bridge, 0) << "ruptured";

  // The same body on two lanes: lane 0 the near pair, lane 1 the far one.
  using L = Lanes<2>;
  auto lanes = [](double x0, double x1) { return L(_mm_set_pd(x1, x0)); };
  const PairState s0 = apart_by(0.1e-3), s1 = apart_by(0.3e-3);
  auto v3 = [&](const Vec3& p, const Vec3& q) {
    return Vec3L<2>{lanes(p.x, q.x), lanes(p.y, q.y), lanes(p.z, q.z)};
  };
  const PairStateT<L> st{v3(s0.xa, s1.xa), v3(s0.va, s1.va), v3(s0.wa, s1.wa), lanes(s0.ra, s1.ra),
                         v3(s0.xb, s1.xb), v3(s0.vb, s1.vb), v3(s0.wb, s1.wb), lanes(s0.rb, s1.rb)};
  Vec3L<2> xi{};
  LaneMask<2> bridge(true);
  PairResultT<L> r;
  kGrowing.evaluate(st, xi, bridge, 1e-5, r);
  EXPECT_TRUE(r.interacting[0]);
  EXPECT_EQ(r.f_adhesive[0], a.f_adhesive);
  EXPECT_EQ(r.force.x[0], a.force.x);
  EXPECT_TRUE(bridge[0]);
  EXPECT_FALSE(r.interacting[1]);
  EXPECT_FALSE(bridge[1]) << "ruptured";
}

TEST(Simd, LevelNamesTheOverrideAndTheRefusals) {
  EXPECT_EQ(simd::parse("scalar", "k"), simd::Level::Scalar);
  EXPECT_EQ(simd::parse("sse2", "k"), simd::Level::SSE2);
  EXPECT_EQ(simd::parse("avx2", "k"), simd::Level::AVX2);
  EXPECT_EQ(simd::parse("avx512", "k"), simd::Level::AVX512);
  EXPECT_EQ(simd::parse("auto", "k"), simd::Level::Auto);
  try {
    simd::parse("avx", "WETSHEAR_SIMD");
    ADD_FAILURE() << "avx accepted";
  } catch (const ws::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("WETSHEAR_SIMD"), std::string::npos) << m;
    EXPECT_NE(m.find("'avx'"), std::string::npos) << m;
    EXPECT_NE(m.find("scalar, sse2, avx2, avx512"), std::string::npos) << m;
  }
  EXPECT_TRUE(simd::supported(simd::Level::SSE2)) << "baseline x86-64";
  EXPECT_TRUE(simd::supported(simd::widest()));
  EXPECT_NE(simd::widest(), simd::Level::Scalar);

  ::unsetenv("WETSHEAR_SIMD");
  EXPECT_EQ(simd::resolve(simd::Level::Auto), simd::default_level());
  EXPECT_EQ(simd::default_level(), simd::supported(simd::Level::AVX2) ? simd::Level::AVX2 : simd::Level::Scalar);
  ::setenv("WETSHEAR_SIMD", "auto", 1);
  EXPECT_EQ(simd::resolve(simd::Level::Auto), simd::widest()) << "auto asked for: the widest level";
  ::setenv("WETSHEAR_SIMD", "scalar", 1);
  EXPECT_EQ(simd::resolve(simd::Level::Auto), simd::Level::Scalar);
  EXPECT_EQ(simd::resolve(simd::Level::SSE2), simd::Level::SSE2) << "a level asked for by the API wins";
  ::setenv("WETSHEAR_SIMD", "sse4", 1);
  EXPECT_THROW(simd::resolve(simd::Level::Auto), ws::InputError);
  ::unsetenv("WETSHEAR_SIMD");
  for (simd::Level l : {simd::Level::AVX2, simd::Level::AVX512}) {
    if (simd::supported(l)) EXPECT_EQ(simd::resolve(l), l);
    else EXPECT_THROW(simd::resolve(l), ws::InputError) << simd::name(l) << " is not on this CPU";
  }
}
