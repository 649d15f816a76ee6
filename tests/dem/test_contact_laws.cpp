// SPDX-License-Identifier: GPL-3.0-or-later
// Two-particle tests of the contact laws against docs/physics.md §5 (E1-E7).
#include <gtest/gtest.h>
#include <gsl/gsl_integration.h>

#include <cmath>
#include <numbers>

#include "common/error.hpp"
#include "common/physics/scaling.hpp"
#include "dem/contact/pair.hpp"
#include "dem/two_particle.hpp"

using namespace ws::dem;

namespace {
constexpr double kPi = std::numbers::pi;
const double kTheta = 20.0 * kPi / 180.0;
const law::NormalLinear kNormal{120.0, 0.5e-3};
const law::TangentialSpring kTang{120.0, 0.5e-3, 0.01};

/// Two spheres on the x axis at surface separation s (overlap -s), at rest.
PairState at_separation(double ra, double rb, double s) {
  const double gap = ra + rb + s;
  return {{gap, 0, 0}, {}, {}, ra, {0, 0, 0}, {}, {}, rb};
}

/// The Willett force written out independently of dem/contact/adhesion.hpp (E3-E5).
double willett(double s, double r, double vb, double gamma, double theta, double d_p) {
  const double fmax = kPi * d_p * gamma * std::cos(theta);
  const double sbar = s * std::sqrt(r / vb);
  return fmax * (2.0 * r / d_p) / (1.0 + 1.05 * sbar + 2.5 * sbar * sbar);
}
}  // namespace

TEST(LiquidBridge, NoAttractionOnApproachThenContactForceThenE5) {
  const double r = 1.1e-3, vb = 14e-12, gamma = 0.02;
  LiquidContact law{kNormal, kTang, {gamma, kTheta, vb}};
  const double sc = law.range(r);
  EXPECT_NEAR(sc, (1.0 + kTheta / 2.0) * std::cbrt(vb), 1e-18);  // E4
  PairHistory h;
  // Approach: no force at any separation inside the rupture distance.
  for (double s : {2.0 * sc, sc, 0.5 * sc, 1e-9}) {
    const auto res = law.evaluate(at_separation(r, r, s), h, 1e-6);
    EXPECT_EQ(res.f_normal, 0.0) << "attraction on approach at s = " << s;
    EXPECT_EQ(h.bridge, 0);
  }
  // Contact: constant f_max (2r/d_p) on top of k delta (E2, E5 at S = 0).
  const double f0 = kPi * 2.2e-3 * gamma * std::cos(kTheta);  // E3 for d = 2.2 mm = 2 r
  for (double delta : {0.0, 1e-6, 1e-5, 2.2e-5}) {
    const auto res = law.evaluate(at_separation(r, r, -delta), h, 1e-6);
    EXPECT_NEAR(res.f_normal, 120.0 * delta - f0, 1e-15) << delta;
    EXPECT_EQ(h.bridge, 1);
  }
  // Separation: E5 at >= 5 separations to 1e-10 relative.
  for (double s : {1e-7, 1e-6, 1e-5, 5e-5, 1e-4, 2e-4, 0.999999 * sc}) {
    const auto res = law.evaluate(at_separation(r, r, s), h, 1e-6);
    const double expect = willett(s, r, vb, gamma, kTheta, 2.2e-3);
    EXPECT_NEAR(-res.f_normal, expect, 1e-10 * expect) << "s = " << s;
    EXPECT_GT(expect, 0.0);
  }
}

TEST(LiquidBridge, RuptureExactlyAtScAndNoForceOnReapproach) {
  const double r = 1.1e-3, vb = 8e-12;
  LiquidContact law{kNormal, kTang, {0.04, kTheta, vb}};
  const double sc = law.range(r);
  PairHistory h;
  law.evaluate(at_separation(r, r, -1e-6), h, 1e-6);  // touch: bridge forms
  ASSERT_EQ(h.bridge, 1);
  auto at_sc = law.evaluate(at_separation(r, r, sc * (1 - 1e-9)), h, 1e-6);
  EXPECT_EQ(h.bridge, 1) << "the bridge still exists at S = S_c";
  EXPECT_GT(-at_sc.f_normal, 0.0);
  const auto past = law.evaluate(at_separation(r, r, sc * (1 + 1e-9)), h, 1e-6);
  EXPECT_EQ(h.bridge, 0) << "the bridge ruptures just past S_c";
  EXPECT_EQ(past.f_normal, 0.0);
  // Re-approach after rupture: no force until contact.
  for (double s : {0.9 * sc, 0.5 * sc, 1e-8}) {
    EXPECT_EQ(law.evaluate(at_separation(r, r, s), h, 1e-6).f_normal, 0.0);
  }
  EXPECT_LT(law.evaluate(at_separation(r, r, 0.0), h, 1e-6).f_normal, 0.0);  // touching again: adhesion back
}

TEST(LiquidBridge, PolydispersePairUsesEffectiveRadius) {
  const double ra = 1.0e-3, rb = 0.5e-3, vb = 14e-12, gamma = 0.02;
  const double r = 2.0 * ra * rb / (ra + rb);  // E1
  EXPECT_DOUBLE_EQ(law::effective_radius(ra, rb), r);
  LiquidContact law{kNormal, kTang, {gamma, kTheta, vb}};
  PairHistory h;
  const auto touch = law.evaluate(at_separation(ra, rb, 0.0), h, 1e-6);
  EXPECT_NEAR(-touch.f_normal, 2.0 * kPi * r * gamma * std::cos(kTheta), 1e-15);
  for (double s : {1e-6, 3e-5, 1e-4, 2e-4, 2.5e-4}) {
    const auto res = law.evaluate(at_separation(ra, rb, s), h, 1e-6);
    const double expect = willett(s, r, vb, gamma, kTheta, 2.2e-3);
    EXPECT_NEAR(-res.f_normal, expect, 1e-10 * expect);
  }
}

TEST(LiquidBridge, ReducedRadiusVariantE5r) {
  // E59 (E5r): E5 with r / 2 = r_i r_j / (r_i + r_j) in the prefactor and in Sbar, written out here
  // from the reduced radius itself; E4's S_c is unchanged.
  const double ra = 1.0e-3, rb = 0.5e-3, vb = 75e-12, gamma = 0.02;
  const double r_red = ra * rb / (ra + rb);
  LiquidContact e5{kNormal, kTang, {gamma, kTheta, vb}};
  LiquidContact e5r{kNormal, kTang, {gamma, kTheta, vb, 0.5}};
  const double r = law::effective_radius(ra, rb);
  EXPECT_EQ(e5r.range(r), e5.range(r));
  PairHistory h, h_ref;
  const auto touch = e5r.evaluate(at_separation(ra, rb, 0.0), h, 1e-6);
  EXPECT_NEAR(-touch.f_normal, 2.0 * kPi * r_red * gamma * std::cos(kTheta), 1e-15);  // half of E5's
  e5.evaluate(at_separation(ra, rb, 0.0), h_ref, 1e-6);
  for (double s : {1e-6, 3e-5, 1e-4, 2e-4, 4e-4}) {
    const double sbar = s * std::sqrt(r_red / vb);
    const double expect = 2.0 * kPi * r_red * gamma * std::cos(kTheta) / (1.0 + 1.05 * sbar + 2.5 * sbar * sbar);
    const double f = -e5r.evaluate(at_separation(ra, rb, s), h, 1e-6).f_normal;
    EXPECT_NEAR(f, expect, 1e-10 * expect) << "s = " << s;
    // slower decay than E5: more than half of E5's force at every separation
    const double f5 = -e5.evaluate(at_separation(ra, rb, s), h_ref, 1e-6).f_normal;
    EXPECT_GT(f, 0.5 * f5) << "s = " << s;
    EXPECT_LT(f, f5) << "s = " << s;
  }
  // the default (scale 1) is E5 bitwise
  LiquidContact one{kNormal, kTang, {gamma, kTheta, vb, 1.0}};
  PairHistory h1, h2;
  for (double s : {-1e-5, 0.0, 1e-5, 2e-4}) {
    EXPECT_EQ(one.evaluate(at_separation(ra, rb, s), h1, 1e-6).f_normal,
              e5.evaluate(at_separation(ra, rb, s), h2, 1e-6).f_normal);
  }
}

TEST(LiquidBridge, Limits) {
  const double r = 1.1e-3;
  PairHistory h;
  // V_b = 0: adhesion only while touching.
  LiquidContact zero_v{kNormal, kTang, {0.02, kTheta, 0.0}};
  EXPECT_EQ(zero_v.range(r), 0.0);
  EXPECT_LT(zero_v.evaluate(at_separation(r, r, 0.0), h, 1e-6).f_normal, 0.0);
  EXPECT_EQ(zero_v.evaluate(at_separation(r, r, 1e-12), h, 1e-6).f_normal, 0.0);
  EXPECT_EQ(h.bridge, 0);
  // gamma = 0: the plain linear elastic model.
  LiquidContact dry_like{kNormal, kTang, {0.0, kTheta, 14e-12}};
  const auto c = dry_like.evaluate(at_separation(r, r, -1e-5), h, 1e-6);
  EXPECT_NEAR(c.f_normal, 120.0 * 1e-5, 1e-15);
  EXPECT_EQ(dry_like.evaluate(at_separation(r, r, 1e-5), h, 1e-6).f_normal, 0.0);
}

TEST(LinearAdhesion, E6BranchesRuptureAndInfiniteStiffness) {
  const double r = 1.1e-3, fmax = 1.3e-4, kc = 0.5;
  LinearContact law{kNormal, kTang, {fmax, kc, 2.2e-3}};
  const double sc = fmax / kc;  // E6
  EXPECT_NEAR(law.range(r), sc, 1e-18);
  PairHistory h;
  EXPECT_EQ(law.evaluate(at_separation(r, r, 0.5 * sc), h, 1e-6).f_normal, 0.0);  // approach
  EXPECT_NEAR(law.evaluate(at_separation(r, r, -1e-5), h, 1e-6).f_normal, 120.0 * 1e-5 - fmax, 1e-16);
  for (double s : {1e-6, 0.1 * sc, 0.5 * sc, 0.9 * sc, sc}) {
    const auto res = law.evaluate(at_separation(r, r, s), h, 1e-6);
    EXPECT_NEAR(-res.f_normal, fmax - kc * s, 1e-15) << s;  // f_a = f_max + k_c delta, delta = -s
  }
  EXPECT_EQ(law.evaluate(at_separation(r, r, sc * (1 + 1e-9)), h, 1e-6).f_normal, 0.0);
  EXPECT_EQ(h.bridge, 0);
  EXPECT_EQ(law.evaluate(at_separation(r, r, 0.3 * sc), h, 1e-6).f_normal, 0.0);  // re-approach
  // k_c = inf: adhesion only while touching.
  LinearContact hard{kNormal, kTang, {fmax, INFINITY, 2.2e-3}};
  PairHistory h2;
  EXPECT_EQ(hard.range(r), 0.0);
  EXPECT_NEAR(hard.evaluate(at_separation(r, r, 0.0), h2, 1e-6).f_normal, -fmax, 1e-18);
  const auto after = hard.evaluate(at_separation(r, r, 1e-12), h2, 1e-6);
  EXPECT_EQ(after.f_normal, 0.0);
  EXPECT_TRUE(std::isfinite(after.f_normal));
}

namespace {
double integrand(double s, void* p) {
  const double* a = static_cast<const double*>(p);
  return willett(s, a[0], a[1], a[2], kTheta, 2.2e-3);
}
}  // namespace

TEST(AdhesiveEnergy, E7ClosedFormQuadratureAndSimulatedWork) {
  const double r = 1.1e-3, gamma = 0.02;
  for (double vb_nl : {1.0, 14.0, 200.0}) {
    const double vb = vb_nl * ws::kNanolitre;
    const double sc = law::rupture_distance(vb, kTheta);
    const double f0 = law::bridge_max_force(2.0 * r, gamma, kTheta);
    const double closed = law::capillary_energy(r, vb, kTheta, f0);
    // Independent: adaptive quadrature of E5 from 0 to S_c.
    double args[3] = {r, vb, gamma};
    gsl_function F{&integrand, args};
    gsl_integration_workspace* w = gsl_integration_workspace_alloc(1000);
    double quad = 0, err = 0;
    gsl_integration_qags(&F, 0.0, sc, 0.0, 1e-12, 1000, w, &quad, &err);
    gsl_integration_workspace_free(w);
    EXPECT_NEAR(closed, quad, 1e-10 * quad) << vb_nl;
    // The work the bridge does during one simulated separation (scene quadrature).
    TwoParticleOptions o;
    o.model = "liquid";
    o.vb_nl = vb_nl;
    o.gamma = gamma;
    const auto res = run_two_particle(o);
    EXPECT_NEAR(res.adhesive_energy, closed, 2e-4 * closed) << vb_nl;
    EXPECT_NEAR(res.rupture_distance, sc, 1e-18);
  }
  // Linear model: E_lin = f_max^2 / (2 k_c).
  TwoParticleOptions o;
  o.model = "linear";
  o.kc = 0.25;
  o.fmax = 1.3e-4;
  const auto res = run_two_particle(o);
  EXPECT_NEAR(res.adhesive_energy, 1.3e-4 * 1.3e-4 / 0.5, 1e-4 * 1.3e-4 * 1.3e-4 / 0.5);
  EXPECT_DOUBLE_EQ(law::linear_energy(1.3e-4, 0.25), 1.3e-4 * 1.3e-4 / 0.5);
}

TEST(TwoParticleScene, LoopShapeAndRowCounts) {
  TwoParticleOptions o;  // liquid, 14 nl, 0.02 N/m
  const auto res = run_two_particle(o);
  int approach = 0, separate = 0;
  const double f0 = res.f_max;
  EXPECT_NEAR(f0, 1.2989e-4, 1e-8);  // §11: gamma = 0.020 N/m gives f_max = 1.30e-4 N
  for (const auto& row : res.rows) {
    (row.approach ? approach : separate)++;
    if (row.approach && row.delta < 0) {
      EXPECT_EQ(row.force, 0.0);
    }
    if (row.delta >= 0) {
      const double damping = 0.5e-3 * 1e-4 * (row.approach ? 1 : -1);
      EXPECT_NEAR(row.force, 120.0 * row.delta + damping - f0, 1e-12);
    }
    if (!row.approach && row.delta < 0 && -row.delta < res.rupture_distance) {
      EXPECT_LT(row.force, 0.0);
    }
    if (!row.approach && -row.delta > res.rupture_distance) {
      EXPECT_EQ(row.force, 0.0);
    }
  }
  EXPECT_GE(approach, 200);
  EXPECT_GE(separate, 200);
  EXPECT_NEAR(res.rows.front().delta, -2.0 * res.rupture_distance, 1e-15);
  EXPECT_NEAR(res.rows[static_cast<std::size_t>(approach) - 1].delta, 0.01 * 2.2e-3, 1e-15);
}

TEST(TwoParticleScene, BadOptionsAreRejectedTogether) {
  // The scene's own options; those that stand for scene keys are the command line's to check
  // (SchemaDoc.ContactOptionsAreCheckedLikeTheirSceneKeys).
  TwoParticleOptions o;
  o.speed = NAN;
  o.rows_per_phase = 10;
  o.substeps_per_phase = 5;
  try {
    run_two_particle(o);
    FAIL();
  } catch (const ws::InputError& e) {
    EXPECT_EQ(e.messages().size(), 3u);
  }
}

TEST(LinearAdhesion, DefaultLawIsTheSameForEveryPair) {
  // E6 as in the reference study: f_max^lin and k_c do not depend on the pair's size.
  const double ra = 1.0e-3, rb = 0.5e-3, fmax = 1.3e-4, kc = 0.5, d_p = 2.2e-3;
  LinearContact law{kNormal, kTang, {fmax, kc, d_p}};
  EXPECT_FALSE(law.adhesion.size_scaled);
  PairHistory h;
  EXPECT_NEAR(law.evaluate(at_separation(ra, rb, 0.0), h, 1e-6).f_normal, -fmax, 1e-18);
  for (double s : {1e-5, 1e-4, 2e-4}) {
    EXPECT_NEAR(-law.evaluate(at_separation(ra, rb, s), h, 1e-6).f_normal, fmax - kc * s, 1e-15) << s;
  }
  // A pair of small particles (r = 0.25 d_p) carries the same force as a pair of large ones
  // (r = 0.75 d_p) at the same separation; the size-scaled variant would give a ratio of 3.
  PairHistory h_small, h_large;
  law.evaluate(at_separation(0.5e-3, 0.5e-3, 0.0), h_small, 1e-6);  // touch: the bridge forms
  law.evaluate(at_separation(1.5e-3, 1.5e-3, 0.0), h_large, 1e-6);
  const double f_small = law.evaluate(at_separation(0.5e-3, 0.5e-3, 1e-4), h_small, 1e-6).f_normal;
  const double f_large = law.evaluate(at_separation(1.5e-3, 1.5e-3, 1e-4), h_large, 1e-6).f_normal;
  EXPECT_NEAR(f_small, -(fmax - kc * 1e-4), 1e-18);
  EXPECT_NEAR(f_large, f_small, 1e-18);
}

TEST(LinearAdhesion, SizeScaledVariantScalesForceAndStiffnessAlike) {
  const double ra = 1.0e-3, rb = 0.5e-3, fmax = 1.3e-4, kc = 0.5, d_p = 2.2e-3;
  const double r = 2.0 * ra * rb / (ra + rb), scale = 2.0 * r / d_p;  // E1
  LinearContact law{kNormal, kTang, {fmax, kc, d_p, true}};
  EXPECT_DOUBLE_EQ(law.range(r), fmax / kc) << "the interaction distance is the same for every pair";
  PairHistory h;
  EXPECT_NEAR(law.evaluate(at_separation(ra, rb, 0.0), h, 1e-6).f_normal, -scale * fmax, 1e-18);
  for (double s : {1e-5, 1e-4, 2e-4}) {
    EXPECT_NEAR(-law.evaluate(at_separation(ra, rb, s), h, 1e-6).f_normal, scale * (fmax - kc * s), 1e-15) << s;
  }
  EXPECT_EQ(law.evaluate(at_separation(ra, rb, 1.0001 * fmax / kc), h, 1e-6).f_normal, 0.0);
}
