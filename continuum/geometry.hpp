// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Split-bottom cell geometry (docs/physics.md §4.1) and the geometric torque factor M (E15).
#include <string>

#include "common/config.hpp"
#include "common/physics/cell.hpp"
#include "common/physics/torque.hpp"

namespace ws::continuum {

/// Radii and fill height of the split-bottom ring shear cell [m] (§4.1; common/physics/cell.hpp).
using physics::CellGeometry;

/// Throws InputError unless 0 <= R_i < R_s < R_o and H > 0 (all finite).
void validate(const CellGeometry& g);

/// The scene's geometry with geometry.scale applied (as dem/ simulates it), validated.
CellGeometry geometry_from_scene(const config::Config& scene);

/// E15 by parts and whole (common/physics/torque.hpp); M is the whole, as in the calibration.
using physics::GeometryFactor;
using physics::geometry_factor;

}  // namespace ws::continuum
