// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// docs/physics.md §7.2: the geometric factor M of the split-bottom cell (E15), the torque from
// the yield law (E14) and the equivalent cohesion of a measured torque (E16). Any consistent
// units: SI (lengths in m, M in m^3, stresses in Pa, torque in N m) or scaled (M* = M / d_p^3,
// stresses in f_g / d_p^2, torque in f_g d_p).
#include "common/physics/cell.hpp"

namespace ws::physics {

/// E15 split into the boundary surfaces it sums over. With a uniform yield stress tau on every
/// boundary, each part times tau is the torque that surface transmits; rotating parts count +,
/// static parts - (as the net torque of E9):
///   outer wall       +2 pi H R_o^2
///   inner wall       -2 pi H R_i^2
///   rotating bottom  +(2/3) pi (R_o^3 - R_s^3)   (annulus R_s < r < R_o)
///   static bottom    -(2/3) pi (R_s^3 - R_i^3)   (annulus R_i < r < R_s)
struct GeometryFactor {
  double outer_wall = 0.0;
  double inner_wall = 0.0;
  double rotating_bottom = 0.0;
  double static_bottom = 0.0;
  /// E15 in its printed form, M = 2 pi H (R_o^2 - R_i^2) + (2/3) pi (R_o^3 + R_i^3 - 2 R_s^3):
  /// the M of every stage (calibration and continuum). The four parts sum to it up to round-off
  /// (the last bits); they say where the torque acts, M is what the laws use.
  double M = 0.0;
};

/// E15 for the cell g, by parts and whole; g.H is the filling height (the measured bed height
/// of a run, E20; CellGeometry::at_height). No checks: the callers validate their geometry.
GeometryFactor geometry_factor(const CellGeometry& g);

/// E14: T_z^macro = M (mu P_avg + c), on the footing of the net torque of E9.
inline double macro_torque(double M, double mu, double p_avg, double c) { return M * (mu * p_avg + c); }

/// E16: c_eq = T_z / M - mu P_avg, T_z the measured net torque (E9).
inline double equivalent_cohesion(double torque, double M, double mu, double p_avg) { return torque / M - mu * p_avg; }

}  // namespace ws::physics
