// SPDX-License-Identifier: GPL-3.0-or-later
#include "continuum/geometry.hpp"

#include <fmt/format.h>

#include <cmath>
#include <vector>

#include "common/error.hpp"
#include "common/scene_schema.hpp"

namespace ws::continuum {

void validate(const CellGeometry& g) {
  std::vector<std::string> errors;
  const auto finite = [&](double v, const char* name) {
    if (!std::isfinite(v)) errors.push_back(fmt::format("geometry: {} = {} is not finite", name, v));
  };
  finite(g.R_o, "R_o");
  finite(g.R_i, "R_i");
  finite(g.R_s, "R_s");
  finite(g.H, "H");
  if (!errors.empty()) throw InputError(errors);
  if (!(g.R_i >= 0.0)) errors.push_back(fmt::format("geometry: R_i = {} m must be >= 0", g.R_i));
  if (!(g.R_s > g.R_i)) errors.push_back(fmt::format("geometry: R_s = {} m must exceed R_i = {} m", g.R_s, g.R_i));
  if (!(g.R_o > g.R_s)) errors.push_back(fmt::format("geometry: R_o = {} m must exceed R_s = {} m", g.R_o, g.R_s));
  if (!(g.H > 0.0)) errors.push_back(fmt::format("geometry: H = {} m must be > 0", g.H));
  if (!errors.empty()) throw InputError(errors);
}

CellGeometry geometry_from_scene(const config::Config& scene) {
  const CellGeometry g = scene_geometry(scene);
  validate(g);
  return g;
}

}  // namespace ws::continuum
