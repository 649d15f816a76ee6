// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/physics/torque.hpp"

#include <numbers>

namespace ws::physics {

GeometryFactor geometry_factor(const CellGeometry& g) {
  constexpr double pi = std::numbers::pi;
  const auto cube = [](double x) { return x * x * x; };
  const double R_o = g.R_o, R_i = g.R_i, R_s = g.R_s, H = g.H;
  GeometryFactor m;
  m.outer_wall = 2.0 * pi * H * R_o * R_o;                       // E15 (docs/physics.md), first term (+R_o^2)
  m.inner_wall = -2.0 * pi * H * R_i * R_i;                      // E15, first term (-R_i^2)
  m.rotating_bottom = 2.0 / 3.0 * pi * (cube(R_o) - cube(R_s));  // E15, second term
  m.static_bottom = -2.0 / 3.0 * pi * (cube(R_s) - cube(R_i));   // E15, second term
  m.M = 2.0 * pi * H * (R_o * R_o - R_i * R_i) + 2.0 / 3.0 * pi * (R_o * R_o * R_o + R_i * R_i * R_i - 2.0 * R_s * R_s * R_s);  // E15
  return m;
}

}  // namespace ws::physics
