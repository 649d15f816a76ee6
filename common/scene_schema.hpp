// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The scene schema: every key of a scene file with its type, unit, default, range and
// description (docs/config-reference.md is generated from it). wetshear-dem validates its
// input with it; wetshear-continuum reads the same scene files (geometry, particles, liquid).
#include "common/config.hpp"

namespace ws {
const config::Schema& scene_schema();
}  // namespace ws
