#pragma once
#include "common/config.hpp"

namespace ws::dem {
/// The scene schema of wetshear-dem (every key: type, unit, default, range, description).
const config::Schema& scene_schema();
}  // namespace ws::dem
