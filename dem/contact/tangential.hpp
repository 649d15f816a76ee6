#pragma once
// docs/physics.md §5.2: linear tangential spring with history (Cundall-Strack) and Coulomb limit.
#include <cmath>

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
};

}  // namespace ws::dem::law
