// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Angular periodic boundary of the wedge 0 <= phi < Phi (docs/physics.md §4.1). A particle leaving
// through one face re-enters through the other with position, velocity and angular
// velocity rotated by Phi; contacts across the seam use rotated images. Phi = 2 pi: no seam.
// A wedge narrower than the interaction reach near the axis sees several images, rotated
// by s Phi with 1 <= |s| <= m (images_needed); the scheme is valid while m Phi < pi.
#include <array>
#include <cmath>
#include <numbers>

#include "dem/vec3.hpp"

namespace ws::dem {

class Periodicity {
 public:
  /// Largest image index |s| a pair can carry (Pair::image is 8 bits).
  static constexpr int kMaxImage = 127;

  Periodicity() : Periodicity(2.0 * std::numbers::pi) {}
  explicit Periodicity(double phi) : phi_(phi), periodic_(phi < 2.0 * std::numbers::pi - 1e-12) {
    rot_[kMaxImage] = RotZ{};
    for (int s = 1; s <= kMaxImage; ++s) {
      rot_[kMaxImage + s] = RotZ::angle(s * phi);
      rot_[kMaxImage - s] = rot_[kMaxImage + s].inverse();
    }
    // §4.1: images +-1..+-m are distinct copies only while m Phi < pi (no image seen
    // from both sides of the wedge).
    if (periodic_)
      while (max_images_ < kMaxImage && (max_images_ + 1) * phi < std::numbers::pi * (1.0 - 1e-12)) ++max_images_;
  }
  bool periodic() const { return periodic_; }
  double angle() const { return phi_; }
  /// Rotation by s * Phi, s in [-kMaxImage, kMaxImage] (a table look-up).
  RotZ rotation(int s) const { return rot_[static_cast<std::size_t>(s + kMaxImage)]; }
  /// The table itself, centred: rotations()[s] is rotation(s) (the lane kernels' look-up).
  const RotZ* rotations() const { return rot_.data() + kMaxImage; }

  // The engine's boundary interface (LeesEdwards, dem/lees_edwards.hpp, has the same): image
  // s of a point, b's state as image s in a's frame, a vector of a's frame as it acts on b,
  // the boundary's motion per step (none) and whether it needs a rebuild (never).
  Vec3 image_point(int s, const Vec3& x) const { return rotation(s)(x); }
  void map_image(int s, Vec3& x, Vec3& v, Vec3& w) const {
    const RotZ R = rotation(s);
    x = R(x);
    v = R(v);
    w = R(w);
  }
  Vec3 to_b(int s, const Vec3& v) const { return rotation(-s)(v); }
  void advance(double /*dt*/) {}
  bool stale(double /*skin*/) const { return false; }

  /// The validity limit: the largest m with m Phi < pi (and m <= kMaxImage); 0 without a seam.
  int max_images() const { return max_images_; }
  /// Images s = 1..m needed for particles at least r_min from the axis and a centre-to-
  /// centre cut: image s >= 1 is needed while the gap between the faces Phi and s Phi at
  /// r_min, 2 r_min sin((s-1) Phi / 2), is below the cut (§4.1). Image 1 is always
  /// needed. A result above max_images() means the scheme does not apply; 0 without a seam.
  int images_needed(double r_min, double cut) const {
    if (!periodic_) return 0;
    int m = 1;
    while (m <= max_images_ && 2.0 * r_min * std::sin(0.5 * m * phi_) < cut) ++m;  // is image m + 1 needed?
    return m;
  }

  /// Smallest distance from the axis at which a sphere of radius r clears its own nearest
  /// copies, the images +-1 at 2 rho sin(Phi/2) (§4.1); 0 without a seam.
  double clear_of_own_images(double r) const { return periodic_ ? r / std::sin(0.5 * phi_) : 0.0; }

  /// How many wedges to rotate a point by to bring it into [0, Phi): -1, 0 or +1
  /// (returns the rotation sign to apply: +1 means rotate by +Phi).
  int wrap_sign(const Vec3& x) const {
    if (!periodic_) return 0;
    double phi = std::atan2(x.y, x.x);
    if (phi < 0) phi += 2.0 * std::numbers::pi;
    if (phi < phi_) return 0;
    // Outside the wedge: closer to the face at Phi (went out forward) or to 0 (went back)?
    return (phi - phi_ < 2.0 * std::numbers::pi - phi) ? -1 : +1;
  }

  /// Distance from x to the face phi = 0 (the half plane y = 0, x >= 0).
  static double distance_to_face0(const Vec3& x) {
    if (x.x >= 0.0) return std::abs(x.y);
    return std::sqrt(x.x * x.x + x.y * x.y);
  }

 private:
  double phi_ = 2.0 * std::numbers::pi;
  bool periodic_ = false;
  int max_images_ = 0;
  std::array<RotZ, 2 * kMaxImage + 1> rot_{};  ///< rot_[kMaxImage + s]: rotation by s Phi
};

}  // namespace ws::dem
