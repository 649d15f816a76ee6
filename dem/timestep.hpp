#pragma once
// docs/physics.md §5.5: time step as a fraction of the collision time, and the stability limit.
#include <cmath>
#include <numbers>
#include <string>

namespace ws::dem {

/// §5.5: t_col = pi / sqrt(k / m_r - (gamma_0 / (2 m_r))^2) for reduced mass m_r.
/// Returns +inf for an overdamped pair.
inline double collision_time(double k, double gamma0, double m_r) {
  const double w2 = k / m_r - (gamma0 / (2.0 * m_r)) * (gamma0 / (2.0 * m_r));
  return w2 > 0 ? std::numbers::pi / std::sqrt(w2) : HUGE_VAL;
}

/// Stability limit of velocity Verlet for the stiffest, lightest pair: the highest
/// contact frequency is omega = sqrt(max(k / m_r, k_t (1/m_r) (1 + m r^2 / I)) ...) for two
/// of the lightest particles (m_r = m/2; the tangential mode couples translation and
/// rotation, a factor 1 + m r^2 / I = 3.5 for solid spheres), and a damped oscillator is
/// stable for omega dt < 2 (sqrt(1 + zeta^2) - zeta), zeta the damping ratio.
inline double stability_limit(double k, double kt, double gamma0, double m_min) {
  const double m_r = 0.5 * m_min;
  const double w2 = std::max(k / m_r, 3.5 * kt / m_r);
  const double w = std::sqrt(w2);
  const double zeta = gamma0 / (2.0 * m_r * w);
  return 2.0 / w * (std::sqrt(1.0 + zeta * zeta) - zeta);
}

}  // namespace ws::dem
