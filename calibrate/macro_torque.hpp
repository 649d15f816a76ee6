// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// E14-E16 (docs/physics.md): torque from the yield law and the equivalent cohesion of a
// measured torque, from the physics core (common/physics/torque.hpp). Any consistent units:
// SI (M in m^3, stresses in Pa, torque in N m) or scaled (M* = M / d_p^3, stresses in
// f_g/d_p^2, torque in f_g d_p).
#include "common/physics/torque.hpp"

namespace ws::calib {

using physics::equivalent_cohesion;  // E16: c_eq = T_z / M - mu P_avg
using physics::geometry_factor;      // E15: M = 2 pi H (R_o^2 - R_i^2) + (2/3) pi (R_o^3 + R_i^3 - 2 R_s^3) (.M)
using physics::macro_torque;         // E14: T_z^macro = M (mu P_avg + c)

}  // namespace ws::calib
