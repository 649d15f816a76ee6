// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Split-bottom cell geometry (docs/physics.md §4.1) and the geometric torque factor M (E15).
#include <string>

#include "common/config.hpp"
#include "common/physics/torque.hpp"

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

/// E15 by parts (common/physics/torque.hpp).
using physics::GeometryFactor;

/// E15 by parts for a validated geometry (throws InputError otherwise).
GeometryFactor geometry_factor(const CellGeometry& g);

/// E15 evaluated directly in its printed form (a cross-check of the parts).
double geometry_factor_e15(const CellGeometry& g);

}  // namespace ws::continuum
