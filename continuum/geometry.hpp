#pragma once
// Split-bottom cell geometry (docs/physics.md §4.1) and the geometric torque factor M (E15).
#include <string>

#include "common/config.hpp"

namespace ws::continuum {

/// Radii and fill height of the split-bottom ring shear cell [m] (§4.1).
struct CellGeometry {
  double R_o = 0.110;   ///< outer cylinder radius [m]
  double R_i = 0.0147;  ///< inner cylinder radius [m] (0: no inner cylinder)
  double R_s = 0.085;   ///< radius of the split in the bottom [m]
  double H = 0.040;     ///< fill height [m]

  /// Throws InputError unless 0 <= R_i < R_s < R_o and H > 0 (all finite).
  void validate() const;
};

/// The scene's geometry with geometry.scale applied (as dem/ simulates it).
CellGeometry geometry_from_scene(const config::Config& scene);

/// E15 split into the boundary surfaces it sums over [m^3]. With a uniform
/// yield stress tau on every boundary, each part times tau is the torque that
/// surface transmits; rotating parts count +, static parts - (as the torque
/// difference of E9):
///   outer wall       +2 pi H R_o^2
///   inner wall       -2 pi H R_i^2
///   rotating bottom  +(2/3) pi (R_o^3 - R_s^3)   (annulus R_s < r < R_o)
///   static bottom    -(2/3) pi (R_s^3 - R_i^3)   (annulus R_i < r < R_s)
struct GeometryFactor {
  double outer_wall = 0.0;
  double inner_wall = 0.0;
  double rotating_bottom = 0.0;
  double static_bottom = 0.0;
  /// E15: M = 2 pi H (R_o^2 - R_i^2) + (2/3) pi (R_o^3 + R_i^3 - 2 R_s^3).
  double total() const { return outer_wall + inner_wall + rotating_bottom + static_bottom; }
};

GeometryFactor geometry_factor(const CellGeometry& g);

/// E15 evaluated directly in its printed form (a cross-check of the parts).
double geometry_factor_e15(const CellGeometry& g);

}  // namespace ws::continuum
