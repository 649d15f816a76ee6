// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// On-the-fly coarse-graining (docs/physics.md §6): the engine hands one snapshot at a time to
// Accumulator::add() as plain spans, and takes the time-averaged fields from finish().
// Nothing here depends on engine classes. docs/coarse-graining.md has the definitions.
//
// Usage:
//   cg::Accumulator acc(grid, {cg::Options::Kernel::Gaussian, w, Phi, t_start, t_end});
//   every cg.interval:  acc.add(particle_view, contact_views, t);   // ignored outside the window
//   at a checkpoint:     acc.save(group);   ... on restart: acc = cg::Accumulator::load(group);
//   at the end:          cg::write_fields(fields_group, acc.finish());
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "common/h5.hpp"
#include "dem/cg/fields.hpp"
#include "dem/vec3.hpp"

namespace ws::dem::cg {

/// One snapshot of the particles; index k in [0, n). All spans of length n, except
/// `bridges`, which may be empty (then the bridge field is 0).
struct ParticleView {
  std::span<const Vec3> pos, vel;          ///< m, m/s (Cartesian; z up; cell axis = z axis)
  std::span<const double> mass, radius;    ///< kg, m
  std::span<const std::uint8_t> is_free;   ///< 1 = free bulk particle, 0 = wall particle
  std::span<const std::uint16_t> bridges;  ///< optional: liquid bridges per particle
  std::size_t size() const { return pos.size(); }
};

/// One interacting pair (touching or bridged), each pair listed once.
struct ContactView {
  std::uint32_t i = 0, j = 0;  ///< particle indices; i is free, j may be a wall particle
  Vec3 xi, xj;                 ///< centres; xj is the image used for the force (may lie outside the wedge)
  Vec3 contact_point;          ///< m
  Vec3 force;                  ///< total force on i from j [N]
  bool touching = false;       ///< overlap >= 0 (counts for the coordination number)
};

struct Options {
  enum class Kernel { Gaussian, Lucy };
  Kernel kernel = Kernel::Gaussian;
  double width = 0;        ///< kernel width w [m] (Gaussian sigma; Lucy cut-off 3w)
  double wedge_angle = 0;  ///< Phi [rad], (0, 2 pi]
  double t_start = -std::numeric_limits<double>::infinity();  ///< averaging window [s]
  double t_end = std::numeric_limits<double>::infinity();
  void validate() const;  ///< throws InputError
};
const char* kernel_name(Options::Kernel k);
Options::Kernel kernel_from_name(const std::string& name);  ///< "gaussian" | "lucy", throws InputError

class Accumulator {
 public:
  Accumulator(Grid grid, Options options);

  /// Add one snapshot at `time` if it lies in [t_start, t_end]; returns whether it was used.
  /// Cost O(n + contacts) times the nodes inside one kernel's cut-off; no allocation
  /// except when n grows beyond any earlier snapshot.
  /// Throws InputError on inconsistent views (span lengths, indices, i not free).
  bool add(const ParticleView& particles, std::span<const ContactView> contacts, double time);

  /// The time-averaged fields. Throws InputError if no snapshot was added.
  Fields finish() const;

  /// Checkpoint/restart: save() then load() continues bitwise identically.
  void save(h5::Group& group) const;
  static Accumulator load(const h5::Group& group);

  long long n_snapshots() const { return n_snapshots_; }
  const Grid& grid() const { return grid_; }
  const Options& options() const { return options_; }
  /// Raw sums (node-major, kChannels per node); for tests and checkpoints.
  std::span<const double> sums() const { return sums_; }

  /// Channels summed per node over particles, contacts and snapshots (see accumulator.cpp).
  static constexpr std::size_t kChannels = 31;

 private:
  template <class K>
  void add_particles(const K& kernel, const ParticleView& p);
  template <class K>
  void add_contacts(const K& kernel, const ParticleView& p, std::span<const ContactView> contacts);
  template <class K, class F>
  void for_each_node(const K& kernel, double rp, double zp, F&& f);

  Grid grid_;
  Options options_;
  std::size_t nr_ = 0, nz_ = 0;
  std::vector<double> sums_;  // nr * nz * kChannels
  long long n_snapshots_ = 0;
  double t_first_ = 0, t_last_ = 0;  // times of the first and last snapshot added
  // Scratch, reused between calls (not part of the state).
  std::vector<std::uint32_t> touching_;
  std::vector<double> factor_z_;  // separable kernel factors along z for one point
};

}  // namespace ws::dem::cg
