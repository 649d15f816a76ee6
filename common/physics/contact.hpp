// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The contact formulas of docs/physics.md §4.2 and §5 as pure functions (SI units): E1, E3-E7,
// the linear model's equivalences E23/E24. The engine's law types (dem/contact/) call these in
// their per-pair force, so they stay inline and branch-free where the pair loop needs it; the
// calibration and continuum stages use the same functions for mean pairs.
#include <cmath>
#include <numbers>

namespace ws::physics {

/// E1 (docs/physics.md): effective radius of a pair, r = 2 r_i r_j / (r_i + r_j) [m]
/// (T: double, or the pair kernel's SIMD lanes).
template <class T>
constexpr T effective_radius(T ri, T rj) {
  return 2.0 * ri * rj / (ri + rj);
}

/// E3: maximum adhesive force f_max = pi d gamma cos(theta) [N] (d: diameter [m],
/// gamma [N/m], theta [rad]). With d = 2 r it is the contact force f_max (2 r / d_p) of E5.
inline double bridge_max_force(double d, double gamma, double theta) {
  return std::numbers::pi * d * gamma * std::cos(theta);
}

/// E4: rupture distance S_c = (1 + theta/2) V_b^(1/3) [m], theta in radians, V_b [m^3].
inline double rupture_distance(double vb, double theta) { return (1.0 + 0.5 * theta) * std::cbrt(vb); }

/// E5 denominator variable: Sbar = S sqrt(r / V_b).
inline double scaled_separation(double s, double r, double vb) { return s * std::sqrt(r / vb); }

/// E5: the Willett decay 1 / (1 + 1.05 Sbar + 2.5 Sbar^2) of the capillary force (T: double,
/// or the pair kernel's SIMD lanes).
template <class T>
inline T willett_decay(T sbar) {
  return 1.0 / (1.0 + 1.05 * sbar + 2.5 * sbar * sbar);
}

/// E5: capillary force at separation s >= 0 [m] while a bridge exists, for a pair of effective
/// radius r [m]; f0 = f_max (2 r / d_p) = 2 pi r gamma cos(theta) is the force at contact [N].
inline double capillary_force(double s, double r, double vb, double f0) {
  if (s <= 0.0) return f0;
  if (vb <= 0.0) return 0.0;
  return f0 * willett_decay(scaled_separation(s, r, vb));
}

/// E7 for E5: adhesive energy E = int_0^{S_c} f_a(S) dS in closed form [J].
/// With x = Sbar: int dx / (1 + 1.05 x + 2.5 x^2) = (2/q) atan((5 x + 1.05)/q), q = sqrt(10 - 1.05^2).
inline double capillary_energy(double r, double vb, double theta, double f0) {
  if (vb <= 0.0) return 0.0;
  const double s = std::sqrt(r / vb);
  const double xc = rupture_distance(vb, theta) * s;
  const double q = std::sqrt(10.0 - 1.05 * 1.05);
  return f0 / s * (2.0 / q) * (std::atan((5.0 * xc + 1.05) / q) - std::atan(1.05 / q));
}

/// E6: adhesive force of the linear irreversible model while it acts [N]: f_max^lin while
/// touching (delta >= 0), f_max^lin + k_c delta after separation (delta < 0, down to
/// -S_c^lin). The hysteresis (whether it acts) is the caller's.
inline double linear_adhesion(double delta, double fmax, double kc) { return delta >= 0.0 ? fmax : fmax + kc * delta; }

/// E6: interaction distance S_c^lin = f_max^lin / k_c [m]; 0 for k_c = inf.
inline double linear_range(double fmax, double kc) { return std::isinf(kc) ? 0.0 : fmax / kc; }

/// E7 for E6: adhesive energy of the linear model, E_lin = f_max^2 / (2 k_c) [J]; 0 for k_c = inf.
inline double linear_energy(double fmax, double kc) { return std::isinf(kc) ? 0.0 : fmax * fmax / (2.0 * kc); }

/// E23: k_c of the linear model with the bridge's interaction distance, f_max / S_c [N/m];
/// inf for S_c = 0 (adhesion only while touching).
inline double kc_equal_distance(double fmax, double s_c) { return s_c > 0.0 ? fmax / s_c : HUGE_VAL; }

/// E24: k_c of the linear model with the bridge's adhesive energy E (E7), f_max^2 / (2 E) [N/m];
/// inf for E = 0.
inline double kc_equal_energy(double fmax, double energy) { return energy > 0.0 ? fmax * fmax / (2.0 * energy) : HUGE_VAL; }

}  // namespace ws::physics
