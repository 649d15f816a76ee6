// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The time loop: velocity Verlet for translation and rotation (docs/physics.md §5.5), the pair loop
// instantiated once per contact law (a dry scene runs no adhesion code), neighbour
// rebuilds on demand. Pair forces are added to both partners as each pair is evaluated
// (scatter), never gathered in a second pass:
//  - deterministic (default): the pairs are cut into one contiguous range per thread; a
//    particle's sum is formed in pair order as with one thread, shares for particles of an
//    earlier range being added after a barrier (ordered_scatter). Bitwise identical results
//    for any thread count;
//  - fast (EngineSettings::deterministic = false, several threads): per-thread force
//    buffers summed per particle; round-off differences between thread counts.
// The per-pair results (contact point, force, torques: what coarse-graining and wall torques
// need) are stored only on the steps that ask for them (step(true)); results() refuses
// stale ones.
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <utility>
#include <type_traits>
#include <vector>

#include "dem/contact/dispatch.hpp"
#include "dem/contact/pair.hpp"
#include "dem/lees_edwards.hpp"
#include "dem/neighbours.hpp"
#include "dem/particles.hpp"
#include "dem/periodicity.hpp"
#include "dem/walls.hpp"

namespace ws::dem {

struct EngineSettings {
  double dt = 1e-5;          ///< time step [s]
  Vec3 gravity{0, 0, -9.81}; ///< [m/s^2]
  double omega_rot = 0.0;    ///< angular velocity of Rotating particles about z [rad/s]
  double skin = 0.0;         ///< Verlet skin [m]
  bool sort = true;          ///< re-sort particles by cell at rebuilds
  double drag = 0.0;         ///< background viscous drag rate on free particles [1/s] (settling only)
  /// Several threads: sum pair forces in a fixed order (bitwise the one-thread result);
  /// false: per-thread buffers, faster, round-off differences between thread counts.
  bool deterministic = true;
  /// The pair loop (dem/contact/dispatch.hpp): Auto (default) is WETSHEAR_SIMD if set, else
  /// simd::default_level() (AVX2 where the CPU has it, else the scalar reference path);
  /// Scalar is one pair at a time, SSE2, AVX2, AVX512 the law on 2, 4, 8 lanes. Every level gives bitwise the same result, for any thread count.
  simd::Level simd = simd::Level::Auto;
  /// Several threads, deterministic: the pair loops between two measured rebalances of the
  /// threads' ranges when no rebuild rebalances first (any value >= 1 gives the same bits).
  std::size_t rebalance_steps = 200;
};

/// Everything needed to continue a run bitwise identically (checkpoint restart).
struct EngineState {
  Particles particles;  ///< with forces and torques of the last step
  std::vector<Pair> pairs;
  std::vector<PairHistory> history;
  std::vector<Vec3> build_pos;
  std::vector<PairResult> results;
  double t = 0.0, t_ref = 0.0;
  std::uint64_t steps = 0;
};

/// Sums over the pairs at the current step.
struct PairStats {
  std::size_t contacts = 0;  ///< touching pairs
  std::size_t bridges = 0;   ///< pairs with an adhesive bridge
  double overlap_sum = 0.0;  ///< sum of overlaps of touching pairs [m]
  /// z torque exerted by the wall particles of each group on the material [N m] (E9,
  /// before scaling to the full ring): sum of (c x f)_z, f the force on the free particle.
  std::array<double, kGroupCount> wall_torque{};
};

/// Boundary: Periodicity (the wedge seam) or LeesEdwards (the shear box, dem/lees_edwards.hpp);
/// the engine maps pairs across it through its image_point, map_image, to_b, advance, stale.
template <class Law, class Boundary = Periodicity>
class Engine {
 public:
  /// Loops shorter than this run on one thread (thread start-up would cost more).
  static constexpr std::size_t kParallelMin = 2048;
  /// Pairs classified at once by the vector path (live ones onto lanes, the rest set aside).
  static constexpr std::size_t kBlock = 256;

  Engine(Law law, Particles particles, Boundary per, SmoothWalls walls, EngineSettings s)
      : law_(law), p_(std::move(particles)), per_(per), walls_(walls), s_(s),
        nl_({s.skin, max_range(), s.sort}) {
    choose_kernel();
    rebuild();
    rotate_walls();
    compute_forces();
  }

  /// Continue from a saved state (no rebuild, no force evaluation: history is not touched).
  Engine(Law law, EngineState st, Boundary per, SmoothWalls walls, EngineSettings s)
      : law_(law), p_(std::move(st.particles)), per_(per), walls_(walls), s_(s), nl_({s.skin, max_range(), s.sort}),
        results_(std::move(st.results)), t_(st.t), t_ref_(st.t_ref), steps_(st.steps) {
    choose_kernel();
    nl_.restore(std::move(st.pairs), std::move(st.history), std::move(st.build_pos), p_.id);
    results_.resize(nl_.pairs.size());
    results_valid_ = false;  // a saved state's results may be from an earlier step: step first
  }
  EngineState state() const {
    return {p_, nl_.pairs, nl_.history, nl_.build_positions(), results_, t_, t_ref_, steps_};
  }

  const Law& law() const { return law_; }
  Particles& particles() { return p_; }
  const Particles& particles() const { return p_; }
  const NeighbourList& neighbours() const { return nl_; }
  NeighbourList& neighbours() { return nl_; }
  /// Per-pair results of the last step; only after a step that kept them (step(true), the
  /// last step of run(), the constructor).
  const std::vector<PairResult>& results() const {
    if (!results_valid_) throw std::logic_error("Engine::results(): the last step did not keep its pair results");
    return results_;
  }
  const Boundary& periodicity() const { return per_; }
  /// The boundary, for a scene that moves it between steps (the shear box's barostat).
  Boundary& boundary() { return per_; }
  const EngineSettings& settings() const { return s_; }
  /// How often the pairs and particles were cut into the threads' ranges (several threads).
  std::size_t partitions() const { return partitions_; }
  /// The pair loop this engine runs (settings().simd resolved on this CPU).
  simd::Level simd_level() const { return level_; }
  double time() const { return t_; }
  std::uint64_t steps() const { return steps_; }
  EngineSettings& settings() { return s_; }
  /// step()'s visitor: nothing.
  struct NoVisit {
    void operator()(const Pair& /*q*/, const PairResult& /*r*/) const {}
  };

  /// One velocity-Verlet step; keep_results: store the per-pair results (for results(),
  /// stats(); costs time, so the time loop asks only on output steps). Two passes over the
  /// particles: half kick, drift, walls placed, rebuild check and force sums cleared in the
  /// first; the force sums finished and the second half kick in the second.
  void step(bool keep_results = true) { step(keep_results, NoVisit{}); }

  /// The same, and visit(pair, result) for every interacting pair, in pair order: on one
  /// thread as the pairs are evaluated (their results need not be stored), on several from
  /// the stored results after the pair loop. A sum that visit forms is therefore the same
  /// bits for any thread count and level, and those of a pass over results() after the step.
  template <class Visit>
  void step(bool keep_results, Visit&& visit) {
    const double dt = s_.dt;
    const std::size_t n = p_.size();
    t_ += dt;
    ++steps_;
    per_.advance(dt);  // a sliding boundary moves with the step (none for the wedge)
    const bool turn = s_.omega_rot != 0.0;
    const RotZ R = wall_rotation();
    const bool tracked = nl_.tracks(n);
    int moved = 0;
    auto first_pass = [&](std::size_t i) __attribute__((always_inline)) {
      const Kind kind = p_.kind[i];
      if (kind == Kind::Free) {
        half_kick(i, p_.force[i], p_.torque[i]);
        p_.pos[i] += dt * p_.vel[i];
      } else if (kind == Kind::Rotating && turn) {
        place_rotating(i, R);
      }
      p_.force[i] = Vec3{};  // the pair loop's sums start here
      p_.torque[i] = Vec3{};
      return kind != Kind::Fixed && tracked && nl_.moved_too_far(i, p_.pos[i]);
    };
    const auto parts = partition_parts_;
    if (parts > 1 && parts == static_cast<std::size_t>(omp_get_max_threads()) && pcuts_.back() == n) {
      // Each thread takes the particles it finished in the last pair loop (the particle cuts
      // of the pairs' work-balanced ranges), so that they stay in its core's cache from the
      // second half kick through this pass into its pair range. Per-particle work: the same
      // bits for any split.
#pragma omp parallel num_threads(static_cast<int>(parts)) reduction(| : moved)
      {
        const auto nt = static_cast<std::size_t>(omp_get_num_threads());  // fewer if the runtime says so
        for (auto r = static_cast<std::size_t>(omp_get_thread_num()); r < parts; r += nt)
          for (std::size_t i = pcuts_[r]; i < pcuts_[r + 1]; ++i) moved |= first_pass(i) ? 1 : 0;
      }
    } else {
#pragma omp parallel for schedule(static) if (n > kParallelMin) reduction(| : moved)
      for (std::size_t i = 0; i < n; ++i) moved |= first_pass(i) ? 1 : 0;
    }
    if (!tracked || moved || per_.stale(s_.skin)) rebuild();
    forces(keep_results, true, visit);
  }

  /// nsteps steps; the pair results are kept for the last one.
  void run(std::uint64_t nsteps) {
    for (std::uint64_t k = 0; k < nsteps; ++k) step(k + 1 == nsteps);
  }

  /// Kinetic energy (translation + rotation) of the free particles [J].
  double kinetic_energy() const {
    double e = 0;
    for (std::size_t i = 0; i < p_.size(); ++i)
      if (p_.kind[i] == Kind::Free) e += 0.5 * p_.mass[i] * norm2(p_.vel[i]) + 0.5 * p_.inertia[i] * norm2(p_.omega[i]);
    return e;
  }

  PairStats stats() const {
    PairStats st;
    const auto& res = results();
    for (std::size_t k = 0; k < res.size(); ++k) {
      const PairResult& r = res[k];
      if (!r.interacting) continue;
      if (r.touching) {
        ++st.contacts;
        st.overlap_sum += r.delta;
      }
      if (nl_.history[k].bridge) ++st.bridges;
      const Pair& q = nl_.pairs[k];
      // Force on the free partner and the wall's group (z torque is invariant under the seam rotation).
      if (!p_.is_free(q.a)) st.wall_torque[p_.group[q.a]] += cross(r.contact_point, -r.force).z;
      else if (!p_.is_free(q.b)) st.wall_torque[p_.group[q.b]] += cross(r.contact_point, r.force).z;
    }
    return st;
  }

  /// Force a neighbour rebuild now (after changing particles or at a checkpoint).
  void rebuild() {
    nl_.build(p_, per_);
    results_.resize(nl_.pairs.size());
    results_valid_ = false;  // they belonged to the old list
    partition_parts_ = 0;    // new pairs: partition again
    // Rotating particles: reference positions move to where they are now.
    t_ref_ = t_;
    for (std::size_t i = 0; i < p_.size(); ++i)
      if (p_.kind[i] == Kind::Rotating) p_.ref_pos[i] = p_.pos[i];
  }

  /// Forces and torques on every particle for the current positions (no kick).
  void compute_forces(bool keep_results = true) {
    std::fill(p_.force.begin(), p_.force.end(), Vec3{});
    std::fill(p_.torque.begin(), p_.torque.end(), Vec3{});
    NoVisit none;
    forces(keep_results, false, none);
  }

 private:
  /// Pair forces summed onto the particles, whose force and torque sums must be zero on
  /// entry; kick: the second half kick of velocity Verlet in the same pass; visit: step()'s.
  template <class Visit>
  void forces(bool keep_results, bool kick, Visit& visit) {
    const std::size_t npairs = nl_.pairs.size();
    const int threads = npairs > kParallelMin ? omp_get_max_threads() : 1;
    if constexpr (std::is_same_v<Boundary, LeesEdwards>) {
      if (kernel_ != nullptr) {  // the sliding images where they are now (lane_images())
        shifts_ = per_.shifts();
        jumps_ = per_.velocity_jumps();
      }
    }
    if (threads == 1) {
      keep_results ? scatter_all<true>(kick, visit) : scatter_all<false>(kick, visit);
      results_valid_ = keep_results;
      return;
    }
    constexpr bool visits = !std::is_same_v<std::remove_cvref_t<Visit>, NoVisit>;
    const bool keep = keep_results || visits;  // several threads: the visits read the stored results
    const auto parts = static_cast<std::size_t>(threads);
    if (!s_.deterministic) keep ? buffered_scatter<true>(threads, kick) : buffered_scatter<false>(threads, kick);
    else keep ? ordered_scatter<true>(parts, kick) : ordered_scatter<false>(parts, kick);
    if constexpr (visits) {
      for (std::size_t k = 0; k < npairs; ++k)
        if (results_[k].interacting) visit(nl_.pairs[k], results_[k]);
    }
    results_valid_ = keep;
  }

  /// Pair k's force, torques and flags into `out` (b's image mapped into a's frame). law
  /// and dt are the callers' local copies: stores into the force sums cannot alias them,
  /// so their constants (1/k_t, ...) stay out of the loop.
  WS_HOT_INLINE void evaluate_pair(std::size_t k, const Law& law, double dt, PairResult& out) {
    law.evaluate(pair_state(k), nl_.history[k], dt, out);
  }
  /// Pair k's kinematics, b's image mapped into a's frame.
  WS_HOT_INLINE PairState pair_state(std::size_t k) const {
    const Pair& q = nl_.pairs[k];
    PairState st{p_.pos[q.a], p_.vel[q.a], p_.omega[q.a], p_.radius[q.a],
                 p_.pos[q.b], p_.vel[q.b], p_.omega[q.b], p_.radius[q.b]};
    if (q.image != 0) per_.map_image(q.image, st.xb, st.vb, st.wb);  // seam pairs: b's image in a's frame
    return st;
  }

  /// Pairs [k0, k1) evaluated in pair order, sink(k, result) called for each. The vector
  /// path takes blocks of kBlock pairs: the lane kernel sorts out the pairs that are apart
  /// without a bridge (the law's first return), evaluates the others N at a time (a lane
  /// would otherwise be wasted on each pair that does not interact), and the sink is then
  /// called for the block's pairs in order, so the sums the sinks form are the scalar path's.
  /// (Where the sink only forms the force sums, the lane kernel's Output::Sums does it all
  /// instead: add_sums.)
  template <bool Keep, class Sink>
  WS_HOT_INLINE void evaluate_range(std::size_t k0, std::size_t k1, Sink&& sink) {
    const Law law = law_;
    const double dt = s_.dt;
    std::size_t k = k0;
    if (kernel_ != nullptr) {
      const simd::PairArrays arrays = lane_arrays();
      static const PairResult kApart{};  // what the scalar path gives a pair that is apart
      std::array<PairResult, kBlock> res;
      std::array<std::uint32_t, kBlock> live;
      for (; k < k1; k += kBlock) {
        const std::size_t end = std::min(k + kBlock, k1);
        const std::size_t m = kernel_(law, arrays, dt, static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(end),
                                      live.data(), res.data());
        std::size_t c = 0;
        for (std::size_t j = k; j < end; ++j) {
          if (c < m && live[c] == j) sink(j, res[c++]);
          else sink(j, kApart);
        }
      }
      return;
    }
    for (; k < k1; ++k) {
      PairResult res;  // on the stack: what no one reads is never computed
      evaluate_pair(k, law, dt, res);
      sink(k, res);
    }
  }

  /// settings().simd resolved and its lane kernel (none for the scalar path).
  void choose_kernel() {
    level_ = simd::resolve(s_.simd);
    kernel_ = simd::block_kernel<Law, simd::Output::Full>(level_);
    kernel_sums_ = simd::block_kernel<Law, simd::Output::Sums>(level_);
  }

  /// Pairs [k0, k1) through the lane kernel's Output::Sums, block by block.
  void add_sums(const simd::PairArrays& arrays, std::size_t k0, std::size_t k1) {
    const Law law = law_;
    std::array<std::uint32_t, kBlock> live;
    for (std::size_t k = k0; k < k1; k += kBlock)
      kernel_sums_(law, arrays, s_.dt, static_cast<std::uint32_t>(k),
                   static_cast<std::uint32_t>(std::min(k + kBlock, k1)), live.data(), nullptr);
  }

  /// What the lane kernel reads and updates (the sums: for Output::Sums only).
  simd::PairArrays lane_arrays(Vec3* force = nullptr, Vec3* torque = nullptr) {
    return {p_.pos.data(),    p_.vel.data(),       p_.omega.data(), p_.radius.data(),
            nl_.pairs.data(), nl_.history.data(), lane_images(),   force, torque};
  }

  /// The image maps the lane kernel reads, as the boundary's map_image: the wedge's rotation
  /// table, or the box's translations and velocity jumps at its offset and height now (they
  /// move every step; refilled before every pair loop, see forces()).
  simd::ImageMaps lane_images() const {
    if constexpr (std::is_same_v<Boundary, Periodicity>) {
      return {per_.rotations(), nullptr, nullptr};
    } else {
      return {nullptr, shifts_.data() + LeesEdwards::kMaxCode, jumps_.data() + LeesEdwards::kMaxCode};
    }
  }

  /// Pair result r's share for a (force on a, torque on a).
  WS_HOT_INLINE static void add_a(const PairResult& r, Vec3& f, Vec3& t) {
    f += r.force;
    t += r.torque_a;
  }
  /// Pair result r's share for b: -force, torque on b, back from a's frame across the seam.
  WS_HOT_INLINE void add_b(const PairResult& r, int image, Vec3& f, Vec3& t) const {
    if (image == 0) {
      f -= r.force;
      t += r.torque_b;
    } else {
      f -= per_.to_b(image, r.force);
      t += per_.to_b(image, r.torque_b);
    }
  }

  /// The particle's summed pair force f, t: wall particles get none (they move as
  /// prescribed), free ones get the smooth walls' force added and, with kick, the second
  /// half kick.
  WS_HOT_INLINE void finish_particle(std::size_t i, Vec3 f, const Vec3& t, bool kick) {
    if (p_.kind[i] != Kind::Free) {
      p_.force[i] = Vec3{};
      p_.torque[i] = Vec3{};
      return;
    }
    f += walls_.force(p_.pos[i], p_.vel[i], p_.radius[i]);
    p_.force[i] = f;
    p_.torque[i] = t;
    if (kick) half_kick(i, f, t);
  }

  /// Half a velocity-Verlet kick of free particle i by force f and torque t (§5.5),
  /// with gravity and the background drag.
  WS_HOT_INLINE void half_kick(std::size_t i, const Vec3& f, const Vec3& t) {
    const double h = 0.5 * s_.dt;
    p_.vel[i] += h * (p_.inv_mass[i] * f + s_.gravity - s_.drag * p_.vel[i]);
    p_.omega[i] += (h * p_.inv_inertia[i]) * t;
  }

  /// Prescribed rigid rotation about z (§4.1): x = R(omega (t - t_ref)) x_ref.
  RotZ wall_rotation() const { return RotZ::angle(s_.omega_rot * (t_ - t_ref_)); }
  /// Rotating particle i placed by R, moving with the wall.
  WS_HOT_INLINE void place_rotating(std::size_t i, const RotZ& R) {
    const Vec3 w{0, 0, s_.omega_rot};
    p_.pos[i] = R(p_.ref_pos[i]);
    p_.vel[i] = cross(w, p_.pos[i]);
    p_.omega[i] = w;
  }

  /// Cost of a pair that interacts, in units of one that does not (for cutting the pairs
  /// into ranges of equal work; the ordered scatter's result does not depend on the cuts).
  static constexpr std::size_t kInteractingCost = 4;

  /// Cut the pairs into `parts` contiguous ranges [cuts_[r], cuts_[r + 1]), range r getting
  /// the fraction share_[r] of the estimated work, pairs with a history (touching or
  /// bridged at the last build) counting kInteractingCost, and the particles into the ranges
  /// [pcuts_[r], pcuts_[r + 1]) of the second pass. balance (ordered scatter only, whose
  /// result depends on neither cut): move the pair shares towards equal measured times of
  /// the pair ranges since the last partition, and the particle shares towards equal times
  /// of the second pass, each on its own: a barrier parts the two, so a thread that is
  /// early in one and late in the other waits twice. Else equal pair shares. Without
  /// measured particle times the particle cuts follow the pair cuts (the earlier partner of
  /// each range's first pair: a thread then finishes mostly the particles whose pairs it
  /// evaluated). For the ordered scatter: each particle's owner is the range of its first
  /// pair (pair order); pairs of later ranges defer their share for it, and its deferred
  /// entries are the tail of its gather list from defer_from_[i].
  void partition(std::size_t parts, bool balance) {
    const std::size_t n = p_.size(), npairs = nl_.pairs.size();
    if (!balance || share_.size() != parts) share_.assign(parts, 1.0 / static_cast<double>(parts));
    if (balance) rebalance(share_, range_time_);
    range_time_.assign(parts, 0.0);
    auto weight = [&](std::size_t k) { return nl_.history[k].empty() ? 1.0 : kInteractingCost; };
    double total = 0;
    for (std::size_t k = 0; k < npairs; ++k) total += weight(k);
    cuts_.assign(parts + 1, npairs);
    cuts_[0] = 0;
    std::size_t r = 1;
    double sum = 0, target = share_[0] * total;
    for (std::size_t k = 0; k < npairs && r < parts; ++k) {
      while (r < parts && sum >= target) {
        cuts_[r] = k;
        target += share_[r++] * total;
      }
      sum += weight(k);
    }
    pcuts_.assign(parts + 1, n);
    pcuts_[0] = 0;
    if (balance && pshare_.size() == parts && rebalance(pshare_, finish_time_)) {
      double cum = 0;
      for (std::size_t q = 1; q < parts; ++q) {
        cum += pshare_[q - 1];
        pcuts_[q] = std::clamp(static_cast<std::size_t>(std::lround(cum * static_cast<double>(n))), pcuts_[q - 1], n);
      }
    } else {
      // Kept monotonic whatever the pair order, so every particle is finished once.
      for (std::size_t q = 1; q < parts; ++q) {
        const std::size_t first = cuts_[q] < npairs ? std::min(nl_.pairs[cuts_[q]].a, nl_.pairs[cuts_[q]].b) : n;
        pcuts_[q] = std::clamp(first, pcuts_[q - 1], n);
      }
      pshare_.resize(parts);  // where the measured balance starts (no share at zero: it would stay there)
      double norm = 0;
      for (std::size_t q = 0; q < parts; ++q)
        norm += pshare_[q] = std::max(static_cast<double>(pcuts_[q + 1] - pcuts_[q]), 1.0);
      for (double& x : pshare_) x /= norm;
    }
    finish_time_.assign(parts, 0.0);
    since_partition_ = 0;
    ++partitions_;
    first_pair_.resize(n);
    defer_from_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t e = nl_.gather_start[i];
      const std::uint32_t end = nl_.gather_start[i + 1];
      if (e == end) {  // no pairs
        first_pair_[i] = static_cast<std::uint32_t>(npairs);
        defer_from_[i] = end;
        continue;
      }
      const std::size_t k = nl_.gather_entry[e] >> 2;
      first_pair_[i] = static_cast<std::uint32_t>(k);
      const std::size_t owned_end = *std::upper_bound(cuts_.begin(), cuts_.end(), k);  // end of k's range
      while (e < end && (nl_.gather_entry[e] >> 2) < owned_end) ++e;
      defer_from_[i] = e;
    }
    partition_parts_ = parts;
    partition_balanced_ = balance;
  }

  /// Shares moved towards equal measured times (damped: a range's share scaled by the square
  /// root of mean time over its time, then normalised). Returns false, leaving the shares,
  /// when the times are not one positive time per share.
  static bool rebalance(std::vector<double>& share, const std::vector<double>& time) {
    if (time.size() != share.size() || share.empty() || !std::all_of(time.begin(), time.end(), [](double x) { return x > 0.0; }))
      return false;
    double mean = 0, norm = 0;
    for (double x : time) mean += x / static_cast<double>(time.size());
    for (std::size_t r = 0; r < share.size(); ++r) norm += share[r] *= std::sqrt(mean / time[r]);
    for (double& x : share) x /= norm;
    return true;
  }

  /// Deterministic, several threads (one: scatter_all): the pairs are cut into `parts` contiguous
  /// ranges, one per thread. A range adds each pair's shares straight into the sums of the
  /// particles it owns, in pair order; a share for a particle owned by an earlier range is
  /// left in results_ and added after the barrier, in pair order. Every particle's sum is
  /// then formed in pair order, as one thread forms it: bitwise the same for any thread
  /// count. Only particles whose pairs span two ranges (near the cuts, and the partners of
  /// seam pairs, which join the two faces of the wedge) defer anything.
  template <bool Keep>
  void ordered_scatter(std::size_t parts, bool kick) {
    // Partitioned again after a rebuild and every rebalance_steps pair loops (a bed that is
    // not rebuilt for long still follows its measured times).
    if (partition_parts_ != parts || !partition_balanced_ || ++since_partition_ >= s_.rebalance_steps)
      partition(parts, true);
#pragma omp parallel num_threads(static_cast<int>(parts))
    {
#pragma omp for schedule(static)
      for (std::size_t r = 0; r < parts; ++r) {
        const double t0 = omp_get_wtime();
        ordered_range<Keep>(r);
        range_time_[r] += omp_get_wtime() - t0;  // for the next partition's balance
      }
#pragma omp for schedule(static)
      for (std::size_t r = 0; r < parts; ++r) {
        const double t0 = omp_get_wtime();
        finish_range(pcuts_[r], pcuts_[r + 1], kick);
        finish_time_[r] += omp_get_wtime() - t0;
      }
    }
  }

  /// Range r of `parts` of the ordered scatter: shares for the particles it owns are added
  /// straight away, the pair results with a share for an earlier range's particle are kept.
  template <bool Keep>
  void ordered_range(std::size_t r) {
    const std::size_t k0 = cuts_[r], k1 = cuts_[r + 1];
    Vec3* f = p_.force.data();
    Vec3* t = p_.torque.data();
    if constexpr (!Keep) {
      if (kernel_sums_ != nullptr) {  // the same in the lane kernel (simd::Output::Sums)
        simd::PairArrays arrays = lane_arrays(f, t);
        arrays.first_pair = first_pair_.data();
        arrays.owned_from = static_cast<std::uint32_t>(k0);
        arrays.deferred = results_.data();
        add_sums(arrays, k0, k1);
        return;
      }
    }
    evaluate_range<Keep>(k0, k1, [&](std::size_t k, const PairResult& res) __attribute__((always_inline)) {
      const Pair& q = nl_.pairs[k];
      const bool own_a = first_pair_[q.a] >= k0, own_b = first_pair_[q.b] >= k0;
      if constexpr (Keep) {
        results_[k] = res;
      } else if (!own_a || !own_b) {  // only what finish_range reads
        PairResult& d = results_[k];
        d.interacting = res.interacting;
        d.force = res.force;
        d.torque_a = res.torque_a;
        d.torque_b = res.torque_b;
      }
      if (!res.interacting) return;
      if (own_a) add_a(res, f[q.a], t[q.a]);
      if (own_b) add_b(res, q.image, f[q.b], t[q.b]);
    });
  }

  /// Particles [i0, i1): their deferred shares added in pair order, then finished.
  void finish_range(std::size_t i0, std::size_t i1, bool kick) {
    for (std::size_t i = i0; i < i1; ++i) {
      Vec3 fi = p_.force[i], ti = p_.torque[i];
      for (std::uint32_t e = defer_from_[i]; e < nl_.gather_start[i + 1]; ++e) {
        const std::uint32_t entry = nl_.gather_entry[e];  // (pair << 2) | (i is b) << 1 | seam
        const PairResult& res = results_[entry >> 2];
        if (!res.interacting) continue;
        if ((entry & 2u) == 0) add_a(res, fi, ti);
        else add_b(res, nl_.pairs[entry >> 2].image, fi, ti);
      }
      finish_particle(i, fi, ti, kick);
    }
  }

  /// One thread (the one range owns every particle: a plain scatter, nothing deferred): every
  /// pair evaluated, its shares added and visited, then every particle finished.
  template <bool Keep, class Visit>
  void scatter_all(bool kick, Visit& visit) {
    scatter_range<Keep>(0, nl_.pairs.size(), p_.force.data(), p_.torque.data(), visit);
    for (std::size_t i = 0; i < p_.size(); ++i) finish_particle(i, p_.force[i], p_.torque[i], kick);
  }

  /// Pairs [k0, k1) evaluated and both shares added to f, t as they go, visit(pair, result)
  /// called for each interacting one (Keep: the results stored too).
  template <bool Keep, class Visit = NoVisit>
  void scatter_range(std::size_t k0, std::size_t k1, Vec3* f, Vec3* t, Visit&& visit = {}) {
    if constexpr (!Keep && std::is_same_v<std::remove_cvref_t<Visit>, NoVisit>) {
      if (kernel_sums_ != nullptr) {  // nothing but the sums: the lane kernel adds the shares itself
        add_sums(lane_arrays(f, t), k0, k1);
        return;
      }
    }
    evaluate_range<Keep>(k0, k1, [&](std::size_t k, const PairResult& res) __attribute__((always_inline)) {
      if constexpr (Keep) results_[k] = res;
      if (!res.interacting) return;
      const Pair& q = nl_.pairs[k];
      add_a(res, f[q.a], t[q.a]);
      add_b(res, q.image, f[q.b], t[q.b]);
      visit(q, res);
    });
  }

  /// Fast mode, several threads: the pairs are cut into one contiguous range per thread as
  /// for the ordered scatter; thread 0 scatters into the particles' sums, thread s > 0 into
  /// buffer s - 1, and the buffers are added per particle in thread order. Particles whose
  /// pairs fall to two threads get their sum in another order than one thread forms it:
  /// round-off differences between thread counts.
  template <bool Keep>
  void buffered_scatter(int threads, bool kick) {
    const std::size_t n = p_.size();
    const auto parts = static_cast<std::size_t>(threads);
    if (partition_parts_ != parts || partition_balanced_) partition(parts, false);  // cuts by counts: reproducible
    const std::size_t need = (parts - 1) * n;
    if (buf_force_.size() != need) {  // once per thread count and size, not per step
      buf_force_.assign(need, Vec3{});
      buf_torque_.assign(need, Vec3{});
    }
#pragma omp parallel num_threads(threads)
    {
      const auto nt = static_cast<std::size_t>(omp_get_num_threads());
      const auto id = static_cast<std::size_t>(omp_get_thread_num());
      // The buffers are zero on entry: zero when allocated, cleared again as they are summed.
      Vec3* f = id == 0 ? p_.force.data() : buf_force_.data() + (id - 1) * n;
      Vec3* t = id == 0 ? p_.torque.data() : buf_torque_.data() + (id - 1) * n;
      // One contiguous range of pairs per thread: its pairs then touch mostly the particles
      // of its part of the cell (cell order), which stay in its cache. (Blocks dealt in
      // turn measured 10-15 % slower on two threads.)
#pragma omp for schedule(static)
      for (std::size_t r = 0; r < parts; ++r) scatter_range<Keep>(cuts_[r], cuts_[r + 1], f, t);
#pragma omp for schedule(static)
      for (std::size_t i = 0; i < n; ++i) {
        Vec3 fi = p_.force[i], ti = p_.torque[i];
        for (std::size_t s = 1; s < nt; ++s) {
          fi += std::exchange(buf_force_[(s - 1) * n + i], Vec3{});
          ti += std::exchange(buf_torque_[(s - 1) * n + i], Vec3{});
        }
        finish_particle(i, fi, ti, kick);
      }
    }
  }

  double max_range() const {
    return law_.range(p_.max_radius());  // ranges grow with the pair's effective radius
  }

  /// Every rotating particle placed at the current wall angle (at construction).
  void rotate_walls() {
    if (s_.omega_rot == 0.0) return;
    const RotZ R = wall_rotation();
    for (std::size_t i = 0; i < p_.size(); ++i)
      if (p_.kind[i] == Kind::Rotating) place_rotating(i, R);
  }

  Law law_;
  Particles p_;
  Boundary per_;
  SmoothWalls walls_;
  EngineSettings s_;
  simd::Level level_ = simd::Level::Scalar;
  simd::BlockFn<Law> kernel_ = nullptr;
  simd::BlockFn<Law> kernel_sums_ = nullptr;
  LeesEdwards::Table shifts_{}, jumps_{};  ///< LeesEdwards: its images for the lane kernel (lane_images())
  NeighbourList nl_;
  std::vector<PairResult> results_;
  bool results_valid_ = false;
  std::vector<Vec3> buf_force_, buf_torque_;  ///< fast mode: per-thread sums of threads 1..T-1
  /// Ranges of the current partition (0: none), their cuts and balance; for the ordered scatter,
  /// each particle's first pair and the start of its deferred gather entries.
  std::size_t partition_parts_ = 0;
  bool partition_balanced_ = false;  ///< the cuts follow measured times (ordered scatter only)
  std::vector<std::size_t> cuts_, pcuts_;  ///< pair and particle cuts
  std::vector<double> share_, range_time_;     ///< pair ranges: work fraction and measured seconds
  std::vector<double> pshare_, finish_time_;  ///< particle ranges (second pass): the same
  std::size_t since_partition_ = 0;           ///< pair loops since the last partition
  std::size_t partitions_ = 0;
  std::vector<std::uint32_t> first_pair_, defer_from_;
  double t_ = 0.0, t_ref_ = 0.0;
  std::uint64_t steps_ = 0;
};

}  // namespace ws::dem
