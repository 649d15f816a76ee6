#pragma once
// Angular periodic boundary of the wedge 0 <= phi < Phi (SPEC §4.1). A particle leaving
// through one face re-enters through the other with position, velocity and angular
// velocity rotated by Phi; contacts across the seam use rotated images. Phi = 2 pi: no seam.
#include <cmath>
#include <numbers>

#include "dem/vec3.hpp"

namespace ws::dem {

class Periodicity {
 public:
  Periodicity() = default;
  explicit Periodicity(double phi) : phi_(phi), periodic_(phi < 2.0 * std::numbers::pi - 1e-12) {
    plus_ = RotZ::angle(phi);
    minus_ = plus_.inverse();
  }
  bool periodic() const { return periodic_; }
  double angle() const { return phi_; }
  /// Rotation by s * Phi, s in {-1, 0, 1}.
  RotZ rotation(int s) const { return s == 0 ? RotZ{} : (s > 0 ? plus_ : minus_); }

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
  RotZ plus_, minus_;
};

}  // namespace ws::dem
