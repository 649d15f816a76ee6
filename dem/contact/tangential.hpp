// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// docs/physics.md §5.2: linear tangential spring with history (Cundall-Strack) and Coulomb limit.
#include <cmath>

#include "dem/contact/lanes.hpp"
#include "dem/vec3.hpp"

namespace ws::dem::law {

struct TangentialSpring {
  double kt = 120.0;       ///< tangential stiffness [N/m] (default k_t = k)
  double gammat = 0.5e-3;  ///< tangential damping [kg/s] (default gamma_t = gamma_0)
  double mu = 0.01;        ///< sliding friction coefficient mu_p [1]

  /// Rotate the spring xi into the tangent plane of n, keeping its length.
  WS_HOT_INLINE static Vec3 project(const Vec3& xi, const Vec3& n) {
    const double len2 = norm2(xi);
    if (len2 == 0.0) return xi;
    Vec3 p = xi - dot(xi, n) * n;
    const double p2 = norm2(p);
    if (p2 == 0.0) return Vec3{};
    return std::sqrt(len2 / p2) * p;
  }

  /// §5.2: advance the spring by the tangential relative velocity vt over dt and
  /// return the tangential force on particle i. |f_t| <= mu f_rep, f_rep the repulsive
  /// normal force (E2) alone; when sliding, xi is reset to the Coulomb-limited value.
  WS_HOT_INLINE Vec3 force(Vec3& xi, const Vec3& n, const Vec3& vt, double dt, double f_rep) const {
    const double minus_inv_kt = -1.0 / kt;  // unconditional: a loop over pairs computes it once
    xi = project(xi, n) + dt * vt;
    Vec3 ft = -kt * xi - gammat * vt;
    const double limit = mu * (f_rep > 0.0 ? f_rep : 0.0);
    const double ft2 = norm2(ft);
    if (ft2 > limit * limit) {
      ft = (ft2 > 0.0 ? limit / std::sqrt(ft2) : 0.0) * ft;
      xi = minus_inv_kt * (ft + gammat * vt);
    }
    return ft;
  }

  /// force() on SIMD lanes (one pair per lane, the same operations; the branches as masks).
  WS_HOT_INLINE Vec3L force(Vec3L& xi, const Vec3L& n, const Vec3L& vt, double dt, const Lane& f_rep) const {
    const double minus_inv_kt = -1.0 / kt;
    const Lane len2 = norm2(xi);
    const Vec3L p = xi - dot(xi, n) * n;
    const Lane p2 = norm2(p);
    const Vec3L projected = select(len2 == 0.0, xi, select(p2 == 0.0, Vec3L{}, sqrt(len2 / p2) * p));
    xi = projected + Lane(dt) * vt;
    Vec3L ft = Lane(-kt) * xi - Lane(gammat) * vt;
    const Lane limit = mu * select(f_rep > 0.0, f_rep, Lane(0.0));
    const Lane ft2 = norm2(ft);
    const LaneMask slide = ft2 > limit * limit;
    if (stdx::any_of(slide)) {
      const Vec3L ft_s = select(ft2 > 0.0, limit / sqrt(ft2), Lane(0.0)) * ft;
      xi = select(slide, Lane(minus_inv_kt) * (ft_s + Lane(gammat) * vt), xi);
      ft = select(slide, ft_s, ft);
    }
    return ft;
  }
};

}  // namespace ws::dem::law
