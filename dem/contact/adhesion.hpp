// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// docs/physics.md §5.3-5.4: adhesion laws with hysteresis. Each law is a small value type:
//   range(r)                  interaction distance beyond contact for a pair of effective radius r [m]
//   force(delta, r, bridge&)  adhesive (attractive, >= 0) force magnitude [N] and bridge-state update
// The state "bridge exists" lives in the pair's history, not in the law.
// Net normal force of §5.3: (delta >= 0) f_n - f_a; (-S_c <= delta < 0, bridge) -f_a; else 0.
#include <cmath>
#include <numbers>

#include "common/physics/contact.hpp"
#include "dem/contact/lanes.hpp"
#include "dem/vec3.hpp"

namespace ws::dem::law {

// The pure formulas live in the physics core (common/physics/contact.hpp), shared with the
// calibration and continuum stages; the laws below call them.
using physics::bridge_max_force;   // E3
using physics::capillary_energy;   // E7 for E5
using physics::capillary_force;    // E5
using physics::linear_energy;      // E7 for E6
using physics::rupture_distance;   // E4
using physics::scaled_separation;  // E5
using physics::willett_decay;      // E5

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

/// §5.4: linear irreversible adhesive model (E6). By default (the reference study's law)
/// f_max^lin and k_c are the same for every pair, whatever its size. With `size_scaled`
/// (scene key linear.size_scaled) a pair of effective radius r gets both scaled by
/// (2 r / d_p), as the liquid bridge's contact force is (E5); S_c^lin = f_max / k_c is the
/// same for every pair in both variants.
struct LinearAdhesion {
  static constexpr bool kActive = true;
  double fmax = 1.3e-4;      ///< f_max^lin (of a pair of mean particles when size scaled) [N]
  double kc = 1.0;           ///< adhesive stiffness (of a mean pair when size scaled) [N/m]; inf: only while touching
  double d_p = 2.2e-3;       ///< mean diameter, for the (2 r / d_p) size scaling [m]
  bool size_scaled = false;  ///< the per-pair (2 r / d_p) variant

  /// The factor on f_max and k_c for a pair of effective radius r: 1, or 2 r / d_p.
  double scale(double r) const { return size_scaled ? 2.0 * r / d_p : 1.0; }
  double contact_force(double r) const { return fmax * scale(r); }
  /// E6: S_c^lin = f_max^lin / k_c (pair independent).
  double range(double) const { return physics::linear_range(fmax, kc); }
  WS_HOT_INLINE double force(double delta, double r, bool& bridge) const {
    if (!update_bridge(delta, range(r), bridge)) return 0.0;
    return scale(r) * physics::linear_adhesion(delta, fmax, kc);  // E6 (E22 when size scaled)
  }
  /// force() on SIMD lanes.
  WS_HOT_INLINE Lane force(const Lane& delta, const Lane& r, LaneMask& bridge) const {
    const LaneMask on = update_bridge(delta, range(0.0), bridge);
    const Lane scale = size_scaled ? Lane(2.0) * r / d_p : Lane(1.0);  // as scale(r), bitwise
    return select(on, select(delta >= 0.0, scale * fmax, scale * (fmax + kc * delta)), Lane(0.0));
  }
};

}  // namespace ws::dem::law
