#pragma once
// The time loop: velocity Verlet for translation and rotation (SPEC §5.5), the pair loop
// instantiated once per contact law (a dry scene runs no adhesion code), neighbour
// rebuilds on demand. Forces are computed per pair into `results` (contact point, force,
// torques: what coarse-graining and wall torques need, no second pass), then gathered per
// particle in a fixed order, so results are bitwise identical for any thread count.
#include <omp.h>

#include <array>
#include <cstdint>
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
  }
  EngineState state() const {
    return {p_, nl_.pairs, nl_.history, nl_.build_positions(), results_, t_, t_ref_, steps_};
  }

  const Law& law() const { return law_; }
  Particles& particles() { return p_; }
  const Particles& particles() const { return p_; }
  const NeighbourList& neighbours() const { return nl_; }
  NeighbourList& neighbours() { return nl_; }
  const std::vector<PairResult>& results() const { return results_; }
  const Periodicity& periodicity() const { return per_; }
  const EngineSettings& settings() const { return s_; }
  double time() const { return t_; }
  std::uint64_t steps() const { return steps_; }
  EngineSettings& settings() { return s_; }
  /// One velocity-Verlet step.
  void step() {
    const double dt = s_.dt, h = 0.5 * dt;
    const std::size_t n = p_.size();
    const Vec3 g = s_.gravity;
    const double drag = s_.drag;
#pragma omp parallel for schedule(static) if (n > kParallelMin)
    for (std::size_t i = 0; i < n; ++i) {
      if (p_.kind[i] != Kind::Free) continue;
      p_.vel[i] += h * (p_.inv_mass[i] * p_.force[i] + g - drag * p_.vel[i]);
      p_.omega[i] += (h * p_.inv_inertia[i]) * p_.torque[i];
      p_.pos[i] += dt * p_.vel[i];
    }
    t_ += dt;
    ++steps_;
    rotate_walls();
    if (nl_.needs_rebuild(p_)) rebuild();
    compute_forces();
#pragma omp parallel for schedule(static) if (n > kParallelMin)
    for (std::size_t i = 0; i < n; ++i) {
      if (p_.kind[i] != Kind::Free) continue;
      p_.vel[i] += h * (p_.inv_mass[i] * p_.force[i] + g - drag * p_.vel[i]);
      p_.omega[i] += (h * p_.inv_inertia[i]) * p_.torque[i];
    }
  }

  void run(std::uint64_t nsteps) {
    for (std::uint64_t k = 0; k < nsteps; ++k) step();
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
    for (std::size_t k = 0; k < results_.size(); ++k) {
      const PairResult& r = results_[k];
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

  void compute_forces() {
    const std::size_t npairs = nl_.pairs.size();
    const double dt = s_.dt;
#pragma omp parallel for schedule(static) if (npairs > kParallelMin)
    for (std::size_t k = 0; k < npairs; ++k) {
      const Pair& q = nl_.pairs[k];
      PairState st{p_.pos[q.a], p_.vel[q.a], p_.omega[q.a], p_.radius[q.a],
                   p_.pos[q.b], p_.vel[q.b], p_.omega[q.b], p_.radius[q.b]};
      if (q.image != 0) {  // seam pairs (listed last): b's image in a's frame
        const RotZ R = per_.rotation(q.image);
        st.xb = R(st.xb);
        st.vb = R(st.vb);
        st.wb = R(st.wb);
      }
      law_.evaluate(st, nl_.history[k], dt, results_[k]);
    }
    const std::size_t n = p_.size();
#pragma omp parallel for schedule(static) if (n > kParallelMin)
    for (std::size_t i = 0; i < n; ++i) {
      Vec3 f, t;
      if (p_.kind[i] != Kind::Free) {  // wall particles move as prescribed: no sum needed
        p_.force[i] = f;
        p_.torque[i] = t;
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
      f += walls_.force(p_.pos[i], p_.vel[i], p_.radius[i]);
      p_.force[i] = f;
      p_.torque[i] = t;
    }
  }

 private:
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
  double t_ = 0.0, t_ref_ = 0.0;
  std::uint64_t steps_ = 0;
};

}  // namespace ws::dem
