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
struct PairState {
  Vec3 xa, va, wa;
  double ra;
  Vec3 xb, vb, wb;
  double rb;
};

/// What a pair does this step.
struct PairResult {
  Vec3 force;          ///< total force on a [N] (on b: -force)
  Vec3 torque_a;       ///< torque on a [N m]
  Vec3 torque_b;       ///< torque on b [N m] (in a's frame)
  Vec3 contact_point;  ///< [m]
  double delta = 0;    ///< overlap [m]
  double f_normal = 0; ///< net normal force along n, positive repulsive [N]
  double f_adhesive = 0;  ///< adhesive force magnitude [N]
  bool touching = false;
  bool interacting = false;  ///< touching or bridged
};

/// PairState on SIMD lanes, one pair per lane.
struct PairStateL {
  Vec3L xa, va, wa;
  Lane ra;
  Vec3L xb, vb, wb;
  Lane rb;
};

/// PairResult on SIMD lanes.
struct PairResultL {
  Vec3L force, torque_a, torque_b, contact_point;
  Lane delta, f_normal, f_adhesive;
  LaneMask touching, interacting;
};

template <class Adhesion>
struct Contact {
  law::NormalLinear normal;
  law::TangentialSpring tangential;
  Adhesion adhesion;
  using AdhesionLaw = Adhesion;

  /// Interaction range beyond contact for effective radius r [m].
  double range(double r) const { return adhesion.range(r); }

  PairResult evaluate(const PairState& s, PairHistory& h, double dt) const {
    PairResult out;
    evaluate(s, h, dt, out);
    return out;
  }

  /// The same into `out`; a pair that does not interact only gets its flags cleared (the
  /// pair loop's hot path: most pairs in the Verlet list are not in contact).
  WS_HOT_INLINE void evaluate(const PairState& s, PairHistory& h, double dt, PairResult& out) const {
    const Vec3 d = s.xa - s.xb;
    const double dist2 = norm2(d);
    const double rsum = s.ra + s.rb;
    if (dist2 > rsum * rsum) {  // apart: only a bridge can act
      if (!Adhesion::kActive || !h.bridge) {
        h.xi = Vec3{};
        out.interacting = out.touching = false;
        return;
      }
    }
    if (dist2 == 0.0) {  // coincident centres (a head-on pass-through): no normal, no force
      out.interacting = out.touching = false;
      return;
    }
    const double dist = std::sqrt(dist2);
    const double delta = rsum - dist;
    out.delta = delta;
    const double r = law::effective_radius(s.ra, s.rb);  // E1 (docs/physics.md)
    if (delta < 0.0 && (!h.bridge || -delta > range(r))) {
      h.xi = Vec3{};
      h.bridge = 0;
      out.interacting = out.touching = false;
      return;
    }
    const Vec3 n = (1.0 / dist) * d;  // from b to a
    const double aa = s.ra - 0.5 * delta, ab = s.rb - 0.5 * delta;
    out.contact_point = s.xa - aa * n;
    double fn = 0.0;
    Vec3 ft;
    out.touching = false;
    if (delta >= 0.0) {
      const Vec3 vrel = s.va - s.vb;
      const double vn = dot(vrel, n);
      fn = normal.force(delta, -vn);  // E2, d(delta)/dt = -v_n
      const Vec3 vt = vrel - vn * n - cross(aa * s.wa + ab * s.wb, n);
      ft = tangential.force(h.xi, n, vt, dt, fn);  // §5.2, Coulomb on the repulsive part
      out.touching = true;
    } else {
      h.xi = Vec3{};  // spring deleted when the contact opens
    }
    double fa = 0.0;
    if constexpr (Adhesion::kActive) {
      bool bridge = h.bridge != 0;
      fa = adhesion.force(delta, r, bridge);  // E5 / E6 with hysteresis
      h.bridge = bridge ? 1 : 0;
    }
    out.f_adhesive = fa;
    out.f_normal = fn - fa;  // §5.3: net normal force
    out.force = out.f_normal * n + ft;
    const Vec3 nxft = cross(n, ft);
    out.torque_a = -aa * nxft;
    out.torque_b = -ab * nxft;
    out.interacting = out.touching || fa != 0.0;
  }

  /// evaluate() on SIMD lanes, one pair per lane: every lane computes what evaluate()
  /// computes for its pair, the early returns as masks (a lane that returns early there
  /// gets the same spring, bridge, flags and zero results here). xi, bridge: the pairs'
  /// history, updated.
  WS_HOT_INLINE void evaluate(const PairStateL& s, Vec3L& xi, LaneMask& bridge, double dt, PairResultL& out) const {
    const Vec3L d = s.xa - s.xb;
    const Lane dist2 = norm2(d);
    const Lane rsum = s.ra + s.rb;
    // The early returns of the scalar law, in its order.
    const LaneMask none_left = (dist2 > rsum * rsum) && (Adhesion::kActive ? !bridge : LaneMask(true));
    const LaneMask coincident = !none_left && dist2 == 0.0;
    const Lane dist = sqrt(dist2);
    const Lane delta = rsum - dist;
    const Lane r = law::effective_radius(s.ra, s.rb);
    const LaneMask ruptured = !none_left && !coincident && delta < 0.0 && (!bridge || -delta > range(0.0));
    const LaneMask live = !(none_left || coincident || ruptured);
    const Vec3L n = (1.0 / dist) * d;
    const Lane aa = s.ra - 0.5 * delta, ab = s.rb - 0.5 * delta;
    const LaneMask touch = live && delta >= 0.0;
    Lane fn(0.0);
    Vec3L ft{};
    Vec3L xi_new{};  // the spring is deleted unless the pair touches (or returns at coincidence)
    if (stdx::any_of(touch)) {
      const Vec3L vrel = s.va - s.vb;
      const Lane vn = dot(vrel, n);
      fn = select(touch, normal.force(delta, Lane(-vn)), Lane(0.0));  // E2
      const Vec3L vt = vrel - vn * n - cross(aa * s.wa + ab * s.wb, n);
      Vec3L xt = xi;
      ft = select(touch, tangential.force(xt, n, vt, dt, fn), Vec3L{});  // §5.2
      xi_new = select(touch, xt, Vec3L{});
    }
    xi = select(coincident, xi, xi_new);
    Lane fa(0.0);
    if constexpr (Adhesion::kActive) {
      LaneMask b = bridge;
      const Lane f = adhesion.force(delta, r, b);  // E5 / E6 with hysteresis
      fa = select(live, f, Lane(0.0));
      bridge = (live && b) || (!live && !ruptured && bridge);
    }
    out.delta = select(live || ruptured, delta, Lane(0.0));
    out.contact_point = select(live, s.xa - aa * n, Vec3L{});
    out.f_adhesive = fa;
    out.f_normal = select(live, fn - fa, Lane(0.0));
    out.force = select(live, out.f_normal * n + ft, Vec3L{});
    const Vec3L nxft = cross(n, ft);
    out.torque_a = select(live, -aa * nxft, Vec3L{});
    out.torque_b = select(live, -ab * nxft, Vec3L{});
    out.touching = touch;
    out.interacting = live && (touch || fa != 0.0);
  }
};

using DryContact = Contact<law::NoAdhesion>;
using LiquidContact = Contact<law::LiquidBridge>;
using LinearContact = Contact<law::LinearAdhesion>;

}  // namespace ws::dem
