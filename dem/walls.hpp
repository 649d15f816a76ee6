// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Smooth safety walls behind the rough shells (docs/physics.md §4.1): a cylinder inside, a cylinder
// outside and a floor, acting on free particles only with the normal law (E2). They keep
// bulk particles from escaping through gaps between wall particles.
#include <cmath>

#include "dem/contact/normal.hpp"
#include "dem/vec3.hpp"

namespace ws::dem {

struct SmoothWalls {
  bool active = false;
  double r_in = 0.0;    ///< particles stay at r > r_in [m] (0: no inner wall)
  double r_out = 0.0;   ///< particles stay at r < r_out [m]
  double z_floor = 0.0; ///< particles stay at z > z_floor [m]
  law::NormalLinear normal;

  /// Force on a free particle at x with velocity v and radius r.
  WS_HOT_INLINE Vec3 force(const Vec3& x, const Vec3& v, double r) const {
    Vec3 f;
    if (!active) return f;
    const double rho = std::sqrt(x.x * x.x + x.y * x.y);
    if (rho > 0.0) {
      const Vec3 er{x.x / rho, x.y / rho, 0.0};
      const double vr = dot(v, er);
      const double d_out = rho + r - r_out;  // overlap with the outer wall
      if (d_out > 0) f += -normal.force(d_out, vr) * er;
      if (r_in > 0) {
        const double d_in = r_in - (rho - r);
        if (d_in > 0) f += normal.force(d_in, -vr) * er;
      }
    }
    const double d_floor = z_floor - (x.z - r);
    if (d_floor > 0) f.z += normal.force(d_floor, -v.z);
    return f;
  }
};

}  // namespace ws::dem
