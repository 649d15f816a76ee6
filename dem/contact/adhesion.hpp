// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// docs/physics.md §5.3-5.4: adhesion laws with hysteresis. Each law is a small value type
// (the concept AdhesionModel below lists what it provides; ARCHITECTURE.md, "How to add a contact law"):
//   kActive                   false for no adhesion at all (the pair loop leaves it out)
//   range(r)                  interaction distance beyond contact for a pair of effective radius r [m]
//   force(delta, r, bridge&)  adhesive (attractive, >= 0) force magnitude [N] and bridge-state update
//   contact_force(r)          (active laws) the force at contact [N]: f_max of the run file and the
//                             two-particle scene, the sanity guard's energy bound
// The state "bridge exists" lives in the pair's history, not in the law.
// Net normal force of §5.3: (delta >= 0) f_n - f_a; (-S_c <= delta < 0, bridge) -f_a; else 0.
#include <cmath>
#include <concepts>
#include <numbers>

#include "common/physics/contact.hpp"
#include "common/physics/liquid.hpp"
#include "dem/contact/lanes.hpp"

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

/// What Contact<Adhesion> (dem/contact/pair.hpp) and the code over it need of an adhesion law:
/// a copyable value type with kActive, range and force on one pair (double, bool) and on
/// lanes (Lanes<N>, LaneMask<N>; checked on 2), and, where it is active, contact_force.
template <class A>
concept AdhesionModel =
    std::copy_constructible<A> &&
    requires(const A& a, double x, bool& bridge, Lanes<2> xl, LaneMask<2>& bridge_l) {
      { A::kActive } -> std::convertible_to<bool>;
      { a.range(x) } -> std::same_as<double>;
      { a.force(x, x, bridge) } -> std::same_as<double>;
      { a.range(xl) } -> std::same_as<Lanes<2>>;
      { a.force(xl, xl, bridge_l) } -> std::same_as<Lanes<2>>;
    } &&
    (!A::kActive || requires(const A& a, double r) {
      { a.contact_force(r) } -> std::same_as<double>;
    });

/// Shared hysteresis (§5.3): bridge forms on touch, ruptures beyond range. Returns true
/// (per lane: a mask) where the pair carries adhesion now. T: double, or Lanes<N>.
template <class T, class M = mask_t<T>>
WS_HOT_INLINE M update_bridge(const T& delta, const T& range, M& bridge) {
  // forms when the particles first touch; ruptured beyond range: no force until contact again
  bridge = (bridge || delta >= 0.0) && !(delta < 0.0 && -delta > range);
  return bridge;
}

/// Dry scene: no adhesion code at all.
struct NoAdhesion {
  static constexpr bool kActive = false;
  template <class T>
  T range(const T&) const {
    return T(0.0);
  }
  template <class T, class M>
  T force(const T&, const T&, M&) const {
    return T(0.0);
  }
};

/// §5.3: Willett liquid bridge with hysteresis and rupture. The parameters are fixed
/// at construction; the constants the pair loop needs (cos theta, S_c, 1/V_b) are computed
/// once there, not per pair.
class LiquidBridge {
 public:
  static constexpr bool kActive = true;
  LiquidBridge() : LiquidBridge(0.02, 20.0 * std::numbers::pi / 180.0, 14e-12) {}
  /// gamma: surface tension [N/m]; theta: contact angle [rad]; vb: bridge volume [m^3];
  /// radius_scale: the factor on E1's r wherever E5 uses it, 1 (E5 as written) or 0.5 (the
  /// E59 variant E5r, scene key liquid.radius = "reduced": r_i r_j / (r_i + r_j) in the prefactor
  /// and in Sbar). Both factors are folded into the constants below; at 1 they are exactly
  /// E5's, so the default law is bitwise unchanged.
  LiquidBridge(double gamma, double theta, double vb, double radius_scale = 1.0)
      : gamma_(gamma), theta_(theta), vb_(vb), radius_scale_(radius_scale),
        two_pi_gamma_cos_(2.0 * std::numbers::pi * gamma * std::cos(theta) * radius_scale),
        sc_(rupture_distance(vb, theta)), inv_vb_(vb > 0.0 ? radius_scale / vb : 0.0) {}
  explicit LiquidBridge(const physics::Liquid& l, double radius_scale = 1.0)
      : LiquidBridge(l.gamma, l.theta, l.vb, radius_scale) {}
  double gamma() const { return gamma_; }
  double theta() const { return theta_; }
  double vb() const { return vb_; }
  double radius_scale() const { return radius_scale_; }

  /// E4 (pair independent).
  template <class T>
  T range(const T&) const {
    return T(sc_);
  }
  /// f_max (2 r / d_p) of E5 = 2 pi r gamma cos(theta) (E3 with d = 2 r); half of it in the
  /// E59 variant (E5r).
  template <class T>
  T contact_force(const T& r) const {
    return two_pi_gamma_cos_ * r;
  }
  /// E5 with the §5.3 hysteresis: the adhesive force of a pair of effective radius r at
  /// overlap delta, and its bridge state updated.
  template <class T, class M>
  WS_HOT_INLINE T force(const T& delta, const T& r, M& bridge) const {
    const M on = update_bridge(delta, range(r), bridge);
    const T f0 = contact_force(r);
    T f = select(delta >= 0.0, f0, T(0.0));  // E5 at S = 0: constant while touching
    const M apart = on && delta < 0.0;
    if (vb_ > 0.0 && any(apart))
      f = select(apart, f0 * willett_decay(-delta * sqrt(r * inv_vb_)), f);  // E5: Sbar = S sqrt(r / V_b) (E59: r / 2)
    return select(on, f, T(0.0));
  }

 private:
  double gamma_, theta_, vb_, radius_scale_;
  double two_pi_gamma_cos_, sc_, inv_vb_;  // E5's 2 pi gamma cos(theta) and 1 / V_b, each times radius_scale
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
  template <class T>
  T scale(const T& r) const {
    return size_scaled ? 2.0 * r / d_p : T(1.0);
  }
  double contact_force(double r) const { return fmax * scale(r); }
  /// E6: S_c^lin = f_max^lin / k_c (pair independent).
  template <class T>
  T range(const T&) const {
    return T(physics::linear_range(fmax, kc));
  }
  /// E6 (E22 when size scaled) with the §5.3 hysteresis.
  template <class T, class M>
  WS_HOT_INLINE T force(const T& delta, const T& r, M& bridge) const {
    const M on = update_bridge(delta, range(r), bridge);
    // physics::linear_adhesion (E6) on T: f_max touching, f_max + k_c delta apart
    const T f = select(delta >= 0.0, T(fmax), fmax + kc * delta);
    return select(on, scale(r) * f, T(0.0));
  }
};

static_assert(AdhesionModel<NoAdhesion> && AdhesionModel<LiquidBridge> && AdhesionModel<LinearAdhesion>);

}  // namespace ws::dem::law
