// SPDX-License-Identifier: GPL-3.0-or-later
// Optimised paths against simple ones (issue 8): the Verlet-list pair loop against a
// brute-force reference over 1000 steps; 1 thread against 2 and 3 (bitwise, deterministic
// mode), and the fast mode within round-off.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <map>
#include <numbers>
#include <random>

#include "dem/engine.hpp"
#include "dem/lees_edwards.hpp"

using namespace ws::dem;

namespace {
constexpr double kPi = std::numbers::pi;

/// A jittered lattice of `row` x `row` particles per layer, radii r_min + r_spread u, and
/// velocities v_spread (u - 1/2) per component with a mean of -0.1 m/s in z.
struct Lattice {
  double cell, jitter, r_min, r_spread, v_spread;
  std::size_t row;
};
Particles lattice(std::size_t n, unsigned seed, const Lattice& l) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Particles p;
  auto jit = [&] { return l.jitter * (2 * u(rng) - 1); };
  for (std::size_t k = 0; p.size() < n; ++k) {
    const double ix = static_cast<double>(k % l.row), iy = static_cast<double>((k / l.row) % l.row),
                 iz = static_cast<double>(k / (l.row * l.row));
    const double x = (ix + 0.5) * l.cell + jit(), y = (iy + 0.5) * l.cell + jit(), z = (iz + 0.5) * l.cell + jit();
    const auto i = p.add({x, y, z}, l.r_min + l.r_spread * u(rng), 2000.0);
    const double vx = l.v_spread * (u(rng) - 0.5), vy = l.v_spread * (u(rng) - 0.5);
    p.vel[i] = {vx, vy, l.v_spread * (u(rng) - 0.5) - 0.1};
  }
  return p;
}

/// A loose polydisperse column (no overlaps) falling onto a floor: collisions, friction, bridges.
Particles column(std::size_t n, unsigned seed) { return lattice(n, seed, {2.6e-3, 0.3e-3, 0.5e-3, 0.5e-3, 0.05, 5}); }

/// A dense block with random velocities: lattice neighbours are within the list's reach
/// (about 3 pairs per particle), and collide and form bridges within tens of steps. Large
/// enough for the pair loop to run on several threads.
Particles dense_block(std::size_t n, unsigned seed) {
  return lattice(n, seed, {2.2e-3, 0.05e-3, 0.9e-3, 0.15e-3, 0.5, 12});
}

/// The simplest correct implementation: all pairs every step, history in a map by ids.
struct Reference {
  LiquidContact law;
  Particles p;
  double dt;
  SmoothWalls walls;
  std::map<std::pair<std::uint32_t, std::uint32_t>, PairHistory> hist;

  void forces() {
    const std::size_t n = p.size();
    for (std::size_t i = 0; i < n; ++i) {
      p.force[i] = walls.force(p.pos[i], p.vel[i], p.radius[i]);
      p.torque[i] = {};
    }
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = a + 1; b < n; ++b) {
        const auto key = std::make_pair(p.id[a], p.id[b]);
        const double reach = p.radius[a] + p.radius[b] + law.range(0.5e-3 * 2);
        if (norm2(p.pos[a] - p.pos[b]) > reach * reach && !hist.count(key)) continue;
        PairHistory& h = hist[key];
        const auto r = law.evaluate({p.pos[a], p.vel[a], p.omega[a], p.radius[a], p.pos[b], p.vel[b], p.omega[b],
                                     p.radius[b]},
                                    h, dt);
        if (h.empty()) hist.erase(key);
        if (!r.interacting) continue;
        p.force[a] += r.force;
        p.force[b] -= r.force;
        p.torque[a] += r.torque_a;
        p.torque[b] += r.torque_b;
      }
  }
  void step() {
    const Vec3 g{0, 0, -9.81};
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.vel[i] += 0.5 * dt * (p.inv_mass[i] * p.force[i] + g);
      p.omega[i] += (0.5 * dt * p.inv_inertia[i]) * p.torque[i];
      p.pos[i] += dt * p.vel[i];
    }
    forces();
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.vel[i] += 0.5 * dt * (p.inv_mass[i] * p.force[i] + g);
      p.omega[i] += (0.5 * dt * p.inv_inertia[i]) * p.torque[i];
    }
  }
};

const LiquidContact kLaw{{120.0, 0.5e-3}, {120.0, 0.5e-3, 0.3}, {0.05, 20 * kPi / 180, 14e-12}};
const SmoothWalls kFloor{true, 0.0, 1.0, 0.0, {120.0, 0.5e-3}};  // floor only (r_out far away)

void expect_bitwise_equal(const Particles& x, const Particles& y) {
  ASSERT_EQ(x.size(), y.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    ASSERT_EQ(x.id[i], y.id[i]);
    ASSERT_EQ(std::memcmp(&x.pos[i], &y.pos[i], sizeof(Vec3)), 0) << i;
    ASSERT_EQ(std::memcmp(&x.vel[i], &y.vel[i], sizeof(Vec3)), 0) << i;
    ASSERT_EQ(std::memcmp(&x.omega[i], &y.omega[i], sizeof(Vec3)), 0) << i;
  }
}

EngineSettings settings() {
  EngineSettings s;
  s.dt = 2e-5;
  s.skin = 2e-4;
  return s;
}
}  // namespace

TEST(Reference, VerletListPairLoopMatchesBruteForceOver1000Steps) {
  const Particles start = column(250, 4);
  const EngineSettings s = settings();
  Engine<LiquidContact> fast(kLaw, start, Periodicity(), kFloor, s);
  Reference ref{kLaw, start, s.dt, kFloor, {}};
  ref.forces();
  // The engine's first force evaluation advanced the springs; start the reference alike.
  ref.hist.clear();
  for (std::size_t k = 0; k < fast.neighbours().pairs.size(); ++k) {
    const auto& q = fast.neighbours().pairs[k];
    if (!fast.neighbours().history[k].empty())
      ref.hist[{fast.particles().id[q.a], fast.particles().id[q.b]}] = fast.neighbours().history[k];
  }
  for (int k = 0; k < 1000; ++k) {
    fast.step();
    ref.step();
  }
  double worst = 0;
  std::size_t bridges_fast = fast.stats().bridges;
  const auto& pf = fast.particles();
  for (std::size_t i = 0; i < pf.size(); ++i) worst = std::max(worst, norm(pf.pos[i] - ref.p.pos[pf.id[i]]));
  std::size_t bridges_ref = 0;
  for (const auto& [key, h] : ref.hist) bridges_ref += h.bridge;
  EXPECT_LT(worst, 1e-12) << "positions agree to round-off (m)";
  EXPECT_EQ(bridges_fast, bridges_ref);
  EXPECT_GT(fast.neighbours().builds, 3u) << "the list was rebuilt during the run";
  EXPECT_GT(bridges_fast, 20u);
}

TEST(Reference, OneAndTwoThreadsGiveBitwiseIdenticalResults) {
  const Particles start = dense_block(3000, 8);
  EngineSettings s = settings();
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    Engine<LiquidContact> e(kLaw, start, Periodicity(), kFloor, s);
    e.run(300);
    EXPECT_GT(e.neighbours().pairs.size(), Engine<LiquidContact>::kParallelMin) << "two threads really ran";
    EXPECT_GT(e.stats().bridges, 1000u);
    return e.particles();
  };
  const Particles one = run(1), two = run(2), three = run(3);
  omp_set_num_threads(1);
  expect_bitwise_equal(one, two);
  expect_bitwise_equal(one, three);
}

TEST(Reference, ThreadCountDoesNotChangeAPeriodicWedgeBitwise) {
  // A dense 30 deg wedge: the seam pairs (listed last) are the ones whose shares are most
  // often deferred to the second pass of the ordered scatter.
  const double phi = 30 * kPi / 180;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Particles start;
  const double cell = 2.2e-3;
  for (int iz = 0; start.size() < 3000; ++iz)
    for (double r = 20e-3; r < 42e-3; r += cell) {
      const int arcs = static_cast<int>(phi * r / cell);
      for (int k = 0; k < arcs; ++k) {
        const double angle = (k + 0.5) * phi / arcs;
        const auto i = start.add({r * std::cos(angle), r * std::sin(angle), (iz + 0.5) * cell}, 0.9e-3 + 0.1e-3 * u(rng),
                                 2000.0);
        start.vel[i] = {0.5 * (u(rng) - 0.5), 0.5 * (u(rng) - 0.5), 0.5 * (u(rng) - 0.5)};
      }
    }
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    Engine<LiquidContact> e(kLaw, start, Periodicity(phi), kFloor, settings());
    e.run(200);
    std::size_t seam = 0;
    for (std::size_t k = 0; k < e.results().size(); ++k) seam += e.neighbours().pairs[k].image != 0 && e.results()[k].interacting;
    EXPECT_GT(seam, 100u) << "pairs across the seam interact";
    EXPECT_GT(e.neighbours().pairs.size(), Engine<LiquidContact>::kParallelMin);
    return e.particles();
  };
  const Particles one = run(1), two = run(2), three = run(3);
  omp_set_num_threads(1);
  expect_bitwise_equal(one, two);
  expect_bitwise_equal(one, three);
}

namespace {
/// Largest position difference between two runs of the same particles [m] (ids must match).
double max_position_difference(const Particles& x, const Particles& y) {
  double worst = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ(x.id[i], y.id[i]);
    worst = std::max(worst, norm(x.pos[i] - y.pos[i]));
  }
  return worst;
}
}  // namespace

TEST(Reference, FastModeForcesAgreeWithDeterministicToRoundOff) {
  // Same state, forces summed by one thread and by two threads' own buffers (fast mode).
  const Particles start = dense_block(3000, 8);
  EngineSettings s = settings();
  omp_set_num_threads(1);
  Engine<LiquidContact> run(kLaw, start, Periodicity(), kFloor, s);
  run.run(100);  // into contact and bridges
  // Both from the same state (an evaluation advances the springs, so each evaluates once).
  Engine<LiquidContact> ref(kLaw, run.state(), Periodicity(), kFloor, s);
  ref.compute_forces();
  s.deterministic = false;
  omp_set_num_threads(2);
  Engine<LiquidContact> fast(kLaw, run.state(), Periodicity(), kFloor, s);
  fast.compute_forces();
  omp_set_num_threads(1);
  ASSERT_GT(fast.neighbours().pairs.size(), Engine<LiquidContact>::kParallelMin) << "two threads really ran";
  ASSERT_GT(fast.stats().contacts, 500u);
  double fmax = 0, worst = 0;
  std::size_t differ = 0;
  for (std::size_t i = 0; i < start.size(); ++i) {
    fmax = std::max(fmax, norm(ref.particles().force[i]));
    const double d = norm(fast.particles().force[i] - ref.particles().force[i]) +
                     norm(fast.particles().torque[i] - ref.particles().torque[i]) / 1e-3;
    worst = std::max(worst, d);
    differ += d != 0.0;
  }
  std::printf("fast mode, one step: %zu of %zu particles differ, by up to %.3g of the largest force\n", differ,
              start.size(), worst / fmax);
  EXPECT_LT(worst, 1e-13 * fmax) << differ << " particles differ";
  EXPECT_LT(differ, start.size() / 10) << "only particles whose pairs fall to both threads";
}

TEST(Reference, FastModeTrajectoriesStayCloseOver300Steps) {
  // The documented tolerance of the fast mode (docs/performance.md): round-off in the
  // force sums, grown by the dynamics. Measured: ~1e-16 m after 300 steps here.
  const Particles start = dense_block(3000, 8);
  EngineSettings s = settings();
  omp_set_num_threads(1);
  Engine<LiquidContact> one(kLaw, start, Periodicity(), kFloor, s);
  one.run(300);
  s.deterministic = false;
  omp_set_num_threads(2);
  Engine<LiquidContact> two(kLaw, start, Periodicity(), kFloor, s);
  two.run(300);
  omp_set_num_threads(1);
  const double d = max_position_difference(one.particles(), two.particles());
  std::printf("fast mode, 2 threads against 1, after 300 steps: max |dx| = %.3g m\n", d);
  EXPECT_LT(d, 1e-12);
  EXPECT_EQ(one.stats().bridges, two.stats().bridges);
}

TEST(Reference, KeepingPairResultsDoesNotChangeTheRun) {
  // step(false) skips storing the per-pair results; the trajectory is bitwise the same.
  const Particles start = dense_block(400, 3);
  EngineSettings s = settings();
  Engine<LiquidContact> keep(kLaw, start, Periodicity(), kFloor, s), lean(kLaw, start, Periodicity(), kFloor, s);
  for (int k = 0; k < 200; ++k) {
    keep.step(true);
    lean.step(false);
  }
  EXPECT_THROW((void)lean.results(), std::logic_error) << "stale results are refused";
  EXPECT_THROW((void)lean.stats(), std::logic_error);
  EXPECT_NO_THROW((void)keep.stats());
  for (std::size_t i = 0; i < start.size(); ++i) {
    ASSERT_EQ(std::memcmp(&keep.particles().pos[i], &lean.particles().pos[i], sizeof(Vec3)), 0) << i;
    ASSERT_EQ(std::memcmp(&keep.particles().omega[i], &lean.particles().omega[i], sizeof(Vec3)), 0) << i;
  }
  lean.step(true);
  keep.step(true);
  EXPECT_EQ(lean.stats().bridges, keep.stats().bridges);
  EXPECT_EQ(lean.stats().contacts, keep.stats().contacts);
}

TEST(Reference, ThreadCountDoesNotMatterForAnyPairOrder) {
  // The ordered scatter relies on no order of the pairs (a checkpoint from an older build
  // may list them otherwise): reversed pairs, 1 against 2 and 3 threads, bitwise.
  const Particles start = dense_block(3000, 9);
  omp_set_num_threads(1);
  Engine<LiquidContact> e(kLaw, start, Periodicity(), kFloor, settings());
  e.run(50);
  const std::size_t built = e.neighbours().builds;
  while (e.neighbours().builds == built) e.step(false);  // just rebuilt: 5 steps need no other
  EngineState st = e.state();
  std::reverse(st.pairs.begin(), st.pairs.end());
  std::reverse(st.history.begin(), st.history.end());
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    Engine<LiquidContact> r(kLaw, st, Periodicity(), kFloor, settings());
    const std::size_t builds = r.neighbours().builds;
    r.run(5);
    EXPECT_EQ(r.neighbours().builds, builds) << "the reversed list was used, not rebuilt";
    return r.particles();
  };
  const Particles one = run(1), two = run(2), three = run(3);
  omp_set_num_threads(1);
  expect_bitwise_equal(one, two);
  expect_bitwise_equal(one, three);
}

namespace {
/// A contact law of each kind with the test's parameters (dry, liquid, linear).
const DryContact kDry{{120.0, 0.5e-3}, {120.0, 0.5e-3, 0.3}, {}};
const LinearContact kLinear{{120.0, 0.5e-3}, {120.0, 0.5e-3, 0.3}, {1.3e-4, 1.0, 2.2e-3}};

/// The vector levels this CPU runs (SSE2 always; AVX2, AVX-512 where present).
std::vector<simd::Level> vector_levels() {
  std::vector<simd::Level> v;
  for (simd::Level l : {simd::Level::SSE2, simd::Level::AVX2, simd::Level::AVX512})
    if (simd::supported(l)) v.push_back(l);
  return v;
}

/// The dense block less its particles within 5 mm of the z axis: in a 90 deg wedge its
/// first row (y ~ 1 mm) meets the images of its first column (x ~ 1 mm) across the seam.
Particles wedge_block() {
  const Particles b = dense_block(600, 6);
  Particles p;
  for (std::size_t i = 0; i < b.size(); ++i) {
    if (std::hypot(b.pos[i].x, b.pos[i].y) < 5e-3) continue;
    const auto j = p.add(b.pos[i], b.radius[i], 2000.0);
    p.vel[j] = b.vel[i];
  }
  return p;
}

/// Pair results a and b bit for bit (every number; the flags).
void expect_bitwise_equal(const std::vector<PairResult>& a, const std::vector<PairResult>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(std::memcmp(&a[k], &b[k], offsetof(PairResult, touching)), 0) << k;
    ASSERT_EQ(a[k].touching, b[k].touching) << k;
    ASSERT_EQ(a[k].interacting, b[k].interacting) << k;
  }
}

/// Pair q uses an image across the wedge's seam, or across the box's sliding boundary (iz != 0).
bool across(const Pair& q, const Periodicity& /*wedge*/) { return q.image != 0; }
bool across(const Pair& q, const LeesEdwards& /*box*/) {
  int ix = 0, iy = 0, iz = 0;
  LeesEdwards::digits(q.image, ix, iy, iz);
  return iz != 0;
}

/// What a scene does between steps (the box's barostat): here nothing.
struct Unchanged {
  template <class E>
  void operator()(E& /*engine*/) const {}
};

/// The run expect_levels_bitwise makes of each level, besides the law, start and boundary.
struct LevelRun {
  int steps = 1000;
  bool seam = false;  ///< pairs across the seam (or the box's sliding boundary) must interact
  SmoothWalls walls = kFloor;
  EngineSettings engine = settings();
  /// Of the runs on each level (the scalar reference runs on one); above one, the scalar and
  /// the widest level only.
  int threads = 1;
};

/// Both engines' particles (with the force and torque sums) and pair histories bit for bit.
template <class E>
void expect_same_state(const E& ref, const E& other) {
  expect_bitwise_equal(ref.particles(), other.particles());
  const Particles& x = ref.particles();
  const Particles& y = other.particles();
  for (std::size_t i = 0; i < x.size(); ++i) {
    ASSERT_EQ(std::memcmp(&x.force[i], &y.force[i], sizeof(Vec3)), 0) << i;
    ASSERT_EQ(std::memcmp(&x.torque[i], &y.torque[i], sizeof(Vec3)), 0) << i;
  }
  const auto& hx = ref.neighbours().history;
  const auto& hy = other.neighbours().history;
  ASSERT_EQ(hx.size(), hy.size());
  for (std::size_t q = 0; q < hx.size(); ++q) {
    ASSERT_EQ(std::memcmp(&hx[q].xi, &hy[q].xi, sizeof(Vec3)), 0) << q;
    ASSERT_EQ(hx[q].bridge, hy[q].bridge) << q;
  }
}

/// Every vector level on o.threads threads (on several: the scalar and the widest level)
/// against the scalar reference path on one, over o.steps steps, bitwise: positions,
/// velocities, spins, the force and torque sums, the pair histories and (every 100th step)
/// the pair results; between(engine) after each step of both. Also checks that the run was
/// not trivial.
template <class Law, class Boundary = Periodicity, class Between = Unchanged>
void expect_levels_bitwise(const Law& law, const Particles& start, const Boundary& per, const LevelRun& o = {},
                           Between between = {}) {
  EngineSettings s = o.engine, reference = o.engine;
  reference.simd = simd::Level::Scalar;
  std::vector<simd::Level> levels = vector_levels();
  if (o.threads > 1) levels = {simd::Level::Scalar, simd::widest()};  // the threads' part is the levels' own
  for (simd::Level level : levels) {
    SCOPED_TRACE(simd::name(level));
    s.simd = level;
    omp_set_num_threads(o.threads);
    Engine<Law, Boundary> other(law, start, per, o.walls, s);
    ASSERT_EQ(other.simd_level(), level);
    omp_set_num_threads(1);
    Engine<Law, Boundary> ref(law, start, per, o.walls, reference);
    ASSERT_EQ(ref.simd_level(), simd::Level::Scalar);
    std::size_t touching = 0, bridged = 0, seam_pairs = 0;  // summed over every 100th step
    for (int k = 1; k <= o.steps; ++k) {
      const bool keep = k % 100 == 0;
      omp_set_num_threads(1);
      ref.step(keep);
      between(ref);
      omp_set_num_threads(o.threads);
      other.step(keep);
      between(other);
      if (!keep) continue;
      expect_bitwise_equal(ref.results(), other.results());
      for (std::size_t q = 0; q < other.results().size(); ++q) {
        touching += other.results()[q].touching;
        bridged += other.neighbours().history[q].bridge;
        seam_pairs += across(other.neighbours().pairs[q], per) && other.results()[q].interacting;
      }
    }
    omp_set_num_threads(1);
    EXPECT_GT(touching, start.size() / 10) << "the particles touch";
    if (Law::AdhesionLaw::kActive) {
      EXPECT_GT(bridged, start.size() / 10) << "bridges formed";
    }
    if (o.seam) {
      EXPECT_GT(seam_pairs, 10u) << "pairs across the seam interact";
    }
    if (o.threads > 1) {
      EXPECT_GT(other.neighbours().pairs.size(), (Engine<Law, Boundary>::kParallelMin)) << "several threads ran";
    }
    EXPECT_GT(other.neighbours().builds, 2u) << "the list was rebuilt during the run";
    expect_same_state(ref, other);
  }
}
}  // namespace

TEST(Reference, EveryVectorLevelIsBitwiseTheScalarPathOver1000Steps) {
  // Per law, a dense block (collisions, friction, bridges), the liquid column falling on the
  // floor (bridges form and rupture) and the block in a 90 deg wedge (seam images,
  // wedge_block), on each level this CPU has.
  const Particles block = dense_block(600, 6);
  const Particles col = column(250, 4);
  const Periodicity wedge(kPi / 2);
  const Particles in_wedge = wedge_block();
  const SmoothWalls around{true, 4e-3, 1.0, 0.0, {120.0, 0.5e-3}};  // keeps them off the axis
  LinearContact scaled = kLinear;
  scaled.adhesion.size_scaled = true;
  {
    SCOPED_TRACE("liquid block");
    expect_levels_bitwise(kLaw, block, Periodicity());
  }
  {
    SCOPED_TRACE("dry block");
    expect_levels_bitwise(kDry, block, Periodicity());
  }
  {
    SCOPED_TRACE("linear block");
    expect_levels_bitwise(kLinear, block, Periodicity());
  }
  {
    SCOPED_TRACE("linear size-scaled block");
    expect_levels_bitwise(scaled, block, Periodicity());
  }
  {
    SCOPED_TRACE("liquid column");
    expect_levels_bitwise(kLaw, col, Periodicity());
  }
  {
    SCOPED_TRACE("liquid wedge");
    expect_levels_bitwise(kLaw, in_wedge, wedge, {.seam = true, .walls = around});
  }
  {
    SCOPED_TRACE("dry wedge");
    expect_levels_bitwise(kDry, in_wedge, wedge, {.seam = true, .walls = around});
  }
}

namespace {
/// A sheared box of 1331 particles: the dense block's jittered lattice (about 2 pairs per
/// particle dry, 3 liquid: the pair loop runs on two threads) centred in a periodic cube, on
/// the profile u_x = 10/s z with the block's random velocities about it. Pairs cross every
/// face, the sliding one included, whose images move at 0.24 m/s and drift by half the skin
/// in 21 steps.
Particles sheared_box(unsigned seed, LeesEdwards& box) {
  const std::size_t row = 11;
  const double cell = 2.2e-3, side = static_cast<double>(row) * cell;
  box = LeesEdwards(side, side, side, 10.0);
  Particles p = lattice(row * row * row, seed, {cell, 0.05e-3, 0.9e-3, 0.15e-3, 0.5, row});
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.pos[i] -= Vec3{0.5 * side, 0.5 * side, 0.5 * side};
    p.vel[i] += box.profile(p.pos[i]);
  }
  return p;
}

/// The box's barostat step (scene::barostat_step, E56) at a fixed rate: the height and
/// every particle's z scaled by 1 - 2e-6 (the images' shifts change every step).
struct Compress {
  template <class E>
  void operator()(E& e) const {
    const double f = 1.0 - 2e-6;
    e.boundary().set_height(e.periodicity().lz() * f);
    for (auto& x : e.particles().pos) x.z *= f;
  }
};

/// Each law in the sheared box, every level on `threads` threads against the scalar path.
void expect_box_levels_bitwise(int threads) {
  LeesEdwards box;
  const Particles start = sheared_box(12, box);
  EngineSettings s = settings();
  s.gravity = {};
  s.sort = false;  // as the shear box runs (engine_settings)
  const LevelRun run{.seam = true, .walls = {}, .engine = s, .threads = threads};
  {
    SCOPED_TRACE("liquid box");
    expect_levels_bitwise(kLaw, start, box, run, Compress{});
  }
  {
    SCOPED_TRACE("dry box");
    expect_levels_bitwise(kDry, start, box, run, Compress{});
  }
  {
    SCOPED_TRACE("linear box");
    expect_levels_bitwise(kLinear, start, box, run, Compress{});
  }
}
}  // namespace

TEST(Reference, EveryVectorLevelIsBitwiseTheScalarPathInTheShearBox) {
  // The Lees-Edwards images are translations with a velocity jump (no rotation): the lane
  // kernels' image maps for them, on one thread, 1000 steps.
  expect_box_levels_bitwise(1);
}

TEST(Reference, ShearBoxOnTwoThreadsIsBitwiseTheScalarPathOnOne) {
  // The same on two threads (the ordered scatter's deferred shares): the scalar path and the
  // widest level.
  expect_box_levels_bitwise(2);
}

TEST(Reference, RebalancingTheThreadsEveryStepDoesNotChangeABit) {
  // The ordered scatter's cuts follow measured times (noise): moved at every step here, the
  // pair and particle cuts land somewhere else each time, and the result must not move.
  const Particles start = dense_block(3000, 8);
  for (const simd::Level level : {simd::Level::Scalar, simd::widest()}) {
    EngineSettings s = settings();
    s.simd = level;
    auto run = [&](int threads, std::size_t every) {
      omp_set_num_threads(threads);
      s.rebalance_steps = every;
      Engine<LiquidContact> e(kLaw, start, Periodicity(), kFloor, s);
      e.run(300);
      if (threads > 1) {
        EXPECT_GT(e.neighbours().pairs.size(), Engine<LiquidContact>::kParallelMin) << "several threads really ran";
        if (every == 1) {
          EXPECT_GE(e.partitions(), 300u) << "cut again at every pair loop";
        }
      }
      return e.particles();
    };
    const Particles one = run(1, 200), two = run(2, 1), three = run(3, 1);
    omp_set_num_threads(1);
    expect_bitwise_equal(one, two);
    expect_bitwise_equal(one, three);
  }
}

TEST(Reference, VectorPathThreadCountDoesNotMatterBitwise) {
  const Particles start = dense_block(3000, 8);
  EngineSettings s = settings();
  s.simd = simd::widest();
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    Engine<LiquidContact> e(kLaw, start, Periodicity(), kFloor, s);
    e.run(200);
    EXPECT_GT(e.neighbours().pairs.size(), Engine<LiquidContact>::kParallelMin) << "two threads really ran";
    return e.particles();
  };
  const Particles one = run(1), two = run(2), three = run(3);
  omp_set_num_threads(1);
  expect_bitwise_equal(one, two);
  expect_bitwise_equal(one, three);
}
