// SPDX-License-Identifier: GPL-3.0-or-later
// Numerical stability at the extremes (issue 9), on small scenes: no NaN or infinity, the
// kinetic energy bounded by the energy put into the system, no particle escapes, and a time
// step above the limit refused with a message rather than blowing up.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "common/error.hpp"
#include "common/h5.hpp"
#include "dem/engine.hpp"
#include "dem/io/state_io.hpp"
#include "dem/scene/fill.hpp"
#include "dem/scene/params.hpp"
#include "dem/scene/run.hpp"
#include "common/scene_schema.hpp"
#include "scene_fixture.hpp"
#include "common/physics/timestep.hpp"

namespace fs = std::filesystem;
using namespace ws::dem;

namespace {
constexpr double kPi = std::numbers::pi;
using ws::dem::test::kTiny;

fs::path dir() { return ws::dem::test::scratch_dir("extremes"); }

fs::path packing() {
  const fs::path p = dir() / "pack.h5";
  if (!fs::exists(p)) scene::fill_split_bottom(ws::scene_schema().load(fs::path(kTiny), {}), p, false);
  return p;
}

bool finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

/// Run the tiny cell with overrides for 0.1 s and check the extreme-case invariants.
void check_run(const std::string& name, std::vector<std::string> sets) {
  sets.push_back("time.t_end=0.1");
  sets.push_back("cg.t_start=0.05");
  // Rows every 0.2 ms: the walls' work below is integrated from the sampled torque, and the
  // spin-up at the start (an impulsive start of the rotation) lasts about a millisecond.
  sets.push_back("output.ts_interval=2e-4");
  const auto cfg = ws::scene_schema().load(fs::path(kTiny), sets);
  const auto sp = scene::params_from(cfg);
  scene::RunOptions ro;
  ro.out = dir() / (name + ".h5");
  ro.packing = packing();
  ro.progress = false;
  scene::run_split_bottom(cfg, ro);
  ws::h5::Reader r(ro.out);
  const auto ts = r.root().open_group("timeseries");
  const auto t = ts.read("t"), ke = ts.read("kinetic_energy"), tout = ts.read("torque_outer"), nb = ts.read("n_bridges");
  const auto fin = io::read_particles(r.root().open_group("final"));
  const auto start = scene::load_packing(*ro.packing, cfg).particles;
  // Energy put in: work of the rotating walls (torque on the wedge times omega), all the
  // potential energy the bed could release (every free mass falling by H + d_p), and the
  // work adhesion can do: at most f_max (2r/d_p) over the rupture distance plus 5 % of d
  // of overlap per bridge.
  double mass = 0;
  for (std::size_t i = 0; i < start.size(); ++i)
    if (start.is_free(i)) mass += start.mass[i];
  const double f0_max = sp.f_max() * sp.d_max / sp.d_p;
  double bridges_max = 0;
  for (double x : nb) bridges_max = std::max(bridges_max, x);
  const double adhesion_bound = bridges_max * f0_max * (sp.max_range() + 0.05 * sp.d_max);
  double w_in = 0;
  for (std::size_t k = 1; k < t.size(); ++k) {
    // The larger of the two ends of each interval (the torque is sampled, not integrated).
    w_in += std::max(std::abs(tout[k - 1]), std::abs(tout[k])) * sp.geom.Phi / (2 * kPi) * sp.omega_rot * (t[k] - t[k - 1]);
    const double bound = w_in + mass * ws::kGravity * (sp.geom.H + sp.d_p) + adhesion_bound;
    ASSERT_TRUE(std::isfinite(ke[k])) << name << " t = " << t[k];
    ASSERT_LE(ke[k], bound) << name << ": kinetic energy above the energy put in at t = " << t[k];
    ASSERT_TRUE(std::isfinite(tout[k])) << name;
  }
  for (std::size_t i = 0; i < fin.size(); ++i) {
    ASSERT_TRUE(finite(fin.pos[i]) && finite(fin.vel[i]) && finite(fin.omega[i])) << name << " particle " << i;
    if (!fin.is_free(i)) continue;
    const double rr = std::hypot(fin.pos[i].x, fin.pos[i].y);
    EXPECT_GT(rr, sp.geom.R_i) << name << ": particle escaped through the inner wall";
    EXPECT_LT(rr, sp.geom.R_o) << name << ": particle escaped through the outer wall";
    EXPECT_GT(fin.pos[i].z, 0.0) << name << ": particle escaped through the bottom";
  }
  std::printf("%-22s max kinetic energy %.3g J, bridges up to %.0f, walls' work %.3g J\n", name.c_str(),
              *std::max_element(ke.begin(), ke.end()), bridges_max, w_in);
}
}  // namespace

TEST(Extremes, StrongSurfaceTension) { check_run("gamma_1", {"liquid.gamma=1.0"}); }  // gamma* ~ 20
TEST(Extremes, LargeBridgeVolume) { check_run("vb_1000", {"liquid.vb_nl=1000"}); }
TEST(Extremes, ZeroBridgeVolume) { check_run("vb_0", {"liquid.vb_nl=0"}); }
TEST(Extremes, InfiniteAdhesiveStiffness) { check_run("kc_inf", {"contact.model=linear", "linear.kc=inf"}); }
TEST(Extremes, FastRotation) { check_run("frot_x20", {"drive.f_rot=10"}); }

TEST(Extremes, TimeStepAtNineTenthsOfTheLimitRunsAndAboveIsRefused) {
  const auto sp = scene::params_from(ws::scene_schema().load(fs::path(kTiny), {}));
  const double ratio = 0.9 * sp.dt_limit / sp.t_col;
  // The run's own fill settles at fill.dt_over_tcol; the shear runs at 0.9 of the limit.
  const std::string set = "time.dt_over_tcol=" + std::to_string(ratio);
  const auto cfg = ws::scene_schema().load(fs::path(kTiny), {set, "time.t_end=0.05", "cg.t_start=0"});
  scene::RunOptions ro;
  ro.out = dir() / "dt09.h5";
  ro.progress = false;
  EXPECT_NO_THROW(scene::run_split_bottom(cfg, ro));
  ws::h5::Reader r(ro.out);
  for (double k : r.root().open_group("timeseries").read("kinetic_energy")) ASSERT_TRUE(std::isfinite(k));
  // Above the limit: refused with a message naming the key (the settling step has the same limit).
  auto refusal = [&](const std::string& key) {
    const std::string set_above = key + "=" + std::to_string(1.05 * sp.dt_limit / sp.t_col);
    try {
      scene::params_from(ws::scene_schema().load(fs::path(kTiny), {set_above}));
    } catch (const ws::InputError& e) {
      return std::string(e.what());
    }
    return std::string("not refused");
  };
  const std::string shear = refusal("time.dt_over_tcol"), fill = refusal("fill.dt_over_tcol");
  EXPECT_NE(shear.find("stability limit"), std::string::npos) << shear;
  EXPECT_NE(shear.find("time.dt_over_tcol"), std::string::npos) << shear;
  EXPECT_NE(fill.find("stability limit"), std::string::npos) << fill;
  EXPECT_EQ(fill.find("time.dt_over_tcol"), std::string::npos) << fill;
}

TEST(Extremes, ParticlesReleasedExactlyTouching) {
  // A liquid bridge forms at contact and pulls the pair together from rest.
  const double r = 1.1e-3;
  Particles p;
  p.add({-r, 0, 0}, r, 2000.0);
  p.add({r, 0, 0}, r, 2000.0);
  EngineSettings s;
  s.dt = 1e-6;
  s.gravity = {};
  s.skin = 1e-4;
  const LiquidContact law{{120, 0.5e-3}, {120, 0.5e-3, 0.3}, {0.06, 20 * kPi / 180, 14e-12}};
  Engine<LiquidContact> e(law, p, Periodicity(), {}, s);
  const double f0 = law.adhesion.contact_force(r);
  double ke_max = 0;
  for (int k = 0; k < 20000; ++k) {
    e.step();
    ke_max = std::max(ke_max, e.kinetic_energy());
    ASSERT_TRUE(finite(e.particles().pos[0]) && finite(e.particles().vel[0]));
  }
  EXPECT_GT(ke_max, 0.0) << "the bridge pulls the touching pair together";
  EXPECT_LE(ke_max, 2.0 * f0 * f0 / 120.0) << "bounded by the adhesion's work over the largest overlap 2 f0 / k";
  EXPECT_EQ(e.stats().bridges, 1u);
}

TEST(Extremes, HeadOnCollisionAtTenMetresPerSecond) {
  const double r = 1.1e-3;
  Particles p;
  p.add({-r - 1e-4, 0, 0}, r, 2000.0);
  p.add({r + 1e-4, 0, 0}, r, 2000.0);
  p.vel[0] = {5, 0, 0};
  p.vel[1] = {-5, 0, 0};
  EngineSettings s;
  s.dt = 0.02 * ws::physics::collision_time(120, 0.5e-3, 0.5 * p.mass[0]);
  s.gravity = {};
  s.skin = 1e-4;
  Engine<LiquidContact> e({{120, 0.5e-3}, {120, 0.5e-3, 0.3}, {0.02, 20 * kPi / 180, 14e-12}}, p, Periodicity(), {}, s);
  const double ke0 = e.kinetic_energy();
  for (int k = 0; k < 5000; ++k) {
    e.step();
    for (std::size_t i = 0; i < 2; ++i) ASSERT_TRUE(finite(e.particles().pos[i]) && finite(e.particles().vel[i]));
    ASSERT_LE(e.kinetic_energy(), ke0 * (1 + 1e-9)) << "a damped collision cannot gain energy";
  }
}

TEST(Extremes, ParticleAtTheSeamNextToTheInnerWall) {
  // A free particle sitting across the seam (phi just below Phi) against the inner wall.
  const auto cfg = ws::scene_schema().load(fs::path(kTiny), {});
  const auto sp = scene::params_from(cfg);
  Particles p = scene::load_packing(packing(), cfg).particles;
  const double r = 0.5 * sp.d_p, rr = sp.geom.R_i + r + 1e-6, phi = sp.geom.Phi - 1e-7;
  p.add({rr * std::cos(phi), rr * std::sin(phi), sp.geom.H + 2 * sp.d_p}, r, sp.rho);
  EngineSettings s;
  s.dt = sp.dt;
  s.gravity = {0, 0, -ws::kGravity};
  s.omega_rot = sp.omega_rot;
  s.skin = sp.skin;
  Engine<LiquidContact> e(std::get<LiquidContact>(sp.contact), p, Periodicity(sp.geom.Phi),
                          SmoothWalls{true, sp.geom.R_i, sp.geom.R_o, 0.0, sp.normal()}, s);
  for (int k = 0; k < 3000; ++k) e.step();
  const auto& q = e.particles();
  for (std::size_t i = 0; i < q.size(); ++i) {
    ASSERT_TRUE(finite(q.pos[i]) && finite(q.vel[i]));
    if (q.is_free(i)) {
      EXPECT_GT(std::hypot(q.pos[i].x, q.pos[i].y), sp.geom.R_i);
    }
  }
}
