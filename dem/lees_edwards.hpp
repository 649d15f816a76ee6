// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Lees–Edwards boundary of the shear box (docs/physics.md E54): the box
// [-Lx/2, Lx/2) x [-Ly/2, Ly/2) x [-Lz/2, Lz/2) is periodic in x and y; its images above and
// below (z +- Lz) slide by +-delta in x, delta' = gammadot_s Lz, and move at +-gammadot_s Lz
// in x. A particle leaving through the top re-enters through the bottom, shifted by -delta
// in x, with the velocity jump -gammadot_s Lz. The imposed profile is u_x = gammadot_s z.
//
// The engine's boundary interface (Periodicity has the same members): image_point,
// map_image, to_b, advance, stale. An image is a translation T(ix, iy, iz) =
// (ix Lx + iz delta, iy Ly, iz Lz), ix, iy, iz in {-1, 0, 1}, coded as the balanced-ternary
// integer ix + 3 iy + 9 iz in [-13, 13]: the code of -T is minus the code, as the pair
// list's canonical orientation needs. delta is wrapped into [-Lx/2, Lx/2) only at a
// neighbour build (between builds the pairs' codes keep their meaning).
#include <array>
#include <cmath>
#include <cstdint>

#include "dem/particles.hpp"
#include "dem/vec3.hpp"

namespace ws::dem {

class LeesEdwards {
 public:
  /// The boundary's whole state (checkpoints store it; restoring it continues bitwise).
  struct State {
    double lx = 0, ly = 0, lz = 0;  ///< box sides [m]
    double rate = 0;                ///< imposed shear rate gammadot_s = du_x/dz [1/s]
    double offset = 0;              ///< delta: x shift of the image above [m]
    double offset_build = 0, lz_build = 0;  ///< delta and Lz at the last neighbour build
  };

  LeesEdwards() = default;
  LeesEdwards(double lx, double ly, double lz, double rate) : s_{lx, ly, lz, rate, 0.0, 0.0, lz} {}
  explicit LeesEdwards(const State& s) : s_(s) {}
  const State& state() const { return s_; }
  double lx() const { return s_.lx; }
  double ly() const { return s_.ly; }
  double lz() const { return s_.lz; }
  double rate() const { return s_.rate; }
  double offset() const { return s_.offset; }
  double volume() const { return s_.lx * s_.ly * s_.lz; }

  static constexpr int kMaxCode = 13;
  static constexpr int code(int ix, int iy, int iz) { return ix + 3 * iy + 9 * iz; }
  /// The digits of an image code in [-13, 13].
  static constexpr void digits(int c, int& ix, int& iy, int& iz) {
    const int d = c + kMaxCode;  // (ix + 1) + 3 (iy + 1) + 9 (iz + 1) in [0, 26]
    ix = d % 3 - 1;
    iy = (d / 3) % 3 - 1;
    iz = d / 9 - 1;
  }
  /// The translation of image c.
  Vec3 shift(int c) const {
    int ix = 0, iy = 0, iz = 0;
    digits(c, ix, iy, iz);
    return {ix * s_.lx + iz * s_.offset, iy * s_.ly, iz * s_.lz};
  }
  /// The velocity of image c relative to the box: the profile's jump across iz boxes (E54).
  Vec3 velocity_jump(int c) const {
    int ix = 0, iy = 0, iz = 0;
    digits(c, ix, iy, iz);
    return {iz * s_.rate * s_.lz, 0.0, 0.0};
  }
  /// shift(c) and velocity_jump(c) of every code c at index c + kMaxCode (the same numbers:
  /// look-up tables for the lane kernels and the neighbour search).
  using Table = std::array<Vec3, 2 * kMaxCode + 1>;
  Table shifts() const {
    Table t;
    for (int c = -kMaxCode; c <= kMaxCode; ++c) t[static_cast<std::size_t>(c + kMaxCode)] = shift(c);
    return t;
  }
  Table velocity_jumps() const {
    Table t;
    for (int c = -kMaxCode; c <= kMaxCode; ++c) t[static_cast<std::size_t>(c + kMaxCode)] = velocity_jump(c);
    return t;
  }
  /// The imposed streaming velocity at x (E54).
  Vec3 profile(const Vec3& x) const { return {s_.rate * x.z, 0.0, 0.0}; }

  // --- the engine's boundary interface
  Vec3 image_point(int c, const Vec3& x) const { return x + shift(c); }
  /// b's state as image c: translated, with the velocity jump; the spin is unchanged.
  void map_image(int c, Vec3& x, Vec3& v, Vec3& /*w*/) const {
    x += shift(c);
    v += velocity_jump(c);
  }
  /// A force or torque of a's frame as it acts on b: translations turn nothing.
  static Vec3 to_b(int /*c*/, const Vec3& f) { return f; }
  /// One time step: the images slide by gammadot_s Lz dt.
  void advance(double dt) { s_.offset += s_.rate * s_.lz * dt; }
  /// Image drift a neighbour list tolerates beyond the particles' own skin/2 each: the
  /// list's reach carries it as extra range (NeighbourList::build for this boundary).
  static double drift_allowance(double skin) { return 0.5 * skin; }
  /// The images moved since the last build by more than drift_allowance (a rebuild is due).
  bool stale(double skin) const {
    return std::abs(s_.offset - s_.offset_build) + std::abs(s_.lz - s_.lz_build) > drift_allowance(skin);
  }

  // --- the barostat and the neighbour build
  /// New box height (barostat, E56); the caller moves the particles.
  void set_height(double lz) { s_.lz = lz; }
  /// At a neighbour build: delta wrapped into [-Lx/2, Lx/2), the build's reference kept.
  void mark_built() {
    s_.offset -= s_.lx * std::floor(s_.offset / s_.lx + 0.5);
    s_.offset_build = s_.offset;
    s_.lz_build = s_.lz;
  }
  /// Bring a particle back into the box (through the top: shifted by -delta, velocity
  /// jump -gammadot_s Lz; E54). Returns true where it moved.
  bool wrap(Vec3& x, Vec3& v) const {
    bool moved = false;
    const double kz = std::floor(x.z / s_.lz + 0.5);  // boxes above (> 0) or below the primary one
    if (kz != 0.0) {
      x.z -= kz * s_.lz;
      x.x -= kz * s_.offset;
      v.x -= kz * s_.rate * s_.lz;
      moved = true;
    }
    const double kx = std::floor(x.x / s_.lx + 0.5), ky = std::floor(x.y / s_.ly + 0.5);
    if (kx != 0.0 || ky != 0.0) {
      x.x -= kx * s_.lx;
      x.y -= ky * s_.ly;
      moved = true;
    }
    return moved;
  }

 private:
  State s_;
};

}  // namespace ws::dem
