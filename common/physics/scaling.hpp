// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Reference scales for the dimensionless (*) quantities of docs/physics.md §2.
#include <cmath>
#include <numbers>

namespace ws {

inline constexpr double kGravity = 9.81;  // m/s^2, §2

struct Scales {
  double d_p = 2.2e-3;   ///< mean particle diameter [m]
  double rho = 2000.0;   ///< particle density [kg/m^3]
  double g = kGravity;   ///< gravitational acceleration [m/s^2]

  /// §2: force unit f_g = rho g (pi/6) d_p^3 [N]
  double force() const { return rho * g * std::numbers::pi / 6.0 * d_p * d_p * d_p; }
  /// §2: stress unit f_g / d_p^2 [Pa]
  double stress() const { return force() / (d_p * d_p); }
  /// §2: surface-tension unit f_g / d_p [N/m]
  double surface_tension() const { return force() / d_p; }
  /// §2: volume unit d_p^3 [m^3]
  double volume() const { return d_p * d_p * d_p; }
  /// §2: torque and energy unit f_g d_p [N m] = [J]
  double torque() const { return force() * d_p; }
  double energy() const { return torque(); }
  double length() const { return d_p; }
};

inline constexpr double kNanolitre = 1e-12;             // m^3
inline constexpr double kDegree = std::numbers::pi / 180.0;  // rad

}  // namespace ws
