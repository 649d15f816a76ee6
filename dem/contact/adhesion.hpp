#pragma once
// docs/physics.md §5.3-5.4: adhesion laws with hysteresis. Each law is a small value type:
//   range(r)                  interaction distance beyond contact for a pair of effective radius r [m]
//   force(delta, r, bridge&)  adhesive (attractive, >= 0) force magnitude [N] and bridge-state update
// The state "bridge exists" lives in the pair's history, not in the law (STYLE.md point 3).
// Net normal force of §5.3: (delta >= 0) f_n - f_a; (-S_c <= delta < 0, bridge) -f_a; else 0.
#include <cmath>
#include <limits>
#include <numbers>

#include "dem/contact/lanes.hpp"
#include "dem/vec3.hpp"

namespace ws::dem::law {

/// E3: maximum adhesive force f_max = pi d gamma cos(theta) [N] (d: diameter).
inline double bridge_max_force(double d, double gamma, double theta) {
  return std::numbers::pi * d * gamma * std::cos(theta);
}

/// E4: rupture distance S_c = (1 + theta/2) V_b^(1/3) [m], theta in radians.
inline double rupture_distance(double vb, double theta) { return (1.0 + 0.5 * theta) * std::cbrt(vb); }

/// E5 denominator variable: Sbar = S sqrt(r / V_b).
inline double scaled_separation(double s, double r, double vb) { return s * std::sqrt(r / vb); }

/// E5: the Willett decay 1 / (1 + 1.05 Sbar + 2.5 Sbar^2) of the capillary force (T: double,
/// or SIMD lanes).
template <class T>
inline T willett_decay(T sbar) {
  return 1.0 / (1.0 + 1.05 * sbar + 2.5 * sbar * sbar);
}

/// E5: Willett capillary force at separation s >= 0 for a pair of effective radius r.
/// f0 = f_max (2 r / d_p) = 2 pi r gamma cos(theta) is the force at contact.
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

/// E6/E7: adhesive energy of the linear model, E_lin = f_max^2 / (2 k_c) [J].
inline double linear_energy(double fmax, double kc) { return std::isinf(kc) ? 0.0 : fmax * fmax / (2.0 * kc); }

/// Shared hysteresis (§5.3): bridge forms on touch, ruptures beyond range.
/// Returns true if the pair carries adhesion now.
inline bool update_bridge(double delta, double range, bool& bridge) {
  if (delta >= 0.0) {
    bridge = true;  // forms when the particles first touch
  } else if (-delta > range) {
    bridge = false;  // ruptured: no force until contact again
  }
  return bridge;
}
/// update_bridge on SIMD lanes.
WS_HOT_INLINE LaneMask update_bridge(const Lane& delta, double range, LaneMask& bridge) {
  bridge = (bridge || delta >= 0.0) && !(delta < 0.0 && -delta > range);
  return bridge;
}

/// Dry scene: no adhesion code at all.
struct NoAdhesion {
  static constexpr bool kActive = false;
  double range(double) const { return 0.0; }
  double force(double, double, bool&) const { return 0.0; }
  Lane force(const Lane&, const Lane&, LaneMask&) const { return Lane(0.0); }
};

/// §5.3: Willett liquid bridge with hysteresis and rupture. The parameters are fixed
/// at construction; the constants the pair loop needs (cos theta, S_c, 1/V_b) are computed
/// once there, not per pair.
class LiquidBridge {
 public:
  static constexpr bool kActive = true;
  LiquidBridge() : LiquidBridge(0.02, 20.0 * std::numbers::pi / 180.0, 14e-12) {}
  /// gamma: surface tension [N/m]; theta: contact angle [rad]; vb: bridge volume [m^3].
  LiquidBridge(double gamma, double theta, double vb)
      : gamma_(gamma), theta_(theta), vb_(vb), two_pi_gamma_cos_(2.0 * std::numbers::pi * gamma * std::cos(theta)),
        sc_(rupture_distance(vb, theta)), inv_vb_(vb > 0.0 ? 1.0 / vb : 0.0) {}
  double gamma() const { return gamma_; }
  double theta() const { return theta_; }
  double vb() const { return vb_; }

  /// E4 (pair independent).
  double range(double) const { return sc_; }
  /// f_max (2 r / d_p) of E5 = 2 pi r gamma cos(theta) (E3 with d = 2 r).
  template <class T>
  T contact_force(T r) const {
    return two_pi_gamma_cos_ * r;
  }
  WS_HOT_INLINE double force(double delta, double r, bool& bridge) const {
    if (!update_bridge(delta, sc_, bridge)) return 0.0;
    const double f0 = contact_force(r);
    if (delta >= 0.0) return f0;  // E5 at S = 0: constant while touching
    if (vb_ <= 0.0) return 0.0;
    return f0 * willett_decay(-delta * std::sqrt(r * inv_vb_));  // E5: Sbar = S sqrt(r / V_b)
  }
  /// force() on SIMD lanes.
  WS_HOT_INLINE Lane force(const Lane& delta, const Lane& r, LaneMask& bridge) const {
    const LaneMask on = update_bridge(delta, sc_, bridge);
    const Lane f0 = contact_force(r);
    const Lane apart = vb_ <= 0.0 ? Lane(0.0) : f0 * willett_decay(-delta * sqrt(r * inv_vb_));
    return select(on, select(delta >= 0.0, f0, apart), Lane(0.0));
  }

 private:
  double gamma_, theta_, vb_;
  double two_pi_gamma_cos_, sc_, inv_vb_;
};

/// §5.4: linear irreversible adhesive model. fmax and kc are the values for a pair of
/// mean particles (d_p). A pair of effective radius r gets both scaled by (2 r / d_p), as the
/// liquid bridge's contact force is: its interaction distance S_c^lin = f_max / k_c is then
/// the same for every pair, as the bridge's S_c (E4) is, so "equal interaction distance"
/// holds pair by pair.
struct LinearAdhesion {
  static constexpr bool kActive = true;
  double fmax = 1.3e-4;  ///< f_max^lin for a pair of mean particles [N]
  double kc = 1.0;       ///< adhesive stiffness for a pair of mean particles [N/m]; inf: only while touching
  double d_p = 2.2e-3;   ///< mean diameter, for the (2 r / d_p) size scaling [m]

  double contact_force(double r) const { return fmax * 2.0 * r / d_p; }
  /// E6: S_c^lin = f_max^lin / k_c (pair independent).
  double range(double) const { return std::isinf(kc) ? 0.0 : fmax / kc; }
  WS_HOT_INLINE double force(double delta, double r, bool& bridge) const {
    if (!update_bridge(delta, range(r), bridge)) return 0.0;
    const double scale = 2.0 * r / d_p;
    if (delta >= 0.0) return scale * fmax;
    return scale * (fmax + kc * delta);  // E6: f_a = f_max^lin + k_c delta, delta < 0
  }
  /// force() on SIMD lanes.
  WS_HOT_INLINE Lane force(const Lane& delta, const Lane& r, LaneMask& bridge) const {
    const LaneMask on = update_bridge(delta, range(0.0), bridge);
    const Lane scale = 2.0 * r / d_p;
    return select(on, select(delta >= 0.0, scale * fmax, scale * (fmax + kc * delta)), Lane(0.0));
  }
};

}  // namespace ws::dem::law
