// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A contact law composed at compile time: Contact<Adhesion> = normal spring-dashpot (E2)
// + tangential spring with Coulomb limit (§5.2) + an adhesion law (§5.3/5.4, or none).
// evaluate() is the one place where a pair's force is computed; the pair loop and the
// two-particle scene both call it.
#include <cmath>
#include <cstdint>

#include "dem/contact/adhesion.hpp"
#include "dem/contact/normal.hpp"
#include "dem/contact/tangential.hpp"
#include "dem/vec3.hpp"

namespace ws::dem {

/// State a pair carries between steps (survives neighbour rebuilds and re-sorting).
struct PairHistory {
  Vec3 xi;                  ///< tangential spring [m] (§5.2); zeroed when the contact opens
  std::uint8_t bridge = 0;  ///< adhesive bridge exists (§5.3 hysteresis)
  bool empty() const { return bridge == 0 && xi.x == 0.0 && xi.y == 0.0 && xi.z == 0.0; }
};

/// Kinematics of both particles, with b already mapped into a's frame (seam images).
/// T: double (PairState), or Lanes<N> (one pair per lane).
template <class T, class V = vec_t<T>>
struct PairStateT {
  V xa, va, wa;
  T ra;
  V xb, vb, wb;
  T rb;
};
using PairState = PairStateT<double>;

/// What a pair does this step (T: double, PairResult; or Lanes<N>).
template <class T, class V = vec_t<T>, class M = mask_t<T>>
struct PairResultT {
  V force;               ///< total force on a [N] (on b: -force)
  V torque_a;            ///< torque on a [N m]
  V torque_b;            ///< torque on b [N m] (in a's frame)
  V contact_point;       ///< [m]
  T delta = T(0.0);      ///< overlap [m]
  T f_normal = T(0.0);   ///< net normal force along n, positive repulsive [N]
  T f_adhesive = T(0.0); ///< adhesive force magnitude [N]
  M touching = M(false);
  M interacting = M(false);  ///< touching or bridged
};
using PairResult = PairResultT<double>;

template <law::AdhesionModel Adhesion>
struct Contact {
  law::NormalLinear normal;
  law::TangentialSpring tangential;
  Adhesion adhesion;
  using AdhesionLaw = Adhesion;

  /// Interaction range beyond contact for effective radius r [m].
  double range(double r) const { return adhesion.range(r); }
  /// The adhesive force at contact for effective radius r [N] (0 without adhesion).
  double contact_force(double r) const {
    if constexpr (Adhesion::kActive) return adhesion.contact_force(r);
    else return 0.0;
  }

  PairResult evaluate(const PairState& s, PairHistory& h, double dt) const {
    PairResult out;
    evaluate(s, h, dt, out);
    return out;
  }

  /// The same into `out`, which must hold PairResult{} (zeros) on entry; a pair that does
  /// not interact only gets its flags cleared (the pair loop's hot path: most pairs in the
  /// Verlet list are not in contact).
  WS_HOT_INLINE void evaluate(const PairState& s, PairHistory& h, double dt, PairResult& out) const {
    bool bridge = h.bridge != 0;
    evaluate(s, h.xi, bridge, dt, out);
    h.bridge = bridge ? 1 : 0;
  }

  /// The pair law, written once: T = double for one pair, Lanes<N> for N pairs at once
  /// (the early returns of one pair as masks, which return only when no lane is left).
  /// xi, bridge: the pair's history (§5.2 spring, §5.3 bridge), updated. `out` holds
  /// zeros on entry; a pair that does not interact keeps them (delta aside: set once
  /// known, also for a bridge that ruptures now).
  template <class T, class V = vec_t<T>, class M = mask_t<T>>
  WS_HOT_INLINE void evaluate(const PairStateT<T>& s, V& xi, M& bridge, double dt, PairResultT<T>& out) const {
    const V d = s.xa - s.xb;
    const T dist2 = norm2(d);
    const T rsum = s.ra + s.rb;
    M done = dist2 > rsum * rsum;  // apart: only a bridge can act
    if constexpr (Adhesion::kActive) done = done && !bridge;
    xi = select(done, V{}, xi);
    out.interacting = out.touching = M(false);
    if (all(done)) return;
    done = done || dist2 == 0.0;  // coincident centres (a head-on pass-through): no normal, no force
    if (all(done)) return;
    const T dist = sqrt(dist2);
    const T delta = rsum - dist;
    out.delta = select(done, T(0.0), delta);
    const T r = law::effective_radius(s.ra, s.rb);  // E1 (docs/physics.md)
    const M ruptured = !done && delta < 0.0 && (!bridge || -delta > adhesion.range(r));
    xi = select(ruptured, V{}, xi);
    bridge = bridge && !ruptured;
    done = done || ruptured;
    if (all(done)) return;
    const M live = !done;
    const V n = (1.0 / dist) * d;  // from b to a
    const T aa = s.ra - 0.5 * delta, ab = s.rb - 0.5 * delta;
    out.contact_point = select(live, s.xa - aa * n, V{});
    const M touch = live && delta >= 0.0;
    T fn(0.0);
    V ft{};
    if (any(touch)) {
      const V vrel = s.va - s.vb;
      const T vn = dot(vrel, n);
      fn = select(touch, normal.force(delta, -vn), T(0.0));  // E2, d(delta)/dt = -v_n
      const V vt = vrel - vn * n - cross(aa * s.wa + ab * s.wb, n);
      V xt = xi;
      const V f = tangential.force(xt, n, vt, dt, fn);  // §5.2, Coulomb on the repulsive part
      ft = select(touch, f, V{});
      xi = select(touch, xt, xi);
    }
    xi = select(live && !touch, V{}, xi);  // spring deleted when the contact opens
    T fa(0.0);
    if constexpr (Adhesion::kActive) {
      M b = bridge;
      const T f = adhesion.force(delta, r, b);  // E5 / E6 with hysteresis
      fa = select(live, f, T(0.0));
      bridge = select(live, b, bridge);
    }
    out.f_adhesive = fa;
    out.f_normal = select(live, fn - fa, T(0.0));  // §5.3: net normal force
    out.force = select(live, out.f_normal * n + ft, V{});
    const V nxft = cross(n, ft);
    out.torque_a = select(live, -aa * nxft, V{});
    out.torque_b = select(live, -ab * nxft, V{});
    out.touching = touch;
    out.interacting = live && (touch || fa != 0.0);
  }
};

using DryContact = Contact<law::NoAdhesion>;
using LiquidContact = Contact<law::LiquidBridge>;
using LinearContact = Contact<law::LinearAdhesion>;

}  // namespace ws::dem
