// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The split-bottom ring shear cell (docs/physics.md §4.1): the one description of its
// geometry, shared by the DEM scene, the calibration and the continuum model.
#include <numbers>

namespace ws::physics {

/// Radii and fill height [m] of the cell and the wedge of it that is simulated [rad]. The
/// defaults are the reference cell (§4.1), the full ring.
struct CellGeometry {
  double R_o = 0.110;   ///< outer cylinder radius [m]
  double R_i = 0.0147;  ///< inner cylinder radius [m] (0: no inner cylinder)
  double R_s = 0.085;   ///< radius of the split in the bottom [m]
  double H = 0.040;     ///< fill height [m]: the nominal one, or a run's settled bed height (E20)
  double Phi = 2.0 * std::numbers::pi;  ///< wedge angle [rad] (2 pi: the full ring, no seam)

  /// The same cell filled to height h [m] (E15 at a run's measured bed height).
  CellGeometry at_height(double h) const {
    CellGeometry g = *this;
    g.H = h;
    return g;
  }
};

}  // namespace ws::physics
