// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The scene schema: every key of a scene file with its type, unit, default, range and
// description (docs/config-reference.md is generated from it). wetshear-dem validates its
// input with it; wetshear-continuum reads the same scene files (geometry, particles, liquid).
#include "common/config.hpp"
#include "common/physics/cell.hpp"

namespace ws {
const config::Schema& scene_schema();
/// The cell of a validated scene (geometry.*): the radii and H times geometry.scale, as the DEM
/// simulates them, and the wedge geometry.phi_deg in radians.
physics::CellGeometry scene_geometry(const config::Config& scene);
}  // namespace ws
