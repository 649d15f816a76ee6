#pragma once
// The time loop: velocity Verlet for translation and rotation (SPEC §5.5), the pair loop
// instantiated once per contact law (a dry scene runs no adhesion code), neighbour
// rebuilds on demand. Three ways to sum the pair forces onto the particles, chosen per step:
//  - one thread: each pair adds its force to both partners as it is evaluated (scatter),
//    in pair order;
//  - several threads, deterministic (default): each pair's force goes into `results`, then
//    every particle sums its pairs in pair order (gather). This is the same order as the
//    scatter, so one thread and any number of threads give bitwise identical results;
//  - several threads, fast (EngineSettings::deterministic = false): each thread scatters its
//    share of the pairs into its own force buffer and the buffers are summed per particle.
//    Forces then differ from the one-thread ones by round-off in the particles whose pairs
//    fall to two threads.
// The per-pair results (contact point, force, torques: what coarse-graining and wall torques
// need) are stored only on the steps that ask for them (step(true)); results() refuses
// stale ones.
#include <omp.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <utility>
#include <vector>

#include "dem/contact/pair.hpp"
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

template <class Law>
class Engine {
 public:
  /// Loops shorter than this run on one thread (thread start-up would cost more).
  static constexpr std::size_t kParallelMin = 2048;

  Engine(Law law, Particles particles, Periodicity per, SmoothWalls walls, EngineSettings s)
      : law_(law), p_(std::move(particles)), per_(per), walls_(walls), s_(s),
        nl_({s.skin, max_range(), s.sort}) {
    rebuild();
    rotate_walls();
    compute_forces();
  }

  /// Continue from a saved state (no rebuild, no force evaluation: history is not touched).
  Engine(Law law, EngineState st, Periodicity per, SmoothWalls walls, EngineSettings s)
      : law_(law), p_(std::move(st.particles)), per_(per), walls_(walls), s_(s), nl_({s.skin, max_range(), s.sort}),
        results_(std::move(st.results)), t_(st.t), t_ref_(st.t_ref), steps_(st.steps) {
    nl_.restore(std::move(st.pairs), std::move(st.history), std::move(st.build_pos), p_.size());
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
  const Periodicity& periodicity() const { return per_; }
  const EngineSettings& settings() const { return s_; }
  double time() const { return t_; }
  std::uint64_t steps() const { return steps_; }
  EngineSettings& settings() { return s_; }
  /// One velocity-Verlet step; keep_results: store the per-pair results (for results(),
  /// stats(); costs time, so the time loop asks only on output steps). Two passes over the
  /// particles: half kick, drift, walls placed, rebuild check and force sums cleared in the
  /// first; the force sums finished and the second half kick in the second.
  void step(bool keep_results = true) {
    const double dt = s_.dt, h = 0.5 * dt;
    const std::size_t n = p_.size();
    const Vec3 g = s_.gravity;
    const double drag = s_.drag;
    t_ += dt;
    ++steps_;
    // Prescribed rigid rotation about z (SPEC §4.1): x = R(omega (t - t_ref)) x_ref.
    const bool turn = s_.omega_rot != 0.0;
    const RotZ R = RotZ::angle(s_.omega_rot * (t_ - t_ref_));
    const Vec3 w{0, 0, s_.omega_rot};
    const bool tracked = nl_.tracks(n);
    int moved = 0;
#pragma omp parallel for schedule(static) if (n > kParallelMin) reduction(| : moved)
    for (std::size_t i = 0; i < n; ++i) {
      const Kind kind = p_.kind[i];
      if (kind == Kind::Free) {
        p_.vel[i] += h * (p_.inv_mass[i] * p_.force[i] + g - drag * p_.vel[i]);
        p_.omega[i] += (h * p_.inv_inertia[i]) * p_.torque[i];
        p_.pos[i] += dt * p_.vel[i];
      } else if (kind == Kind::Rotating && turn) {
        p_.pos[i] = R(p_.ref_pos[i]);
        p_.vel[i] = cross(w, p_.pos[i]);
        p_.omega[i] = w;
      }
      p_.force[i] = Vec3{};  // the pair loop's sums start here
      p_.torque[i] = Vec3{};
      if (kind != Kind::Fixed && tracked && nl_.moved_too_far(i, p_.pos[i])) moved = 1;
    }
    if (!tracked || moved) rebuild();
    forces(keep_results, true);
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
    // Rotating particles: reference positions move to where they are now.
    t_ref_ = t_;
    for (std::size_t i = 0; i < p_.size(); ++i)
      if (p_.kind[i] == Kind::Rotating) p_.ref_pos[i] = p_.pos[i];
  }

  /// Forces and torques on every particle for the current positions (no kick).
  void compute_forces(bool keep_results = true) {
    std::fill(p_.force.begin(), p_.force.end(), Vec3{});
    std::fill(p_.torque.begin(), p_.torque.end(), Vec3{});
    forces(keep_results, false);
  }

 private:
  /// Pair forces summed onto the particles, whose force and torque sums must be zero on
  /// entry; kick: the second half kick of velocity Verlet in the same pass.
  void forces(bool keep_results, bool kick) {
    const std::size_t npairs = nl_.pairs.size();
    const int threads = npairs > kParallelMin ? omp_get_max_threads() : 1;
    if (threads > 1 && s_.deterministic) {
      gather_forces(kick);
      results_valid_ = true;
    } else if (keep_results) {
      scatter_forces<true>(threads, kick);
      results_valid_ = true;
    } else {
      scatter_forces<false>(threads, kick);
      results_valid_ = false;
    }
  }

  /// Pair k's force, torques and flags into `out` (b's image mapped into a's frame).
  WS_HOT_INLINE void evaluate_pair(std::size_t k, PairResult& out) {
    const Pair& q = nl_.pairs[k];
    PairState st{p_.pos[q.a], p_.vel[q.a], p_.omega[q.a], p_.radius[q.a],
                 p_.pos[q.b], p_.vel[q.b], p_.omega[q.b], p_.radius[q.b]};
    if (q.image != 0) {  // seam pairs (listed last): b's image in a's frame
      const RotZ R = per_.rotation(q.image);
      st.xb = R(st.xb);
      st.vb = R(st.vb);
      st.wb = R(st.wb);
    }
    law_.evaluate(st, nl_.history[k], s_.dt, out);
  }

  /// Add pair k's result to its partners' sums f, t, a first; b's share back from a's frame.
  WS_HOT_INLINE void add_pair(std::size_t k, const PairResult& r, Vec3* f, Vec3* t) const {
    const Pair& q = nl_.pairs[k];
    f[q.a] += r.force;
    t[q.a] += r.torque_a;
    if (q.image == 0) {
      f[q.b] -= r.force;
      t[q.b] += r.torque_b;
    } else {
      const RotZ Rinv = per_.rotation(-q.image);
      f[q.b] -= Rinv(r.force);
      t[q.b] += Rinv(r.torque_b);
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
    if (kick) {
      const double h = 0.5 * s_.dt;
      p_.vel[i] += h * (p_.inv_mass[i] * f + s_.gravity - s_.drag * p_.vel[i]);
      p_.omega[i] += (h * p_.inv_inertia[i]) * t;
    }
  }

  /// Pairs [k0, k1) evaluated and added to f, t as they go (Keep: also stored in results_).
  template <bool Keep>
  void scatter_range(std::size_t k0, std::size_t k1, Vec3* f, Vec3* t) {
    for (std::size_t k = k0; k < k1; ++k) {
      PairResult local;
      PairResult& r = Keep ? results_[k] : local;
      evaluate_pair(k, r);
      if (r.interacting) add_pair(k, r, f, t);
    }
  }

  /// One thread: scatter straight into the particles' sums. Several (fast mode): thread 0
  /// into the particles' sums, thread s > 0 into buffer s - 1, then summed in thread order.
  template <bool Keep>
  void scatter_forces(int threads, bool kick) {
    const std::size_t n = p_.size(), npairs = nl_.pairs.size();
    if (threads <= 1) {
      scatter_range<Keep>(0, npairs, p_.force.data(), p_.torque.data());
      for (std::size_t i = 0; i < n; ++i) finish_particle(i, p_.force[i], p_.torque[i], kick);
      return;
    }
    const std::size_t need = static_cast<std::size_t>(threads - 1) * n;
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
      // One contiguous share of the pairs per thread: its pairs then touch mostly the
      // particles of its share of the cell (cell order), which stay in its cache. (Blocks
      // dealt in turn balance the seam pairs, listed last, better but measured 10-15 %
      // slower on two threads.)
      scatter_range<Keep>(npairs * id / nt, npairs * (id + 1) / nt, f, t);
#pragma omp barrier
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

  /// Deterministic with several threads: every pair into results_, then each particle sums
  /// its pairs in pair order through the gather index (the scatter's order).
  void gather_forces(bool kick) {
    const std::size_t npairs = nl_.pairs.size();
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < npairs; ++k) evaluate_pair(k, results_[k]);
    const std::size_t n = p_.size();
#pragma omp parallel for schedule(static) if (n > kParallelMin)
    for (std::size_t i = 0; i < n; ++i) {
      Vec3 f, t;
      if (p_.kind[i] != Kind::Free) {  // wall particles move as prescribed: no sum needed
        finish_particle(i, f, t, kick);
        continue;
      }
      for (std::uint32_t e = nl_.gather_start[i]; e < nl_.gather_start[i + 1]; ++e) {
        const std::uint32_t entry = nl_.gather_entry[e];
        const PairResult& r = results_[entry >> 2];
        if (!r.interacting) continue;
        if ((entry & 2u) == 0) {  // i is a
          f += r.force;
          t += r.torque_a;
        } else if ((entry & 1u) == 0) {  // i is b, direct pair
          f -= r.force;
          t += r.torque_b;
        } else {  // i is b across the seam: back from a's frame
          const RotZ Rinv = per_.rotation(-nl_.pairs[entry >> 2].image);
          f -= Rinv(r.force);
          t += Rinv(r.torque_b);
        }
      }
      finish_particle(i, f, t, kick);
    }
  }

  double max_range() const {
    double r = 0;
    for (double x : p_.radius) r = std::max(r, x);
    return law_.range(r);  // ranges grow with the pair's effective radius
  }

  /// Prescribed rigid rotation about z (SPEC §4.1): x = R(omega (t - t_ref)) x_ref.
  void rotate_walls() {
    if (s_.omega_rot == 0.0) return;
    const RotZ R = RotZ::angle(s_.omega_rot * (t_ - t_ref_));
    for (std::size_t i = 0; i < p_.size(); ++i)
      if (p_.kind[i] == Kind::Rotating) p_.pos[i] = R(p_.ref_pos[i]);
    set_wall_velocities();
  }
  void set_wall_velocities() {
    const Vec3 w{0, 0, s_.omega_rot};
    for (std::size_t i = 0; i < p_.size(); ++i)
      if (p_.kind[i] == Kind::Rotating) {
        p_.vel[i] = cross(w, p_.pos[i]);
        p_.omega[i] = w;
      }
  }

  Law law_;
  Particles p_;
  Periodicity per_;
  SmoothWalls walls_;
  EngineSettings s_;
  NeighbourList nl_;
  std::vector<PairResult> results_;
  bool results_valid_ = false;
  std::vector<Vec3> buf_force_, buf_torque_;  ///< fast mode: per-thread sums of threads 1..T-1
  double t_ = 0.0, t_ref_ = 0.0;
  std::uint64_t steps_ = 0;
};

}  // namespace ws::dem
