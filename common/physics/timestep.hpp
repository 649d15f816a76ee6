// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// docs/physics.md §5.5: the collision time (E25) and the stability limit of velocity Verlet (E26).
#include <algorithm>
#include <cmath>
#include <numbers>

namespace ws::physics {

/// E25 (docs/physics.md): t_col = pi / sqrt(k / m_r - (gamma_0 / (2 m_r))^2) [s] for stiffness
/// k [N/m], damping gamma_0 [kg/s] and reduced mass m_r [kg]. +inf for an overdamped pair.
inline double collision_time(double k, double gamma0, double m_r) {
  const double w2 = k / m_r - (gamma0 / (2.0 * m_r)) * (gamma0 / (2.0 * m_r));
  return w2 > 0 ? std::numbers::pi / std::sqrt(w2) : HUGE_VAL;
}

/// E26: stability limit of velocity Verlet for the stiffest, lightest pair [s]: two of the
/// lightest particles (mass m_min, m_r = m_min / 2); the fastest mode is
/// omega = sqrt(max(k, 3.5 k_t) / m_r) (the tangential mode couples translation and rotation,
/// 1 + m r^2 / I = 3.5 for solid spheres), and a damped oscillator is stable for
/// omega dt < 2 (sqrt(1 + zeta^2) - zeta), zeta the damping ratio.
inline double stability_limit(double k, double kt, double gamma0, double m_min) {
  const double m_r = 0.5 * m_min;
  const double w2 = std::max(k / m_r, 3.5 * kt / m_r);
  const double w = std::sqrt(w2);
  const double zeta = gamma0 / (2.0 * m_r * w);
  return 2.0 / w * (std::sqrt(1.0 + zeta * zeta) - zeta);
}

}  // namespace ws::physics
