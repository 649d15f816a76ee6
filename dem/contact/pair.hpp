#pragma once
// A contact law composed at compile time: Contact<Adhesion> = normal spring-dashpot (E2)
// + tangential spring with Coulomb limit (§5.2) + an adhesion law (§5.3/5.4, or none).
// evaluate() is the one place where a pair's force is computed; the pair loop and the
// two-particle scene both call it (STYLE.md points 1-3).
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

template <class Adhesion>
struct Contact {
  law::NormalLinear normal;
  law::TangentialSpring tangential;
  Adhesion adhesion;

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
};

using DryContact = Contact<law::NoAdhesion>;
using LiquidContact = Contact<law::LiquidBridge>;
using LinearContact = Contact<law::LinearAdhesion>;

}  // namespace ws::dem
