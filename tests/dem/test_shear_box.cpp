// SPDX-License-Identifier: GPL-3.0-or-later
// The shear-box scene (docs/shear-box.md, docs/physics.md E54-E57): an ideal gas keeps the
// imposed profile (each particle's velocity about it changes by -gammadot_s v_z t exactly,
// across the sliding boundary too), the virial of a static lattice and the barostat's fixed
// point, the dry box's mu_eff as a regression, a stopped run resumed bitwise, bad keys.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <thread>

#include "common/error.hpp"
#include "common/h5.hpp"
#include "common/scene_schema.hpp"
#include "dem/contact/dispatch.hpp"
#include "dem/scene/shear_box.hpp"
#include "scene_fixture.hpp"

using namespace ws::dem;
namespace fs = std::filesystem;

namespace {
constexpr double kRho = 2000.0;
const std::string kBoxTiny = std::string(WS_SOURCE_DIR) + "/pipelines/scenes/box-tiny.toml";

ws::config::Config box_cfg(std::vector<std::string> sets = {}) {
  return ws::scene_schema().load(fs::path(kBoxTiny), sets);
}

EngineSettings settings(double dt, double skin) {
  EngineSettings s;
  s.dt = dt;
  s.gravity = {};
  s.skin = skin;
  s.sort = false;
  return s;
}
}  // namespace

TEST(ShearBox, IdealGasKeepsTheImposedProfile) {
  // Tiny particles that never meet, random velocities about the profile u_x = rate z. Free
  // flight: v_x is constant, so the velocity about the profile changes by -rate v_z t; at a
  // crossing of the sliding boundary v_x jumps by -+rate L_z and z by -+L_z, which keeps it
  // continuous. Any wrong sign or missing jump shows in every crossing particle.
  const double l = 0.01, rate = 40.0, dt = 1e-5, r = 1e-8;  // r: no two ever meet
  LeesEdwards box(LeesEdwards::State{l, l, l, rate, 0.0, 0.0, l});
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  Particles p;
  const std::size_t n = 1500;  // below the engine's threading threshold: one thread
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 x{l * u(rng), l * u(rng), l * u(rng)};
    const std::size_t k = p.add(x, r, kRho);
    p.vel[k] = box.profile(x) + Vec3{0.05 * u(rng), 0.05 * u(rng), u(rng)};
  }
  std::vector<Vec3> pec0(n), v0(n);
  for (std::size_t i = 0; i < n; ++i) {
    pec0[p.id[i]] = p.vel[i] - box.profile(p.pos[i]);
    v0[p.id[i]] = p.vel[i];
  }
  Engine<DryContact, LeesEdwards> e(DryContact{{120.0, 0.5e-3}, {120.0, 0.5e-3, 0.3}, {}}, p, box, {},
                                    settings(dt, 2e-4));
  const std::uint64_t steps = 2000;  // t = 0.02 s: |v_z| t up to 0.01 m = L_z, many crossings
  e.run(steps);
  const double t = e.time();
  std::size_t crossed = 0;
  double sxz = 0, sz2 = 0;
  const auto& q = e.particles();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t id = q.id[i];
    const Vec3 pec = q.vel[i] - e.periodicity().profile(q.pos[i]);
    EXPECT_NEAR(pec.x, pec0[id].x - rate * pec0[id].z * t, 1e-9) << "particle " << id;
    EXPECT_EQ(q.vel[i].z, v0[id].z);
    EXPECT_EQ(q.vel[i].y, v0[id].y);
    if (q.vel[i].x != v0[id].x) ++crossed;  // v_x changes only by the jumps
    sxz += q.vel[i].x * q.pos[i].z;
    sz2 += q.pos[i].z * q.pos[i].z;
  }
  EXPECT_GT(crossed, n / 5) << "the test must exercise the sliding boundary";
  // The mean profile stays linear with the imposed slope: the least-squares slope of v_x on z.
  EXPECT_NEAR(sxz / sz2, rate, 0.05 * rate);
  EXPECT_EQ(e.stats().contacts, 0u);
}

TEST(ShearBox, VirialOfAStaticLatticeAndTheBarostatsFixedPoint) {
  // A simple cubic lattice of equal spheres, spacing a < d (overlap delta), at rest, no
  // shear: every particle has 6 contacts, 3 of them its own, each f = k delta along the
  // axis with branch a: sigma_xx = k delta a / a^3 (E55). Most pairs cross the periodic
  // images.
  const double d = 2e-3, k = 120.0, delta = 0.02 * d, a = d - delta, dt = 1e-6;
  const int m = 4;
  const double side = m * a;
  LeesEdwards box(LeesEdwards::State{side, side, side, 0.0, 0.0, 0.0, side});
  Particles p;
  for (int iz = 0; iz < m; ++iz)
    for (int iy = 0; iy < m; ++iy)
      for (int ix = 0; ix < m; ++ix)
        p.add({(ix + 0.5) * a - 0.5 * side, (iy + 0.5) * a - 0.5 * side, (iz + 0.5) * a - 0.5 * side}, 0.5 * d, kRho);
  Engine<DryContact, LeesEdwards> e(DryContact{{k, 1e-4}, {k, 1e-4, 0.3}, {}}, p, box, {}, settings(dt, 0.05 * d));
  const scene::BoxStress st = scene::box_stress(e);
  const double expect = k * delta / (a * a);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(st.contact[static_cast<std::size_t>(i)], expect, 1e-9 * expect) << i;
  for (int i = 3; i < 6; ++i) EXPECT_NEAR(st.contact[static_cast<std::size_t>(i)], 0.0, 1e-9 * expect) << i;
  EXPECT_EQ(st.kinetic[0], 0.0);
  EXPECT_NEAR(scene::mean_pressure(st.total()), expect, 1e-9 * expect);
  EXPECT_NEAR(scene::shear_invariant(st.total()), 0.0, 1e-9 * expect);
  EXPECT_EQ(e.stats().contacts, static_cast<std::size_t>(3 * m * m * m));
  // Barostat at 0.8 of the lattice's pressure: only the height moves (E56), the lattice stays
  // affine and at rest, so the fixed point solves 2 k delta / (a a_z) + k (d - a_z) / a^2 = 3 P_set (z contacts still closed).
  scene::BoxParams bp;
  bp.pressure = 0.8 * expect;
  bp.tau_p = 400 * dt;
  for (int s = 0; s < 3000; ++s) {
    e.step(true);
    scene::barostat_step(e, scene::mean_pressure(scene::box_stress(e).total()), bp);
  }
  double az = a;  // Newton on f(a_z) = 2 delta / (a a_z) + (d - a_z) / a^2 - 3 P_set / k
  for (int it = 0; it < 50; ++it) {
    const double f = 2 * delta / (a * az) + (d - az) / (a * a) - 3 * bp.pressure / k;
    const double df = -2 * delta / (a * az * az) - 1 / (a * a);
    az -= f / df;
  }
  EXPECT_GT(az, a) << "a lower pressure: the box grows";
  EXPECT_LT(az, d) << "the z contacts stay closed (the formula assumes it)";
  EXPECT_NEAR(e.periodicity().lz() / m, az, 1e-6 * az);
  EXPECT_NEAR(scene::mean_pressure(scene::box_stress(e).total()), bp.pressure, 1e-4 * bp.pressure);
  EXPECT_LT(std::abs(e.particles().vel[0].x) + std::abs(e.particles().vel[0].z), 1e-9);
}

TEST(ShearBox, DryMuRegressionAtASmallSize) {
  // box-tiny (200 dry particles, mu_p = 0.01, P* = 10, I = 0.05): the steady mu_eff, P held
  // by the barostat, I as set. Regression values of this code (docs/shear-box.md).
  const fs::path dir = ws::dem::test::scratch_dir("box_mu");
  scene::RunOptions ro;
  ro.out = dir / "box.h5";
  ro.progress = false;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(scene::run_shear_box(box_cfg(), ro), scene::RunStatus::Complete);
  std::printf("box-tiny: %.2f s\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  ws::h5::Reader r(ro.out);
  const auto s = r.root().open_group("steady");
  const double p_set = r.root().open_group("parameters").attr_real("pressure_set");
  const double mu = s.attr_real("mu_eff"), mu_err = s.attr_real("mu_eff_error");
  std::printf("box-tiny: mu_eff = %.4f +- %.4f, mu_xz = %.4f, P/P_set = %.4f +- %.4f, I = %.4f, phi = %.4f, Z = %.3f\n",
              mu, mu_err, s.attr_real("mu_xz"), s.attr_real("P") / p_set, s.attr_real("P_error") / p_set,
              s.attr_real("inertial_number"), s.attr_real("solid_fraction"), s.attr_real("coordination"));
  EXPECT_NEAR(s.attr_real("P"), p_set, 0.05 * p_set) << "the barostat holds the prescribed pressure";
  EXPECT_NEAR(s.attr_real("inertial_number"), 0.05, 0.005);
  EXPECT_GT(mu, 5 * mu_err) << "mu is resolved";
  // This code's value at this commit: 0.2152 +- 0.0057 (one thread, bitwise reproducible;
  // 800 and 1600 particles give 0.2171 +- 0.0024 and 0.2128 +- 0.0019). The tolerance,
  // about 3.5 errors, admits round-off-level changes of the algorithm and catches a wrong
  // sign, a factor of two, a lost image or the upward bias of averaging sqrt(J2) per row
  // (0.242 here).
  EXPECT_NEAR(mu, 0.2152, 0.02);
}

TEST(ShearBox, StoppedRunResumesBitwise) {
  const fs::path dir = ws::dem::test::scratch_dir("box_restart");
  const auto cfg = box_cfg({"box.strain=2", "box.strain_steady=1"});
  scene::RunOptions ro;
  ro.progress = false;
  ro.out = dir / "whole.h5";
  ASSERT_EQ(scene::run_shear_box(cfg, ro), scene::RunStatus::Complete);
  ro.out = dir / "stopped.h5";
  ro.checkpoint_every_steps = 1000;
  const fs::path ckpt = scene::checkpoint_path(ro.out);
  std::thread stopper([&] {  // SIGTERM's request once the first checkpoint exists
    for (int k = 0; k < 20000 && !fs::exists(ckpt); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    scene::request_stop(SIGTERM);
  });
  const auto status = scene::run_shear_box(cfg, ro);
  stopper.join();
  scene::request_stop(0);
  ASSERT_EQ(status, scene::RunStatus::Interrupted);
  ASSERT_FALSE(fs::exists(ro.out));
  ASSERT_TRUE(fs::exists(ckpt));
  ASSERT_EQ(scene::run_shear_box(cfg, ro), scene::RunStatus::Complete);  // resumes
  EXPECT_FALSE(fs::exists(ckpt));
  ws::h5::Reader ra(dir / "whole.h5"), rb(ro.out);
  for (const char* group : {"timeseries", "final"}) {
    const auto ga = ra.root().open_group(group), gb = rb.root().open_group(group);
    for (const char* name : {"t", "height", "P", "tau", "stress_xz", "n_contacts", "pos", "vel", "omega"}) {
      if (!ga.has(name)) continue;
      const auto va = ga.read(name), vb = gb.read(name);
      ASSERT_EQ(va.size(), vb.size()) << group << "/" << name;
      for (std::size_t i = 0; i < va.size(); ++i)
        ASSERT_EQ(std::memcmp(&va[i], &vb[i], sizeof(double)), 0) << group << "/" << name << "[" << i << "]";
    }
  }
}

namespace {
/// Two box run files bit for bit: every dataset of the time series and the final state, every
/// attribute of the steady means.
void expect_same_box_bits(const fs::path& a, const fs::path& b) {
  ws::h5::Reader ra(a), rb(b);
  for (const char* group : {"timeseries", "final"}) {
    const auto ga = ra.root().open_group(group), gb = rb.root().open_group(group);
    ASSERT_EQ(ga.dataset_names(), gb.dataset_names()) << group;
    for (const std::string& name : ga.dataset_names()) {
      const auto va = ga.read(name), vb = gb.read(name);
      ASSERT_EQ(va.size(), vb.size()) << group << "/" << name;
      ASSERT_EQ(std::memcmp(va.data(), vb.data(), va.size() * sizeof(double)), 0) << group << "/" << name;
    }
  }
  const auto sa = ra.root().open_group("steady"), sb = rb.root().open_group("steady");
  ASSERT_EQ(sa.attr_names(), sb.attr_names());
  for (const std::string& name : sa.attr_names()) {
    if (name == "description" || name.ends_with("_unit")) continue;
    if (name.ends_with("_plateau")) {
      EXPECT_EQ(sa.attr_bool(name), sb.attr_bool(name)) << name;
    } else if (name == "n_rows") {
      EXPECT_EQ(sa.attr_int(name), sb.attr_int(name));
    } else {
      const double x = sa.attr_real(name), y = sb.attr_real(name);
      EXPECT_EQ(std::memcmp(&x, &y, sizeof(double)), 0) << name << ": " << x << " " << y;
    }
  }
}

/// A pair-loop level for the scenes (WETSHEAR_SIMD) while it lives.
struct SimdLevel {
  explicit SimdLevel(ws::dem::simd::Level l) { ::setenv("WETSHEAR_SIMD", ws::dem::simd::name(l), 1); }
  ~SimdLevel() { ::unsetenv("WETSHEAR_SIMD"); }
  SimdLevel(const SimdLevel&) = delete;
  SimdLevel& operator=(const SimdLevel&) = delete;
};
}  // namespace

TEST(ShearBox, EveryLevelAndTwoThreadsGiveTheScalarRunBitwise) {
  // 1000 liquid-bridged particles compressed fast (about 3 pairs per particle: above the
  // engine's threading threshold): the run file of the scalar path on one thread, and of
  // every vector level on one thread and the widest on two (the barostat reads the stress
  // summed in the pair loop on one thread, from the stored pair results on two). The
  // engine's tests (Reference.*ShearBox*) check each law.
  const fs::path dir = ws::dem::test::scratch_dir("box_levels");
  using ws::dem::simd::Level;
  for (const char* model : {"liquid"}) {
    SCOPED_TRACE(model);
    const std::vector<std::string> keys = {"box.n_particles=1000",    "box.barostat_time=5",
                                           "box.solid_fraction_start=0.4", "box.strain=0.4",
                                           "box.strain_steady=0.2",   std::string("contact.model=") + model};
    scene::RunOptions ro;
    ro.progress = false;
    auto run = [&](Level level, int threads, const std::string& name) {
      const SimdLevel env(level);
      std::vector<std::string> k = keys;
      k.push_back("run.threads=" + std::to_string(threads));
      ro.out = dir / (std::string(model) + "_" + name + ".h5");
      EXPECT_EQ(scene::run_shear_box(box_cfg(k), ro), scene::RunStatus::Complete);
      return ro.out;
    };
    const fs::path ref = run(Level::Scalar, 1, "scalar");
    ws::h5::Reader r(ref);
    EXPECT_GT(r.root().open_group("steady").attr_real("coordination"), 1.0) << "a dense, sheared box";
    for (Level level : {Level::SSE2, Level::AVX2, Level::AVX512}) {
      if (!ws::dem::simd::supported(level)) continue;
      SCOPED_TRACE(ws::dem::simd::name(level));
      expect_same_box_bits(ref, run(level, 1, ws::dem::simd::name(level)));
    }
    SCOPED_TRACE("two threads");
    expect_same_box_bits(ref, run(ws::dem::simd::widest(), 2, "two_threads"));
  }
}

TEST(ShearBox, StressSummedInThePairLoopIsTheStoredResultsSum) {
  // box_stress(e, contact) with the contact part visited during the step, against
  // box_stress(e) over the stored results, bit for bit, on one and two threads.
  const double d = 2e-3, k = 120.0, a = 0.97 * d, dt = 1e-6;
  const int m = 12;  // 1728 particles, 5184 pairs: two threads run the pair loop
  const double side = m * a;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  LeesEdwards box(LeesEdwards::State{side, side, side, 50.0, 0.0, 0.0, side});
  Particles p;
  for (int iz = 0; iz < m; ++iz)
    for (int iy = 0; iy < m; ++iy)
      for (int ix = 0; ix < m; ++ix) {
        const Vec3 x{(ix + 0.5) * a - 0.5 * side, (iy + 0.5) * a - 0.5 * side, (iz + 0.5) * a - 0.5 * side};
        const std::size_t i = p.add(x + Vec3{0.02 * d * u(rng), 0.02 * d * u(rng), 0.02 * d * u(rng)}, 0.5 * d, kRho);
        p.vel[i] = box.profile(p.pos[i]) + Vec3{0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng)};
      }
  for (const int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    omp_set_num_threads(threads);
    Engine<DryContact, LeesEdwards> e(DryContact{{k, 1e-4}, {k, 1e-4, 0.3}, {}}, p, box, {}, settings(dt, 0.05 * d));
    ASSERT_GT(e.neighbours().pairs.size(), (Engine<DryContact, LeesEdwards>::kParallelMin));
    for (int step = 0; step < 50; ++step) {
      scene::ContactStress contact(e.particles(), e.periodicity());
      e.step(true, contact);
      const scene::BoxStress visited = scene::box_stress(e, contact), stored = scene::box_stress(e);
      ASSERT_EQ(std::memcmp(&visited, &stored, sizeof(scene::BoxStress)), 0) << step;
      ASSERT_NE(visited.contact[4], 0.0);
    }
  }
  omp_set_num_threads(1);
}

TEST(ShearBox, BadKeysAreRefusedWithTheirNames) {
  // A skin of d_p: the cut is d_max + 1.5 d_p, so 60 particles make too small a box.
  const auto cfg = box_cfg({"box.n_particles=60", "box.strain_steady=3.95", "neighbours.skin=1.0"});
  try {
    scene::box_params(cfg, scene::params_from(cfg));
    FAIL();
  } catch (const ws::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("box.n_particles = 60"), std::string::npos) << m;
    EXPECT_NE(m.find("box.strain_steady = 3.95"), std::string::npos) << m;
    EXPECT_EQ(e.messages().size(), 2u);
  }
}

TEST(ShearBox, FillPlanPackingAndRunPackingRefuseTheBoxWithExit2) {
  // The box makes its own start: `fill`, `plan --packing` and `run --packing` are the cell's.
  const fs::path dir = ws::dem::test::scratch_dir("box_cli");
  const std::string bin = std::string(WS_BINARY_DIR) + "/bin/wetshear-dem";
  const std::string err = (dir / "err.txt").string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"fill --config " + kBoxTiny + " --out " + (dir / "p.h5").string() + " --quiet", "fill is for the split-bottom"},
      {"plan --config " + kBoxTiny + " --packing " + kBoxTiny, "`plan --packing` and `--keys` are for the split-bottom"},
      {"run --config " + kBoxTiny + " --packing " + kBoxTiny + " --out " + (dir / "r.h5").string() + " --quiet",
       "makes its own start; give no packing"},
  };
  for (const auto& [args, message] : cases) {
    const int rc = std::system((bin + " " + args + " 2> " + err).c_str());
    ASSERT_TRUE(WIFEXITED(rc)) << args;
    EXPECT_EQ(WEXITSTATUS(rc), 2) << args;
    std::ifstream in(err);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find(message), std::string::npos) << args << ": " << text;
  }
  EXPECT_FALSE(fs::exists(dir / "p.h5"));
  EXPECT_FALSE(fs::exists(dir / "r.h5"));
}

TEST(ShearBox, PlanCountsTheBoxsParticlesAndSteps) {
  // `wetshear-dem plan` for the box (the sweep's estimate, the Slurm requests): box.n_particles, no
  // walls, box_params' steps; no fill.
  const fs::path dir = ws::dem::test::scratch_dir("box_plan");
  const std::string bin = std::string(WS_BINARY_DIR) + "/bin/wetshear-dem";
  const std::string out = (dir / "plan.json").string();
  const int rc = std::system((bin + " plan --config " + kBoxTiny + " --set box.n_particles=300 > " + out).c_str());
  ASSERT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0);
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto cfg = box_cfg({"box.n_particles=300"});
  const auto bp = scene::box_params(cfg, scene::params_from(cfg));
  EXPECT_NE(text.find("\"scene\": \"shear-box\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"free\": 300, \"wall\": 0"), std::string::npos) << text;
  EXPECT_NE(text.find(fmt::format("\"steps\": {},", bp.steps)), std::string::npos) << text;
  EXPECT_NE(text.find("\"fill_free\": 0, \"fill_steps_max\": 0"), std::string::npos) << text;
  EXPECT_GT(bp.steps, 1000u);
}
