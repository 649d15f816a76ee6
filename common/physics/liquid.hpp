// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The liquid of the bridges (docs/physics.md §5.3, E3-E5) as one value type in SI units, and
// the one conversion from the units of the scene keys (liquid.vb_nl, liquid.gamma,
// liquid.theta_deg; docs/config-reference.md) into it.
#include "common/physics/scaling.hpp"

namespace ws::physics {

struct Liquid {
  double vb = 0.0;     ///< bridge volume V_b [m^3]
  double gamma = 0.0;  ///< surface tension [N/m]
  double theta = 0.0;  ///< contact angle [rad]

  /// From the keys' units: V_b in nanolitres, gamma in N/m, theta in degrees.
  static Liquid from_keys(double vb_nl, double gamma, double theta_deg) {
    return {vb_nl * kNanolitre, gamma, theta_deg * kDegree};
  }
};

}  // namespace ws::physics
