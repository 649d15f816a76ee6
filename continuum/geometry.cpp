// SPDX-License-Identifier: GPL-3.0-or-later
#include "continuum/geometry.hpp"

#include <fmt/format.h>

#include <cmath>
#include <vector>

#include "common/error.hpp"

namespace ws::continuum {

void CellGeometry::validate() const {
  std::vector<std::string> errors;
  const auto finite = [&](double v, const char* name) {
    if (!std::isfinite(v)) errors.push_back(fmt::format("geometry: {} = {} is not finite", name, v));
  };
  finite(R_o, "R_o");
  finite(R_i, "R_i");
  finite(R_s, "R_s");
  finite(H, "H");
  if (!errors.empty()) throw InputError(errors);
  if (!(R_i >= 0.0)) errors.push_back(fmt::format("geometry: R_i = {} m must be >= 0", R_i));
  if (!(R_s > R_i)) errors.push_back(fmt::format("geometry: R_s = {} m must exceed R_i = {} m", R_s, R_i));
  if (!(R_o > R_s)) errors.push_back(fmt::format("geometry: R_o = {} m must exceed R_s = {} m", R_o, R_s));
  if (!(H > 0.0)) errors.push_back(fmt::format("geometry: H = {} m must be > 0", H));
  if (!errors.empty()) throw InputError(errors);
}

CellGeometry geometry_from_scene(const config::Config& scene) {
  const double s = scene.real("geometry.scale");
  CellGeometry g{s * scene.real("geometry.R_o"), s * scene.real("geometry.R_i"), s * scene.real("geometry.R_s"),
                 s * scene.real("geometry.H")};
  g.validate();
  return g;
}

GeometryFactor geometry_factor(const CellGeometry& g) {
  g.validate();
  return physics::geometry_factor_parts(g.R_o, g.R_i, g.R_s, g.H);  // E15 (docs/physics.md)
}

double geometry_factor_e15(const CellGeometry& g) {
  g.validate();
  return physics::geometric_factor(g.R_o, g.R_i, g.R_s, g.H);  // E15
}

}  // namespace ws::continuum
