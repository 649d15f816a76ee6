#include "continuum/geometry.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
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
  constexpr double pi = std::numbers::pi;
  const auto cube = [](double x) { return x * x * x; };
  GeometryFactor m;
  m.outer_wall = 2.0 * pi * g.H * g.R_o * g.R_o;                       // E15 (docs/physics.md), first term (+R_o^2)
  m.inner_wall = -2.0 * pi * g.H * g.R_i * g.R_i;                      // E15, first term (-R_i^2)
  m.rotating_bottom = 2.0 / 3.0 * pi * (cube(g.R_o) - cube(g.R_s));    // E15, second term
  m.static_bottom = -2.0 / 3.0 * pi * (cube(g.R_s) - cube(g.R_i));     // E15, second term
  return m;
}

double geometry_factor_e15(const CellGeometry& g) {
  g.validate();
  constexpr double pi = std::numbers::pi;
  // E15
  return 2.0 * pi * g.H * (g.R_o * g.R_o - g.R_i * g.R_i) +
         2.0 / 3.0 * pi * (g.R_o * g.R_o * g.R_o + g.R_i * g.R_i * g.R_i - 2.0 * g.R_s * g.R_s * g.R_s);
}

}  // namespace ws::continuum
