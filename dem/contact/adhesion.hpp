#pragma once
// SPEC §5.3-5.4: adhesion laws with hysteresis. Each law is a small value type:
//   range(r)                  interaction distance beyond contact for a pair of effective radius r [m]
//   force(delta, r, bridge&)  adhesive (attractive, >= 0) force magnitude [N] and bridge-state update
// The state "bridge exists" lives in the pair's history, not in the law (STYLE.md point 3).
// Net normal force of SPEC §5.3: (delta >= 0) f_n - f_a; (-S_c <= delta < 0, bridge) -f_a; else 0.
#include <cmath>
#include <limits>
#include <numbers>

namespace ws::dem::law {

/// SPEC E3: maximum adhesive force f_max = pi d gamma cos(theta) [N] (d: diameter).
inline double bridge_max_force(double d, double gamma, double theta) {
  return std::numbers::pi * d * gamma * std::cos(theta);
}

/// SPEC E4: rupture distance S_c = (1 + theta/2) V_b^(1/3) [m], theta in radians.
inline double rupture_distance(double vb, double theta) { return (1.0 + 0.5 * theta) * std::cbrt(vb); }

/// SPEC E5 denominator variable: Sbar = S sqrt(r / V_b).
inline double scaled_separation(double s, double r, double vb) { return s * std::sqrt(r / vb); }

/// SPEC E5: Willett capillary force at separation s >= 0 for a pair of effective radius r.
/// f0 = f_max (2 r / d_p) = 2 pi r gamma cos(theta) is the force at contact.
inline double capillary_force(double s, double r, double vb, double f0) {
  if (s <= 0.0) return f0;
  if (vb <= 0.0) return 0.0;
  const double sb = scaled_separation(s, r, vb);
  return f0 / (1.0 + 1.05 * sb + 2.5 * sb * sb);
}

/// SPEC E7 for E5: adhesive energy E = int_0^{S_c} f_a(S) dS in closed form [J].
/// With x = Sbar: int dx / (1 + 1.05 x + 2.5 x^2) = (2/q) atan((5 x + 1.05)/q), q = sqrt(10 - 1.05^2).
inline double capillary_energy(double r, double vb, double theta, double f0) {
  if (vb <= 0.0) return 0.0;
  const double s = std::sqrt(r / vb);
  const double xc = rupture_distance(vb, theta) * s;
  const double q = std::sqrt(10.0 - 1.05 * 1.05);
  return f0 / s * (2.0 / q) * (std::atan((5.0 * xc + 1.05) / q) - std::atan(1.05 / q));
}

/// SPEC E6/E7: adhesive energy of the linear model, E_lin = f_max^2 / (2 k_c) [J].
inline double linear_energy(double fmax, double kc) { return std::isinf(kc) ? 0.0 : fmax * fmax / (2.0 * kc); }

/// Shared hysteresis (SPEC §5.3): bridge forms on touch, ruptures beyond range.
/// Returns true if the pair carries adhesion now.
inline bool update_bridge(double delta, double range, bool& bridge) {
  if (delta >= 0.0) {
    bridge = true;  // forms when the particles first touch
  } else if (-delta > range) {
    bridge = false;  // ruptured: no force until contact again
  }
  return bridge;
}

/// Dry scene: no adhesion code at all.
struct NoAdhesion {
  static constexpr bool kActive = false;
  double range(double) const { return 0.0; }
  double force(double, double, bool&) const { return 0.0; }
};

/// SPEC §5.3: Willett liquid bridge with hysteresis and rupture.
struct LiquidBridge {
  static constexpr bool kActive = true;
  double gamma = 0.02;  ///< surface tension [N/m]
  double theta = 20.0 * std::numbers::pi / 180.0;  ///< contact angle [rad]
  double vb = 14e-12;   ///< bridge volume [m^3]

  /// SPEC E4 (pair independent).
  double range(double) const { return rupture_distance(vb, theta); }
  /// f_max (2 r / d_p) of E5 = 2 pi r gamma cos(theta).
  double contact_force(double r) const { return bridge_max_force(2.0 * r, gamma, theta); }
  double force(double delta, double r, bool& bridge) const {
    if (!update_bridge(delta, range(r), bridge)) return 0.0;
    return capillary_force(-delta, r, vb, contact_force(r));  // SPEC E5 (constant while touching)
  }
};

/// SPEC §5.4: linear irreversible adhesive model. fmax is the force at contact of a
/// pair of mean diameter d_p; a pair of effective radius r gets fmax (2 r / d_p), as the
/// liquid bridge does, so the two are equivalent pair by pair.
struct LinearAdhesion {
  static constexpr bool kActive = true;
  double fmax = 1.3e-4;  ///< f_max^lin for a pair of mean particles [N]
  double kc = 1.0;       ///< adhesive stiffness [N/m]; inf: adhesion only while touching
  double d_p = 2.2e-3;   ///< mean diameter, for the (2 r / d_p) size scaling [m]

  double contact_force(double r) const { return fmax * 2.0 * r / d_p; }
  /// SPEC E6: S_c^lin = f_max^lin / k_c.
  double range(double r) const { return std::isinf(kc) ? 0.0 : contact_force(r) / kc; }
  double force(double delta, double r, bool& bridge) const {
    if (!update_bridge(delta, range(r), bridge)) return 0.0;
    const double f0 = contact_force(r);
    if (delta >= 0.0) return f0;
    return f0 + kc * delta;  // SPEC E6: f_a = f_max^lin + k_c delta, delta < 0
  }
};

}  // namespace ws::dem::law
