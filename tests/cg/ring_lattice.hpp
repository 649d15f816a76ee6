// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Test fixture: a rotationally symmetric "ring lattice" of equal spheres in a wedge
// 0 <= phi <= Phi. Ring i (radius r_i = i * dr) carries n_i = i * per_ring particles at
// phi = (j + 1/2) Phi / n_i in every layer z_l = z0 + l dz. The number per unit
// volume is then uniform: n_i / (Phi r_i dr dz) = per_ring / (Phi dr^2 dz), so the exact
// density is m per_ring / (Phi dr^2 dz). Using per_ring and 3 * per_ring for Phi and 3 Phi
// gives the same particle set seen in a 30 and a 90 degree wedge.
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <vector>

#include "dem/cg/accumulator.hpp"

namespace ws::dem::cg::test {

struct RingLattice {
  double phi = std::numbers::pi / 6;  // wedge angle
  int per_ring = 1;
  int i0 = 5, i1 = 30;  // ring indices (inclusive)
  double dr = 4e-3, dz = 2e-3, z0 = 1e-3;
  int layers = 40;
  double radius = 1e-3, rho_s = 2000;
  bool wall_below = false;  // one layer of wall particles at z0 - dz

  std::vector<Vec3> pos, vel;
  std::vector<double> mass, radius_;
  std::vector<std::uint8_t> is_free;
  std::vector<std::uint16_t> bridges;
  std::vector<int> layer, ring, slot;  // per particle (layer -1 = wall)

  double particle_mass() const { return rho_s * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius; }
  double bulk_density() const { return particle_mass() * per_ring / (phi * dr * dr * dz); }
  int n_in_ring(int i) const { return i * per_ring; }
  Vec3 position(int i, int j, int l) const {
    const double r = i * dr, a = (j + 0.5) * phi / n_in_ring(i);
    return {r * std::cos(a), r * std::sin(a), z0 + l * dz};
  }
  /// Index of particle (ring i, slot j, layer l) in the arrays (walls are layer -1).
  int index(int i, int j, int l) const {
    const int first = wall_below ? -1 : 0;
    int before = 0;
    for (int ii = i0; ii < i; ++ii) before += n_in_ring(ii);
    int per_layer = 0;
    for (int ii = i0; ii <= i1; ++ii) per_layer += n_in_ring(ii);
    return (l - first) * per_layer + before + j;
  }

  void build(const std::function<Vec3(const Vec3&)>& velocity = {}) {
    pos.clear(); vel.clear(); mass.clear(); radius_.clear(); is_free.clear(); bridges.clear();
    layer.clear(); ring.clear(); slot.clear();
    for (int l = wall_below ? -1 : 0; l < layers; ++l)
      for (int i = i0; i <= i1; ++i)
        for (int j = 0; j < n_in_ring(i); ++j) {
          const Vec3 x = position(i, j, l);
          pos.push_back(x);
          vel.push_back(velocity && l >= 0 ? velocity(x) : Vec3{});
          mass.push_back(particle_mass());
          radius_.push_back(radius);
          is_free.push_back(l >= 0 ? 1 : 0);
          bridges.push_back(static_cast<std::uint16_t>(l >= 0 ? 2 : 0));
          layer.push_back(l);
          ring.push_back(i);
          slot.push_back(j);
        }
  }
  ParticleView view() const { return {pos, vel, mass, radius_, is_free, bridges}; }

  /// Each free particle touches the one below it (a wall particle for layer 0), which
  /// pushes it up with `force(l)` along z; the contact point is halfway.
  std::vector<ContactView> vertical_contacts(const std::function<double(int)>& force) const {
    std::vector<ContactView> cs;
    for (int l = wall_below ? 0 : 1; l < layers; ++l)
      for (int i = i0; i <= i1; ++i)
        for (int j = 0; j < n_in_ring(i); ++j) {
          ContactView c;
          c.i = static_cast<std::uint32_t>(index(i, j, l));
          c.j = static_cast<std::uint32_t>(index(i, j, l - 1));
          c.xi = pos[c.i];
          c.xj = pos[c.j];
          c.contact_point = 0.5 * (c.xi + c.xj);
          c.force = {0, 0, force(l)};
          c.touching = true;
          cs.push_back(c);
        }
    return cs;
  }

  /// Each free particle and its azimuthal neighbour at larger phi, across the periodic seam
  /// for the last slot (the partner is then the image of slot 0 rotated by +Phi): a
  /// repulsive force f_n along the branch plus f_t along z, not touching (a bridge).
  std::vector<ContactView> ring_contacts(double f_n, double f_t) const {
    std::vector<ContactView> cs;
    const RotZ seam = RotZ::angle(phi);
    for (int l = 0; l < layers; ++l)
      for (int i = i0; i <= i1; ++i)
        for (int j = 0; j < n_in_ring(i); ++j) {
          ContactView c;
          const bool wraps = j + 1 == n_in_ring(i);
          c.i = static_cast<std::uint32_t>(index(i, j, l));
          c.j = static_cast<std::uint32_t>(index(i, wraps ? 0 : j + 1, l));
          c.xi = pos[c.i];
          c.xj = wraps ? seam(pos[c.j]) : pos[c.j];
          c.contact_point = 0.5 * (c.xi + c.xj);
          const Vec3 b = c.xi - c.xj;
          c.force = (f_n / norm(b)) * b + Vec3{0, 0, f_t};
          c.touching = false;
          cs.push_back(c);
        }
    return cs;
  }
};

/// Numerical ∫ F Phi r dr dz over the grid nodes (midpoint/trapezoid rule; the kernels
/// vanish at the grid edge in the tests that use it).
inline double volume_integral(const Fields& f, const std::vector<double>& field, double phi) {
  const double h = f.r.size() > 1 ? f.r[1] - f.r[0] : 0;
  double sum = 0;
  for (std::size_t a = 0; a < f.nr; ++a)
    for (std::size_t b = 0; b < f.nz; ++b) sum += field[f.index(a, b)] * phi * f.r[a] * h * h;
  return sum;
}

}  // namespace ws::dem::cg::test
