// SPDX-License-Identifier: GPL-3.0-or-later
// ARCHITECTURE.md's "How to add a contact law" followed for a law outside the library
// (new_law.hpp: a constant pull while touching). It provides what step 1 lists and nothing
// more, and step 2's Contact and lane kernels (new_law_kernel_*.cpp); the code that step 4 says
// is a template over the law (the engine on every pair-loop level, its checkpoint state, the
// two-particle scene) then runs it. A piece the code needs of a law that the list lacks is a
// compile error here. The law is the linear model with k_c = inf, which is the reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "dem/contact/dispatch.hpp"
#include "dem/engine.hpp"
#include "dem/two_particle.hpp"
#include "new_law.hpp"

using namespace ws::dem;
using ws::dem::test::ConstantPull;
using ws::dem::test::PullContact;

namespace {

static_assert(law::AdhesionModel<ConstantPull>, "step 1: what a law provides");

constexpr double kPull = 1e-4;  // N
const law::NormalLinear kNormal{120.0, 0.5e-3};
const law::TangentialSpring kTangential{120.0, 0.5e-3, 0.3};
const PullContact kNew{kNormal, kTangential, {kPull}};
const LinearContact kReference{kNormal, kTangential, {kPull, HUGE_VAL, 2e-3}};

/// Two spheres of 1 mm radius closing at 2 cm/s off-centre (the tangential spring works too),
/// without gravity: they touch, are held by the pull, and bounce apart.
Particles two_spheres() {
  Particles p;
  p.add({0.0, 0.0, 0.0}, 1e-3, 2000.0);
  p.add({2.05e-3, 0.4e-3, 0.0}, 1e-3, 2000.0);
  p.vel[0] = {0.01, 0.0, 0.0};
  p.vel[1] = {-0.01, 0.0, 0.0};
  return p;
}

EngineSettings settings(simd::Level level) {
  EngineSettings es;
  es.dt = 1e-5;
  es.gravity = {};
  es.skin = 1e-4;
  es.simd = level;
  return es;
}

/// Positions, velocities and spins of both spheres.
std::vector<double> state_of(const Particles& p) {
  std::vector<double> out;
  for (std::size_t i = 0; i < 2; ++i)
    for (const Vec3& v : {p.pos[i], p.vel[i], p.omega[i]}) out.insert(out.end(), {v.x, v.y, v.z});
  return out;
}

/// The state after `steps` steps; pull_seen: the largest adhesive force of any step.
template <class Law>
std::vector<double> run(const Law& law, simd::Level level, int steps, double* pull_seen = nullptr) {
  Engine<Law> e(law, two_spheres(), Periodicity(), SmoothWalls{}, settings(level));
  for (int k = 0; k < steps; ++k) {
    e.step(true);
    for (const PairResult& r : e.results())
      if (pull_seen) *pull_seen = std::max(*pull_seen, r.f_adhesive);
  }
  return state_of(e.particles());
}

}  // namespace

TEST(NewLaw, TheTwoParticleSceneRunsItAsTheLinearLawWithInfiniteKc) {
  TwoParticleOptions o;
  o.model = "linear";
  o.kc = HUGE_VAL;
  o.fmax = kPull;
  o.rows_per_phase = 200;
  o.substeps_per_phase = 4000;
  check_two_particle_options(o);
  const TwoParticleResult want = run_two_particle(o);
  const TwoParticleResult got = run_two_particle(kNew, o, kNew.contact_force(0.5 * o.diameter));
  ASSERT_EQ(got.rows.size(), want.rows.size());
  for (std::size_t k = 0; k < got.rows.size(); ++k) {
    EXPECT_EQ(got.rows[k].delta, want.rows[k].delta) << k;
    EXPECT_EQ(got.rows[k].force, want.rows[k].force) << k;
  }
  EXPECT_EQ(got.f_max, want.f_max);
  EXPECT_EQ(got.rupture_distance, 0.0);
  EXPECT_EQ(got.adhesive_energy, want.adhesive_energy);
  // Touching on the approach, the net normal force is the spring-dashpot's (E2) minus the pull.
  int touching = 0;
  for (const auto& row : got.rows)
    if (row.approach && row.delta > 0.0) {
      ++touching;
      EXPECT_NEAR(row.force, kNormal.k * row.delta + kNormal.gamma0 * o.speed - kPull, 1e-12) << row.delta;
    }
  EXPECT_GT(touching, 0);
}

TEST(NewLaw, TheEngineRunsItOnEveryLevelBitwiseAndResumesFromItsState) {
  double pull = 0.0;
  const std::vector<double> scalar = run(kNew, simd::Level::Scalar, 1000, &pull);
  EXPECT_EQ(pull, kPull) << "the spheres touched and were pulled";
  EXPECT_EQ(scalar, run(kReference, simd::Level::Scalar, 1000)) << "the linear law with k_c = inf";
  EXPECT_LT(scalar[3], 0.0) << "the spheres bounced apart (the first one now moves to -x)";
  for (simd::Level l : {simd::Level::SSE2, simd::Level::AVX2, simd::Level::AVX512})
    if (simd::supported(l)) {
      EXPECT_EQ(run(kNew, l, 1000), scalar) << simd::name(l);
    }

  // The checkpoint mid-contact (the spheres touch from about step 450 to 520): the state after
  // 480 steps, a new engine from it, 520 steps more.
  Engine<PullContact> first(kNew, two_spheres(), Periodicity(), SmoothWalls{}, settings(simd::Level::Scalar));
  first.run(480);
  ASSERT_EQ(first.neighbours().pairs.size(), 1u);
  EXPECT_EQ(first.neighbours().history[0].bridge, 1) << "in contact at the checkpoint";
  Engine<PullContact> resumed(kNew, first.state(), Periodicity(), SmoothWalls{}, settings(simd::Level::Scalar));
  resumed.run(520);
  EXPECT_EQ(state_of(resumed.particles()), scalar);
}
