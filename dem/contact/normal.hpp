// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// docs/physics.md §5.1: normal linear spring-dashpot.
#include "common/physics/contact.hpp"

namespace ws::dem::law {

using physics::effective_radius;  // E1, common/physics/contact.hpp

struct NormalLinear {
  double k = 120.0;        ///< normal stiffness [N/m]
  double gamma0 = 0.5e-3;  ///< normal viscous damping [kg/s]

  /// E2: f_n = k delta + gamma_0 d(delta)/dt, for delta > 0 (positive = repulsive).
  template <class T>
  constexpr T force(T delta, T delta_dot) const {
    return k * delta + gamma0 * delta_dot;
  }
};

}  // namespace ws::dem::law
