// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// E8 (docs/physics.md): the yield law tau* = mu P* + c* fitted to the shear band's points
// with P* > P*_min (§7.1).
#include <vector>

#include "calibrate/least_squares.hpp"

namespace ws::calib {

inline constexpr double kDefaultPMin = 4.42;  ///< §7.1 reference P*_min

struct YieldFit {
  double mu = 0.0, mu_se = 0.0;  ///< macroscopic friction
  double c = 0.0, c_se = 0.0;    ///< cohesion c* (scaled)
  double p_min = kDefaultPMin;
  FitResult fit;                 ///< parameters "mu", "c"
};

/// Fit (E8) to the points (p_star[i], tau_star[i]) with p_star > p_min.
/// Throws InputError for NaN, fewer than 2 points above p_min, or all P* equal.
YieldFit fit_yield(const std::vector<double>& p_star, const std::vector<double>& tau_star,
                   double p_min = kDefaultPMin, const LossSpec& loss = {});

}  // namespace ws::calib
