#include "calibrate/macro_torque.hpp"

#include <numbers>

namespace ws::calib {

double geometric_factor(double R_o, double R_i, double R_s, double H) {
  constexpr double pi = std::numbers::pi;
  // E15 (docs/physics.md)
  return 2.0 * pi * H * (R_o * R_o - R_i * R_i) + (2.0 / 3.0) * pi * (R_o * R_o * R_o + R_i * R_i * R_i - 2.0 * R_s * R_s * R_s);
}

}  // namespace ws::calib
