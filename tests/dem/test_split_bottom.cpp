// SPDX-License-Identifier: GPL-3.0-or-later
// Split-bottom scene tests on the tiny preset (issue 4): seam, packing, kinematics near the
// split, torque balance, wedge-angle invariance, checkpoint restart bitwise.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <numbers>
#include <thread>

#include "common/error.hpp"
#include "common/h5.hpp"
#include "dem/engine.hpp"
#include "dem/io/state_io.hpp"
#include "dem/scene/fill.hpp"
#include "dem/scene/params.hpp"
#include "dem/scene/run.hpp"
#include "common/scene_schema.hpp"
#include "scene_fixture.hpp"

namespace fs = std::filesystem;
using namespace ws::dem;

namespace {
constexpr double kPi = std::numbers::pi;
using ws::dem::test::kTiny;

fs::path workdir() { return ws::dem::test::scratch_dir("scene"); }

ws::config::Config tiny(std::vector<std::string> sets = {}) {
  return ws::scene_schema().load(fs::path(kTiny), sets);
}

/// Run a tiny scene once per set of overrides (cached for the test binary).
fs::path run_tiny(const std::string& name, const std::vector<std::string>& sets) {
  const fs::path out = workdir() / (name + ".h5");
  if (!fs::exists(out)) {
    scene::RunOptions ro;
    ro.out = out;
    ro.progress = false;
    scene::run_split_bottom(tiny(sets), ro);
  }
  return out;
}

/// Mean and standard error with block averaging (blocks of `b` rows) over rows t >= t0.
std::pair<double, double> block_mean(const std::vector<double>& t, const std::vector<double>& y, double t0,
                                     std::size_t b) {
  std::vector<double> blocks;
  double acc = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (t[i] < t0) continue;
    acc += y[i];
    if (++n == b) {
      blocks.push_back(acc / b);
      acc = 0;
      n = 0;
    }
  }
  double m = 0, v = 0;
  for (double x : blocks) m += x;
  m /= blocks.size();
  for (double x : blocks) v += (x - m) * (x - m);
  v /= (blocks.size() - 1);
  return {m, std::sqrt(v / blocks.size())};
}
/// Steady-state mean and standard error of one time-series column of a run (t >= 0.15 s).
std::pair<double, double> steady_mean(const fs::path& run, const char* column) {
  ws::h5::Reader r(run);
  const auto ts = r.root().open_group("timeseries");
  return block_mean(ts.read("t"), ts.read(column), 0.15, 8);
}
}  // namespace

TEST(Seam, ParticleThroughTheSeamKeepsSpeedAndAngularMomentum) {
  const double phi = kPi / 6;
  Particles p;
  const double r = 0.03;
  p.add({r * std::cos(phi - 0.01), r * std::sin(phi - 0.01), 0.01}, 1e-3, 2000);
  const Vec3 er{std::cos(phi - 0.01), std::sin(phi - 0.01), 0}, ephi{-er.y, er.x, 0};
  p.vel[0] = 0.2 * ephi + Vec3{0, 0, 0.01} + 0.05 * er;
  p.omega[0] = {1, 2, 3};
  EngineSettings s;
  s.dt = 1e-5;
  s.gravity = {};
  s.skin = 1e-4;
  Engine<DryContact> e({{120, 0}, {120, 0, 0.1}, {}}, p, Periodicity(phi), {}, s);
  const auto& q = e.particles();
  const double speed0 = norm(q.vel[0]);
  const double Lz0 = cross(q.pos[0], q.vel[0]).z;
  const double rho0 = std::hypot(q.pos[0].x, q.pos[0].y);
  bool wrapped = false;
  for (int k = 0; k < 5000; ++k) {
    e.step();
    const double a = std::atan2(q.pos[0].y, q.pos[0].x);
    if (a < 0.05) wrapped = true;  // re-entered through the face phi = 0
  }
  ASSERT_TRUE(wrapped);
  EXPECT_NEAR(norm(q.vel[0]), speed0, 1e-14);
  EXPECT_NEAR(cross(q.pos[0], q.vel[0]).z, Lz0, 1e-12 * std::abs(Lz0));
  EXPECT_NEAR(norm(q.omega[0]), std::sqrt(14.0), 1e-13);
  EXPECT_NEAR(q.omega[0].z, 3.0, 1e-13);  // the spin is rotated about z, its z part kept
  EXPECT_GT(std::hypot(q.pos[0].x, q.pos[0].y), rho0);  // still moving outwards
}

TEST(Seam, PairStraddlingTheSeamFeelsExactlyTheRotatedForces) {
  const double phi = kPi / 6, r = 0.03;
  // a just inside face 0, b just inside face Phi; they touch across the seam.
  auto make = [&](double shift) {
    Particles p;
    const double aa = 0.001 + shift, ab = phi - 0.03 + shift;
    p.add({r * std::cos(aa), r * std::sin(aa), 0.01}, 0.5e-3, 2000);
    p.add({r * std::cos(ab), r * std::sin(ab), 0.0101}, 0.45e-3, 2000);
    p.vel[0] = {0.01, -0.02, 0.003};
    p.omega[1] = {5, -3, 2};
    return p;
  };
  EngineSettings s;
  s.dt = 1e-6;
  s.gravity = {};
  s.skin = 1e-4;
  const LiquidContact law{{120, 0.5e-3}, {120, 0.5e-3, 0.3}, {0.02, 20 * kPi / 180, 14e-12}};
  Engine<LiquidContact> seam(law, make(0.0), Periodicity(phi), {}, s);
  // The same pair away from the seam: rotate b's image by -Phi... i.e. b at angle ab - Phi,
  // then the whole pair by +Phi/2, in a full ring with no seam.
  Particles away = make(0.0);
  const RotZ back = RotZ::angle(-phi), half = RotZ::angle(phi / 2);
  away.pos[1] = back(away.pos[1]);
  away.vel[1] = back(away.vel[1]);
  away.omega[1] = back(away.omega[1]);
  for (std::size_t i = 0; i < 2; ++i) {
    away.pos[i] = half(away.pos[i]);
    away.vel[i] = half(away.vel[i]);
    away.omega[i] = half(away.omega[i]);
  }
  Engine<LiquidContact> ring(law, away, Periodicity(2 * kPi), {}, s);
  ASSERT_EQ(seam.stats().contacts, 1u);
  for (int step = 0; step < 50; ++step) {
    seam.step();
    ring.step();
  }
  // Map the seam run's particles into the ring frame and compare forces and torques.
  const auto& ps = seam.particles();
  const auto& pr = ring.particles();
  for (std::size_t k = 0; k < 2; ++k) {
    const std::size_t is = ps.id[0] == k ? 0 : 1, ir = pr.id[0] == k ? 0 : 1;
    RotZ map = half;
    if (k == 1) map = RotZ::angle(phi / 2 - phi);
    const Vec3 f = map(ps.force[is]), t = map(ps.torque[is]);
    const double scale = norm(pr.force[ir]);
    ASSERT_GT(scale, 0.0);
    EXPECT_NEAR(f.x, pr.force[ir].x, 1e-9 * scale);
    EXPECT_NEAR(f.y, pr.force[ir].y, 1e-9 * scale);
    EXPECT_NEAR(f.z, pr.force[ir].z, 1e-9 * scale);
    EXPECT_NEAR(norm(t - pr.torque[ir]), 0.0, 1e-9 * norm(pr.torque[ir]) + 1e-18);
  }
}

TEST(Scene, BridgeRadiusKeySelectsE5OrE5r) {
  // liquid.radius: "effective" (default) is E5 as written, "reduced" the E59 variant (E5r) at half the
  // contact force; the rupture distance (E4) is the same in both.
  const auto e5 = scene::params_from(tiny({"contact.model=liquid"}));
  const auto e5r = scene::params_from(tiny({"contact.model=liquid", "liquid.radius=reduced"}));
  EXPECT_EQ(std::get<LiquidContact>(e5.contact).adhesion.radius_scale(), 1.0);
  EXPECT_EQ(std::get<LiquidContact>(e5r.contact).adhesion.radius_scale(), 0.5);
  EXPECT_DOUBLE_EQ(e5r.f_max(), 0.5 * e5.f_max());
  EXPECT_EQ(e5r.rupture(), e5.rupture());
  EXPECT_THROW(scene::params_from(tiny({"liquid.radius=harmonic"})), ws::InputError);
}

TEST(Scene, ThreadsSharingTheirCoresUnderTheSpinningPolicyAreWarnedAbout) {
  // Two threads on two cores beside a run that keeps one core busy: the default (spinning) wait
  // policy is warned about, naming the numbers and the remedy; passive (any case), one thread, or
  // cores left free for the threads are not.
  const std::string w = scene::shared_cores_warning(2, 2, 1.0, "");
  EXPECT_NE(w.find("2 threads on 2 cores"), std::string::npos) << w;
  EXPECT_NE(w.find("about 1.0 of them busy"), std::string::npos) << w;
  EXPECT_NE(w.find("OMP_WAIT_POLICY=passive"), std::string::npos) << w;
  EXPECT_NE(scene::shared_cores_warning(2, 2, 1.0, "active").find("(OMP_WAIT_POLICY=active)"), std::string::npos);
  EXPECT_EQ(scene::shared_cores_warning(2, 2, 1.0, "passive"), "");
  EXPECT_EQ(scene::shared_cores_warning(2, 2, 1.0, "PASSIVE"), "");
  EXPECT_EQ(scene::shared_cores_warning(1, 2, 1.9, ""), "");
  EXPECT_EQ(scene::shared_cores_warning(2, 2, 0.3, ""), "");   // a quiet machine
  EXPECT_EQ(scene::shared_cores_warning(4, 16, 8.0, ""), "");  // 8 cores left free beside 4 threads
  EXPECT_NE(scene::shared_cores_warning(16, 16, 0.6, ""), "");  // all cores, one of them taken
}

TEST(Scene, KeysAddedLaterAtTheirOldValueAreNoFingerprintDifference) {
  // A checkpoint written before liquid.radius existed (or while it was recorded at "effective")
  // resumes under either; any other value, or another key, is a difference naming both values.
  const std::string old = "contact.model=liquid\nliquid.vb_nl=75\n";
  EXPECT_EQ(scene::fingerprint_difference(old, old + "liquid.radius=effective\n"), "");
  EXPECT_EQ(scene::fingerprint_difference(old + "liquid.radius=effective\n", old), "");
  EXPECT_EQ(scene::fingerprint_difference(old + "fill.walls=rsa\n", old), "");
  EXPECT_EQ(scene::fingerprint_difference(old, old + "liquid.radius=reduced\n"),
            "liquid.radius (not recorded in the checkpoint, reduced now)");
  EXPECT_EQ(scene::fingerprint_difference(old, "contact.model=liquid\nliquid.vb_nl=14\n"),
            "liquid.vb_nl (75 in the checkpoint, 14 now)");
  // the new binary's fingerprint leaves the default out
  const auto cfg = tiny({"contact.model=liquid"});
  EXPECT_EQ(scene::fingerprint(cfg, [](const std::string&) { return true; }).find("liquid.radius"), std::string::npos);
  const auto red = tiny({"contact.model=liquid", "liquid.radius=reduced"});
  EXPECT_NE(scene::fingerprint(red, [](const std::string&) { return true; }).find("liquid.radius=reduced"),
            std::string::npos);
}

TEST(Packing, SettledBedReachesHAndHasADensePackingFraction) {
  const auto cfg = tiny();
  const auto sp = scene::params_from(cfg);
  const auto pk = scene::make_packing(sp);
  std::printf("tiny packing: %zu free + %zu wall particles, bed height %.5f m (H = %.5f m), bulk solid fraction %.3f, "
              "settled in %.3f s%s\n",
              pk.n_free, pk.n_wall, pk.bed_height, sp.geom.H, pk.solid_fraction, pk.settle_time,
              pk.hit_cap ? " (hit cap)" : "");
  EXPECT_NEAR(pk.bed_height, sp.geom.H, sp.d_p) << "bed height within one diameter of H";
  // Nearly frictionless (mu_p = 0.01) polydisperse spheres pack between random loose and
  // random close packing of a size ratio 2 mixture.
  EXPECT_GT(pk.solid_fraction, 0.58);
  EXPECT_LT(pk.solid_fraction, 0.70);
  EXPECT_FALSE(pk.hit_cap);
  EXPECT_GT(pk.n_wall, 50u);
  // No free particle overlaps the walls' smooth backing or starts outside the cell.
  for (std::size_t i = 0; i < pk.particles.size(); ++i) {
    if (!pk.particles.is_free(i)) continue;
    const auto& x = pk.particles.pos[i];
    const double rr = std::hypot(x.x, x.y);
    EXPECT_GT(rr, sp.geom.R_i);
    EXPECT_LT(rr, sp.geom.R_o);
    EXPECT_GT(x.z, 0.0);
  }
}

TEST(Packing, ShellWallsCutFromASettledBedStraddleTheBoundariesDenserThanRsa) {
  // fill.walls = "shells" (§4.1): the layer one mean diameter thick of a bed settled in a cell
  // half a diameter larger on each boundary, kept as the fixed shells.
  const std::size_t rsa_walls = scene::build_walls(scene::params_from(tiny()), 1).size();
  const auto cfg = tiny({"fill.walls=shells"});
  const auto sp = scene::params_from(cfg);
  const auto pk = scene::make_packing(sp);
  std::printf("tiny with shell walls: %zu free + %zu wall particles (RSA walls: %zu), bed height %.5f m, phi %.3f\n",
              pk.n_free, pk.n_wall, rsa_walls, pk.bed_height, pk.solid_fraction);
  EXPECT_GT(pk.n_wall, rsa_walls * 6 / 5) << "a jammed layer holds more than an RSA layer";
  EXPECT_NEAR(pk.bed_height, sp.geom.H, sp.d_p);
  const auto& g = sp.geom;
  const double h = 0.5 * sp.d_p, z_top = g.H + 2 * sp.d_max;
  std::size_t outer = 0, inner = 0, bottom_out = 0, bottom_in = 0;
  for (std::size_t i = 0; i < pk.particles.size(); ++i) {
    const auto& p = pk.particles;
    const double r = std::hypot(p.pos[i].x, p.pos[i].y), z = p.pos[i].z;
    if (p.is_free(i)) {
      EXPECT_GT(r, g.R_i);
      EXPECT_LT(r, g.R_o);
      EXPECT_GT(z, 0.0);
      continue;
    }
    EXPECT_LE(z, z_top);
    EXPECT_GE(z, -h);
    if (g.R_o + h - r < sp.d_p) {  // the outer shell rotates with the outer part
      ++outer;
      EXPECT_EQ(p.kind[i], Kind::Rotating);
      EXPECT_EQ(p.group[i], kOuter);
      EXPECT_GT(r, g.R_o - h - 1e-12);
    } else if (r - (g.R_i - h) < sp.d_p) {  // the inner one is static
      ++inner;
      EXPECT_EQ(p.kind[i], Kind::Fixed);
      EXPECT_EQ(p.group[i], kInner);
    } else {  // the bottom, split at R_s
      EXPECT_LT(z, h + 1e-12);
      const bool out = r > g.R_s;
      (out ? bottom_out : bottom_in)++;
      EXPECT_EQ(p.kind[i], out ? Kind::Rotating : Kind::Fixed);
      EXPECT_EQ(p.group[i], out ? kOuter : kInner);
    }
  }
  EXPECT_GT(outer, 10u);
  EXPECT_GT(inner, 3u);
  EXPECT_GT(bottom_out, 5u);
  EXPECT_GT(bottom_in, 5u);
  // The default (rsa) is left out of the packing's keys, so packings made before the key exist load.
  EXPECT_EQ(scene::fingerprint(tiny(), &scene::defines_packing).find("fill.walls"), std::string::npos);
  EXPECT_NE(scene::fingerprint(cfg, &scene::defines_packing).find("fill.walls=shells"), std::string::npos);
}

namespace {
/// Every free particle of the run's final state is finite and inside the cell and the wedge
/// (up to the skin: particles wrap at the next rebuild), and none is lost.
void expect_inside_cell(const fs::path& run, const scene::SceneParams& sp) {
  ws::h5::Reader r(run);
  const auto fin = io::read_particles(r.root().open_group("final"));
  const long long n_free = r.root().open_group("parameters").attr_int("n_free");
  long long count = 0;
  const double slack = sp.skin;
  for (std::size_t i = 0; i < fin.size(); ++i) {
    if (!fin.is_free(i)) continue;
    ++count;
    const auto& x = fin.pos[i];
    ASSERT_TRUE(std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z)) << "particle " << fin.id[i];
    ASSERT_TRUE(std::isfinite(norm(fin.vel[i])) && std::isfinite(norm(fin.omega[i]))) << "particle " << fin.id[i];
    const double rr = std::hypot(x.x, x.y);
    double a = std::atan2(x.y, x.x);
    EXPECT_GT(rr, sp.geom.R_i);
    EXPECT_LT(rr, sp.geom.R_o);
    EXPECT_GT(x.z, 0.0);
    EXPECT_LT(x.z, sp.geom.H + 4 * sp.d_p);
    EXPECT_GT(a * rr, -slack);
    EXPECT_LT(a * rr, sp.geom.Phi * rr + slack);
  }
  EXPECT_EQ(count, n_free);
  EXPECT_GT(count, 0);
}
}  // namespace

TEST(Packing, WallsOfANarrowWedgeStayClearOfEveryImage) {
  // 10 deg around R_i = 8 mm (1.4 mm wide there): no wall particle overlaps another's copy
  // in any sector. (The nearest copy of a particle is always within one sector, so images
  // +-1 decide; the addition tests +-1..+-3 here.)
  const auto sp = scene::params_from(tiny({"geometry.phi_deg=10", "geometry.R_i=0.008"}));
  const Periodicity per(sp.geom.Phi);
  ASSERT_EQ(per.images_needed(sp.geom.R_i, sp.d_max), 3);
  const Particles w = scene::build_walls(sp, 5);
  ASSERT_GT(w.size(), 30u);
  double worst = 0;      // largest overlap with another particle's copy, over all valid images
  std::size_t near = 0;  // pairs within 5 % of contact across the seam
  for (std::size_t i = 0; i < w.size(); ++i)
    for (std::size_t j = 0; j < w.size(); ++j)
      for (int s = -per.max_images(); s <= per.max_images(); ++s) {
        if (i == j) continue;  // a wall particle may overlap its own copies
        const double d = norm(w.pos[i] - per.rotation(s)(w.pos[j])), sigma = w.radius[i] + w.radius[j];
        worst = std::max(worst, sigma - d);
        near += s != 0 && d < 1.05 * sigma;
      }
  EXPECT_LE(worst, 1e-15);
  EXPECT_GT(near, 0u) << "the seam images constrain the placement";
}

TEST(Scene, MassConservedAcrossTheSeamAndNoParticleLeavesTheCell) {
  expect_inside_cell(run_tiny("liquid", {}), scene::params_from(tiny()));
}

TEST(Scene, TenDegreeWedgeWithSeveralImagesRunsAndKeepsItsParticles) {
  // R_i = 8 mm: the 10 deg wedge is 1.4 mm wide at the inner wall and needs images up to +-3.
  const std::vector<std::string> sets = {"geometry.phi_deg=10", "geometry.R_i=0.008", "time.t_end=0.15",
                                         "cg.t_start=0.1"};
  const auto sp = scene::params_from(tiny(sets));
  ASSERT_EQ(Periodicity(sp.geom.Phi).images_needed(sp.geom.R_i, sp.d_max + sp.max_range() + sp.skin), 3);
  const auto out = run_tiny("wedge10", sets);
  expect_inside_cell(out, sp);
  ws::h5::Reader r(out);
  const auto ts = r.root().open_group("timeseries");
  for (const char* name : {"kinetic_energy", "torque_outer", "torque_inner", "mean_overlap"})
    for (double x : ts.read(name)) ASSERT_TRUE(std::isfinite(x)) << name;
  const auto contacts = ts.read("n_contacts");
  EXPECT_GT(contacts.back(), 0.0);
  const auto fields = r.root().open_group("fields");
  for (double x : fields.read("density")) ASSERT_TRUE(std::isfinite(x));
}

TEST(Scene, DryBedMovesWithTheBottomOutsideTheSplitAndRestsInside) {
  const auto out = run_tiny("dry", {"contact.model=dry"});
  ws::h5::Reader r(out);
  const auto f = r.root().open_group("fields");
  std::vector<std::size_t> dims;
  const auto omega = f.read("omega", &dims);
  const auto rr = f.read("r"), zz = f.read("z");
  const auto rho = f.read("density");
  const auto sp = scene::params_from(tiny({"contact.model=dry"}));
  const std::size_t nz = dims[1];
  // The lowest node row with material above the rough bottom.
  double outside = 0, inside = 0;
  int n_out = 0, n_in = 0;
  for (std::size_t a = 0; a < dims[0]; ++a) {
    const std::size_t b = 1;  // z = 1 d_p
    if (rho[a * nz + b] < 500) continue;
    if (rr[a] > sp.geom.R_s + 2 * sp.d_p && rr[a] < sp.geom.R_o - 2 * sp.d_p) {
      outside += omega[a * nz + b];
      ++n_out;
    }
    if (rr[a] < sp.geom.R_s - 2 * sp.d_p && rr[a] > sp.geom.R_i + 2 * sp.d_p) {
      inside += omega[a * nz + b];
      ++n_in;
    }
  }
  ASSERT_GT(n_out, 0);
  ASSERT_GT(n_in, 0);
  outside /= n_out;
  inside /= n_in;
  std::printf("near the bottom (z = %.4f m): omega = %.3f rad/s outside R_s, %.3f inside; 2 pi f_rot = %.3f\n", zz[1],
              outside, inside, sp.omega_rot);
  EXPECT_NEAR(outside, sp.omega_rot, 0.25 * sp.omega_rot);
  EXPECT_LT(std::abs(inside), 0.15 * sp.omega_rot);
}

TEST(Scene, TorquesOnOuterAndInnerWallsBalance) {
  const auto out = run_tiny("liquid", {});
  const auto [mo, so] = steady_mean(out, "torque_outer");
  const auto [mi, si] = steady_mean(out, "torque_inner");
  std::printf("torque outer %.4g +- %.2g N m, inner %.4g +- %.2g N m\n", mo, so, mi, si);
  EXPECT_GT(mo, 0.0) << "the rotating walls drive the material";
  EXPECT_LT(mi, 0.0) << "the static walls hold it back";
  EXPECT_LT(std::abs(mo + mi), 3.0 * std::hypot(so, si)) << "angular momentum balance";
}

TEST(Scene, ScaledTorqueIndependentOfWedgeAngle) {
  const auto a = run_tiny("liquid", {});
  const auto b = run_tiny("liquid60", {"geometry.phi_deg=60"});
  const auto [m30, s30] = steady_mean(a, "torque_net");
  const auto [m60, s60] = steady_mean(b, "torque_net");
  std::printf("full-ring torque: 30 deg %.4g +- %.2g N m, 60 deg %.4g +- %.2g N m\n", m30, s30, m60, s60);
  EXPECT_LT(std::abs(m30 - m60), 3.0 * std::hypot(s30, s60));
  EXPECT_GT(m30, 5 * s30) << "the torque is resolved";
}

TEST(Scene, KilledRunResumesBitwiseIdentical) {
  const fs::path dir = workdir();
  const fs::path pack = dir / "pack.h5", a = dir / "uninterrupted.h5", b = dir / "killed.h5";
  const auto cfg = tiny({"time.t_end=0.3"});
  if (!fs::exists(pack)) scene::fill_split_bottom(cfg, pack, false);
  scene::RunOptions ro;
  ro.out = a;
  ro.packing = pack;
  ro.progress = false;
  scene::run_split_bottom(cfg, ro);
  // Run the CLI in a child, kill it with SIGKILL after a checkpoint exists, resume.
  const std::string bin = std::string(WS_BINARY_DIR) + "/bin/wetshear-dem";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::execl(bin.c_str(), bin.c_str(), "run", "--config", kTiny.c_str(), "--set", "time.t_end=0.3", "--packing",
            pack.c_str(), "--out", b.c_str(), "--quiet", "--checkpoint-steps", "700", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto ckpt = scene::checkpoint_path(b);
  for (int k = 0; k < 3000 && !fs::exists(ckpt); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed";
  ASSERT_FALSE(fs::exists(b)) << "a killed run leaves no run file";
  ASSERT_TRUE(fs::exists(ckpt));
  ro.out = b;
  scene::run_split_bottom(cfg, ro);  // resumes from the checkpoint
  EXPECT_FALSE(fs::exists(ckpt)) << "the checkpoint is removed after a complete run";
  ws::dem::test::expect_same_run_bits(a, b);
}

TEST(Scene, BadGeometryIsRefusedWithTheKeys) {
  // A 10 deg wedge around an inner cylinder of 1 mm: the reach (3.4 mm) exceeds 2 R_i, no
  // number of images within half a turn covers it.
  try {
    scene::params_from(tiny({"geometry.R_s=0.05", "geometry.R_i=0.001", "geometry.phi_deg=10",
                             "time.dt_over_tcol=0.9"}));
    FAIL();
  } catch (const ws::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("R_i < R_s < R_o"), std::string::npos) << m;
    EXPECT_NE(m.find("geometry.phi_deg = 10: at R_i = 0.001 m"), std::string::npos) << m;
    EXPECT_NE(m.find("m <= 17"), std::string::npos) << m;
    EXPECT_NE(m.find("full ring (360)"), std::string::npos) << m;
    EXPECT_NE(m.find("stability limit"), std::string::npos) << m;
    EXPECT_EQ(e.messages().size(), 3u);
  }
  // Wider than half a turn; exactly half a turn (images +1 and -1 coincide); a wedge whose
  // images would have to reach past half a turn (R_i = 2 mm: the images must span
  // 2 asin(reach / 2 R_i) = 118 deg, two of 100 deg); a wedge on the axis; a 2 deg wedge,
  // in which the largest particles would overlap their own copies everywhere inside R_o.
  for (const auto& [sets, want] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"geometry.phi_deg=200"}, "must be narrower than 180 deg"},
           {{"geometry.phi_deg=180"}, "up to +-1"},
           {{"geometry.phi_deg=100", "geometry.R_i=0.002"}, "up to +-2"},
           {{"geometry.phi_deg=30", "geometry.R_i=0"}, "no periodic wedge at this R_i"},
           {{"geometry.phi_deg=2"}, "narrower than the largest particle"}}) {
    try {
      scene::params_from(tiny(sets));
      ADD_FAILURE() << sets[0];
    } catch (const ws::InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("geometry.phi_deg"), std::string::npos) << m;
      EXPECT_NE(m.find(want), std::string::npos) << m;
      EXPECT_EQ(e.messages().size(), 1u) << m;
    }
  }
  EXPECT_NO_THROW(scene::params_from(tiny({"geometry.phi_deg=360", "geometry.R_i=0"}))) << "the ring has no images";
  EXPECT_NO_THROW(scene::params_from(tiny({"geometry.phi_deg=40", "geometry.R_i=0.002"}))) << "three 40 deg images";
  EXPECT_NO_THROW(scene::params_from(tiny({"geometry.phi_deg=120", "geometry.R_i=0.002"}))) << "one 120 deg image";
}

TEST(Scene, TenDegreeWedgesOfTheReferenceCellAreAccepted) {
  // docs/physics.md §4.1: images up to +-2 at R_i = 14.7 mm, +-3 in the half-size cell (R_i = 7.35 mm).
  const std::string paper = std::string(WS_SOURCE_DIR) + "/pipelines/scenes/paper.toml";
  for (const auto& [scale, images] : {std::pair{"1", 2}, std::pair{"0.5", 3}}) {
    const auto cfg = ws::scene_schema().load(fs::path(paper), {"geometry.phi_deg=10", std::string("geometry.scale=") + scale});
    scene::SceneParams sp;
    ASSERT_NO_THROW(sp = scene::params_from(cfg)) << "scale " << scale;
    const double reach = sp.d_max + sp.max_range() + sp.skin;
    EXPECT_EQ(Periodicity(sp.geom.Phi).images_needed(sp.geom.R_i, reach), images) << "scale " << scale;
  }
}

TEST(Scene, KeptSnapshotsRecomputeTheRunsFields) {
  const auto out = run_tiny("kept", {"output.keep_snapshots=true", "time.t_end=0.3"});
  const fs::path again = workdir() / "kept.cg.h5";
  const std::string bin = std::string(WS_BINARY_DIR) + "/bin/wetshear-dem";
  const std::string cmd = bin + " cg " + out.string() + " --width 1 --window 0.2,0.3 --out " + again.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  ws::h5::Reader a(out), b(again);
  const auto fa = a.root().open_group("fields"), fb = b.root().open_group("fields");
  EXPECT_EQ(fa.attr_int("n_snapshots"), fb.attr_int("n_snapshots"));
  for (const char* name : {"density", "v_phi", "P", "tau", "gammadot"}) {
    const auto va = fa.read(name), vb = fb.read(name);
    ASSERT_EQ(va.size(), vb.size());
    double scale = 0;
    for (double x : va) scale = std::max(scale, std::abs(x));
    ASSERT_GT(scale, 0.0) << name;
    for (std::size_t i = 0; i < va.size(); ++i) EXPECT_NEAR(va[i], vb[i], 1e-12 * scale) << name << "[" << i << "]";
  }
  // --spacing 0.5: a grid twice as fine over the same extent; every other node is a node of the run's grid
  // and holds the same value (a node's kernel sum does not depend on the other nodes).
  const fs::path fine = workdir() / "kept.cg-fine.h5";
  const std::string cmd_fine = bin + " cg " + out.string() + " --width 1 --spacing 0.5 --window 0.2,0.3 --out " +
                               fine.string() + " -q";
  ASSERT_EQ(std::system(cmd_fine.c_str()), 0);
  {
    ws::h5::Reader f(fine);
    const auto ff = f.root().open_group("fields");
    const auto ra = fa.read("r"), za = fa.read("z"), rf = ff.read("r"), zf = ff.read("z");
    ASSERT_EQ(rf.size(), 2 * ra.size() - 1);
    ASSERT_EQ(zf.size(), 2 * za.size() - 1);
    EXPECT_NEAR(zf[1] - zf[0], 0.5 * (za[1] - za[0]), 1e-15);
    for (const char* name : {"density", "P", "stress_rphi"}) {
      const auto va = fa.read(name), vf = ff.read(name);
      double scale = 0;
      for (double x : va) scale = std::max(scale, std::abs(x));
      for (std::size_t i = 0; i < ra.size(); ++i)
        for (std::size_t j = 0; j < za.size(); ++j)
          EXPECT_NEAR(vf[2 * i * zf.size() + 2 * j], va[i * za.size() + j], 1e-12 * scale) << name << " node " << i << "," << j;
    }
  }
  const std::string bad_spacing = bin + " cg " + out.string() + " --spacing -1 --window 0.2,0.3 --out " +
                                  (workdir() / "y.h5").string() + " 2>/dev/null";
  EXPECT_EQ(WEXITSTATUS(std::system(bad_spacing.c_str())), 2) << "a negative spacing is refused";
  // A run without kept snapshots is refused with exit code 2.
  const auto plain = run_tiny("liquid", {});
  const std::string bad = bin + " cg " + plain.string() + " --window 0.2,0.3 --out " + (workdir() / "x.h5").string() +
                          " 2>/dev/null";
  EXPECT_EQ(WEXITSTATUS(std::system(bad.c_str())), 2);
}

TEST(Scene, FullRingWithoutSeamGivesTheWedgesScaledTorque) {
  const auto wedge = run_tiny("liquid", {});
  const auto ring = run_tiny("ring", {"geometry.phi_deg=360"});
  const auto [mw, sw] = steady_mean(wedge, "torque_outer");
  const auto [mr, sr] = steady_mean(ring, "torque_outer");
  ws::h5::Reader r(ring);
  EXPECT_NEAR(r.root().open_group("parameters").attr_real("Phi"), 2 * kPi, 1e-12);
  std::printf("outer-wall torque, full ring: 30 deg wedge x 12 %.4g +- %.2g N m, 360 deg %.4g +- %.2g N m\n", mw, sw, mr,
              sr);
  EXPECT_LT(std::abs(mw - mr), 3.0 * std::hypot(sw, sr));
  EXPECT_GT(mr, 5 * sr);
}

TEST(Scene, ParticleSnapshotsForParaView) {
  const fs::path out = workdir() / "snaps.h5";
  scene::RunOptions ro;
  ro.out = out;
  ro.progress = false;
  scene::run_split_bottom(tiny({"time.t_end=0.1", "cg.t_start=0", "output.snapshot_interval=0.05"}), ro);
  std::ifstream pvd(out.string() + ".pvd");
  std::stringstream index;
  index << pvd.rdbuf();
  EXPECT_NE(index.str().find("snap_0000002.vtu"), std::string::npos) << index.str();
  std::ifstream vtu(workdir() / "snaps.h5_vtu" / "snap_0000002.vtu");
  std::stringstream body;
  body << vtu.rdbuf();
  const std::string b = body.str();
  ws::h5::Reader r(out);
  const long long n = r.root().open_group("parameters").attr_int("n_free") +
                      r.root().open_group("parameters").attr_int("n_wall");
  EXPECT_NE(b.find("NumberOfPoints=\"" + std::to_string(n) + "\" NumberOfCells=\"" + std::to_string(n) + "\""),
            std::string::npos);
  for (const char* name : {"radius", "velocity", "group", "coordination", "bridges"})
    EXPECT_NE(b.find(std::string("Name=\"") + name + "\""), std::string::npos) << name;
}
