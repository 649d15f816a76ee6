// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Particle storage: structure of arrays (one contiguous array per quantity), so the
// pair loop and the integrator stream through memory. Indices change when particles
// are re-sorted by cell; `id` is the persistent identity.
#include <cstdint>
#include <string>
#include <vector>

#include "dem/vec3.hpp"

namespace ws::dem {

enum class Kind : std::uint8_t {
  Free = 0,      ///< integrated by Newton's equations
  Fixed = 1,     ///< never moves
  Rotating = 2,  ///< prescribed rigid rotation about z at the scene's angular velocity
};

/// Named groups for wall particles (torque per group).
enum Group : std::uint8_t { kBulk = 0, kOuter = 1, kInner = 2, kGroupCount = 3 };
inline const char* group_name(std::uint8_t g) {
  switch (g) {
    case kOuter: return "outer";
    case kInner: return "inner";
    default: return "bulk";
  }
}

struct Particles {
  std::vector<Vec3> pos, vel, omega, force, torque;
  std::vector<Vec3> ref_pos;  ///< Rotating: position at ref time (prescribed motion)
  std::vector<double> radius, mass, inv_mass, inertia, inv_inertia;
  std::vector<Kind> kind;
  std::vector<std::uint8_t> group;
  std::vector<std::uint32_t> id;

  std::size_t size() const { return pos.size(); }
  /// The largest radius [m] (0 with no particles).
  double max_radius() const {
    double r = 0;
    for (double x : radius) r = std::max(r, x);
    return r;
  }
  bool is_free(std::size_t i) const { return kind[i] == Kind::Free; }

  /// Append a solid sphere of density rho.
  std::size_t add(const Vec3& x, double r, double rho, Kind k = Kind::Free, std::uint8_t g = kBulk);
  void reserve(std::size_t n);
  /// Apply the permutation: new index k takes old index order[k].
  void permute(const std::vector<std::uint32_t>& order);
  /// Remove the particles for which drop[i] is true (keeps order of the rest).
  void remove_if(const std::vector<bool>& drop);
};

}  // namespace ws::dem
