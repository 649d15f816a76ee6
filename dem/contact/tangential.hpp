// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// docs/physics.md §5.2: linear tangential spring with history (Cundall-Strack) and Coulomb limit.
#include "dem/contact/lanes.hpp"
#include "dem/vec3.hpp"

namespace ws::dem::law {

struct TangentialSpring {
  double kt = 120.0;       ///< tangential stiffness [N/m] (default k_t = k)
  double gammat = 0.5e-3;  ///< tangential damping [kg/s] (default gamma_t = gamma_0)
  double mu = 0.01;        ///< sliding friction coefficient mu_p [1]

  /// §5.2: advance the spring xi by the tangential relative velocity vt over dt and return
  /// the tangential force on particle i. The spring is first rotated into the tangent plane
  /// of n, keeping its length. |f_t| <= mu f_rep, f_rep the repulsive normal force (E2)
  /// alone; when sliding, xi is reset to the Coulomb-limited value. T: double, or Lanes<N>
  /// (one pair per lane; dem/contact/lanes.hpp).
  template <class T, class V = vec_t<T>>
  WS_HOT_INLINE V force(V& xi, const V& n, const V& vt, double dt, const T& f_rep) const {
    const double minus_inv_kt = -1.0 / kt;  // unconditional: a loop over pairs computes it once
    const T len2 = norm2(xi);
    const mask_t<T> some = len2 != 0.0;  // a zero spring stays zero
    V projected = xi;
    if (any(some)) {
      const V p = xi - dot(xi, n) * n;
      const T p2 = norm2(p);
      projected = select(some, select(p2 == 0.0, V{}, sqrt(len2 / p2) * p), xi);
    }
    xi = projected + dt * vt;
    V ft = -kt * xi - gammat * vt;
    const T limit = mu * select(f_rep > 0.0, f_rep, T(0.0));
    const T ft2 = norm2(ft);
    const mask_t<T> slide = ft2 > limit * limit;
    if (any(slide)) {
      const V ft_s = select(ft2 > 0.0, limit / sqrt(ft2), T(0.0)) * ft;
      xi = select(slide, minus_inv_kt * (ft_s + gammat * vt), xi);
      ft = select(slide, ft_s, ft);
    }
    return ft;
  }
};

}  // namespace ws::dem::law
